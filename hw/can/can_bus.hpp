#pragma once
// The one bus interface every CAN user in hw/ talks to. Two backends: SocketCanBus (the kernel's raw
// CAN sockets, production) and VirtualCanBus endpoints (an in-process hub with fault injection, for
// tests and for the in-process simulated drives). Everything here is non-blocking and allocation-free
// so the engine's cycle can call it.
#include <cstddef>
#include <cstdint>
#include <span>

#include "can/can_frame.hpp"

namespace rrf::hw {

enum class TxResult : std::uint8_t {
  Ok,
  Busy,   // transmit queue full (ENOBUFS/EAGAIN): the frame was not sent; retry or drop it next cycle
  Down,   // bus-off, interface down or endpoint severed: nothing can be sent
  Error,  // anything else (bad frame, socket error)
};
const char* txResultName(TxResult r) noexcept;

enum class BusState : std::uint8_t { Active, Warning, Passive, BusOff, Down };
const char* busStateName(BusState s) noexcept;

// Counters a bus keeps; read by diagnostics (status panel, tests). Monotonic, never reset by reads.
struct BusCounters {
  std::uint64_t tx_frames = 0;
  std::uint64_t rx_frames = 0;
  std::uint64_t tx_busy = 0;       // sends refused with Busy
  std::uint64_t tx_failed = 0;     // sends refused with Down/Error
  std::uint64_t rx_overflow = 0;   // frames lost because a receive queue was full
  std::uint64_t error_frames = 0;  // error frames received
  std::uint64_t bus_off_events = 0;
};

class CanBus {
 public:
  virtual ~CanBus() = default;
  // Real-time safe. Queues one frame for transmission.
  virtual TxResult send(const CanFrame& frame) noexcept = 0;
  // Real-time safe. Moves up to out.size() received frames into out (oldest first); returns the count.
  // Error frames are delivered too (isError()), after updating state().
  virtual std::size_t receive(std::span<CanFrame> out) noexcept = 0;
  virtual BusState state() const noexcept = 0;
  virtual BusCounters counters() const noexcept = 0;
  // A short human description ("socketcan vcan0", "virtual endpoint 2").
  virtual const char* describe() const noexcept = 0;
};

}  // namespace rrf::hw
