#pragma once
// One step of an Ornstein-Uhlenbeck process, sampled exactly over dt: mean-reverting with time constant
// tau_s and stationary standard deviation sd. Used for the CCM configuration drift and for coloured
// encoder vibration. Real-time safe.
#include <cmath>

#include "twin/rng.hpp"

namespace rrf {

inline double ouStep(double x, double sd, double tau_s, double mean, double dt_s, TwinRng& rng) noexcept {
  if (sd <= 0.0 || tau_s <= 0.0) return x;
  const double a = std::exp(-dt_s / tau_s);
  return mean + (x - mean) * a + sd * std::sqrt(1.0 - a * a) * rng.normal();
}

}  // namespace rrf
