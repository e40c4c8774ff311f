#pragma once
// The paper's gains (Tables 1-2) in the paper's own units, and the one place where they become SI.
//
// The paper does not state its units. The convention that makes its numbers self-consistent
// (docs/paper-units.md, the project's assumption, confirmed by the twin's calibration, docs/digital-twin.md):
// - output-side angles (phi, phi_r, e, z1, z2, x2, phi_r'') in DEGREES;
// - proximal signals xi = (phi_p, phi_p', phi_p'') in RADIANS (taken in degrees, Table 1's gamma_i
//   adapt theta about 3000x faster and the loop diverges: kept as an option to show it, xi_in_degrees);
// - u_c in the rig's drive command unit: 1 unit = command_unit_Nm of actuator torque at the proximal
//   pulley (the DAC scaling of the paper's drive; 0.1 N m on the default twin, so that alpha = A/J is
//   about 100 deg/s^2 per unit as Table 1's psi_0 = 0.01 implies).
// With D = 180/pi and C = command_unit_Nm the conversions are
//   PID:      K = C D K_p,  K_I = C D K_I,p,  K_D = C D K_D,p
//   adaptive: psi = C D psi_p, H = H_p / D, theta_i = theta_i,p / D (xi in rad), b = b_p,
//             delta = C D^3 delta_p, rho = D^2 rho_p, mu = mu_p, gamma_i = gamma_i,p (xi in rad),
//             k, lambda and the leakages sigma (1/s) unchanged.
#include <array>

#include "control/adaptive_controller.hpp"
#include "control/pid_controller.hpp"

namespace rrf {

struct PaperUnitConvention {
  double command_unit_Nm = 0.1;
  bool xi_in_degrees = false;
  // The alternative the project rejected: every angle in radians (D = 1 below). Kept so that its Table 3
  // can be run (rrf-trial paper --angle-unit rad; docs/digital-twin.md, "Assumptions").
  bool angles_in_degrees = true;
};

struct PaperPidTable {  // Table 2
  double K = 18.0;
  double K_I = 3.0;
  double K_D = 0.432;
};

struct PaperAdaptiveTable {  // Table 1
  double k = 300.0;
  double lambda = 3.5;
  double delta = 0.0001;
  double mu = 0.4;
  double rho = 0.05;
  std::array<double, 3> gamma{0.1, 0.05, 0.01};
  double psi0 = 0.01;
  double H0 = 200.0;
  double b0 = 0.0;
  std::array<double, 3> theta0{0.0, 0.0, 0.0};
  // "set to have 1 % of the corresponding estimated parameter values": read as sigma = 0.01 1/s.
  double sigma = 0.01;
};

// The adaptation law's settings beyond Table 1 of the recommended law, robustAdaptiveFromPaper()
// (docs/adaptive-law.md has the measurements that chose them on the twin):
// - dead zone on z2: three times the rms of the joint-velocity noise the 100 Hz SVF passes from the
//   twin's 0.05 deg encoder vibration (0.166 rad/s = 9.5 deg/s measured), so that 99.7 % of noise-only
//   samples do not adapt (twice it still left psi^ at a bound 13 % of a Fukuchi trial);
// - theta leakage 1 1/s toward theta_0: the proximal acceleration xi_3 is the noisiest regressor, and with
//   Table 1's 1 % the theta^ wander far enough to amplify it into the command (8 N m rms on the sine).
inline constexpr double kDefaultAdaptationDeadZoneRadS = 0.5;  // 28.6 deg/s
inline constexpr double kDefaultThetaLeakagePerS = 1.0;

PidGains pidFromPaper(const PaperPidTable& t = {}, const PaperUnitConvention& c = {});
// Table 1 in SI with the project's default law: robustAdaptiveFromPaper() (docs/adaptive-law.md has the
// measurements that chose it). The engine's axes, the Gains panel's Table 1 preset and rrf-trial start
// from it.
AdaptiveGains adaptiveFromPaper(const PaperAdaptiveTable& t = {}, const PaperUnitConvention& c = {});
// Table 1 in SI with the former law: AdaptationVariant::Projection at setLegacyProjectionBounds(), no
// dead zone, one leakage for every estimate. This is what a gain set file or stored trial without a
// variant means, and what "projection at the old bounds" runs in the ablation.
AdaptiveGains legacyAdaptiveFromPaper(const PaperAdaptiveTable& t = {}, const PaperUnitConvention& c = {});
// Table 1 with the recommended law: AdaptationVariant::DesiredCompensation, the dead zone and theta
// leakage above, and setRobustAdaptiveBounds().
AdaptiveGains robustAdaptiveFromPaper(const PaperAdaptiveTable& t = {}, const PaperUnitConvention& c = {});

// The projection bounds of the former law, from g.initial: psi within [psi_0 / 2, 1.2 psi_0] (above
// about 1.3 psi_0 the inner loop (k + lambda) psi^ alpha limit-cycles at the torque clamp on the twin),
// H within [0, 5 H_0], b within [0, 50] 1/s, theta_i within [0, (50, 20, 2)].
void setLegacyProjectionBounds(AdaptiveGains& g) noexcept;
// The recommended law's bounds: as the legacy ones, but theta_i within [-(50, 20, 2), (50, 20, 2)] (the
// coupling terms' sign depends on the model's conventions; a bound at 0 held theta_3 on it 20-35 % of
// a trial).
void setRobustAdaptiveBounds(AdaptiveGains& g) noexcept;
// Table 1 as printed: AdaptationVariant::Literal (bounds set as the default's, unused by the law).
AdaptiveGains literalAdaptiveFromPaper(const PaperAdaptiveTable& t = {}, const PaperUnitConvention& c = {});

}  // namespace rrf
