#pragma once
// The paper's robust adaptive controller, Eqs. 12-16, in SI units (see paper_presets.hpp for Table 1
// converted from the paper's units; docs/adaptive-law.md for the variants and the measurements behind
// the default):
//   z1 = x1 - phi_r,   z2 = z1' + lambda z1                                              (12)
//   u_c = psi^ u_bar
//   u_bar = -(k + lambda) z2 + (lambda^2 - 1) z1 + phi_r'' + b^ x2 + sum theta^_i xi_i - H^ sgn(z2)  (15)
//   psi^' = -delta z2 u_bar - sigma_psi psi^      b^' = -rho z2 x2 - sigma_b b^
//   H^'   =  mu |z2| - sigma_H H^                 theta^_i' = -gamma_i z2 xi_i - sigma_i theta^_i     (16)
// with xi = (phi_p, phi_p', phi_p''). x2 = phi' and xi_2, xi_3 come from the SVF estimator
// (derivative_estimator.hpp) on the joint and proximal encoders. The estimates integrate with forward
// Euler once per control step. psi = 1/alpha is the code's name for the inverse control gain.
//
// How the estimates are updated is AdaptiveGains::variant (AdaptationVariant below). Common to all:
// - optional boundary layer: sgn(z2) becomes sat(z2 / phi_bl) when phi_bl > 0;
// - output clamp at the drive's torque limit;
// - a non-finite estimate or virtual control (a diverged law) never reaches the drive: the law latches
//   diverged(), commands 0 N m with a 0 speed limit (the drive brakes) until reset(), and the engine's
//   supervisor then trips on the tracking error it leaves.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "control/controller.hpp"
#include "control/derivative_estimator.hpp"
#include "control/speed_limit_law.hpp"

namespace rrf {

struct AdaptiveEstimates {
  double psi = 0.0;               // N m per rad/s^2: estimate of 1/alpha
  double b = 0.0;                 // 1/s: viscous term nu/J
  double H = 0.0;                 // rad/s^2: bound of hysteresis + offset friction
  std::array<double, 3> theta{};  // 1/s^2, 1/s, 1: proximal stiffness, damping, inertia over J
};

// How the update laws (16) run. Names as parseAdaptationVariant() reads them.
enum class AdaptationVariant : std::uint8_t {
  // "literal": Eqs. 12-16 exactly as printed: no projection, no dead zone, leakage toward 0. Only the
  // output clamp. On the twin psi^ climbs without bound (the +delta (k + lambda) z2^2 term of
  // -delta z2 u_bar, fed by encoder noise in z2) and the command saturates (docs/adaptive-law.md).
  Literal,
  // "projection": (16), then every estimate clipped to [lower, upper] after each Euler step (the
  // discrete form of the projection operator, Ioannou & Sun 1996, "Robust Adaptive Control", sec. 8.5.2).
  // The dead zone applies when dead_zone_rad_s > 0. With the bounds of
  // legacyProjectionBounds() (paper_presets.hpp) this is the project's former law.
  Projection,
  // "desired-compensation": the regressors of psi^ and b^ built from the reference instead of the
  // measured, noisy states (the desired compensation adaptation law, Sadegh & Horowitz 1990, "Stability
  // and robustness analysis of a class of adaptive controllers for robotic manipulators", Int. J.
  // Robotics Research 9(3)), with leakage toward the initial estimates (sigma-modification toward a
  // prior, Ioannou & Kokotovic 1983; Ioannou & Sun 1996 sec. 8.4.1), a dead zone on z2 (Peterson &
  // Narendra 1982; Ioannou & Sun 1996 sec. 8.4.4) and the projection above as a last safety net:
  //   u_d   = phi_r'' + b^ phi_r' + sum theta^_i xi_i            (the feed-forward part of u_bar)
  //   z2_dz = z2 - sat(z2, dead_zone)  i.e. 0 inside |z2| <= dead_zone, shifted outside
  //   psi^' = -delta z2_dz u_d      - sigma_psi (psi^ - psi_0)
  //   b^'   = -rho   z2_dz phi_r'   - sigma_b   (b^ - b_0)
  //   H^'   =  mu   |z2_dz|         - sigma_H   (H^ - H_0)
  //   theta^_i' = -gamma_i z2_dz xi_i - sigma_i (theta^_i - theta_i0)
  // Why: -delta z2 u_bar holds -(k + lambda) z2, so E[z2 u_bar] contains -(k + lambda) E[n^2] < 0 for
  // the velocity noise n in z2 and psi^ is pushed up whatever the tracking; likewise -rho z2 x2 holds
  // -rho E[n^2] and pushes b^ down. The reference carries no encoder noise, so those biases vanish and
  // only the correlation of z2 with the feed-forward (a real gain or damping error) moves the estimates.
  // Leakage toward the initial values keeps them bounded (|x - x0| <= F / sigma) without dragging them
  // to 0, and the dead zone keeps the noise floor of |z2| from ratcheting H^ up.
  DesiredCompensation,
};
inline constexpr std::array<AdaptationVariant, 3> kAllAdaptationVariants{
    AdaptationVariant::Literal, AdaptationVariant::Projection, AdaptationVariant::DesiredCompensation};
// "literal" | "projection" | "desired-compensation"
const char* adaptationVariantName(AdaptationVariant v) noexcept;
// The inverse of adaptationVariantName(); nullopt for anything else.
std::optional<AdaptationVariant> parseAdaptationVariant(std::string_view name) noexcept;

// Which estimate is at a bound, by index: psi, b, H, theta_1, theta_2, theta_3.
enum class EstimateIndex : std::uint8_t { Psi, B, H, Theta1, Theta2, Theta3 };
inline constexpr std::size_t kEstimateCount = 6;
const char* estimateName(std::size_t index) noexcept;  // "psi", "b", "H", "theta_1", "theta_2", "theta_3"

struct AdaptiveGains {
  double k_per_s = 300.0;
  double lambda_per_s = 3.5;
  double delta = 0.0;             // psi adaptation
  double mu = 0.0;                // H adaptation
  double rho = 0.0;               // b adaptation
  std::array<double, 3> gamma{};  // theta adaptation
  double sigma_psi_per_s = 0.01;  // leakage
  double sigma_b_per_s = 0.01;
  double sigma_H_per_s = 0.01;
  std::array<double, 3> sigma_theta_per_s{0.01, 0.01, 0.01};
  AdaptiveEstimates initial;
  AdaptiveEstimates lower;  // projection bounds (every variant but literal); see paper_presets.hpp
  AdaptiveEstimates upper;
  // Projection: what a set built field by field meant before the variants; adaptiveFromPaper() sets the
  // default law (paper_presets.hpp).
  AdaptationVariant variant = AdaptationVariant::Projection;
  // Dead zone on z2 of the update laws (not of the control): 0 = none. Every variant but literal.
  double dead_zone_rad_s = 0.0;
  double boundary_layer_rad_s = 0.0;  // 0: sign(z2) as in the paper
  double joint_velocity_cutoff_hz = 100.0;
  double proximal_cutoff_hz = 50.0;
  double output_limit_Nm = 20.0;
  SpeedLimitGains speed;
};

std::optional<std::string> validate(const AdaptiveGains& g, double control_rate_hz);

// Which estimates sit at (or beyond) their projection bounds, by index (estimateName(i)), within a
// relative 1e-9 of the bound (the projection puts them exactly on it). All false for the literal variant,
// which has no bounds. Pure and real-time safe: for "time at bound" figures from recorded samples.
std::array<bool, kEstimateCount> estimatesAtBound(const AdaptiveEstimates& e, const AdaptiveGains& g) noexcept;
// g with its filters' cutoffs lowered where the control rate needs it (DerivativeEstimator::cutoffForRate).
AdaptiveGains withFiltersForRate(AdaptiveGains g, double control_rate_hz) noexcept;

class AdaptiveController final : public Controller {
 public:
  explicit AdaptiveController(const AdaptiveGains& g);

