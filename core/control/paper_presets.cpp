#include "control/paper_presets.hpp"

#include "common/units.hpp"

namespace rrf {

PidGains pidFromPaper(const PaperPidTable& t, const PaperUnitConvention& c) {
  const double cd = c.command_unit_Nm * (c.angles_in_degrees ? kDegPerRad : 1.0);
  PidGains g;
  g.kp_Nm_per_rad = cd * t.K;
  g.ki_Nm_per_rad_s = cd * t.K_I;
  g.kd_Nm_s_per_rad = cd * t.K_D;
  return g;
}

AdaptiveGains legacyAdaptiveFromPaper(const PaperAdaptiveTable& t, const PaperUnitConvention& c) {
  const double D = c.angles_in_degrees ? kDegPerRad : 1.0;
  const double C = c.command_unit_Nm;
  AdaptiveGains g;
  g.k_per_s = t.k;
  g.lambda_per_s = t.lambda;
  g.delta = C * D * D * D * t.delta;
  g.rho = D * D * t.rho;
  g.mu = t.mu;
  // theta^_i xi_i is an output-side acceleration (deg/s^2 in the paper's units, rad/s^2 here).
  const double theta_scale = c.xi_in_degrees ? 1.0 : 1.0 / D;
  const double gamma_scale = c.xi_in_degrees ? D * D : 1.0;
  for (std::size_t i = 0; i < 3; ++i) {
    g.gamma[i] = gamma_scale * t.gamma[i];
    g.initial.theta[i] = theta_scale * t.theta0[i];
    g.sigma_theta_per_s[i] = t.sigma;
  }
  g.sigma_psi_per_s = g.sigma_b_per_s = g.sigma_H_per_s = t.sigma;
  g.initial.psi = C * D * t.psi0;
  g.initial.H = t.H0 / D;
  g.initial.b = t.b0;

  g.variant = AdaptationVariant::Projection;
  g.dead_zone_rad_s = 0.0;
  setLegacyProjectionBounds(g);
  return g;
}

AdaptiveGains adaptiveFromPaper(const PaperAdaptiveTable& t, const PaperUnitConvention& c) {
  return robustAdaptiveFromPaper(t, c);
}

AdaptiveGains robustAdaptiveFromPaper(const PaperAdaptiveTable& t, const PaperUnitConvention& c) {
  AdaptiveGains g = legacyAdaptiveFromPaper(t, c);
  g.variant = AdaptationVariant::DesiredCompensation;
  g.dead_zone_rad_s = kDefaultAdaptationDeadZoneRadS;
  g.sigma_theta_per_s = {kDefaultThetaLeakagePerS, kDefaultThetaLeakagePerS, kDefaultThetaLeakagePerS};
  setRobustAdaptiveBounds(g);
  return g;
}

void setRobustAdaptiveBounds(AdaptiveGains& g) noexcept {
  setLegacyProjectionBounds(g);
  g.lower.theta = {-g.upper.theta[0], -g.upper.theta[1], -g.upper.theta[2]};
}

void setLegacyProjectionBounds(AdaptiveGains& g) noexcept {
  // psi^ within [psi_0 / 2, 1.2 psi_0]: on the twin the inner loop (k + lambda) psi^ alpha limit-cycles
  // at the torque clamp once psi^ exceeds about 1.3 psi_0 (docs/digital-twin.md). The others within
  // physically plausible ranges for this rig.
  g.lower.psi = g.initial.psi / 2.0;
  g.upper.psi = g.initial.psi * 1.2;
  g.lower.H = 0.0;
  g.upper.H = 5.0 * g.initial.H;
  g.lower.b = 0.0;
  g.upper.b = 50.0;
  g.lower.theta = {0.0, 0.0, 0.0};
  g.upper.theta = {50.0, 20.0, 2.0};
}

AdaptiveGains literalAdaptiveFromPaper(const PaperAdaptiveTable& t, const PaperUnitConvention& c) {
  AdaptiveGains g = legacyAdaptiveFromPaper(t, c);
  g.variant = AdaptationVariant::Literal;
  return g;
}

}  // namespace rrf
