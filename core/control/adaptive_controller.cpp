#include "control/adaptive_controller.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {
namespace {

bool finiteNonNeg(double v) { return std::isfinite(v) && v >= 0.0; }

std::optional<std::string> checkBounds(const char* name, double lo, double init, double hi) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && std::isfinite(init)))
    return std::string("adaptive ") + name + ": bounds and initial value must be finite";
  if (!(lo <= init && init <= hi))
    return std::string("adaptive ") + name + ": initial value must lie within [min, max]";
  return std::nullopt;
}

bool atBound(double v, double lo, double hi) {
  const auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(b), 1e-300); };
  return v <= lo || v >= hi || near(v, lo) || near(v, hi);
}

bool finite(const AdaptiveEstimates& e) {
  return std::isfinite(e.psi) && std::isfinite(e.b) && std::isfinite(e.H) && std::isfinite(e.theta[0]) &&
         std::isfinite(e.theta[1]) && std::isfinite(e.theta[2]);
}

}  // namespace

const char* adaptationVariantName(AdaptationVariant v) noexcept {
  switch (v) {
    case AdaptationVariant::Literal:
      return "literal";
    case AdaptationVariant::Projection:
      return "projection";
    case AdaptationVariant::DesiredCompensation:
      return "desired-compensation";
  }
  return "?";
}

std::optional<AdaptationVariant> parseAdaptationVariant(std::string_view name) noexcept {
  for (AdaptationVariant v : kAllAdaptationVariants)
    if (name == adaptationVariantName(v)) return v;
  return std::nullopt;
}

const char* estimateName(std::size_t index) noexcept {
  static constexpr const char* kNames[kEstimateCount] = {"psi", "b", "H", "theta_1", "theta_2", "theta_3"};
  return index < kEstimateCount ? kNames[index] : "?";
}

std::array<bool, kEstimateCount> estimatesAtBound(const AdaptiveEstimates& e, const AdaptiveGains& g) noexcept {
  std::array<bool, kEstimateCount> r{};
  if (g.variant == AdaptationVariant::Literal) return r;
  r[0] = atBound(e.psi, g.lower.psi, g.upper.psi);
  r[1] = atBound(e.b, g.lower.b, g.upper.b);
  r[2] = atBound(e.H, g.lower.H, g.upper.H);
  for (std::size_t i = 0; i < 3; ++i) r[3 + i] = atBound(e.theta[i], g.lower.theta[i], g.upper.theta[i]);
  return r;
}

