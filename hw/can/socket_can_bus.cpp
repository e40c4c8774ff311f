#include "can/socket_can_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>

namespace rrf::hw {
namespace {

static_assert(can_err::kBusOff == CAN_ERR_BUSOFF && can_err::kRestarted == CAN_ERR_RESTARTED &&
                  can_err::kCrtl == CAN_ERR_CRTL && can_err::kAck == CAN_ERR_ACK && can_err::kCnt == 0x200,
              "can_err constants must equal linux/can/error.h");
static_assert(kCanErrFlag == CAN_ERR_FLAG && kCanEffFlag == CAN_EFF_FLAG);

std::int64_t monotonicNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string errnoText(int e) { return std::strerror(e); }

std::string interfacePrefix(const std::string& iface) { return "CAN interface '" + iface + "': "; }

// Closes the descriptor unless released (open() failing half-way).
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) ::close(fd);
  }
  int release() {
    const int f = fd;
    fd = -1;
    return f;
  }
};

CanFrame fromKernel(const can_frame& k) noexcept {
  CanFrame f;
  if ((k.can_id & CAN_ERR_FLAG) != 0) {
    f.flags = CanFrame::kError;
    f.id = k.can_id & CAN_ERR_MASK;
  } else if ((k.can_id & CAN_EFF_FLAG) != 0) {
    f.flags = CanFrame::kExtended;
    f.id = k.can_id & CAN_EFF_MASK;
  } else {
    f.id = k.can_id & CAN_SFF_MASK;
  }
  if ((k.can_id & CAN_RTR_FLAG) != 0 && !f.isError()) f.flags = static_cast<std::uint8_t>(f.flags | CanFrame::kRtr);
  f.len = k.len > 8 ? 8 : k.len;
  for (std::size_t i = 0; i < 8; ++i) f.data[i] = k.data[i];
  return f;
}

}  // namespace

std::vector<RawCanFilter> buildRawFilters(std::span<const CanIdFilter> filters) {
  std::vector<RawCanFilter> raw;
  raw.reserve(filters.size());
  for (const CanIdFilter& f : filters) {
    const std::uint32_t id_mask = f.extended ? CanFrame::kEffMask : CanFrame::kSffMask;
    RawCanFilter r;
    r.can_id = (f.id & id_mask) | (f.extended ? kCanEffFlag : 0u) | (f.inverted ? CAN_INV_FILTER : 0u);
    r.can_mask = (f.mask & id_mask) | kCanEffFlag;
    raw.push_back(r);
  }
  return raw;
}

bool rawFilterPasses(const RawCanFilter& raw, const CanFrame& frame) noexcept {
  // The kernel compares the full can_id (with EFF/RTR flags) under the mask; CAN_INV_FILTER inverts.
  std::uint32_t can_id = frame.id;
  if (frame.isExtended()) can_id |= kCanEffFlag;
  if (frame.isRtr()) can_id |= CAN_RTR_FLAG;
  const bool inverted = (raw.can_id & CAN_INV_FILTER) != 0;
  const std::uint32_t want = raw.can_id & ~static_cast<std::uint32_t>(CAN_INV_FILTER);
  const bool match = (can_id & raw.can_mask) == (want & raw.can_mask);
  return inverted ? !match : match;
}

bool SocketCanBus::kernelHasSocketCan(std::string* why) {
  const int fd = ::socket(PF_CAN, SOCK_RAW, CAN_RAW);
  if (fd < 0) {
    const int e = errno;
    if (why != nullptr)
      *why = e == EAFNOSUPPORT ? "this kernel has no SocketCAN support (AF_CAN: " + errnoText(e) +
                                     "); load the can and can-raw modules, or run the tests in the qemu stage"
                               : "socket(PF_CAN, SOCK_RAW, CAN_RAW) failed: " + errnoText(e);
    return false;
  }
  ::close(fd);
  return true;
}

SocketCanBus::OpenResult SocketCanBus::open(const SocketCanOptions& options) {
  OpenResult result;
  const std::string prefix = interfacePrefix(options.interface);
  auto fail = [&](int e, const std::string& what) {
    result.errno_value = e;
    result.error = prefix + what;
    return std::move(result);
  };
  if (options.interface.empty() || options.interface.size() >= IFNAMSIZ)
    return fail(EINVAL, "an interface name must have 1 to " + std::to_string(IFNAMSIZ - 1) + " characters");

  FdGuard guard{::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW)};
  if (guard.fd < 0) {
    const int e = errno;
    if (e == EAFNOSUPPORT)
      return fail(e, "this kernel has no SocketCAN support (AF_CAN: " + errnoText(e) +
                         "). Load the can, can-raw and CAN driver modules (or vcan for a virtual bus); "
                         "containers usually cannot.");
    return fail(e, "cannot create a raw CAN socket: " + errnoText(e));
  }

  const unsigned ifindex = ::if_nametoindex(options.interface.c_str());
  if (ifindex == 0) {
    const int e = errno;
    return fail(e, "no such network interface (" + errnoText(e) +
                       "); create it first, e.g. 'ip link add dev vcan0 type vcan && ip link set up vcan0'");
  }

  const std::vector<RawCanFilter> raw = buildRawFilters(options.filters);
  if (!raw.empty()) {
    std::vector<can_filter> k(raw.size());
    for (std::size_t i = 0; i < raw.size(); ++i) {
      k[i].can_id = raw[i].can_id;
      k[i].can_mask = raw[i].can_mask;
    }
    if (::setsockopt(guard.fd, SOL_CAN_RAW, CAN_RAW_FILTER, k.data(),
                     static_cast<socklen_t>(k.size() * sizeof(can_filter))) != 0)
      return fail(errno, "setting " + std::to_string(k.size()) + " receive filters failed: " + errnoText(errno));
  }
  const can_err_mask_t err_mask = options.error_mask & CAN_ERR_MASK;
  if (::setsockopt(guard.fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) != 0)
    return fail(errno, "setting the error-frame mask failed: " + errnoText(errno));
  const int loopback = options.loopback ? 1 : 0;
  if (::setsockopt(guard.fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loopback, sizeof(loopback)) != 0)
    return fail(errno, "setting CAN_RAW_LOOPBACK failed: " + errnoText(errno));
  const int own = options.receive_own ? 1 : 0;
  if (::setsockopt(guard.fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof(own)) != 0)
    return fail(errno, "setting CAN_RAW_RECV_OWN_MSGS failed: " + errnoText(errno));
  const int one = 1;
  if (::setsockopt(guard.fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof(one)) != 0)
    return fail(errno, "enabling SO_RXQ_OVFL (drop counter) failed: " + errnoText(errno));

  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(ifindex);
  if (::bind(guard.fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0)
    return fail(errno, "bind failed: " + errnoText(errno));

  result.bus = std::unique_ptr<SocketCanBus>(new SocketCanBus(guard.release(), options));
  return result;
}

