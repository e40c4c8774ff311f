#pragma once
// The port from the engine to the rig: read every axis's sensors, write every axis's drive command.
// Two families implement it: the in-process digital twin (twin_rig_io.hpp) and, with hw/, the CiA 402
// drives on a CAN bus. The engine never knows which. Rig-level rather than per-axis because a CAN
// master reads and writes all drives on one SYNC.
#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>

#include "common/joint.hpp"

namespace rrf {

struct AxisReading {
  double joint_angle_rad = 0.0;
  double proximal_angle_rad = 0.0;
  double motor_velocity_rad_s = 0.0;
  double actuator_torque_Nm = 0.0;  // torque sensor between gearbox and proximal pulley
  // How much time the joint reading covers since the previous new one: 0 (or one period) when a new
  // reading arrives every cycle; k periods when it is the first new one after k - 1 cycles without
  // (feedback that came late on a bus). The encoder-jump check allows the motion of that time.
  double joint_sample_interval_s = 0.0;
  // The drive's speed limiter cut the torque during the period that ended with this reading (a CiA 402
  // drive's statusword bit 11, "internal limit active"; the twin: its drive model capped the torque).
  bool speed_limited = false;
  bool ok = true;                  // false: this axis's I/O failed this cycle (the supervisor trips)
  std::uint32_t fault_detail = 0;  // when !ok: why (engine/io_fault.hpp packIoFault)
};

struct AxisDrive {
  double torque_cmd_Nm = 0.0;
  double speed_limit_motor_rad_s = 0.0;
  // The axis is armed, running or stopping: a drive should be (or become) operation-enabled. When
  // false a drive is brought to a non-powered state; the twin ignores it.
  bool power_enabled = false;
};

struct RigReading {
  std::array<AxisReading, kJointCount> axes{};
};

struct RigCommand {
  std::array<AxisDrive, kJointCount> axes{};
  // The upper-leg mechanism's state: the foot is on the ground. A real rig's leg mechanism acts on it
  // physically; the twin applies its ground/shoe load.
  bool ground_contact = false;
};

// The rig's lifecycle, after ros2_control's hardware interface: a rig is built Unconfigured,
// configure() brings the hardware up (a CAN rig: NMT reset, SDO configuration, PDO mapping, until every
// drive sends process data), activate() lets it take commands, deactivate() powers it down again. Only
// an Active rig can be armed. A failed transition returns why; a failed configure() leaves the rig
// Unconfigured, the others leave the state where it was.
enum class RigLifecycle : std::uint8_t { Unconfigured, Inactive, Active };
const char* rigLifecycleName(RigLifecycle s) noexcept;  // "unconfigured" | "inactive" | "active"

class RigIo {
 public:
  virtual ~RigIo() = default;

  // Lifecycle transitions. Not real-time (they may block for a bring-up, allocate, log), and never while
  // a loop cycles this rig: the engine stops its thread around them (Engine::bringUpRig, replaceRig).
  // Each returns the reason when it fails. configure(): Unconfigured or Inactive -> Inactive (again:
  // a fresh bring-up), or -> Unconfigured when it fails; activate(): Inactive -> Active; deactivate():
  // Active -> Inactive (even when powering down failed: the engine no longer arms it).
  std::optional<std::string> configure();
  std::optional<std::string> activate();
  std::optional<std::string> deactivate();
  // Any thread.
  RigLifecycle lifecycleState() const noexcept { return lifecycle_.load(std::memory_order_acquire); }
  // Real-time safe. Reads the sensors of this cycle.
  virtual void read(RigReading& out) noexcept = 0;
  // Real-time safe. Sends this cycle's commands; on the twin also advances its physics by one period.
  virtual void write(const RigCommand& cmd) noexcept = 0;
  // Proximal turns per joint turn, to estimate joint torque from the actuator's torque sensor.
  virtual double transmissionRatio(Joint j) const noexcept = 0;
  // Motor turns per joint turn (gear ratio x transmission ratio): the motor speed a joint velocity
  // needs, from which the engine derives the speed limit's floor (speed_limit_law.hpp).
  virtual double motorTurnsPerJointTurn(Joint j) const noexcept = 0;
  virtual const char* describe() const noexcept = 0;

  // Readiness, for the engine's arm() and start() (any thread; the twin is always ready):
  // ready(): the rig can be armed (a CAN rig: every drive brought up, no fault latched);
  // torqueApplied(): the torque commands of powered axes reach the plant now (a CAN rig: every drive in
  // operation enabled with its mode confirmed), which after arming takes a few cycles plus an SDO read.
  virtual bool ready() const noexcept { return true; }
  virtual bool torqueApplied() const noexcept { return true; }
  // Why the rig is not ready, in words (non-real-time: it may allocate). Empty when ready.
  virtual std::string notReadyReason() const { return {}; }

 protected:
  // What each transition does on this rig; the defaults have nothing to do (the twin).
  virtual std::optional<std::string> onConfigure() { return std::nullopt; }
  virtual std::optional<std::string> onActivate() { return std::nullopt; }
  virtual std::optional<std::string> onDeactivate() { return std::nullopt; }

 private:
  std::atomic<RigLifecycle> lifecycle_{RigLifecycle::Unconfigured};
};

}  // namespace rrf
