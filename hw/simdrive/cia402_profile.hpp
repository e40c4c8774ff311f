#pragma once
// The CiA 402 profile of the simulated servo drive in torque mode, on top of the generic CANopen slave
// (canopen_slave.hpp), over one joint of the digital twin (core/twin/axis_twin.hpp):
//   - its objects (docs/canopen-cia402.md section 2.4) and the PDOs a drive leaves the factory with;
//   - the state machine driven by the controlword, the statusword, modes (0x6061 follows 0x6060 in
//     Operation enabled, for modes in 0x6502 only);
//   - the torque path: CST torque = clamp(0x6071 + 0x60B2, -min(0x6072, 0x60E1), +min(0x6072, 0x60E0)),
//     PT ramps toward it at 0x6087, in per mille of 0x6076 -> N m at the proximal pulley
//     (SimDriveScaling); 0x6080 rpm -> the twin's speed limiter; zero torque outside Operation enabled;
//   - the period of the physics (0x1006 in us when set, else 0x60C2), the reactions to a lost
//     connection (0x6007), quick stop (0x605A) and faults (0x605E).
//
// The oracle's own tables: the state machine, the statusword bits and the scaling below are written
// from the standard's state diagram (docs/canopen-cia402.md sections 2.1-2.2), not shared with the
// master's hw/cia402, so that a mistake in the master's tables shows up as a disagreement with this
// drive instead of being mirrored by it.
//
// Per SYNC, in a real drive's order: (1) onSyncSample: sample the sensors (AxisTwin::read(): proximal
// encoder -> 0x6064/0x6063, joint encoder -> 0x60E4:1, torque sensor -> 0x6077, motor velocity -> 0x606C
// rpm) and the statusword, before the slave packs the synchronous TPDOs; (2) the slave applies the
// latched RPDOs and checks its deadlines; (3) onSync: run the state machine, compute the torque and
// advance the twin by one communication period with it.
#include <atomic>
#include <cstdint>

#include "simdrive/canopen_slave.hpp"
#include "twin/axis_twin.hpp"
#include "twin/shoe_model.hpp"

namespace rrf::hw::simdrive {

// The states of the CiA 402 power drive system (docs/canopen-cia402.md section 2.2).
enum class DriveState : std::uint8_t {
  NotReadyToSwitchOn,
  SwitchOnDisabled,
  ReadyToSwitchOn,
  SwitchedOn,
  OperationEnabled,
  QuickStopActive,
  FaultReactionActive,
  Fault,
};
const char* driveStateName(DriveState s) noexcept;

// Statusword 0x6041 bits (section 2.2).
namespace drive_statusword {
constexpr std::uint16_t kReadyToSwitchOn = 1u << 0;
constexpr std::uint16_t kSwitchedOn = 1u << 1;
constexpr std::uint16_t kOperationEnabled = 1u << 2;
constexpr std::uint16_t kFault = 1u << 3;
constexpr std::uint16_t kVoltageEnabled = 1u << 4;
constexpr std::uint16_t kQuickStop = 1u << 5;  // 1 = no quick stop in progress
constexpr std::uint16_t kSwitchOnDisabled = 1u << 6;
constexpr std::uint16_t kWarning = 1u << 7;
constexpr std::uint16_t kRemote = 1u << 9;
constexpr std::uint16_t kTargetReached = 1u << 10;
constexpr std::uint16_t kInternalLimit = 1u << 11;
constexpr std::uint16_t kFollowingTarget = 1u << 12;  // CST: the drive follows the target torque
}  // namespace drive_statusword

// The drive's units: torque in per mille of the motor's rated torque (0x6076) with the motor behind a
// gear (the twin's torque is at the proximal pulley), positions in increments of the proximal and the
// joint encoders, speeds in motor rpm.
struct SimDriveScaling {
  double rated_torque_mNm = 2500.0;
  double gear_ratio = 8.0;  // motor turns per proximal pulley turn
  double position_counts_per_rev = 10000.0;
  double joint_counts_per_rev = 30000.0;