SocketCanBus::SocketCanBus(int fd, SocketCanOptions options)
    : fd_(fd), options_(std::move(options)), description_("socketcan " + options_.interface) {}

SocketCanBus::~SocketCanBus() {
  if (fd_ >= 0) ::close(fd_);
}

TxResult SocketCanBus::send(const CanFrame& frame) noexcept {
  const std::uint32_t id_mask = frame.isExtended() ? CanFrame::kEffMask : CanFrame::kSffMask;
  if (frame.len > 8 || frame.isError() || (frame.id & ~id_mask) != 0) {
    counters_.tx_failed.fetch_add(1, std::memory_order_relaxed);
    return TxResult::Error;
  }
  can_frame k{};
  k.can_id = frame.id | (frame.isExtended() ? CAN_EFF_FLAG : 0u) | (frame.isRtr() ? CAN_RTR_FLAG : 0u);
  k.len = frame.len;
  for (std::size_t i = 0; i < 8; ++i) k.data[i] = frame.data[i];
  const ssize_t n = ::send(fd_, &k, sizeof(k), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof(k))) {
    counters_.tx_frames.fetch_add(1, std::memory_order_relaxed);
    return TxResult::Ok;
  }
  const int e = n < 0 ? errno : EIO;
  last_errno_.store(e, std::memory_order_relaxed);
  if ((e == ENOBUFS || e == EAGAIN) && state_.load(std::memory_order_relaxed) != BusState::BusOff) {
    counters_.tx_busy.fetch_add(1, std::memory_order_relaxed);
    return TxResult::Busy;
  }
  counters_.tx_failed.fetch_add(1, std::memory_order_relaxed);
  if (state_.load(std::memory_order_relaxed) == BusState::BusOff) return TxResult::Down;
  if (e == ENETDOWN || e == ENXIO || e == ENODEV) {
    if (state_.load(std::memory_order_relaxed) != BusState::BusOff) state_.store(BusState::Down);
    return TxResult::Down;
  }
  return TxResult::Error;
}

std::size_t SocketCanBus::receive(std::span<CanFrame> out) noexcept {
  std::size_t n = 0;
  while (n < out.size()) {
    can_frame k{};
    iovec iov{&k, sizeof(k)};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof(control);
    const ssize_t got = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (got < 0) {
      const int e = errno;
      if (e == EINTR) continue;
      if (e != EAGAIN && e != EWOULDBLOCK) {
        last_errno_.store(e, std::memory_order_relaxed);
        if (e == ENETDOWN) state_.store(BusState::Down);
      }
      break;
    }
    const std::int64_t t_ns = monotonicNs();
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t drops = 0;
        std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
        // The kernel reports its running total for this socket; count what is new since the last frame.
        counters_.rx_overflow.fetch_add(drops - kernel_drops_seen_, std::memory_order_relaxed);
        kernel_drops_seen_ = drops;
      }
    }
    if (got != static_cast<ssize_t>(sizeof(k))) continue;  // not a classic frame (FD is never enabled)
    CanFrame f = fromKernel(k);
    f.t_ns = t_ns;
    if (f.isError()) {
      counters_.error_frames.fetch_add(1, std::memory_order_relaxed);
      const BusState before = state_.load(std::memory_order_relaxed);
      const BusState after = busStateAfter(before == BusState::Down ? BusState::Active : before, f);
      if (after == BusState::BusOff && before != BusState::BusOff)
        counters_.bus_off_events.fetch_add(1, std::memory_order_relaxed);
      state_.store(after, std::memory_order_relaxed);
    } else {
      counters_.rx_frames.fetch_add(1, std::memory_order_relaxed);
    }
    out[n++] = f;
  }
  return n;
}

BusState SocketCanBus::state() const noexcept { return state_.load(std::memory_order_relaxed); }

BusCounters SocketCanBus::counters() const noexcept {
  BusCounters c;
  c.tx_frames = counters_.tx_frames.load(std::memory_order_relaxed);
  c.rx_frames = counters_.rx_frames.load(std::memory_order_relaxed);
  c.tx_busy = counters_.tx_busy.load(std::memory_order_relaxed);
  c.tx_failed = counters_.tx_failed.load(std::memory_order_relaxed);
  c.rx_overflow = counters_.rx_overflow.load(std::memory_order_relaxed);
  c.error_frames = counters_.error_frames.load(std::memory_order_relaxed);
  c.bus_off_events = counters_.bus_off_events.load(std::memory_order_relaxed);
  return c;
}

}  // namespace rrf::hw
