#include "control/paper_presets.hpp"

#include "common/units.hpp"

namespace rrf {

PidGains pidFromPaper(const PaperPidTable& t, const PaperUnitConvention& c) {
  const double cd = c.command_unit_Nm * kDegPerRad;
  PidGains g;
  g.kp_Nm_per_rad = cd * t.K;
  g.ki_Nm_per_rad_s = cd * t.K_I;
  g.kd_Nm_s_per_rad = cd * t.K_D;
  return g;
}

AdaptiveGains adaptiveFromPaper(const PaperAdaptiveTable& t, const PaperUnitConvention& c) {
  const double D = kDegPerRad;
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

  // Projection bounds (not in the paper). psi^ is held within [psi_0 / 2, 1.2 psi_0]: its update law
  // contains +delta (k + lambda) z2^2 >= 0, so any residual error or encoder noise pushes it up, and
  // the 1 % leakage hardly holds it; on the twin the inner loop (k + lambda) psi^ alpha limit-cycles
  // at the torque clamp once psi^ exceeds about 1.3 psi_0 (docs/digital-twin.md). The others stay
  // within physically plausible ranges for this rig.
  g.lower.psi = g.initial.psi / 2.0;
  g.upper.psi = g.initial.psi * 1.2;
  g.lower.H = 0.0;
  g.upper.H = 5.0 * g.initial.H;
  g.lower.b = 0.0;
  g.upper.b = 50.0;
  g.lower.theta = {0.0, 0.0, 0.0};
  g.upper.theta = {50.0, 20.0, 2.0};
  return g;
}

}  // namespace rrf
