#pragma once
// The production CAN backend: a Linux raw CAN socket (PF_CAN, SOCK_RAW, CAN_RAW) bound to one interface.
// Non-blocking both ways: a full transmit queue (ENOBUFS/EAGAIN; the default txqueuelen is 10) is reported
// as Busy and counted, never waited for; receive() drains what is there with recvmsg, reads the kernel's
// drop counter (SO_RXQ_OVFL) into rx_overflow, and stamps each frame with CLOCK_MONOTONIC at receive
// (the kernel's own stamps are CLOCK_REALTIME). Error frames (CAN_RAW_ERR_FILTER) update state() and the
// counters and are delivered like any other frame (isError()).
//
// open() explains every failure in words, including the common one on development machines and in
// containers: a kernel without SocketCAN (socket() fails with EAFNOSUPPORT).
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "can/can_bus.hpp"
#include "can/can_error_frame.hpp"

namespace rrf::hw {

// Receive filter. A frame passes when (frame.id & mask) == (id & mask) and its format (11/29-bit) is the
// filter's; remote and data frames both pass. inverted: passes the frames that do NOT match.
struct CanIdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = CanFrame::kSffMask;
  bool extended = false;
  bool inverted = false;
};

// struct can_filter's two words, as the kernel expects them (can_id with CAN_EFF_FLAG/CAN_INV_FILTER).
struct RawCanFilter {
  std::uint32_t can_id = 0;
  std::uint32_t can_mask = 0;
};

// The kernel filters for a filter list. The format bit (CAN_EFF_FLAG) is always part of the mask, so an
// 11-bit filter never passes a 29-bit frame whose low bits happen to match.
std::vector<RawCanFilter> buildRawFilters(std::span<const CanIdFilter> filters);
// Whether the kernel would pass `frame` through `raw` (the same test as net/can/af_can.c), for tests.
bool rawFilterPasses(const RawCanFilter& raw, const CanFrame& frame) noexcept;

struct SocketCanOptions {
  SocketCanOptions() = default;
  explicit SocketCanOptions(std::string iface) : interface(std::move(iface)) {}

  std::string interface;                             // e.g. "can0", "vcan0"
  std::vector<CanIdFilter> filters;                  // empty: receive every frame
  std::uint32_t error_mask = can_err::kDefaultMask;  // error classes to receive (0: none)
  bool receive_own = false;                          // CAN_RAW_RECV_OWN_MSGS
  bool loopback = true;                              // CAN_RAW_LOOPBACK: other sockets on this host see our frames
};

class SocketCanBus final : public CanBus {
 public:
  struct OpenResult {
    std::unique_ptr<SocketCanBus> bus;  // null on failure
    std::string error;                  // why, in words, naming the interface
    int errno_value = 0;
  };
  // Opens, configures and binds the socket. Not real-time (does syscalls that may sleep, allocates).
  static OpenResult open(const SocketCanOptions& options);
  // True when this kernel can create CAN sockets at all; `why` gets the reason when not.
  static bool kernelHasSocketCan(std::string* why = nullptr);

  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  // Real-time safe (one non-blocking write; no allocation).
  TxResult send(const CanFrame& frame) noexcept override;
  // Real-time safe (non-blocking recvmsg until empty or out is full).
  std::size_t receive(std::span<CanFrame> out) noexcept override;
  BusState state() const noexcept override;
  BusCounters counters() const noexcept override;
  const char* describe() const noexcept override { return description_.c_str(); }

  // For poll()/epoll in a non-real-time reader.
  int fd() const noexcept { return fd_; }
  const std::string& interfaceName() const noexcept { return options_.interface; }
  // The errno of the last failed send/receive (0 if none), for a diagnostic after Error/Down.
  int lastErrno() const noexcept { return last_errno_.load(std::memory_order_relaxed); }

 private:
  SocketCanBus(int fd, SocketCanOptions options);

  int fd_ = -1;
  SocketCanOptions options_;
  std::string description_;
  // Counters and state are written by the cycle thread and may be read by diagnostics on another.
  struct AtomicCounters {
    std::atomic<std::uint64_t> tx_frames{0}, rx_frames{0}, tx_busy{0}, tx_failed{0}, rx_overflow{0}, error_frames{0},
        bus_off_events{0};
  } counters_;
  std::atomic<BusState> state_{BusState::Active};
  std::atomic<int> last_errno_{0};
  std::uint32_t kernel_drops_seen_ = 0;  // last SO_RXQ_OVFL value (wraps as the kernel's u32 does)
};

}  // namespace rrf::hw