std::optional<std::string> validate(const AdaptiveGains& g, double control_rate_hz) {
  if (!(std::isfinite(g.k_per_s) && g.k_per_s > 0.0)) return "adaptive k must be > 0 1/s";
  if (!(std::isfinite(g.lambda_per_s) && g.lambda_per_s > 0.0)) return "adaptive lambda must be > 0 1/s";
  for (double v : {g.delta, g.mu, g.rho, g.gamma[0], g.gamma[1], g.gamma[2]})
    if (!finiteNonNeg(v)) return "adaptive estimating gains (delta, mu, rho, gamma_i) must be finite and >= 0";
  for (double v : {g.sigma_psi_per_s, g.sigma_b_per_s, g.sigma_H_per_s, g.sigma_theta_per_s[0], g.sigma_theta_per_s[1],
                   g.sigma_theta_per_s[2]})
    if (!finiteNonNeg(v)) return "adaptive leakage sigma must be finite and >= 0 1/s";
  if (!parseAdaptationVariant(adaptationVariantName(g.variant)))
    return "adaptive variant must be literal, projection or desired-compensation";
  if (!(std::isfinite(g.initial.psi) && g.initial.psi > 0.0))
    return "adaptive initial psi must be > 0 (psi^ = 0 would cut the control)";
  // The literal law has no bounds: whatever they hold is not used.
  if (g.variant != AdaptationVariant::Literal) {
    if (auto e = checkBounds("psi", g.lower.psi, g.initial.psi, g.upper.psi)) return e;
    if (!(g.lower.psi > 0.0)) return "adaptive psi lower bound must be > 0 (psi^ = 0 would cut the control)";
    if (auto e = checkBounds("b", g.lower.b, g.initial.b, g.upper.b)) return e;
    if (auto e = checkBounds("H", g.lower.H, g.initial.H, g.upper.H)) return e;
    for (std::size_t i = 0; i < 3; ++i)
      if (auto e = checkBounds("theta", g.lower.theta[i], g.initial.theta[i], g.upper.theta[i])) return e;
  } else if (!(std::isfinite(g.initial.b) && std::isfinite(g.initial.H) && std::isfinite(g.initial.theta[0]) &&
               std::isfinite(g.initial.theta[1]) && std::isfinite(g.initial.theta[2]))) {
    return "adaptive initial estimates must be finite";
  }
  if (!finiteNonNeg(g.dead_zone_rad_s)) return "adaptive dead zone must be finite and >= 0 rad/s";
  if (!finiteNonNeg(g.boundary_layer_rad_s)) return "adaptive boundary layer must be finite and >= 0 rad/s";
  for (double f : {g.joint_velocity_cutoff_hz, g.proximal_cutoff_hz})
    if (auto why = DerivativeEstimator::checkCutoff(f, control_rate_hz))
      return "adaptive derivative filter cutoffs " + *why;
  if (!(std::isfinite(g.output_limit_Nm) && g.output_limit_Nm > 0.0)) return "adaptive output limit must be > 0 N m";
  if (auto s = validate(g.speed)) return s;
  return std::nullopt;
}

AdaptiveGains withFiltersForRate(AdaptiveGains g, double control_rate_hz) noexcept {
  g.joint_velocity_cutoff_hz = DerivativeEstimator::cutoffForRate(g.joint_velocity_cutoff_hz, control_rate_hz);
  g.proximal_cutoff_hz = DerivativeEstimator::cutoffForRate(g.proximal_cutoff_hz, control_rate_hz);
  return g;
}

AdaptiveController::AdaptiveController(const AdaptiveGains& g)
    : g_(g), est_(g.initial), joint_(g.joint_velocity_cutoff_hz), proximal_(g.proximal_cutoff_hz), speed_(g.speed) {}

void AdaptiveController::reset() noexcept {
  est_ = g_.initial;
  joint_ = DerivativeEstimator(g_.joint_velocity_cutoff_hz);
  proximal_ = DerivativeEstimator(g_.proximal_cutoff_hz);
  speed_.reset();
  z1_ = z2_ = u_bar_ = 0.0;
  steps_ = psi_at_upper_ = 0;
  at_bound_ = {};
  diverged_ = false;
}

void AdaptiveController::setGains(const AdaptiveGains& g) noexcept {
  g_ = g;
  joint_.setCutoffHz(g.joint_velocity_cutoff_hz);
  proximal_.setCutoffHz(g.proximal_cutoff_hz);
  speed_.setGains(g.speed);
}

void AdaptiveController::track(const ControlInput& in, double /*applied_torque_Nm*/) noexcept {
  joint_.update(in.joint_angle_rad, in.dt_s);
  proximal_.update(in.proximal_angle_rad, in.dt_s);
  z1_ = in.joint_angle_rad - in.ref.angle_rad;
  z2_ = (joint_.velocity() - in.ref.velocity_rad_s) + g_.lambda_per_s * z1_;
  speed_.step(z1_, in.dt_s);
}