  ControlOutput step(const ControlInput& in) noexcept override;
  // Keeps the derivative estimators warm; the estimates stay frozen (no adaptation on a joint it does
  // not drive). The law has no integrator to back-calculate: the axis blends its output in instead.
  void track(const ControlInput& in, double applied_torque_Nm) noexcept override;
  void reset() noexcept override;
  std::string_view name() const noexcept override { return "adaptive"; }

  // Takes effect at the next step; the estimates carry over (bumpless). Real-time safe.
  void setGains(const AdaptiveGains& g) noexcept;
  const AdaptiveGains& gains() const noexcept { return g_; }

  // Readable every cycle.
  const AdaptiveEstimates& estimates() const noexcept { return est_; }
  double z1() const noexcept { return z1_; }
  double z2() const noexcept { return z2_; }
  // The last step's virtual control and estimated derivatives (x2 = phi', xi_2 = phi_p', xi_3 = phi_p'').
  double uBar() const noexcept { return u_bar_; }
  // Share of steps since reset() that ended with psi^ held at its upper projection bound.
  double psiAtUpperBoundFraction() const noexcept {
    return steps_ ? static_cast<double>(psi_at_upper_) / static_cast<double>(steps_) : 0.0;
  }
  // Share of steps since reset() that ended with estimate i (estimateName(i)) at one of its bounds.
  double atBoundFraction(std::size_t index) const noexcept {
    return steps_ && index < kEstimateCount ? static_cast<double>(at_bound_[index]) / static_cast<double>(steps_) : 0.0;
  }
  // A non-finite estimate or virtual control appeared: the law commands 0 until reset().
  bool diverged() const noexcept { return diverged_; }
  double jointVelocity() const noexcept { return joint_.velocity(); }
  double proximalVelocity() const noexcept { return proximal_.velocity(); }
  double proximalAcceleration() const noexcept { return proximal_.acceleration(); }

 private:
  AdaptiveGains g_;
  AdaptiveEstimates est_;
  DerivativeEstimator joint_;
  DerivativeEstimator proximal_;
  SpeedLimitLaw speed_;
  double z1_ = 0.0;
  double z2_ = 0.0;
  double u_bar_ = 0.0;
  std::uint64_t steps_ = 0;
  std::uint64_t psi_at_upper_ = 0;
  std::array<std::uint64_t, kEstimateCount> at_bound_{};
  bool diverged_ = false;
};

}  // namespace rrf
