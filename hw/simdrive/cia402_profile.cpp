#include "simdrive/cia402_profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

#include "canopen/object_ids.hpp"

namespace rrf::hw::simdrive {

using canopen::NmtState;
namespace od = canopen::od;
namespace sw = drive_statusword;

const char* driveStateName(DriveState s) noexcept {
  switch (s) {
    case DriveState::NotReadyToSwitchOn:
      return "not ready to switch on";
    case DriveState::SwitchOnDisabled:
      return "switch on disabled";
    case DriveState::ReadyToSwitchOn:
      return "ready to switch on";
    case DriveState::SwitchedOn:
      return "switched on";
    case DriveState::OperationEnabled:
      return "operation enabled";
    case DriveState::QuickStopActive:
      return "quick stop active";
    case DriveState::FaultReactionActive:
      return "fault reaction active";
    case DriveState::Fault:
      return "fault";
  }
  return "unknown";
}

std::int16_t SimDriveScaling::permilleFromTorqueNm(double torque_Nm) const noexcept {
  const double p = std::round(torque_Nm / proximalTorqueNmPerPermille());
  return static_cast<std::int16_t>(std::fmax(-32768.0, std::fmin(32767.0, p)));
}
double SimDriveScaling::rpmFromRadS(double w_rad_s) noexcept { return w_rad_s * 60.0 / (2.0 * std::numbers::pi); }
double SimDriveScaling::radSFromRpm(double rpm) noexcept { return rpm * 2.0 * std::numbers::pi / 60.0; }

namespace {

// EMCY codes of the drive (docs/canopen-cia402.md section 1.4).
constexpr std::uint16_t kEmcyOverCurrent = 0x2310;
constexpr std::uint16_t kEmcyEncoder = 0x7305;
constexpr std::uint16_t kEmcyDeviceSoftware = 0x6000;  // the simulated plant left its valid range

constexpr std::int8_t kModeProfileTorque = 4;
constexpr std::int8_t kModeCst = 10;
constexpr std::uint16_t kControlwordFaultReset = 1u << 7;
constexpr std::uint16_t kControlwordHalt = 1u << 8;
constexpr double kNoSpeedLimit = 1e9;  // a disabled power stage makes no torque, not even the limiter's

// The device control commands of section 2.1, recognised with these masks in this order (bit 7 must be
// 0 for all of them), and the rising edge of bit 7.
enum class Command : std::uint8_t { None, Shutdown, SwitchOn, EnableOperation, DisableVoltage, QuickStop, FaultReset };
Command decodeCommand(std::uint16_t cw) noexcept {
  if ((cw & 0x0082u) == 0x0000u) return Command::DisableVoltage;
  if ((cw & 0x0086u) == 0x0002u) return Command::QuickStop;
  if ((cw & 0x0087u) == 0x0006u) return Command::Shutdown;
  if ((cw & 0x008Fu) == 0x0007u) return Command::SwitchOn;  // also "disable operation"
  if ((cw & 0x008Fu) == 0x000Fu) return Command::EnableOperation;
  return Command::None;
}

// What else a transition needs besides its command (or, for Command::None, instead of one).
enum class Guard : std::uint8_t {
  Always,
  QuickStopHolds,  // 0x605A = 5..7: the drive stays in Quick stop active once stopped
  QuickStopDone,   // 0x605A = 0..4 and the torque is down
  TorqueDown,      // the fault reaction has brought the torque to 0
  FaultCauseGone,  // no fault that persists (a failed encoder)
};

// 0x6502 bit of each mode of operation (section 2.3).
std::uint32_t modeBit(std::int8_t mode) noexcept {
  switch (mode) {
    case 1:
      return 1u << 0;
    case 2:
      return 1u << 1;
    case 3:
      return 1u << 2;
    case 4:
      return 1u << 3;
    case 6:
      return 1u << 5;
    case 7:
      return 1u << 6;
    case 8:
      return 1u << 7;
    case 9:
      return 1u << 8;
    case 10:
      return 1u << 9;
    default:
      return 0;
  }
}

bool powerStageOn(DriveState s) noexcept {
  return s == DriveState::OperationEnabled || s == DriveState::QuickStopActive || s == DriveState::FaultReactionActive;
}

// The statusword bits 0-6 of each state (the "state" part of section 2.2's table).
std::uint16_t stateBits(DriveState s) noexcept {
  switch (s) {
    case DriveState::NotReadyToSwitchOn:
      return 0;
    case DriveState::SwitchOnDisabled:
      return sw::kSwitchOnDisabled;
    case DriveState::ReadyToSwitchOn:
      return sw::kReadyToSwitchOn | sw::kQuickStop | sw::kVoltageEnabled;
    case DriveState::SwitchedOn:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kQuickStop | sw::kVoltageEnabled;
    case DriveState::OperationEnabled:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kQuickStop | sw::kVoltageEnabled;
    case DriveState::QuickStopActive:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kVoltageEnabled;
    case DriveState::FaultReactionActive:
      return sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kFault | sw::kVoltageEnabled;
    case DriveState::Fault:
      return sw::kFault;
  }
  return 0;
}

std::int32_t countsFromRad(double angle_rad, double counts_per_rev) noexcept {
  if (!std::isfinite(angle_rad)) return 0;  // never a NaN cast to an integer (the drive faults, below)
  const double c = std::round(angle_rad * counts_per_rev / (2.0 * std::numbers::pi));
  return static_cast<std::int32_t>(std::clamp(c, -2147483648.0, 2147483647.0));
}

// 0x60C2 {value, exponent} for a period in microseconds: value x 10^exponent s, value a U8.
std::pair<std::uint8_t, std::int8_t> interpolationPeriod(std::uint32_t period_us) noexcept {
  std::uint32_t v = period_us;
  int e = -6;
  while (v != 0 && v % 10 == 0 && e < 0) {
    v /= 10;
    ++e;
  }
  while (v > 255) {  // not exactly representable: truncated
    v /= 10;
    ++e;
  }
  return {static_cast<std::uint8_t>(v), static_cast<std::int8_t>(e)};
}

}  // namespace

PdoDefaults cia402PdoDefaults(bool all_enabled) noexcept {
  constexpr std::uint32_t kControlword = 0x60400010u;
  constexpr std::uint32_t kStatusword = 0x60410010u;
  constexpr std::uint32_t kTargetTorque = 0x60710010u;
  constexpr std::array<std::uint32_t, 4> kTpdoSecond{0, 0x60640020u, 0x606C0020u, 0x60770010u};
  PdoDefaults d;
  for (std::size_t k = 0; k < ObjectDictionary::kPdoCount; ++k) {
    PdoDefault& r = d.rpdo[k];
    PdoDefault& t = d.tpdo[k];
    r.enabled = t.enabled = k == 0 || all_enabled;
    if (k == 0) {
      r.count = t.count = 1;
      r.entries[0] = kControlword;
      t.entries[0] = kStatusword;
    } else if (all_enabled) {
      r.count = t.count = 2;
      r.entries = {kControlword, kTargetTorque};
      t.entries = {kStatusword, kTpdoSecond[k]};
    }
  }
  return d;
}

Cia402TorqueProfile::Cia402TorqueProfile(const Cia402ProfileConfig& config, AxisTwin& twin)
    : config_(config), twin_(&twin), shoe_(twin.plant().params().shoe) {
  if (config.rated_torque_mNm == 0) throw std::invalid_argument("CiA 402 profile: rated torque 0x6076 is 0");
  const AxisTwinParams& p = twin.plant().params();
  scaling_.rated_torque_mNm = static_cast<double>(config.rated_torque_mNm);
  scaling_.gear_ratio = p.drive.gear_ratio;
  scaling_.position_counts_per_rev = p.encoder.proximal_counts_per_rev;
  scaling_.joint_counts_per_rev = p.encoder.joint_counts_per_rev;
}

void Cia402TorqueProfile::addObjects(ObjectDictionary& d) const {
  using Ty = OdType;
  using A = OdAccess;
  using Range = ObjectDictionary::Range;
  constexpr bool kMap = true;
  constexpr bool kNoMap = false;
  const Cia402ProfileConfig& c = config_;
  d.add({0x6007, 0}, Ty::I16, A::Rw, kNoMap, 1, Range{0, 3});  // 1: fault on connection loss
  d.add({0x603F, 0}, Ty::U16, A::Ro, kMap, 0);
  d.add({0x6040, 0}, Ty::U16, A::Rw, kMap, 0);
  d.add({0x6041, 0}, Ty::U16, A::Ro, kMap, 0);
  d.add({0x605A, 0}, Ty::I16, A::Rw, kNoMap, 2, Range{0, 7});  // quick stop: ramp, then switch on disabled
  d.add({0x605B, 0}, Ty::I16, A::Rw, kNoMap, 0, Range{0, 1});
  d.add({0x605C, 0}, Ty::I16, A::Rw, kNoMap, 0, Range{0, 1});
  d.add({0x605E, 0}, Ty::I16, A::Rw, kNoMap, 0, Range{0, 2});  // fault reaction: 0 = power off at once
  d.add({0x6060, 0}, Ty::I8, A::Rw, kMap, 0);
  d.add({0x6061, 0}, Ty::I8, A::Ro, kMap, 0);
  d.add({0x6063, 0}, Ty::I32, A::Ro, kMap, 0);
  d.add({0x6064, 0}, Ty::I32, A::Ro, kMap, 0);
  d.add({0x606C, 0}, Ty::I32, A::Ro, kMap, 0);
  d.add({0x6071, 0}, Ty::I16, A::Rw, kMap, 0);
  d.add({0x6072, 0}, Ty::U16, A::Rw, kMap, c.max_torque_permille);
  d.add({0x6073, 0}, Ty::U16, A::Rw, kMap, c.max_torque_permille);
  d.add({0x6074, 0}, Ty::I16, A::Ro, kMap, 0);
  d.add({0x6076, 0}, Ty::U32, A::Ro, kNoMap, c.rated_torque_mNm);
  d.add({0x6077, 0}, Ty::I16, A::Ro, kMap, 0);
  d.add({0x6078, 0}, Ty::I16, A::Ro, kMap, 0);
  d.add({0x607F, 0}, Ty::U32, A::Rw, kMap, c.max_motor_speed_rpm);
  d.add({0x6080, 0}, Ty::U32, A::Rw, kMap, c.max_motor_speed_rpm);
  d.add({0x6087, 0}, Ty::U32, A::Rw, kMap, c.torque_slope_permille_s);
  d.add({0x6088, 0}, Ty::I16, A::Rw, kNoMap, 0, Range{0, 0});  // linear only
  d.add({0x60B2, 0}, Ty::I16, A::Rw, kMap, 0);
  const auto [ip_value, ip_exp] = interpolationPeriod(c.cycle_period_us);
  d.add({0x60C2, 0}, Ty::U8, A::Ro, kNoMap, 2);
  d.add({0x60C2, 1}, Ty::U8, A::Rw, kNoMap, ip_value);
  d.add({0x60C2, 2}, Ty::I8, A::Rw, kNoMap, static_cast<std::uint32_t>(static_cast<std::int32_t>(ip_exp)),
        Range{-6, 0});
  d.add({0x60E0, 0}, Ty::U16, A::Rw, kMap, c.max_torque_permille);
  d.add({0x60E1, 0}, Ty::U16, A::Rw, kMap, c.max_torque_permille);
  d.add({0x60E4, 0}, Ty::U8, A::Ro, kNoMap, 1);
  d.add({0x60E4, 1}, Ty::I32, A::Ro, kMap, 0);
  d.add({0x6502, 0}, Ty::U32, A::Ro, kNoMap, c.supported_modes);
}

double Cia402TorqueProfile::periodS() const noexcept {
  const std::uint32_t us = od().raw(od::kCommCyclePeriod);
  if (us > 0) return static_cast<double>(us) * 1e-6;
  const auto v = static_cast<double>(od().raw(od::kInterpolationPeriodValue));
  const auto e = static_cast<int>(od().value(od::kInterpolationPeriodExponent));
  const double p = v * std::pow(10.0, e);
  return p > 0.0 ? p : 1e-3;
}

std::uint16_t Cia402TorqueProfile::statusword() const noexcept {
  return static_cast<std::uint16_t>(od().raw(od::kStatusword));
}

// ---------------------------------------------------------------------------------------------------
// Hooks of the slave

void Cia402TorqueProfile::onApplicationReset(std::int64_t now_ns) noexcept {
  setFsa(DriveState::NotReadyToSwitchOn, now_ns);
  demand_permille_ = 0.0;
  last_controlword_ = 0;
  encoder_fault_active_ = false;
}

void Cia402TorqueProfile::onBooted(std::int64_t) noexcept { updateStatusword(); }

void Cia402TorqueProfile::onNmtStateChange(NmtState from, NmtState, std::int64_t now_ns) noexcept {
  // Without PDOs the master has no control any more: a powered drive drops to switch on disabled.
  if (from == NmtState::Operational && (fsa_ == DriveState::OperationEnabled || fsa_ == DriveState::QuickStopActive)) {
    demand_permille_ = 0.0;
    setFsa(DriveState::SwitchOnDisabled, now_ns);
  }
}

void Cia402TorqueProfile::onServiceBegin(std::int64_t now_ns) noexcept {
  if (inject_over_current_.exchange(false, std::memory_order_relaxed))
    raiseFault(kEmcyOverCurrent, error_register::kCurrent, now_ns);
  const bool enc = encoder_fault_.load(std::memory_order_relaxed);
  if (enc && !encoder_fault_active_) {
    encoder_fault_active_ = true;
    raiseFault(kEmcyEncoder, error_register::kDeviceProfile, now_ns);
  } else if (!enc) {
    encoder_fault_active_ = false;  // the Fault stays until the master resets it
  }
}

void Cia402TorqueProfile::onServiceEnd(std::int64_t now_ns) noexcept { stepStateMachine(now_ns); }

void Cia402TorqueProfile::onSyncSample(std::int64_t) noexcept {
  sampleSensors();
  updateStatusword();
}

void Cia402TorqueProfile::onSync(std::int64_t now_ns) noexcept {
  stepStateMachine(now_ns);
  const double dt = periodS();
  updateTorqueDemand(dt);
  stepPhysics(dt);
  // A plant that left any physical range (a step the model cannot take, a bad parameter) is a drive
  // fault, as a real drive faults on an implausible encoder: EMCY 0x6000 and Fault, not numbers that
  // overflow the position objects.
  const PlantState& x = twin_->truth();
  if (!plant_diverged_ && !(std::isfinite(x.joint_angle_rad) && std::isfinite(x.proximal_angle_rad) &&
                            std::abs(x.joint_angle_rad) < kMaxPlausibleAngleRad &&
                            std::abs(x.proximal_angle_rad) < kMaxPlausibleAngleRad * 10.0)) {
    plant_diverged_ = true;
    raiseFault(kEmcyDeviceSoftware, error_register::kGeneric, now_ns);
  }
  last_physics_ns_ = now_ns;
  physics_clock_started_ = true;
  updateStatusword();
}

// The reaction to a lost connection, 0x6007: 0 none, 1 fault, 2 disable voltage, 3 quick stop.
void Cia402TorqueProfile::onCommunicationError(std::uint16_t code, std::int64_t now_ns) noexcept {
  switch (od().value(od::kAbortConnectionOption)) {
    case 1:
      if (fsa_ != DriveState::Fault && fsa_ != DriveState::FaultReactionActive) {
        od().setInternal(od::kErrorCode, code);
        setFsa(DriveState::FaultReactionActive, now_ns);
        if (od().value({0x605E, 0}) == 0) demand_permille_ = 0.0;
      }
      break;
    case 2:
      if (fsa_ != DriveState::Fault && fsa_ != DriveState::FaultReactionActive &&
          fsa_ != DriveState::NotReadyToSwitchOn) {
        demand_permille_ = 0.0;
        setFsa(DriveState::SwitchOnDisabled, now_ns);
      }
      break;
    case 3:
      if (fsa_ == DriveState::OperationEnabled) {
        setFsa(DriveState::QuickStopActive, now_ns);
        if (od().value({0x605A, 0}) == 0) demand_permille_ = 0.0;
      } else if (fsa_ == DriveState::ReadyToSwitchOn || fsa_ == DriveState::SwitchedOn) {
        setFsa(DriveState::SwitchOnDisabled, now_ns);
      }
      break;
    default:
      break;
  }
}

void Cia402TorqueProfile::onPowerOff(std::int64_t) noexcept { demand_permille_ = 0.0; }

void Cia402TorqueProfile::onPoweredOffService(std::int64_t now_ns) noexcept {
  // The joint coasts with the power stage off; the physics keeps the communication period.
  if (!physics_clock_started_) return;
  const auto period_ns = static_cast<std::int64_t>(std::llround(periodS() * 1e9));
  for (int i = 0; i < 1000 && now_ns - last_physics_ns_ >= period_ns; ++i) {
    stepPhysics(periodS());
    last_physics_ns_ += period_ns;
  }
}

void Cia402TorqueProfile::raiseFault(std::uint16_t code, std::uint8_t register_bits, std::int64_t now_ns) noexcept {
  slave_->raiseError(code, register_bits, now_ns);
  if (fsa_ == DriveState::Fault || fsa_ == DriveState::FaultReactionActive) return;
  od().setInternal(od::kErrorCode, code);
  setFsa(DriveState::FaultReactionActive, now_ns);
  // Over-current and encoder faults cut the power stage at once whatever 0x605E says.
  demand_permille_ = 0.0;
}

// ---------------------------------------------------------------------------------------------------
// Sensors and physics

void Cia402TorqueProfile::sampleSensors() noexcept {
  const AxisMeasurement m = twin_->read();
  if (!encoder_fault_active_) {  // a failed encoder's values freeze
    const std::int32_t pos = countsFromRad(m.proximal_angle_rad, scaling_.position_counts_per_rev);
    od().setInternalSigned(od::kPositionActual, pos);
    od().setInternalSigned({0x6063, 0}, pos);
    od().setInternalSigned(od::kJointPositionActual, countsFromRad(m.joint_angle_rad, scaling_.joint_counts_per_rev));
  }
  od().setInternalSigned(od::kVelocityActual, std::llround(SimDriveScaling::rpmFromRadS(m.motor_velocity_rad_s)));
  const std::int16_t torque = scaling_.permilleFromTorqueNm(m.actuator_torque_Nm);
  od().setInternalSigned(od::kTorqueActual, torque);
  od().setInternalSigned({0x6078, 0}, torque);  // current follows torque in this model
}

// Any period the master sets (0x60C2, up to 10 ms at 100 Hz) is one advance of the twin, which
// substeps it finely enough to stay stable (axis_twin.cpp); a plant that still leaves its range faults.
void Cia402TorqueProfile::stepPhysics(double dt_s) noexcept {
  if (plant_diverged_) return;
  AxisCommand cmd;
  const bool powered = !slave_->poweredOff() && powerStageOn(fsa_);
  cmd.torque_cmd_Nm = powered ? scaling_.torqueNmFromPermille(demand_permille_) : 0.0;
  cmd.speed_limit_motor_rad_s =
      powered ? SimDriveScaling::radSFromRpm(static_cast<double>(od().raw(od::kMaxMotorSpeed))) : kNoSpeedLimit;
  const PlantState& x = twin_->truth();
  cmd.load_torque_Nm =
      shoe_.loadTorqueNm(ground_contact_.load(std::memory_order_relaxed), x.joint_angle_rad, x.joint_velocity_rad_s);
  twin_->advance(cmd, dt_s);
  last_cmd_ = cmd;
  // The speed limiter is an internal limit whenever the twin's drive model let it cap the torque during
  // the period just simulated (its regulator: a proportional speed loop with 0x6080 as set-point,
  // ccm_axis_plant.cpp); the statusword the next SYNC's TPDO carries says so.
  if (powered && fsa_ == DriveState::OperationEnabled && twin_->speedLimited()) limit_active_ = true;
}

// ---------------------------------------------------------------------------------------------------
// State machine

namespace {

// One arrow of the state diagram (section 2.1, "State machine transitions"): from a state, on a
// command (Command::None: by itself, tried only when no command arrow applies), while the guard holds.
struct Transition {
  DriveState from;
  Command command;
  Guard guard;
  DriveState to;
  std::uint8_t number;  // the standard's transition number
  bool then_enable;     // "3 + 4": Enable operation from Ready to switch on, as many drives do
};

using S = DriveState;
using C = Command;
using G = Guard;

// The state diagram of docs/canopen-cia402.md section 2.1, arrow by arrow. Fault reaction active is
// entered by raiseFault() and the 0x6007 reaction (transition 13), not by a command.
constexpr Transition kTransitions[] = {
    {S::NotReadyToSwitchOn, C::None, G::Always, S::SwitchOnDisabled, 1, false},  // the self-test is done
    {S::SwitchOnDisabled, C::Shutdown, G::Always, S::ReadyToSwitchOn, 2, false},
    {S::ReadyToSwitchOn, C::SwitchOn, G::Always, S::SwitchedOn, 3, false},
    {S::ReadyToSwitchOn, C::EnableOperation, G::Always, S::SwitchedOn, 3, true},
    {S::ReadyToSwitchOn, C::DisableVoltage, G::Always, S::SwitchOnDisabled, 7, false},
    {S::ReadyToSwitchOn, C::QuickStop, G::Always, S::SwitchOnDisabled, 7, false},
    {S::SwitchedOn, C::EnableOperation, G::Always, S::OperationEnabled, 4, false},
    {S::SwitchedOn, C::Shutdown, G::Always, S::ReadyToSwitchOn, 6, false},
    {S::SwitchedOn, C::DisableVoltage, G::Always, S::SwitchOnDisabled, 10, false},
    {S::SwitchedOn, C::QuickStop, G::Always, S::SwitchOnDisabled, 10, false},
    {S::OperationEnabled, C::SwitchOn, G::Always, S::SwitchedOn, 5, false},  // disable operation
    {S::OperationEnabled, C::Shutdown, G::Always, S::ReadyToSwitchOn, 8, false},
    {S::OperationEnabled, C::DisableVoltage, G::Always, S::SwitchOnDisabled, 9, false},
    {S::OperationEnabled, C::QuickStop, G::Always, S::QuickStopActive, 11, false},
    {S::QuickStopActive, C::DisableVoltage, G::Always, S::SwitchOnDisabled, 12, false},
    {S::QuickStopActive, C::EnableOperation, G::QuickStopHolds, S::OperationEnabled, 16, false},
    {S::QuickStopActive, C::None, G::QuickStopDone, S::SwitchOnDisabled, 12, false},
    {S::FaultReactionActive, C::None, G::TorqueDown, S::Fault, 14, false},
    {S::Fault, C::FaultReset, G::FaultCauseGone, S::SwitchOnDisabled, 15, false},
};

}  // namespace

void Cia402TorqueProfile::stepStateMachine(std::int64_t now_ns) noexcept {
  const auto cw = static_cast<std::uint16_t>(od().raw(od::kControlword));
  const bool reset_edge = (cw & kControlwordFaultReset) != 0 && (last_controlword_ & kControlwordFaultReset) == 0;
  last_controlword_ = cw;
  // A rising bit 7 is the fault reset whatever the other bits say; with bit 7 set no other command is.
  const Command c = reset_edge ? Command::FaultReset : decodeCommand(cw);
  const std::int64_t quick_stop_option = od().value({0x605A, 0});
  auto holds = [&](Guard g) {
    switch (g) {
      case Guard::Always:
        return true;
      case Guard::QuickStopHolds:
        return quick_stop_option >= 5;
      case Guard::QuickStopDone:
        return demand_permille_ == 0.0 && quick_stop_option < 5;
      case Guard::TorqueDown:
        return demand_permille_ == 0.0;
      case Guard::FaultCauseGone:
        return !encoder_fault_active_;
    }
    return false;
  };
  const Transition* fired = nullptr;
  if (c != Command::None) {
    for (const Transition& t : kTransitions)
      if (t.from == fsa_ && t.command == c && holds(t.guard)) {
        fired = &t;
        break;
      }
  }
  if (fired == nullptr) {
    for (const Transition& t : kTransitions)
      if (t.from == fsa_ && t.command == Command::None && holds(t.guard)) {
        fired = &t;
        break;
      }
  }
  if (fired != nullptr) take(fired->number, fired->to, fired->then_enable, quick_stop_option, now_ns);
  // 0x6061 follows 0x6060 once operation is enabled, and only for modes in 0x6502.
  if (fsa_ == DriveState::OperationEnabled) {
    const auto requested = static_cast<std::int8_t>(od().value(od::kModesOfOperation));
    const std::int8_t shown = modeSupported(requested) ? requested : std::int8_t{0};
    const auto display = static_cast<std::int8_t>(od().value(od::kModesOfOperationDisplay));
    if (shown != display) {
      od().setInternalSigned(od::kModesOfOperationDisplay, shown);
      slave_->pushEvent(DriveEvent::Kind::ModeDisplay, static_cast<std::uint8_t>(shown),
                        static_cast<std::uint8_t>(requested), now_ns);
    }
  }
  updateStatusword();
}

void Cia402TorqueProfile::take(std::uint8_t number, DriveState to, bool then_enable, std::int64_t quick_stop_option,
                               std::int64_t now_ns) noexcept {
  if (number == 15) {
    // The fault reset: the error is cleared and announced (EMCY 0x0000) before the state changes.
    od().setInternal(od::kErrorCode, 0);
    slave_->resetErrors();
    slave_->sendEmergency(0x0000, now_ns);
  }
  setFsa(to, now_ns);
  if (then_enable) setFsa(DriveState::OperationEnabled, now_ns);       // transition 4 in the same step
  if (number == 11 && quick_stop_option == 0) demand_permille_ = 0.0;  // 0x605A = 0: torque off at once
}

bool Cia402TorqueProfile::modeSupported(std::int8_t mode) const noexcept {
  const std::uint32_t bit = modeBit(mode);
  return bit != 0 && (od().raw(od::kSupportedDriveModes) & bit) != 0;
}

void Cia402TorqueProfile::setFsa(DriveState s, std::int64_t now_ns) noexcept {
  if (s == fsa_) return;
  const DriveState old = fsa_;
  fsa_ = s;
  if (!powerStageOn(s)) demand_permille_ = 0.0;
  slave_->pushEvent(DriveEvent::Kind::Cia402State, static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(old),
                    now_ns);
  updateStatusword();
}

// ---------------------------------------------------------------------------------------------------
// Torque path

void Cia402TorqueProfile::updateTorqueDemand(double dt_s) noexcept {
  const auto mode = static_cast<std::int8_t>(od().value(od::kModesOfOperationDisplay));
  const double slope = static_cast<double>(od().raw(od::kTorqueSlope)) * dt_s;  // per mille this period
  auto rampTo = [&](double target) {
    const double d = target - demand_permille_;
    demand_permille_ = std::fabs(d) <= slope ? target : demand_permille_ + std::copysign(slope, d);
  };
  limit_active_ = false;
  target_reached_ = false;
  switch (fsa_) {
    case DriveState::OperationEnabled: {
      if (mode != kModeCst && mode != kModeProfileTorque) {
        demand_permille_ = 0.0;
        break;
      }
      const double max = static_cast<double>(od().raw(od::kMaxTorque));
      const double pos = std::min(max, static_cast<double>(od().raw({0x60E0, 0})));
      const double neg = std::min(max, static_cast<double>(od().raw({0x60E1, 0})));
      double target = static_cast<double>(od().value(od::kTargetTorque));
      if (mode == kModeCst) target += static_cast<double>(od().value({0x60B2, 0}));
      const double clamped = std::clamp(target, -neg, pos);
      limit_active_ = clamped != target;
      if (mode == kModeCst) {
        demand_permille_ = clamped;  // CST follows without a ramp
      } else {
        const bool halt = (od().raw(od::kControlword) & kControlwordHalt) != 0;
        rampTo(halt ? 0.0 : clamped);
        target_reached_ = std::fabs(demand_permille_ - (halt ? 0.0 : clamped)) < 1.0;
      }
      break;
    }
    case DriveState::QuickStopActive:
      if (od().value({0x605A, 0}) == 0)
        demand_permille_ = 0.0;
      else
        rampTo(0.0);
      break;
    case DriveState::FaultReactionActive:
      if (od().value({0x605E, 0}) == 0)
        demand_permille_ = 0.0;
      else
        rampTo(0.0);
      break;
    default:
      demand_permille_ = 0.0;
      break;
  }
  od().setInternalSigned({0x6074, 0}, std::llround(demand_permille_));
  // The speed limiter's share of the internal limit is added by stepPhysics(), from the twin's drive
  // model as it advances over this period.
}

void Cia402TorqueProfile::updateStatusword() noexcept {
  std::uint16_t w = static_cast<std::uint16_t>(stateBits(fsa_) | sw::kRemote);
  const bool fault_state = fsa_ == DriveState::Fault || fsa_ == DriveState::FaultReactionActive;
  if (slave_->errorRegister() != 0 && !fault_state) w = static_cast<std::uint16_t>(w | sw::kWarning);
  if (fsa_ == DriveState::OperationEnabled) {
    const auto mode = static_cast<std::int8_t>(od().value(od::kModesOfOperationDisplay));
    if (limit_active_) w = static_cast<std::uint16_t>(w | sw::kInternalLimit);
    if (mode == kModeCst) w = static_cast<std::uint16_t>(w | sw::kFollowingTarget);
    if (mode == kModeProfileTorque && target_reached_) w = static_cast<std::uint16_t>(w | sw::kTargetReached);
  }
  od().setInternal(od::kStatusword, w);
}

}  // namespace rrf::hw::simdrive