ControlOutput AdaptiveController::step(const ControlInput& in) noexcept {
  const double dt = in.dt_s;
  joint_.update(in.joint_angle_rad, dt);
  proximal_.update(in.proximal_angle_rad, dt);

  const double x1 = in.joint_angle_rad;
  const double x2 = joint_.velocity();
  const std::array<double, 3> xi{in.proximal_angle_rad, proximal_.velocity(), proximal_.acceleration()};
  const double lam = g_.lambda_per_s;

  z1_ = x1 - in.ref.angle_rad;
  z2_ = (x2 - in.ref.velocity_rad_s) + lam * z1_;

  const double sgn = g_.boundary_layer_rad_s > 0.0 ? std::clamp(z2_ / g_.boundary_layer_rad_s, -1.0, 1.0)
                                                   : static_cast<double>((z2_ > 0.0) - (z2_ < 0.0));
  double theta_xi = 0.0;
  for (std::size_t i = 0; i < 3; ++i) theta_xi += est_.theta[i] * xi[i];
  const double u_bar =
      -(g_.k_per_s + lam) * z2_ + (lam * lam - 1.0) * z1_ + in.ref.accel_rad_s2 + est_.b * x2 + theta_xi - est_.H * sgn;

  u_bar_ = u_bar;
  ControlOutput out;  // 0 N m, 0 speed limit: what a diverged law commands
  const double cmd = est_.psi * u_bar;
  if (diverged_ || std::isnan(cmd) || !std::isfinite(u_bar)) {
    diverged_ = true;
    return out;
  }
  out.torque_cmd_Nm = std::clamp(cmd, -g_.output_limit_Nm, g_.output_limit_Nm);
  out.speed_limit_motor_rad_s = speed_.step(z1_, dt);

  // Update laws (16) or their modification (AdaptationVariant), forward Euler.
  const bool literal = g_.variant == AdaptationVariant::Literal;
  const bool desired = g_.variant == AdaptationVariant::DesiredCompensation;
  // z2 as the update laws see it: the dead zone removes its noise floor (the control still uses z2).
  const double dz = literal ? 0.0 : g_.dead_zone_rad_s;
  const double z2a = dz > 0.0 ? z2_ - std::clamp(z2_, -dz, dz) : z2_;
  const double reg_psi = desired ? in.ref.accel_rad_s2 + est_.b * in.ref.velocity_rad_s + theta_xi : u_bar;
  const double reg_b = desired ? in.ref.velocity_rad_s : x2;
  // Leakage toward 0 as printed; toward the initial estimates in the desired-compensation law.
  const AdaptiveEstimates zero{};
  const AdaptiveEstimates& to = desired ? g_.initial : zero;
  const AdaptiveEstimates before = est_;
  est_.psi += dt * (-g_.delta * z2a * reg_psi - g_.sigma_psi_per_s * (est_.psi - to.psi));
  est_.b += dt * (-g_.rho * z2a * reg_b - g_.sigma_b_per_s * (est_.b - to.b));
  est_.H += dt * (g_.mu * std::abs(z2a) - g_.sigma_H_per_s * (est_.H - to.H));
  for (std::size_t i = 0; i < 3; ++i)
    est_.theta[i] += dt * (-g_.gamma[i] * z2a * xi[i] - g_.sigma_theta_per_s[i] * (est_.theta[i] - to.theta[i]));
  if (!finite(est_)) {  // kept at the last finite values, so that what is recorded stays readable
    est_ = before;
    diverged_ = true;
  }

  ++steps_;
  if (!literal) {
    if (est_.psi >= g_.upper.psi) ++psi_at_upper_;
    est_.psi = std::clamp(est_.psi, g_.lower.psi, g_.upper.psi);
    est_.b = std::clamp(est_.b, g_.lower.b, g_.upper.b);
    est_.H = std::clamp(est_.H, g_.lower.H, g_.upper.H);
    for (std::size_t i = 0; i < 3; ++i) est_.theta[i] = std::clamp(est_.theta[i], g_.lower.theta[i], g_.upper.theta[i]);
    const std::array<bool, kEstimateCount> at = estimatesAtBound(est_, g_);
    for (std::size_t i = 0; i < kEstimateCount; ++i) at_bound_[i] += at[i] ? 1u : 0u;
  }
  return out;
}

}  // namespace rrf
