#include "can/can_bus.hpp"

namespace rrf::hw {

const char* txResultName(TxResult r) noexcept {
  switch (r) {
    case TxResult::Ok:
      return "ok";
    case TxResult::Busy:
      return "busy (transmit queue full)";
    case TxResult::Down:
      return "down (bus-off, interface down or node severed)";
    case TxResult::Error:
      return "error";
  }
  return "unknown";
}

const char* busStateName(BusState s) noexcept {
  switch (s) {
    case BusState::Active:
      return "error-active";
    case BusState::Warning:
      return "error-warning";
    case BusState::Passive:
      return "error-passive";
    case BusState::BusOff:
      return "bus-off";
    case BusState::Down:
      return "down";
  }
  return "unknown";
}

}  // namespace rrf::hw
