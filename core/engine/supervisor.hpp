#pragma once
// The safety supervisor: checked every cycle right after the inputs are read and before any command
// is computed, so a trip is acted on in the same cycle's write (reaction within one cycle).
//
// Trips and their safe stop (all end in Faulted; leaving it needs an explicit reset):
// - joint angle limit, motor speed limit, torque command limit, tracking-error watchdog (|error| > E
//   for longer than T, position control only), encoder jump (angle step between two cycles beyond
//   what the joint can move), stuck sensor (the joint encoder reads the same count for T while the
//   reference moves), overrun (a real-time rig's cycle late by more than max_stall_s), torque chattering
//   (the command swings between its clamps: a limit cycle, gains too high; torque_chatter_detector.hpp):
//   controlled stop;
// - software E-stop and I/O fault: immediate torque off.
// A controlled stop commands zero torque with the drive's speed limit at 0, so the drive's own speed
// regulator brakes the motor to standstill; torque off commands zero torque with the speed limit at 0
// too (in torque mode a drive cannot do less). The difference is when Stopping ends: controlled stop
// waits for standstill (|motor speed| < standstill_rad_s, at most stop_timeout_s), torque off ends at
// once.
#include <array>
#include <optional>
#include <string>

#include "engine/engine_types.hpp"
#include "engine/torque_chatter_detector.hpp"

namespace rrf {

struct AxisSafetyLimits {
  double min_angle_rad = degToRad(-45.0);
  double max_angle_rad = degToRad(40.0);
  double max_motor_speed_rad_s = 340.0;  // the controllers' ceiling is 314 (3000 rpm)
  double max_torque_cmd_Nm = 20.0;
  double tracking_error_rad = degToRad(10.0);
  double tracking_error_time_s = 0.1;
  // Per cycle: 100 rad/s at 1 kHz, 5x the joint's speed limit. Scaled by the time the step covers
  // when a reading comes late (a stalled cycle, or feedback that missed cycles): the joint moves on.
  double max_angle_step_rad = 0.1;
  double stuck_time_s = 0.25;
  double stuck_min_ref_speed_rad_s = 0.5;  // a stuck reading only counts while the reference moves
};

struct SupervisorConfig {
  std::array<AxisSafetyLimits, kJointCount> axes{};
  // Lateness policy. The danger of a late cycle is the time the drives spend without fresh commands,
  // so lateness is measured in time: the stall of a cycle = the deadlines it missed x the period + its
  // wake latency. 0: the plant advances in lockstep with the cycle (the twin, the virtual CAN rig), so
  // a stall cannot move a joint: overruns are counted and shown, never tripped on. > 0 (drives that run
  // in real time): a stall longer than this trips (the rig derives it from the drives' RPDO deadline).
  double max_stall_s = 0.0;
  double standstill_rad_s = 2.0;  // motor
  double stop_timeout_s = 1.0;
  // Chattering or a limit cycle at the torque clamp (torque_chatter_detector.hpp), on every axis.
  TorqueChatterLimits chatter;
};

std::optional<std::string> validate(const AxisSafetyLimits& l);
std::optional<std::string> validate(const SupervisorConfig& c);

// What the supervisor sees of one axis in one cycle.
struct SupervisedAxis {
  bool enabled = false;
  bool io_ok = true;
  std::uint32_t io_fault_detail = 0;  // when !io_ok (engine/io_fault.hpp)
  double joint_angle_rad = 0.0;
  double motor_velocity_rad_s = 0.0;
  double error_rad = 0.0;
  double ref_velocity_rad_s = 0.0;
  double joint_sample_interval_s = 0.0;  // AxisReading::joint_sample_interval_s
  bool position_controlled = false;      // the tracking-error watchdog applies
};

class SafetySupervisor {
 public:
  explicit SafetySupervisor(const SupervisorConfig& c = {}) noexcept : c_(c) {}

  void setLimits(Joint j, const AxisSafetyLimits& l) noexcept { c_.axes[jointIndex(j)] = l; }
  // A new rig tolerates another stall (SupervisorConfig::max_stall_s); only while the loop is stopped.
  void setMaxStallS(double s) noexcept { c_.max_stall_s = s; }
  const SupervisorConfig& config() const noexcept { return c_; }
  // Forget per-axis history (the watchdog timer, the last reading); call when a trial starts.
  void rearm() noexcept;

  // Checks the inputs (before the controllers run). Real-time safe.
  // stall_s: how late this cycle is (missed deadlines x period + wake latency).
  std::optional<TripRecord> checkInputs(std::uint64_t cycle, double t_s, double dt_s,
                                        const std::array<SupervisedAxis, kJointCount>& axes, double stall_s) noexcept;
  // Checks a computed command before it is written: the torque limit, and chattering at the clamp of
  // the law that computed it (clamp_Nm: that law's output limit; dt_s: the period). Real-time safe.
  std::optional<TripRecord> checkCommand(std::uint64_t cycle, double t_s, Joint j, double torque_cmd_Nm,
                                         double clamp_Nm, double dt_s) noexcept;
  // The chattering detector's view of an axis (for the Status panel and tests).
  TorqueChatterState chatterState(Joint j) const noexcept { return chatter_[jointIndex(j)].state(); }

  static bool isControlledStop(TripCause c) noexcept { return c != TripCause::EStop && c != TripCause::IoFault; }

 private:
  SupervisorConfig c_;
  struct History {
    bool have_last = false;
    double last_angle_rad = 0.0;
    double error_time_s = 0.0;
    double stuck_time_s = 0.0;
  };
  std::array<History, kJointCount> h_{};
  std::array<TorqueChatterDetector, kJointCount> chatter_{};
};

}  // namespace rrf
