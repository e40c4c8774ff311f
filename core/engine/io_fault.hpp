#pragma once
// What went wrong in the rig's I/O, as one 32-bit code that fits a trip record (which is stored with
// the trial, so it must describe itself after reloading: no pointers, no strings). The high byte is
// the kind, the low 16 bits a kind-specific code (for an emergency: the CiA 301/402 EMCY error code;
// for a lost heartbeat or a reboot: the CANopen node id). The CAN layer (hw/) fills it in; the
// supervisor copies it into the IoFault trip; describeIoFault() turns it into the operator's text.
#include <cstdint>
#include <string>

namespace rrf {

enum class IoFaultKind : std::uint8_t {
  None = 0,
  Unspecified = 1,    // the rig reported a failed read without saying why
  HeartbeatLost = 2,  // code = node id
  Emergency = 3,      // code = EMCY error code (the drive's 0x603F)
  BusOff = 4,         // the CAN controller went bus-off
  SdoTimeout = 5,     // code = node id
  DriveRebooted = 6,  // boot-up message mid-run: the drive lost its configuration; code = node id
  NoDrive = 7,        // no answer at all from the node; code = node id
  StaleFeedback = 8,  // no fresh process data (TPDO) for too many cycles; code = node id
  DriveFault = 9,     // the drive's state machine reports Fault; code = the drive's error code
  BusDown = 10,       // the bus interface is down or sends fail; code = 0
  DriveNotReady = 11,  // the drive's bring-up has not finished yet; code = node id
  BringUpFailed = 12,  // refused at bring-up (no torque mode, configuration rejected); code = node id
};

constexpr std::uint32_t packIoFault(IoFaultKind kind, std::uint16_t code = 0) noexcept {
  return (static_cast<std::uint32_t>(kind) << 24) | code;
}
constexpr IoFaultKind ioFaultKind(std::uint32_t detail) noexcept {
  return static_cast<IoFaultKind>((detail >> 24) & 0xFFu);
}
constexpr std::uint16_t ioFaultCode(std::uint32_t detail) noexcept {
  return static_cast<std::uint16_t>(detail & 0xFFFFu);
}

// "heartbeat of node 2 lost", "drive emergency 0x2310: continuous over-current (device side)", ...
// Not real-time safe (allocates).
std::string describeIoFault(std::uint32_t detail);
// The text of a CiA 301 / CiA 402 emergency error code; the generic class text when the exact code
// is not in the table. Static storage: real-time safe.
const char* emergencyCodeText(std::uint16_t code) noexcept;

}  // namespace rrf
