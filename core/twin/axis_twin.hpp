#pragma once
// One axis of the digital twin as the controller's I/O sees it: a command goes in (torque, speed
// limit, and the load the ground/shoe puts on the joint), encoder readings come out. Owns the plant,
// the encoders, the CCM drift and its own seeded random stream, so a seed fixes the trial bit for bit.
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "twin/ccm_axis_plant.hpp"
#include "twin/encoder.hpp"
#include "twin/rng.hpp"

namespace rrf {

struct AxisCommand {
  double torque_cmd_Nm = 0.0;
  double speed_limit_motor_rad_s = 0.0;
  double load_torque_Nm = 0.0;
};

struct AxisMeasurement {
  double joint_angle_rad = 0.0;       // joint encoder
  double proximal_angle_rad = 0.0;    // proximal encoder, in proximal pulley rad
  double motor_velocity_rad_s = 0.0;  // the drive's velocity actual value
  double actuator_torque_Nm = 0.0;    // the torque sensor between gearbox and pulley
  bool speed_limited = false;         // the drive's speed limiter cut the torque in the last advance()
};

// The per-axis seed a trial seed expands to (each axis has its own random stream).
std::uint64_t axisSeed(std::uint64_t trial_seed, Joint j) noexcept;

// How a control period of period_s is integrated: substeps of step_s (substeps_per_cycle per period,
// and never a step longer than the one it gives at 1 kHz: 250 us by default, where RK4 resolves the
// cable mode), and the command delay resolved to whole substeps. The twin and every simulation that
// must reproduce it (identify/) step alike through this.
struct TwinStepping {
  int substeps = 4;
  double step_s = 2.5e-4;
  std::uint64_t delay_substeps = 2;
};
TwinStepping twinSteppingFor(const AxisTwinParams& p, double period_s) noexcept;

class AxisTwin;
// Why these parameters cannot run at this control rate (the command delay must fit the twin's
// fixed command history), or nothing.
std::optional<std::string> validateForRate(const AxisTwinParams& p, double control_rate_hz);

class AxisTwin {
 public:
  AxisTwin(const AxisTwinParams& p, std::uint64_t seed) noexcept;

  // Samples the sensors (consumes noise). Real-time safe.
  AxisMeasurement read() noexcept;
  // Advances the plant by one control period dt_s with the command held. Real-time safe.
  void advance(const AxisCommand& cmd, double dt_s) noexcept;

  const PlantState& truth() const noexcept { return x_; }
  // The drive model's speed limiter cut the torque in some substep of the last advance().
  bool speedLimited() const noexcept { return speed_limited_; }
  const CcmAxisPlant& plant() const noexcept { return plant_; }
  // The drift's friction scale (without wear).
  double frictionScale() const noexcept { return 1.0 + scale_dev_; }
  // The CCM wear (CcmWearParams): the proximal pulley's accumulated travel, initial_travel_rad + the sum of
  // |phi_p(t + h) - phi_p(t)| over every integration substep so far, and the wear's friction factor
  // 1 + friction_rise_per_krad * travel / 1000 rad, which the next advance() applies on top of the drift.
  double proximalTravelRad() const noexcept { return travel_rad_; }
  double wearScale() const noexcept { return wearScaleFor(plant_.params().wear, travel_rad_); }
  static double wearScaleFor(const CcmWearParams& w, double travel_rad) noexcept {
    if (w.friction_rise_per_krad == 0.0) return 1.0;
    return 1.0 + w.friction_rise_per_krad * travel_rad / 1000.0;
  }
  double offsetT0Nm() const noexcept { return offset_T0_Nm_; }

 private:
  CcmAxisPlant plant_;
  PlantState x_;
  TwinRng rng_;
  IncrementalEncoder joint_enc_;
  IncrementalEncoder proximal_enc_;
  double scale_dev_ = 0.0;
  double joint_vibration_rad_ = 0.0;
  double proximal_vibration_rad_ = 0.0;
  bool speed_limited_ = false;
  double travel_rad_ = 0.0;
  // The last commands, one per control period, for the transport delay; fixed size, so advance() never
  // allocates. 64 periods cover the longest delay (20 ms) down to a 3.2 kHz control rate; above that
  // the delay is capped at what the history holds.

 public:
  static constexpr std::size_t kHistory = 64;

 private:
  std::array<AxisCommand, kHistory> history_{};
  std::uint64_t cycle_ = 0;
  double offset_T0_Nm_;
};

}  // namespace rrf
