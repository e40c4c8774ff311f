#pragma once
// An in-process CAN bus: a hub with N endpoints, each a CanBus, for tests and for the in-process
// simulated drives. Semantics follow a real bus (and Lely's io2 vcan): a frame sent by one endpoint is
// copied into every OTHER endpoint's receive ring (into the sender's own too when own-echo is on, like
// CAN_RAW_RECV_OWN_MSGS), in one global FIFO order; a full ring loses the frame and counts rx_overflow
// (like SO_RXQ_OVFL). Every ring is allocated when the hub is built; send() and receive() never allocate.
//
// Fault injection (any thread, any time): drop or corrupt the k-th (or every) frame matching an id/mask,
// delay matching frames by n hub ticks, force Busy on an endpoint's sends, set the bus state (error frames
// with the SocketCAN class bits go to every endpoint; sends fail with Down while bus-off) and restart it,
// and sever an endpoint (a powered-off node: it receives nothing, its sends vanish or fail).
//
// Time: the hub has an explicit tick() (the test or the simulated cycle calls it), so delays are exact and
// runs are deterministic. Frames are stamped t_ns = ticks() * tick_period_ns when they are delivered.
// Optional bit-time model: every frame put on the wire is charged frameBits() (bus_timing.hpp), so a test
// can read the bus occupancy of one cycle (occupancy(), resetOccupancy()).
//
// Thread safety: one small internal std::mutex per hub guards the rings, fault table and counters. It is
// held only for the copy of a few frames (no allocation, no I/O, no waiting inside) and the GUI never
// takes it (it has no handle to it); so send()/receive() are real-time safe in the sense of the project's
// rules: a lock no non-real-time thread holds for longer than a few frame copies.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "can/bus_timing.hpp"
#include "can/can_bus.hpp"
#include "can/can_frame.hpp"

namespace rrf::hw {

class VirtualCanHub;

// One node's connection to the hub. Obtained from VirtualCanHub::endpoint(i); lives as long as the hub.
class VirtualCanEndpoint final : public CanBus {
 public:
  VirtualCanEndpoint(const VirtualCanEndpoint&) = delete;
  VirtualCanEndpoint& operator=(const VirtualCanEndpoint&) = delete;
  ~VirtualCanEndpoint() override = default;

  // Real-time safe. Ok: queued on the wire (delivered now, or after a delay fault). Busy: forced by
  // forceBusy(). Down: the bus is off, or this endpoint is severed with SeverMode::FailSends. Error: the
  // frame is invalid (len > 8, id wider than its format, error flag set).
  TxResult send(const CanFrame& frame) noexcept override;
  // Real-time safe.
  std::size_t receive(std::span<CanFrame> out) noexcept override;
  // The hub's bus state as this node's controller sees it (Down while severed).
  BusState state() const noexcept override;
  BusCounters counters() const noexcept override;
  const char* describe() const noexcept override { return name_.data(); }

  std::size_t index() const noexcept { return index_; }
  // Frames waiting in this endpoint's receive ring.
  std::size_t pending() const noexcept;
  std::size_t rxCapacity() const noexcept { return ring_.size(); }

 private:
  friend class VirtualCanHub;
  VirtualCanEndpoint(VirtualCanHub& hub, std::size_t index, std::size_t rx_capacity);

  // All below guarded by hub_.mutex_.
  bool pushLocked(const CanFrame& f) noexcept;  // false (and rx_overflow counted) when the ring is full

  VirtualCanHub& hub_;
  std::size_t index_;
  std::array<char, 32> name_{};
  std::vector<CanFrame> ring_;  // sized once at construction, never resized
  std::size_t head_ = 0;        // next to read
  std::size_t count_ = 0;
  bool own_echo_ = false;
  bool severed_ = false;
  bool sever_fails_sends_ = false;
  std::uint64_t busy_sends_left_ = 0;
  BusCounters counters_{};
};

// Which frames a fault applies to: (frame.id & mask) == (id & mask). mask 0 matches every frame. Error
// frames synthesised by the hub are never matched.
struct FrameMatch {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  static constexpr FrameMatch any() noexcept { return {0, 0}; }
  static constexpr FrameMatch exact(std::uint32_t id) noexcept { return {id, CanFrame::kEffMask}; }
  bool matches(const CanFrame& f) const noexcept { return (f.id & mask) == (id & mask); }
};

enum class FaultKind : std::uint8_t { Drop, Corrupt, Delay };

struct FaultRule {
  FaultKind kind = FaultKind::Drop;
  FrameMatch match{};
  // 0: every matching frame. k >= 1: only the k-th matching frame counted from when the rule was added.
  std::uint64_t nth = 0;
  // Corrupt: data[i] ^= xor_data[i]; then, if force_len >= 0, len = force_len (0..8), so a test can send
  // a PDO with the wrong length.
  std::array<std::uint8_t, 8> xor_data{};
  std::int8_t force_len = -1;
  // Delay: the frame reaches the other endpoints after this many tick()s (0 = at the next tick()).
  std::uint32_t delay_ticks = 1;
};

enum class SeverMode : std::uint8_t {
  VanishSends,  // the node's sends return Ok and reach nobody (its transceiver is disconnected)
  FailSends,    // the node's sends return Down
};

struct VirtualCanHubConfig {
  std::size_t endpoints = 2;
  std::size_t rx_capacity = 256;            // frames per endpoint ring
  std::size_t delay_capacity = 256;         // frames that can be held back by Delay faults at once
  std::int64_t tick_period_ns = 1'000'000;  // time stamp step per tick() (one 1 kHz cycle by default)
  double bitrate_bps = 1'000'000.0;         // for the bit-time model
};

// Hub-wide counters (per-endpoint ones are in each endpoint's counters()).
struct HubCounters {
  std::uint64_t frames_on_wire = 0;  // sends accepted (Ok) and not severed
  std::uint64_t dropped = 0;         // by Drop faults
  std::uint64_t corrupted = 0;       // by Corrupt faults
  std::uint64_t delayed = 0;         // held back by Delay faults
  std::uint64_t delay_overflow = 0;  // Delay fault with a full delay queue: the frame was lost
  std::uint64_t error_frames = 0;    // synthesised error frames (each counted once, not per endpoint)
};

// Bus time used since the last resetOccupancy(), by the bit-time model.
struct BusOccupancy {
  std::uint64_t frames = 0;
  std::uint64_t nominal_bits = 0;
  std::uint64_t worst_bits = 0;
  double nominal_s = 0.0;
  double worst_s = 0.0;
};

class VirtualCanHub {
 public:
  static constexpr std::size_t kMaxFaultRules = 16;
  static constexpr std::uint64_t kForever = std::numeric_limits<std::uint64_t>::max();

