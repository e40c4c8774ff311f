#include "control/speed_limit_law.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace rrf {

double speedFloorMotorRadS(double floor_margin, double reference_peak_velocity_rad_s,
                           double motor_turns_per_joint_turn) noexcept {
  const double need = std::abs(reference_peak_velocity_rad_s) * std::abs(motor_turns_per_joint_turn);
  return std::max(floor_margin * need, kStandstillSpeedFloorMotorRadS);
}

SpeedFloorResult withDerivedFloor(const SpeedLimitGains& g, double reference_peak_velocity_rad_s,
                                  double motor_turns_per_joint_turn) {
  SpeedFloorResult r;
  r.gains = g;
  r.gains.reference_peak_velocity_rad_s = reference_peak_velocity_rad_s;
  r.gains.motor_turns_per_joint_turn = motor_turns_per_joint_turn;
  const double need = std::abs(reference_peak_velocity_rad_s) * std::abs(motor_turns_per_joint_turn);
  // The margin gives way to the rated speed: a reference the motor can follow at all is run with the
  // floor at the ceiling rather than refused for want of headroom.
  r.gains.min_motor_rad_s =
      std::min(speedFloorMotorRadS(g.floor_margin, reference_peak_velocity_rad_s, motor_turns_per_joint_turn),
               g.max_motor_rad_s);
  if (need > g.max_motor_rad_s) {
    char why[320];
    std::snprintf(why, sizeof why,
                  "the reference is infeasible: its peak velocity %.2f rad/s (%.0f deg/s) x %.1f motor turns per "
                  "joint turn needs %.0f motor rad/s (%.0f rpm), above the motor's rated %.0f rad/s (%.0f rpm); "
                  "slow it down (a longer stride) or reduce its amplitude",
                  reference_peak_velocity_rad_s, reference_peak_velocity_rad_s * 180.0 / std::numbers::pi,
                  motor_turns_per_joint_turn, need, need * 30.0 / std::numbers::pi, g.max_motor_rad_s,
                  g.max_motor_rad_s * 30.0 / std::numbers::pi);
    r.infeasible = why;
  }
  return r;
}

std::optional<std::string> validate(const SpeedLimitGains& g) {
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!finite_nonneg(g.kv_per_s)) return "speed limit k_V must be finite and >= 0";
  if (!finite_nonneg(g.kvi_per_s2)) return "speed limit k_VI must be finite and >= 0";
  if (!finite_nonneg(g.integral_limit_rad_s)) return "speed limit integral bound must be finite and >= 0";
  if (!(std::isfinite(g.floor_margin) && g.floor_margin >= 1.0))
    return "speed limit floor margin must be >= 1 (below 1 the floor clips the reference itself)";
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
