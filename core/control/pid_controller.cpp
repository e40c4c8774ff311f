#include "control/pid_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rrf {

std::optional<std::string> validate(const PidGains& g, double control_rate_hz) {
  auto bad = [](double v) { return !std::isfinite(v) || v < 0.0; };
  if (bad(g.kp_Nm_per_rad)) return "PID K must be finite and >= 0 N m/rad";
  if (bad(g.ki_Nm_per_rad_s)) return "PID K_I must be finite and >= 0 N m/(rad s)";
  if (bad(g.kd_Nm_s_per_rad)) return "PID K_D must be finite and >= 0 N m s/rad";
  if (!(std::isfinite(g.output_limit_Nm) && g.output_limit_Nm > 0.0)) return "PID output limit must be > 0 N m";
  if (bad(g.integral_limit_Nm)) return "PID integral limit must be finite and >= 0 N m";
  if (auto why = DerivativeEstimator::checkCutoff(g.derivative_cutoff_hz, control_rate_hz))
    return "PID derivative filter cutoff " + *why;
  if (auto s = validate(g.speed)) return s;
  return std::nullopt;
}

PidGains withFiltersForRate(PidGains g, double control_rate_hz) noexcept {
  g.derivative_cutoff_hz = DerivativeEstimator::cutoffForRate(g.derivative_cutoff_hz, control_rate_hz);
  return g;
}

PidController::PidController(const PidGains& g) : g_(g), velocity_(g.derivative_cutoff_hz), speed_(g.speed) {}

void PidController::reset() noexcept {
  velocity_ = DerivativeEstimator(g_.derivative_cutoff_hz);
  speed_.reset();
  integral_Nm_ = 0.0;
  e_ = 0.0;
  de_ = 0.0;
  align_pending_ = false;
}

void PidController::setGains(const PidGains& g) noexcept {
  // Keep u = -(K e + I + K_D de) continuous across the change: I absorbs the P and D steps.
  integral_Nm_ += (g_.kp_Nm_per_rad - g.kp_Nm_per_rad) * e_ + (g_.kd_Nm_s_per_rad - g.kd_Nm_s_per_rad) * de_;
  integral_Nm_ = std::clamp(integral_Nm_, -g.integral_limit_Nm, g.integral_limit_Nm);
  g_ = g;
  velocity_.setCutoffHz(g.derivative_cutoff_hz);
  speed_.setGains(g.speed);
}

void PidController::track(const ControlInput& in, double applied_torque_Nm) noexcept {
  velocity_.update(in.joint_angle_rad, in.dt_s);
  e_ = in.joint_angle_rad - in.ref.angle_rad;
  de_ = velocity_.velocity() - in.ref.velocity_rad_s;
  const double pd = -g_.kp_Nm_per_rad * e_ - g_.kd_Nm_s_per_rad * de_;
  integral_Nm_ = std::clamp(pd - applied_torque_Nm, -g_.integral_limit_Nm, g_.integral_limit_Nm);
  speed_.step(e_, in.dt_s);
}

ControlOutput PidController::step(const ControlInput& in) noexcept {
  velocity_.update(in.joint_angle_rad, in.dt_s);
  e_ = in.joint_angle_rad - in.ref.angle_rad;
  de_ = velocity_.velocity() - in.ref.velocity_rad_s;

  const double pd = -g_.kp_Nm_per_rad * e_ - g_.kd_Nm_s_per_rad * de_;
  if (align_pending_) {  // u = pd - I = the torque applied before the handover
    integral_Nm_ = std::clamp(pd - align_torque_Nm_, -g_.integral_limit_Nm, g_.integral_limit_Nm);
    align_pending_ = false;
  }
  const double candidate_I =
      std::clamp(integral_Nm_ + g_.ki_Nm_per_rad_s * e_ * in.dt_s, -g_.integral_limit_Nm, g_.integral_limit_Nm);
  const double u_unclamped = pd - candidate_I;
  const bool saturated = std::abs(u_unclamped) > g_.output_limit_Nm;
  // Conditional integration: integrate unless saturated and the integration would deepen saturation.
  const bool deepens = (u_unclamped > 0.0) == (-candidate_I > -integral_Nm_);
  if (!(saturated && deepens)) integral_Nm_ = candidate_I;

  ControlOutput out;
  out.torque_cmd_Nm = std::clamp(pd - integral_Nm_, -g_.output_limit_Nm, g_.output_limit_Nm);
  out.speed_limit_motor_rad_s = speed_.step(e_, in.dt_s);
  return out;
}

}  // namespace rrf
