#include "cia402/cia402_state.hpp"

namespace rrf::hw::cia402 {

const char* stateName(State s) noexcept {
  switch (s) {
    case State::NotReadyToSwitchOn: return "not ready to switch on";
    case State::SwitchOnDisabled: return "switch on disabled";
    case State::ReadyToSwitchOn: return "ready to switch on";
    case State::SwitchedOn: return "switched on";
    case State::OperationEnabled: return "operation enabled";
    case State::QuickStopActive: return "quick stop active";
    case State::FaultReactionActive: return "fault reaction active";
    case State::Fault: return "fault";
    case State::Unknown: return "unknown";
  }
  return "unknown";
}

State decodeState(std::uint16_t sw) noexcept {
  if ((sw & 0x4Fu) == 0x00u) return State::NotReadyToSwitchOn;
  if ((sw & 0x4Fu) == 0x40u) return State::SwitchOnDisabled;
  if ((sw & 0x6Fu) == 0x21u) return State::ReadyToSwitchOn;
  if ((sw & 0x6Fu) == 0x23u) return State::SwitchedOn;
  if ((sw & 0x6Fu) == 0x27u) return State::OperationEnabled;
  if ((sw & 0x6Fu) == 0x07u) return State::QuickStopActive;
  if ((sw & 0x4Fu) == 0x0Fu) return State::FaultReactionActive;
  if ((sw & 0x4Fu) == 0x08u) return State::Fault;
  return State::Unknown;
}

std::uint16_t nextControlword(State s, bool want_enabled, bool fault_reset_requested, bool& reset_phase) noexcept {
  using namespace controlword;
  if (s == State::Fault) {
    if (!fault_reset_requested) {
      reset_phase = false;
      return kDisableVoltage;
    }
    // Rising edge: one cycle with bit 7 clear, then set.
    const std::uint16_t cw = reset_phase ? kFaultResetBit : kDisableVoltage;
    reset_phase = !reset_phase;
    return cw;
  }
  reset_phase = false;
  if (!want_enabled) {
    return kDisableVoltage;
  }
  switch (s) {
    case State::SwitchOnDisabled: return kShutdown;
    case State::ReadyToSwitchOn: return kSwitchOn;
    case State::SwitchedOn: return kEnableOperation;
    case State::OperationEnabled: return kEnableOperation;
    case State::QuickStopActive: return kDisableVoltage;  // leave quick stop through switch on disabled
    case State::NotReadyToSwitchOn:
    case State::FaultReactionActive:
    case State::Unknown:
    case State::Fault: return kDisableVoltage;
  }
  return kDisableVoltage;
}

}  // namespace rrf::hw::cia402
