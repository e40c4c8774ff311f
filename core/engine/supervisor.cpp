#include "engine/supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

std::optional<std::string> validate(const AxisSafetyLimits& l) {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!(std::isfinite(l.min_angle_rad) && std::isfinite(l.max_angle_rad) && l.min_angle_rad < l.max_angle_rad))
    return "safety: joint angle limits must be finite with min < max";
  if (!pos(l.max_motor_speed_rad_s)) return "safety: motor speed limit must be > 0";
  if (!pos(l.max_torque_cmd_Nm)) return "safety: torque limit must be > 0";
  if (!pos(l.tracking_error_rad) || !pos(l.tracking_error_time_s))
    return "safety: tracking-error watchdog threshold and time must be > 0";
  if (!pos(l.max_angle_step_rad)) return "safety: encoder jump threshold must be > 0";
  if (!pos(l.stuck_time_s) || !pos(l.stuck_min_ref_speed_rad_s))
    return "safety: stuck-sensor time and speed must be > 0";
  return std::nullopt;
}

std::optional<std::string> validate(const SupervisorConfig& c) {
  for (const AxisSafetyLimits& l : c.axes)
    if (auto e = validate(l)) return e;
  return validate(c.chatter);
}

void SafetySupervisor::rearm() noexcept {
  h_ = {};
  for (auto& d : chatter_) d.reset();
}

std::optional<TripRecord> SafetySupervisor::checkInputs(std::uint64_t cycle, double t_s, double dt_s,
                                                        const std::array<SupervisedAxis, kJointCount>& axes,
                                                        double stall_s) noexcept {
  auto trip = [&](TripCause c, Joint j, double value, double limit) {
    return std::optional<TripRecord>(TripRecord{c, cycle, t_s, j, value, limit});
  };

  // Overrun: a real-time rig's drives went without fresh commands for longer than they tolerate.
  if (c_.max_stall_s > 0.0 && stall_s > c_.max_stall_s)
    return trip(TripCause::Overrun, Joint::Ankle, stall_s, c_.max_stall_s);

  for (Joint j : kAllJoints) {
    const SupervisedAxis& a = axes[jointIndex(j)];
    const AxisSafetyLimits& l = c_.axes[jointIndex(j)];
    History& h = h_[jointIndex(j)];
    if (!a.enabled) continue;
    if (!a.io_ok) {
      TripRecord r{TripCause::IoFault, cycle, t_s, j, 0.0, 0.0};
      r.detail = a.io_fault_detail;
      return std::optional<TripRecord>(r);
    }
    if (!std::isfinite(a.joint_angle_rad)) return trip(TripCause::IoFault, j, a.joint_angle_rad, 0.0);
    // The step covers one period, or longer when this cycle came late or the reading missed cycles.
    const double span_s = std::max({dt_s, dt_s + stall_s, a.joint_sample_interval_s});
    const double max_step_rad = l.max_angle_step_rad * span_s / dt_s;
    if (h.have_last && std::abs(a.joint_angle_rad - h.last_angle_rad) > max_step_rad)
      return trip(TripCause::SensorJump, j, a.joint_angle_rad - h.last_angle_rad, max_step_rad);
    if (a.joint_angle_rad < l.min_angle_rad)
      return trip(TripCause::JointAngleLimit, j, a.joint_angle_rad, l.min_angle_rad);
    if (a.joint_angle_rad > l.max_angle_rad)
      return trip(TripCause::JointAngleLimit, j, a.joint_angle_rad, l.max_angle_rad);
    if (std::abs(a.motor_velocity_rad_s) > l.max_motor_speed_rad_s)
      return trip(TripCause::MotorSpeedLimit, j, a.motor_velocity_rad_s, l.max_motor_speed_rad_s);

    const bool same_reading = h.have_last && a.joint_angle_rad == h.last_angle_rad;
    h.stuck_time_s =
        (same_reading && std::abs(a.ref_velocity_rad_s) > l.stuck_min_ref_speed_rad_s) ? h.stuck_time_s + dt_s : 0.0;
    if (h.stuck_time_s > l.stuck_time_s) return trip(TripCause::SensorStuck, j, h.stuck_time_s, l.stuck_time_s);

    h.error_time_s =
        (a.position_controlled && std::abs(a.error_rad) > l.tracking_error_rad) ? h.error_time_s + dt_s : 0.0;
    if (h.error_time_s > l.tracking_error_time_s)
      return trip(TripCause::TrackingError, j, a.error_rad, l.tracking_error_rad);

    h.last_angle_rad = a.joint_angle_rad;
    h.have_last = true;
  }
  return std::nullopt;
}

std::optional<TripRecord> SafetySupervisor::checkCommand(std::uint64_t cycle, double t_s, Joint j, double torque_cmd_Nm,
                                                         double clamp_Nm, double dt_s) noexcept {
  const double lim = c_.axes[jointIndex(j)].max_torque_cmd_Nm;
  if (!std::isfinite(torque_cmd_Nm) || std::abs(torque_cmd_Nm) > lim)
    return TripRecord{TripCause::TorqueLimit, cycle, t_s, j, torque_cmd_Nm, lim};
  TorqueChatterDetector& d = chatter_[jointIndex(j)];
  if (d.update(c_.chatter, torque_cmd_Nm, clamp_Nm, dt_s)) {
    // value: the share of the window at the clamp; limit: the share that trips; detail: the reversals.
    const TorqueChatterState st = d.state();
    TripRecord r{TripCause::TorqueChattering, cycle, t_s, j, st.clamp_share, c_.chatter.min_clamp_share};
    r.detail = st.reversals;
    return r;
  }
  return std::nullopt;
}

}  // namespace rrf
