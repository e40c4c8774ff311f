#pragma once
// Adaptive gains for hand-computed update steps: round numbers, wide bounds (projection never reached).
#include "control/adaptive_controller.hpp"

namespace rrf::test {

inline AdaptiveGains handGains(AdaptationVariant v = AdaptationVariant::Projection) {
  AdaptiveGains g;
  g.variant = v;
  g.k_per_s = 300.0;
  g.lambda_per_s = 3.5;
  g.delta = 0.2;
  g.mu = 0.4;
  g.rho = 0.05;
  g.gamma = {0.1, 0.05, 0.01};
  g.sigma_psi_per_s = g.sigma_b_per_s = g.sigma_H_per_s = 0.01;
  g.sigma_theta_per_s = {0.01, 0.01, 0.01};
  g.initial = AdaptiveEstimates{0.05, 0.5, 1.0, {0.1, 0.2, 0.3}};
  g.lower = AdaptiveEstimates{1e-6, -1e9, -1e9, {-1e9, -1e9, -1e9}};
  g.upper = AdaptiveEstimates{1e9, 1e9, 1e9, {1e9, 1e9, 1e9}};
  return g;
}

}  // namespace rrf::test
