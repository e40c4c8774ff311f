#pragma once
// SocketCAN error frames (linux/can/error.h) as plain constants and pure functions, shared by the
// SocketCAN backend (which receives them from the kernel) and the virtual hub (which synthesises them), so
// both report a bus problem with the same bits and the same words. The values are the kernel's ABI; they
// are repeated here so this header compiles (and its decoder is tested) where <linux/can/error.h> is absent.
#include <cstddef>
#include <cstdint>
#include <string>

#include "can/can_bus.hpp"
#include "can/can_frame.hpp"

namespace rrf::hw {

// SocketCAN's flag bits of can_id (CanFrame keeps them in its flags field instead). A candump log shows
// CAN_ERR_FLAG in an error frame's id; 29-bit ids are told apart by their 8 digits, not by the flag.
inline constexpr std::uint32_t kCanEffFlag = 0x80000000u;  // CAN_EFF_FLAG
inline constexpr std::uint32_t kCanRtrFlag = 0x40000000u;  // CAN_RTR_FLAG
inline constexpr std::uint32_t kCanErrFlag = 0x20000000u;  // CAN_ERR_FLAG

namespace can_err {
// Error classes: bits of the error frame's id (CanFrame::id without CAN_ERR_FLAG).
inline constexpr std::uint32_t kTxTimeout = 0x001;  // TX timeout (by netdevice driver)
inline constexpr std::uint32_t kLostArb = 0x002;    // lost arbitration, bit number in data[0]
inline constexpr std::uint32_t kCrtl = 0x004;       // controller problems, details in data[1]
inline constexpr std::uint32_t kProt = 0x008;       // protocol violations, data[2] type, data[3] location
inline constexpr std::uint32_t kTrx = 0x010;        // transceiver status, data[4]
inline constexpr std::uint32_t kAck = 0x020;        // no ACK on transmission: no other node on the bus
inline constexpr std::uint32_t kBusOff = 0x040;     // bus off
inline constexpr std::uint32_t kBusError = 0x080;   // bus error (may flood)
inline constexpr std::uint32_t kRestarted = 0x100;  // controller restarted
inline constexpr std::uint32_t kCnt = 0x200;        // TX error counter in data[6], RX in data[7]
inline constexpr std::uint32_t kClassMask = 0x1FFFFFFF;

// data[1] with kCrtl.
inline constexpr std::uint8_t kCrtlRxOverflow = 0x01;
inline constexpr std::uint8_t kCrtlTxOverflow = 0x02;
inline constexpr std::uint8_t kCrtlRxWarning = 0x04;
inline constexpr std::uint8_t kCrtlTxWarning = 0x08;
inline constexpr std::uint8_t kCrtlRxPassive = 0x10;
inline constexpr std::uint8_t kCrtlTxPassive = 0x20;
inline constexpr std::uint8_t kCrtlActive = 0x40;  // recovered to error-active

// data[2] with kProt (error type).
inline constexpr std::uint8_t kProtBit = 0x01;
inline constexpr std::uint8_t kProtForm = 0x02;
inline constexpr std::uint8_t kProtStuff = 0x04;
inline constexpr std::uint8_t kProtBit0 = 0x08;  // unable to send dominant bit
inline constexpr std::uint8_t kProtBit1 = 0x10;  // unable to send recessive bit
inline constexpr std::uint8_t kProtOverload = 0x20;
inline constexpr std::uint8_t kProtActive = 0x40;  // active error announcement
inline constexpr std::uint8_t kProtTx = 0x80;      // error occurred on transmission

// The classes a bus subscribes to by default: everything that changes the bus state or says the bus has
// no partner, but not kBusError/kLostArb, which a noisy bus can raise thousands of times a second.
inline constexpr std::uint32_t kDefaultMask = kTxTimeout | kCrtl | kProt | kTrx | kAck | kBusOff | kRestarted | kCnt;
}  // namespace can_err

// An error frame as the kernel delivers it: kError flag, class bits in id, DLC 8. Real-time safe.
CanFrame makeErrorFrame(std::uint32_t classes, std::uint8_t controller = 0, std::uint8_t prot_type = 0) noexcept;

// The bus state after `err` (an error frame) given the state before it: bus-off -> BusOff, restarted ->
// Active, controller passive bits -> Passive, warning bits -> Warning, "back to active" -> Active; classes
// that say nothing about the state (no ACK, protocol, ...) leave it unchanged. A non-error frame leaves it
// unchanged. Real-time safe.
BusState busStateAfter(BusState current, const CanFrame& err) noexcept;

// Human text for an error frame, e.g. "bus-off" or "controller: TX passive, RX passive; no ACK (no other
// node on the bus?)". Writes at most cap-1 characters and a NUL (truncating), returns the length written.
// A frame without the kError flag is described as "not an error frame". Real-time safe (no allocation).
std::size_t describeErrorFrame(const CanFrame& err, char* out, std::size_t cap) noexcept;
std::string describeErrorFrame(const CanFrame& err);

}  // namespace rrf::hw
