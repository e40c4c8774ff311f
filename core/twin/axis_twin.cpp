#include "twin/axis_twin.hpp"

#include "twin/drift.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

std::uint64_t axisSeed(std::uint64_t trial_seed, Joint j) noexcept {
  return trial_seed * 0x9E3779B97F4A7C15ULL + 0x632BE59BD9B4E019ULL * (jointIndex(j) + 1);
}

std::optional<std::string> validateForRate(const AxisTwinParams& p, double control_rate_hz) {
  const double max_delay_s = static_cast<double>(AxisTwin::kHistory - 1) / control_rate_hz;
  if (p.drive.command_delay_s > max_delay_s)
    return "drive.command_delay_s = " + std::to_string(p.drive.command_delay_s) + " s exceeds what the twin holds at " +
           std::to_string(control_rate_hz) + " Hz (" + std::to_string(max_delay_s) + " s)";
  return std::nullopt;
}

TwinStepping twinSteppingFor(const AxisTwinParams& p, double period_s) noexcept {
  TwinStepping s;
  const int per_cycle = std::max(1, p.substeps_per_cycle);
  const double max_step_s = 1e-3 / per_cycle;
  s.substeps = std::max(per_cycle, static_cast<int>(std::ceil(period_s / max_step_s - 1e-9)));
  s.step_s = period_s / s.substeps;
  s.delay_substeps = static_cast<std::uint64_t>(
      std::llround(std::clamp(p.drive.command_delay_s, 0.0, DriveParams::kMaxDelayS) / s.step_s));
  return s;
}

AxisTwin::AxisTwin(const AxisTwinParams& p, std::uint64_t seed) noexcept
    : plant_(p),
      rng_(seed),
      joint_enc_(p.encoder.joint_counts_per_rev, p.initial_angle_rad),
      proximal_enc_(p.encoder.proximal_counts_per_rev, p.initial_angle_rad * transmissionRatio(p)),
      travel_rad_(p.wear.initial_travel_rad),
      offset_T0_Nm_(p.ccm.offset_T0_Nm) {
  x_.joint_angle_rad = p.initial_angle_rad;
  x_.proximal_angle_rad = p.initial_angle_rad * transmissionRatio(p);
  // Each trial starts with its own CCM configuration.
  scale_dev_ = p.drift.initial_scale_sd * rng_.normal();
}

AxisMeasurement AxisTwin::read() noexcept {
  AxisMeasurement m;
  const auto& e = plant_.params().encoder;
  // White vibration is drawn per sample; coloured vibration evolves in advance().
  const bool white = e.vibration_tau_s <= 0.0;
  const double jv = white ? (e.joint_noise_rad > 0.0 ? e.joint_noise_rad * rng_.normal() : 0.0) : joint_vibration_rad_;
  const double pv =
      white ? (e.proximal_noise_rad > 0.0 ? e.proximal_noise_rad * rng_.normal() : 0.0) : proximal_vibration_rad_;
  m.joint_angle_rad = joint_enc_.read(x_.joint_angle_rad, jv);
  m.proximal_angle_rad = proximal_enc_.read(x_.proximal_angle_rad, pv);
  m.motor_velocity_rad_s = x_.proximal_velocity_rad_s * plant_.params().drive.gear_ratio;
  m.actuator_torque_Nm = x_.actuator_torque_Nm;
  m.speed_limited = speed_limited_;
  return m;
}

void AxisTwin::advance(const AxisCommand& cmd, double dt_s) noexcept {
  const auto& p = plant_.params();
  // Drift and coloured vibration: Ornstein-Uhlenbeck processes sampled exactly over dt (drift.hpp).
  auto ou = [&](double x, double sd, double tau_s, double mean) { return ouStep(x, sd, tau_s, mean, dt_s, rng_); };
  scale_dev_ = ou(scale_dev_, p.drift.friction_scale_sd, p.drift.friction_tau_s, 0.0);
  offset_T0_Nm_ = ou(offset_T0_Nm_, p.drift.offset_sd_Nm, p.drift.offset_tau_s, p.ccm.offset_T0_Nm);
  joint_vibration_rad_ = ou(joint_vibration_rad_, p.encoder.joint_noise_rad, p.encoder.vibration_tau_s, 0.0);
  proximal_vibration_rad_ = ou(proximal_vibration_rad_, p.encoder.proximal_noise_rad, p.encoder.vibration_tau_s, 0.0);

  history_[cycle_ % kHistory] = cmd;
  // A slower loop (100 Hz: 10 ms) is integrated in as many steps as its period needs, so the twin is
  // stable at every rate the engine accepts (twinSteppingFor).
  const TwinStepping st = twinSteppingFor(p, dt_s);
  const double h = st.step_s;
  const auto n_sub = static_cast<std::uint64_t>(st.substeps);
  const auto delay_sub = std::min((kHistory - 1) * n_sub, st.delay_substeps);

  PlantInput u;
  u.load_torque_Nm = cmd.load_torque_Nm;  // the load acts at once: it is physics, not a command
  // Friction never vanishes or reverses; the wear scale is held over the period, as the drift is (1
  // exactly when wear is off, so the product changes nothing then).
  u.friction_scale = std::max(0.1, 1.0 + scale_dev_) * wearScale();
  u.offset_T0_Nm = offset_T0_Nm_;
  speed_limited_ = false;
  for (std::uint64_t j = 0; j < n_sub; ++j) {
    // Substep j of this period acts on the command issued delay_sub substeps earlier: the one of
    // period (now - delay) / n; before the first command, the drive idles (zero torque and speed).
    const std::uint64_t now = cycle_ * n_sub + j;
    const AxisCommand acting = now >= delay_sub ? history_[((now - delay_sub) / n_sub) % kHistory] : AxisCommand{};
    u.torque_cmd_Nm = acting.torque_cmd_Nm;
    u.speed_limit_motor_rad_s = acting.speed_limit_motor_rad_s;
    const double phi_p_before = x_.proximal_angle_rad;
    speed_limited_ = plant_.step(x_, u, h) || speed_limited_;
    travel_rad_ += std::abs(x_.proximal_angle_rad - phi_p_before);
  }
  ++cycle_;
}

}  // namespace rrf
