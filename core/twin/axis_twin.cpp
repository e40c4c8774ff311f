#include "twin/axis_twin.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

AxisTwin::AxisTwin(const AxisTwinParams& p, std::uint64_t seed) noexcept
    : plant_(p),
      rng_(seed),
      joint_enc_(p.encoder.joint_counts_per_rev, p.encoder.joint_noise_rad, p.initial_angle_rad),
      proximal_enc_(p.encoder.proximal_counts_per_rev, p.encoder.proximal_noise_rad,
                    p.initial_angle_rad * transmissionRatio(p)),
      offset_T0_Nm_(p.ccm.offset_T0_Nm) {
  x_.joint_angle_rad = p.initial_angle_rad;
  x_.proximal_angle_rad = p.initial_angle_rad * transmissionRatio(p);
  // Each trial starts with its own CCM configuration.
  scale_dev_ = p.drift.initial_scale_sd * rng_.normal();
}

AxisMeasurement AxisTwin::read() noexcept {
  AxisMeasurement m;
  m.joint_angle_rad = joint_enc_.read(x_.joint_angle_rad, rng_);
  m.proximal_angle_rad = proximal_enc_.read(x_.proximal_angle_rad, rng_);
  m.motor_velocity_rad_s = x_.proximal_velocity_rad_s * plant_.params().drive.gear_ratio;
  m.actuator_torque_Nm = x_.actuator_torque_Nm;
  return m;
}

void AxisTwin::advance(const AxisCommand& cmd, double dt_s) noexcept {
  const auto& p = plant_.params();
  // Drift: Ornstein-Uhlenbeck processes sampled exactly over dt (mean-reverting, stationary SD as set).
  auto ou = [&](double x, double sd, double tau_s, double mean) {
    if (sd <= 0.0 || tau_s <= 0.0) return x;
    const double a = std::exp(-dt_s / tau_s);
    return mean + (x - mean) * a + sd * std::sqrt(1.0 - a * a) * rng_.normal();
  };
  scale_dev_ = ou(scale_dev_, p.drift.friction_scale_sd, p.drift.friction_tau_s, 0.0);
  offset_T0_Nm_ = ou(offset_T0_Nm_, p.drift.offset_sd_Nm, p.drift.offset_tau_s, p.ccm.offset_T0_Nm);

  // The drive acts on the command given command_delay_cycles periods ago (zero before the first one).
  // The load torque acts at once: it is physics, not a command.
  const auto delay =
      static_cast<std::size_t>(std::clamp(p.drive.command_delay_cycles, 0, DriveParams::kMaxDelayCycles));
  pending_[pending_head_] = cmd;
  const AxisCommand acting = pending_[(pending_head_ + pending_.size() - delay) % pending_.size()];
  pending_head_ = (pending_head_ + 1) % pending_.size();

  PlantInput u;
  u.torque_cmd_Nm = acting.torque_cmd_Nm;
  u.speed_limit_motor_rad_s = acting.speed_limit_motor_rad_s;
  u.load_torque_Nm = cmd.load_torque_Nm;
  u.friction_scale = std::max(0.1, 1.0 + scale_dev_);  // friction never vanishes or reverses
  u.offset_T0_Nm = offset_T0_Nm_;
  const int n = std::max(1, p.substeps_per_cycle);
  const double h = dt_s / n;
  for (int i = 0; i < n; ++i) plant_.step(x_, u, h);
}

}  // namespace rrf