  // N m at the proximal pulley per per mille: rated torque [mN m] x 1e-6 (mN m -> N m, per mille) x gear.
  double proximalTorqueNmPerPermille() const noexcept { return rated_torque_mNm * 1e-6 * gear_ratio; }
  double torqueNmFromPermille(double permille) const noexcept { return permille * proximalTorqueNmPerPermille(); }
  // Rounded to the nearest per mille and saturated to 0x6077's I16 range.
  std::int16_t permilleFromTorqueNm(double torque_Nm) const noexcept;
  static double rpmFromRadS(double w_rad_s) noexcept;
  static double radSFromRpm(double rpm) noexcept;
};

// What the drive is beyond its CANopen identity: the values a real drive would have from its firmware
// and motor data.
struct Cia402ProfileConfig {
  // 0x6502: cyclic synchronous torque and profile torque by default.
  std::uint32_t supported_modes = 0;
  std::uint32_t rated_torque_mNm = 2500;            // 0x6076, motor side
  std::uint16_t max_torque_permille = 3000;         // 0x6072, 0x6073, 0x60E0, 0x60E1 defaults
  std::uint32_t max_motor_speed_rpm = 6000;         // 0x607F, 0x6080 defaults
  std::uint32_t torque_slope_permille_s = 1000000;  // 0x6087 default
  std::uint32_t cycle_period_us = 1000;             // 0x60C2 default, as {value, exponent}
};

// The PDOs of a CiA 402 drive from the factory: RPDO1 = controlword, TPDO1 = statusword, the others
// disabled and empty; or, with all_enabled (as many vendor drives ship), every PDO valid: TPDO1-4 with
// statusword and position, velocity, torque; RPDO1-4 with the controlword and the target torque.
PdoDefaults cia402PdoDefaults(bool all_enabled) noexcept;

class Cia402TorqueProfile final : public SlaveProfile {
 public:
  // The twin must outlive the profile. Throws std::invalid_argument for a rated torque of 0.
  Cia402TorqueProfile(const Cia402ProfileConfig& config, AxisTwin& twin);
  // The slave this profile runs on, before its first service().
  void bind(CanopenSlave& slave) noexcept { slave_ = &slave; }

  // --- SlaveProfile ---
  void addObjects(ObjectDictionary& od) const override;
  void onApplicationReset(std::int64_t now_ns) noexcept override;
  void onBooted(std::int64_t now_ns) noexcept override;
  void onNmtStateChange(canopen::NmtState from, canopen::NmtState to, std::int64_t now_ns) noexcept override;
  void onServiceBegin(std::int64_t now_ns) noexcept override;
  void onServiceEnd(std::int64_t now_ns) noexcept override;
  void onSyncSample(std::int64_t now_ns) noexcept override;
  void onSync(std::int64_t now_ns) noexcept override;
  void onCommunicationError(std::uint16_t emcy_code, std::int64_t now_ns) noexcept override;
  void onPowerOff(std::int64_t now_ns) noexcept override;
  void onPoweredOffService(std::int64_t now_ns) noexcept override;

  // --- state (service thread) ---
  DriveState state() const noexcept { return fsa_; }
  std::uint16_t statusword() const noexcept;
  const AxisTwin& twin() const noexcept { return *twin_; }
  const SimDriveScaling& scaling() const noexcept { return scaling_; }
  double torqueDemandPermille() const noexcept { return demand_permille_; }
  const AxisCommand& lastCommand() const noexcept { return last_cmd_; }
  // The shoe under the joint, built from the twin's AxisTwinParams::shoe as TwinRigIo builds its own.
  const ShoeModel& shoe() const noexcept { return shoe_; }
  // The communication period: 0x1006 in us when set, else 0x60C2; 1 ms when neither gives one.
  double periodS() const noexcept;

  // --- any thread; applied at the next physics step / service ---
  void setGroundContact(bool in_contact) noexcept { ground_contact_.store(in_contact, std::memory_order_relaxed); }
  void injectOverCurrent() noexcept { inject_over_current_.store(true, std::memory_order_relaxed); }
  void setEncoderFault(bool on) noexcept { encoder_fault_.store(on, std::memory_order_relaxed); }

 private:
  ObjectDictionary& od() noexcept { return slave_->od(); }
  const ObjectDictionary& od() const noexcept { return slave_->objects(); }
  void sampleSensors() noexcept;
  void stepPhysics(double dt_s) noexcept;
  void stepStateMachine(std::int64_t now_ns) noexcept;
  // Takes transition `number` of the state diagram to `to` (and on to Operation enabled: "3 + 4").
  void take(std::uint8_t number, DriveState to, bool then_enable, std::int64_t quick_stop_option,
            std::int64_t now_ns) noexcept;
  void updateTorqueDemand(double dt_s) noexcept;
  void updateStatusword() noexcept;
  void setFsa(DriveState s, std::int64_t now_ns) noexcept;
  void raiseFault(std::uint16_t code, std::uint8_t register_bits, std::int64_t now_ns) noexcept;
  bool modeSupported(std::int8_t mode) const noexcept;

  static constexpr double kMaxPlausibleAngleRad = 100.0;

  Cia402ProfileConfig config_;
  CanopenSlave* slave_ = nullptr;
  AxisTwin* twin_;
  SimDriveScaling scaling_;
  ShoeModel shoe_;

  DriveState fsa_ = DriveState::NotReadyToSwitchOn;
  std::uint16_t last_controlword_ = 0;
  double demand_permille_ = 0.0;
  bool limit_active_ = false;
  bool target_reached_ = false;  // PT: the ramp has reached the (limited) target
  AxisCommand last_cmd_{};
  std::int64_t last_physics_ns_ = 0;
  bool physics_clock_started_ = false;
  bool plant_diverged_ = false;
  bool encoder_fault_active_ = false;

  std::atomic<bool> ground_contact_{false};
  std::atomic<bool> inject_over_current_{false};
  std::atomic<bool> encoder_fault_{false};
};

}  // namespace rrf::hw::simdrive
