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

void SafetySupervisor::rearm() noexcept {
  h_ = {};
  missed_ring_ = {};
  ring_pos_ = 0;
  missed_in_window_ = 0;
}

std::optional<TripRecord> SafetySupervisor::checkInputs(std::uint64_t cycle, double t_s, double dt_s,
                                                        const std::array<SupervisedAxis, kJointCount>& axes,
                                                        std::uint64_t missed_deadlines) noexcept {
  auto trip = [&](TripCause c, Joint j, double value, double limit) {
    return std::optional<TripRecord>(TripRecord{c, cycle, t_s, j, value, limit});
  };

  // Overrun burst: a sliding window of missed deadlines.
  const std::size_t window = std::clamp<std::size_t>(c_.overrun_window_cycles, 1, kMaxWindow);
  const std::size_t slot = ring_pos_ % window;
  missed_in_window_ -= missed_ring_[slot];
  missed_ring_[slot] = static_cast<std::uint16_t>(std::min<std::uint64_t>(missed_deadlines, 65535));
  missed_in_window_ += missed_ring_[slot];
  ++ring_pos_;
  if (missed_in_window_ >= c_.overrun_burst_count)
    return trip(TripCause::OverrunBurst, Joint::Ankle, static_cast<double>(missed_in_window_),
                static_cast<double>(c_.overrun_burst_count));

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
    if (h.have_last && std::abs(a.joint_angle_rad - h.last_angle_rad) > l.max_angle_step_rad)
      return trip(TripCause::SensorJump, j, a.joint_angle_rad - h.last_angle_rad, l.max_angle_step_rad);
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

std::optional<TripRecord> SafetySupervisor::checkCommand(std::uint64_t cycle, double t_s, Joint j,
                                                         double torque_cmd_Nm) const noexcept {
  const double lim = c_.axes[jointIndex(j)].max_torque_cmd_Nm;
  if (!std::isfinite(torque_cmd_Nm) || std::abs(torque_cmd_Nm) > lim)
    return TripRecord{TripCause::TorqueLimit, cycle, t_s, j, torque_cmd_Nm, lim};
  return std::nullopt;
}

}  // namespace rrf
