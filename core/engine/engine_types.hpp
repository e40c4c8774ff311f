#pragma once
// Plain, fixed-size value types that cross between the control thread and the rest of the program.
// All trivially copyable: they travel through lock-free queues without allocation.
#include <array>
#include <cstdint>

#include "common/joint.hpp"
#include "control/adaptive_controller.hpp"

namespace rrf {

enum class ControlMode : std::uint8_t {
  Position = 0,  // PID or robust adaptive tracks the angle reference (the swing phase)
  Torque = 1,    // the joint torque follows the torque reference (the contact phase)
  Hybrid = 2,    // per gait phase: position in swing, torque in contact, switching at the contact flags
};
const char* modeName(ControlMode m) noexcept;

enum class PositionLaw : std::uint8_t { Pid = 0, Adaptive = 1 };
const char* lawName(PositionLaw l) noexcept;

// idle -> armed -> running -> stopping -> idle (operator stop) or -> faulted (trip); faulted -> idle
// only through an explicit reset.
enum class EngineState : std::uint8_t { Idle = 0, Armed = 1, Running = 2, Stopping = 3, Faulted = 4 };
const char* stateName(EngineState s) noexcept;

// What is driving an axis this cycle.
enum class ActiveLaw : std::uint8_t { None = 0, Pid = 1, Adaptive = 2, Torque = 3 };

struct AxisSample {
  double ref_angle_rad = 0.0;
  double ref_velocity_rad_s = 0.0;
  double ref_accel_rad_s2 = 0.0;
  double torque_ref_Nm = 0.0;
  double joint_angle_rad = 0.0;
  double proximal_angle_rad = 0.0;
  double motor_velocity_rad_s = 0.0;
  double joint_torque_est_Nm = 0.0;  // n * actuator torque sensor
  double torque_cmd_Nm = 0.0;        // u_c sent to the drive
  double speed_limit_motor_rad_s = 0.0;
  double error_rad = 0.0;       // joint - reference
  AdaptiveEstimates estimates;  // the adaptive law's, whether or not it drives
  std::uint8_t in_contact = 0;
  ActiveLaw active = ActiveLaw::None;
  std::uint8_t enabled = 0;
  std::uint8_t io_ok = 1;
  // 1: the drive's speed limiter cut the torque in the period before this sample's reading
  // (AxisReading::speed_limited).
  std::uint8_t speed_limited = 0;
};

struct EngineSample {
  std::uint64_t cycle = 0;
  double t_s = 0.0;  // trial time (0 when the trial started), nominal: cycle x period
  EngineState state = EngineState::Idle;
  ControlMode mode = ControlMode::Position;
  std::int64_t wake_latency_ns = 0;
  std::int64_t compute_ns = 0;  // of the previous cycle (this one's ends after the sample is sent)
  std::array<AxisSample, kJointCount> axes{};
};

// What tripped the supervisor.
enum class TripCause : std::uint8_t {
  None = 0,
  JointAngleLimit,
  MotorSpeedLimit,
  TorqueLimit,
  TrackingError,
  EStop,
  IoFault,
  SensorJump,
  SensorStuck,
  Overrun,  // a real-time rig's cycle ran later than the drives tolerate (SupervisorConfig::max_stall_s)
  // The command swung between its clamps (a limit cycle or chattering: gains too high for the rig;
  // SupervisorConfig::chatter). value: share of the window at the clamp, limit: the share that trips,
  // detail: the clamp-to-clamp reversals in the window.
  TorqueChattering,
};
// The numeric codes are stored (trial store: events.trip_cause): new causes are appended, never
// renumbered. The highest code a reader must accept:
inline constexpr TripCause kLastTripCause = TripCause::TorqueChattering;
const char* tripName(TripCause c) noexcept;

struct TripRecord {
  TripCause cause = TripCause::None;
  std::uint64_t cycle = 0;
  double t_s = 0.0;
  Joint joint = Joint::Ankle;
  double value = 0.0;        // the value that tripped (SI)
  double limit = 0.0;        // the limit it crossed (SI)
  std::uint32_t detail = 0;  // IoFault: why (engine/io_fault.hpp); TorqueChattering: the reversals; 0 otherwise
};

enum class EventKind : std::uint8_t {
  StateChanged,     // a = new state
  ParamsApplied,    // a = what (ParamKind), joint
  ParamsRejected,   // should not happen: validated before; kept for completeness
  ModeSwitched,     // a = new mode
  GaitPhaseSwitch,  // hybrid: a = in contact
  Trip,             // trip filled; a = trip.detail (so a stored trip keeps its I/O fault reason: the store keeps a)
  OverrunsDropped,  // samples dropped: value = count
};

struct EngineEvent {
  EventKind kind = EventKind::StateChanged;
  std::uint64_t cycle = 0;
  double t_s = 0.0;
  Joint joint = Joint::Ankle;
  std::uint32_t a = 0;
  double value = 0.0;
  TripRecord trip;
};

}  // namespace rrf
