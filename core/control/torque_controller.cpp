#include "control/torque_controller.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

std::optional<std::string> validate(const TorqueGains& g) {
  if (!(std::isfinite(g.transmission_ratio) && g.transmission_ratio > 0.0))
    return "torque: transmission ratio must be > 0";
  if (!(std::isfinite(g.kp) && g.kp >= 0.0)) return "torque: K_P must be finite and >= 0";
  if (!(std::isfinite(g.ki_per_s) && g.ki_per_s >= 0.0)) return "torque: K_I must be finite and >= 0 1/s";
  if (!(std::isfinite(g.integral_limit_Nm) && g.integral_limit_Nm >= 0.0))
    return "torque: integral limit must be >= 0 N m";
  if (!(std::isfinite(g.output_limit_Nm) && g.output_limit_Nm > 0.0)) return "torque: output limit must be > 0 N m";
  return validate(g.speed);
}

TorqueController::TorqueController(const TorqueGains& g) : g_(g), speed_(g.speed) {}

void TorqueController::reset() noexcept {
  integral_Nm_ = 0.0;
  speed_.reset();
}

void TorqueController::setGains(const TorqueGains& g) noexcept {
  g_ = g;
  speed_.setGains(g.speed);
}

ControlOutput TorqueController::step(const ControlInput& in) noexcept {
  const double n = g_.transmission_ratio;
  const double err_proximal_Nm = (in.torque_ref_Nm - in.joint_torque_Nm) / n;
  const double ff = in.torque_ref_Nm / n;
  const double candidate =
      std::clamp(integral_Nm_ + g_.ki_per_s * err_proximal_Nm * in.dt_s, -g_.integral_limit_Nm, g_.integral_limit_Nm);
  const double u = ff + g_.kp * err_proximal_Nm + candidate;
  // Conditional integration against the output clamp, as in the PID.
  if (std::abs(u) <= g_.output_limit_Nm || (u > 0.0) != (candidate > integral_Nm_)) integral_Nm_ = candidate;
  ControlOutput out;
  out.torque_cmd_Nm = std::clamp(ff + g_.kp * err_proximal_Nm + integral_Nm_, -g_.output_limit_Nm, g_.output_limit_Nm);
  out.speed_limit_motor_rad_s = speed_.step(0.0, in.dt_s);
  return out;
}

void TorqueController::track(const ControlInput& in, double applied_torque_Nm) noexcept {
  const double n = g_.transmission_ratio;
  const double err_proximal_Nm = (in.torque_ref_Nm - in.joint_torque_Nm) / n;
  integral_Nm_ = std::clamp(applied_torque_Nm - in.torque_ref_Nm / n - g_.kp * err_proximal_Nm, -g_.integral_limit_Nm,
                            g_.integral_limit_Nm);
  speed_.step(0.0, in.dt_s);
}

}  // namespace rrf
