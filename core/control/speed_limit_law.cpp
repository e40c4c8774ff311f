#include "control/speed_limit_law.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

std::optional<std::string> validate(const SpeedLimitGains& g) {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!finite_nonneg(g.kv_per_s)) return "speed limit k_V must be finite and >= 0";
  if (!finite_nonneg(g.kvi_per_s2)) return "speed limit k_VI must be finite and >= 0";
  if (!finite_nonneg(g.integral_limit_rad_s)) return "speed limit integral bound must be finite and >= 0";
  if (!(std::isfinite(g.min_motor_rad_s) && g.min_motor_rad_s > 0.0))
    return "speed limit floor must be > 0 rad/s (a zero floor stops the motor whenever the error crosses 0)";
  if (!(std::isfinite(g.max_motor_rad_s) && g.max_motor_rad_s >= g.min_motor_rad_s))
    return "speed limit ceiling must be >= its floor";
  return std::nullopt;
}

double SpeedLimitLaw::step(double error_rad, double dt_s) noexcept {
  integral_rad_s_ = std::clamp(integral_rad_s_ + error_rad * dt_s, -g_.integral_limit_rad_s, g_.integral_limit_rad_s);
  const double eq10 = std::abs(g_.kv_per_s * error_rad + g_.kvi_per_s2 * integral_rad_s_);
  return std::clamp(eq10, g_.min_motor_rad_s, g_.max_motor_rad_s);
}

}  // namespace rrf