  explicit VirtualCanHub(const VirtualCanHubConfig& config = {});
  VirtualCanHub(std::size_t endpoints, std::size_t rx_capacity)
      : VirtualCanHub(VirtualCanHubConfig{endpoints, rx_capacity}) {}
  VirtualCanHub(const VirtualCanHub&) = delete;
  VirtualCanHub& operator=(const VirtualCanHub&) = delete;

  std::size_t endpointCount() const noexcept { return endpoints_.size(); }
  VirtualCanEndpoint& endpoint(std::size_t i) { return *endpoints_.at(i); }
  const VirtualCanHubConfig& config() const noexcept { return config_; }

  // Also receive this endpoint's own frames (off by default).
  void setOwnEcho(std::size_t endpoint, bool on);

  // --- time ---
  // Advances hub time by n ticks and delivers every delayed frame that is due, in the order they were sent.
  // Real-time safe.
  void tick(std::uint32_t n = 1) noexcept;
  std::uint64_t ticks() const noexcept;
  std::int64_t nowNs() const noexcept;

  // --- fault injection (any thread) ---
  // Returns the rule's handle, or -1 when kMaxFaultRules rules are active.
  int addFault(const FaultRule& rule) noexcept;
  void removeFault(int handle) noexcept;
  void clearFaults() noexcept;
  // How many frames the rule has acted on so far (0 for an unknown handle).
  std::uint64_t faultHits(int handle) const noexcept;
  // Shorthands. nth: 0 = every matching frame, k = the k-th one.
  int dropFrames(FrameMatch match, std::uint64_t nth = 0) noexcept;
  int corruptFrames(FrameMatch match, std::array<std::uint8_t, 8> xor_data, std::int8_t force_len = -1,
                    std::uint64_t nth = 0) noexcept;
  int delayFrames(FrameMatch match, std::uint32_t ticks, std::uint64_t nth = 0) noexcept;

  // The next `sends` sends of this endpoint return Busy (kForever: until cleared; 0 clears).
  void forceBusy(std::size_t endpoint, std::uint64_t sends = kForever);

  // Sets the bus state and delivers the matching error frame to every connected endpoint: Warning and
  // Passive -> controller class (TX+RX warning / passive bits), BusOff -> bus-off class (sends then fail
  // with Down; bus_off_events counted), Active from Warning/Passive -> controller "back to active". Down is
  // not a bus state the hub models (ignored). Setting the current state again sends nothing.
  void setBusState(BusState s) noexcept;
  // Leaves bus-off (or any state) for Active with a "restarted" error frame to every endpoint.
  void restart() noexcept;
  BusState busState() const noexcept;
  // Delivers an arbitrary error frame (e.g. no ACK) to every connected endpoint, and applies the state it
  // implies (busStateAfter).
  void injectErrorFrame(const CanFrame& err) noexcept;

  // A severed endpoint receives nothing (its ring is emptied) and its sends vanish or fail (mode).
  void sever(std::size_t endpoint, SeverMode mode = SeverMode::VanishSends);
  void reconnect(std::size_t endpoint);
  bool isSevered(std::size_t endpoint) const;

  // --- diagnostics ---
  HubCounters hubCounters() const noexcept;
  BusOccupancy occupancy() const noexcept;
  void resetOccupancy() noexcept;

 private:
  friend class VirtualCanEndpoint;
  struct Rule {
    FaultRule rule;
    bool active = false;
    std::uint64_t seen = 0;  // matching frames seen since the rule was added
    std::uint64_t hits = 0;
  };
  struct Delayed {
    CanFrame frame;
    std::size_t sender = 0;
    std::uint64_t due_tick = 0;
  };

  TxResult sendFrom(VirtualCanEndpoint& from, const CanFrame& frame) noexcept;  // takes the lock
  void deliverLocked(std::size_t sender, CanFrame frame) noexcept;
  void broadcastErrorLocked(const CanFrame& err) noexcept;
  void setStateLocked(BusState s) noexcept;
  int addFaultLocked(const FaultRule& rule) noexcept;

  VirtualCanHubConfig config_;
  mutable std::mutex mutex_;
  std::vector<std::unique_ptr<VirtualCanEndpoint>> endpoints_;
  std::array<Rule, kMaxFaultRules> rules_{};
  std::vector<Delayed> delayed_;  // reserved once; FIFO by send order (erase keeps the order)
  std::uint64_t ticks_ = 0;
  BusState state_ = BusState::Active;
  HubCounters hub_counters_{};
  BusOccupancy occupancy_{};
};

}  // namespace rrf::hw
