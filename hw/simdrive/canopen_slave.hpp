#pragma once
// A generic CANopen slave (CiA 301) on a CanBus, with no device profile of its own: what every
// CANopen device does whatever it is (docs/canopen-cia402.md section 1).
//   - NMT slave: boot-up on power-on and after reset node / reset communication, then pre-operational;
//     start / stop / enter pre-operational; heartbeat producer per 0x1017.
//   - SDO server (expedited; other command specifiers are aborted with 0x05040001) with the CiA 301
//     abort codes; PDO (re)mapping with the remap procedure, checked by the ObjectDictionary.
//   - PDO engine over the mapping the master configured: RPDOs of type 0..240 are latched and applied
//     at the next SYNC, 254/255 at once; TPDOs of type 1..240 go out after every n-th SYNC, 0 after a
//     SYNC when changed, 254/255 on change (inhibit time) or by event timer. RPDO event timer
//     (0x1400+k:5) timeout -> EMCY 0x8250 and the profile's communication-error reaction.
//   - Heartbeat consumer per 0x1016 (monitoring starts with the first heartbeat): timeout -> EMCY
//     0x8130, error register bit 4, the profile's reaction, then the 0x1029:1 NMT reaction.
//   - EMCY producer (0x1014), error register 0x1001, pre-defined error field 0x1003.
//
// It owns the object dictionary: the communication area 0x1000-0x1FFF it builds itself, the rest its
// SlaveProfile adds at construction. The profile (cia402_profile.hpp for the simulated drive) sees the
// slave only through the hooks below and the small public API marked "for the profile"; the slave
// knows nothing of what the profile's objects mean.
//
// Threads: service() and everything it touches belong to one thread. The fault hooks and counters may
// be used from any thread (atomics).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "can/can_bus.hpp"
#include "canopen/nmt.hpp"
#include "simdrive/object_dictionary.hpp"

namespace rrf::hw::simdrive {

// The values a device has from its firmware: 0x1000 and the identity object 0x1018.
struct SlaveIdentity {
  std::uint32_t device_type = 0;
  std::uint32_t vendor_id = 0;
  std::uint32_t product_code = 0;
  std::uint32_t revision = 0;
  std::uint32_t serial = 0;
};

// One PDO as it leaves the factory: enabled or not (COB-ID bit 31), and its mapping entries
// (index << 16 | sub << 8 | bits). The COB-IDs are the predefined connection set's, RPDOs event-driven
// (type 255), TPDOs on every SYNC (type 1).
struct PdoDefault {
  bool enabled = false;
  std::uint8_t count = 0;
  std::array<std::uint32_t, ObjectDictionary::kMaxMapped> entries{};
};
struct PdoDefaults {
  std::array<PdoDefault, ObjectDictionary::kPdoCount> rpdo{};
  std::array<PdoDefault, ObjectDictionary::kPdoCount> tpdo{};
};

// Ways real devices differ from a prompt, cooperative node, for testing a master against them.
struct SlaveQuirks {
  // Every SDO answer leaves after a delay drawn from [min, max] ms (a drive writing its flash, or busy
  // with PDOs); answers keep their order. 0/0: at once.
  std::uint16_t sdo_delay_min_ms = 0, sdo_delay_max_ms = 0;
  std::uint64_t jitter_seed = 1;
  // No boot-up message at power-on: the node is only heard of after the master's NMT reset.
  bool silent_power_on = false;
  // The first N reset-communication commands are missed (a node still booting after power-on).
  std::uint8_t missed_nmt_resets = 0;
  // The PDO mapping is fixed: writes to the mapping parameters (0x1600-0x17FF, 0x1A00-0x1BFF) abort
  // with 0x06010002 (read-only).
  bool refuse_pdo_remap = false;
  // TPDO3 and TPDO4 cannot be switched off: writing their COB-ID with bit 31 aborts with 0x08000020.
  bool refuse_tpdo34_disable = false;
};

struct SlaveConfig {
  NodeId node_id = 1;
  SlaveIdentity identity{};
  PdoDefaults pdos{};
  SlaveQuirks quirks{};
};

// What the node did, for a log (rrf-simdrive prints these) or a test. Kept in a small ring that the
// service thread fills and the same thread drains; when nobody drains, the oldest are overwritten.
struct DriveEvent {
  enum class Kind : std::uint8_t {
    BootUp,         // a = reason (BootReason)
    NmtState,       // a = new canopen::NmtState, b = old
    Cia402State,    // from the profile: a = new DriveState, b = old
    Emergency,      // a = EMCY code, b = error register
    ModeDisplay,    // from the profile: a = new 0x6061 (as uint8), b = requested 0x6060
    HeartbeatLost,  // a = producer node
    RpdoTimeout,    // a = RPDO number (1-based)
    PoweredOff,
    PoweredOn,
  };
  Kind kind = Kind::BootUp;
  std::uint32_t a = 0;
  std::uint32_t b = 0;
  std::int64_t t_ns = 0;
};
const char* driveEventKindName(DriveEvent::Kind k) noexcept;

struct SlaveCounters {
  std::uint64_t frames_handled = 0;  // frames received and acted on
  std::uint64_t malformed = 0;       // frames addressed to this node (or NMT/SYNC) that do not parse
  std::uint64_t unexpected = 0;      // valid frames this node cannot use now (PDO while not operational, ...)
  std::uint64_t ignored = 0;         // other nodes' traffic
  std::uint64_t syncs = 0;
  std::uint64_t sdo_requests = 0;
  std::uint64_t sdo_aborts = 0;
  std::uint64_t tpdos_sent = 0;
  std::uint64_t rpdos_applied = 0;
  std::uint64_t emcys_sent = 0;
  std::uint64_t heartbeats_sent = 0;
  std::uint64_t tx_failed = 0;  // sends the bus refused
};

enum class BootReason : std::uint8_t { PowerOn = 0, ResetNode = 1, ResetCommunication = 2, Injected = 3 };

// Error register bits (0x1001) the slave sets itself; a profile adds its own (current, voltage,
// temperature, device profile specific) through raiseError().
namespace error_register {
constexpr std::uint8_t kGeneric = 0x01;
constexpr std::uint8_t kCurrent = 0x02;
constexpr std::uint8_t kCommunication = 0x10;
constexpr std::uint8_t kDeviceProfile = 0x20;
}  // namespace error_register

// The device profile on top of the slave. Every hook runs on the service thread and must be
// real-time safe; the defaults do nothing, so a test can plug in a profile with no objects at all.
class SlaveProfile {
 public:
  virtual ~SlaveProfile() = default;
  // Once, at the slave's construction, before the dictionary is sealed: the profile's objects.
  virtual void addObjects(ObjectDictionary&) const {}
  // Power-on, reset node, injected reboot: the whole dictionary is back at its defaults (before the
  // boot-up message). Not called for reset communication, which keeps the application's state.
  virtual void onApplicationReset(std::int64_t /*now_ns*/) noexcept {}
  // The end of every boot, reset communication included: the node is pre-operational.
  virtual void onBooted(std::int64_t /*now_ns*/) noexcept {}
  virtual void onNmtStateChange(canopen::NmtState /*from*/, canopen::NmtState /*to*/,
                                std::int64_t /*now_ns*/) noexcept {}
  // service(): before the received frames are handled, and after them and the timers (before the
  // event-driven TPDOs are packed).
  virtual void onServiceBegin(std::int64_t /*now_ns*/) noexcept {}
  virtual void onServiceEnd(std::int64_t /*now_ns*/) noexcept {}
  // A SYNC: first onSyncSample (before the synchronous TPDOs are packed: sample the inputs), then, after
  // the latched RPDOs are applied and the deadlines checked, onSync (act on the outputs).
  virtual void onSyncSample(std::int64_t /*now_ns*/) noexcept {}
  virtual void onSync(std::int64_t /*now_ns*/) noexcept {}
  // A heartbeat consumer or an RPDO deadline expired (after its EMCY, before the 0x1029 reaction).
  virtual void onCommunicationError(std::uint16_t /*emcy_code*/, std::int64_t /*now_ns*/) noexcept {}
  // Power: the edge to off, then every service() while off (frames are discarded, nothing is sent).
  // Power-on boots the node (onApplicationReset, onBooted).
  virtual void onPowerOff(std::int64_t /*now_ns*/) noexcept {}
  virtual void onPoweredOffService(std::int64_t /*now_ns*/) noexcept {}
};

class CanopenSlave {
 public:
  static constexpr std::uint32_t kMaxTpdoDelaySyncs = 8;

  // Builds the dictionary (communication area + profile.addObjects()); the node boots at the first
  // service(). bus and profile must outlive the slave. Throws std::invalid_argument for a node id
  // outside 1..127.
  CanopenSlave(CanBus& bus, const SlaveConfig& config, SlaveProfile& profile);
  CanopenSlave(const CanopenSlave&) = delete;
  CanopenSlave& operator=(const CanopenSlave&) = delete;

  // Real-time safe. Handles every frame received since the last call, runs the timers (heartbeat
  // producer/consumer, RPDO deadline) at now_ns, sends the answers.
  void service(std::int64_t now_ns) noexcept;

  NodeId nodeId() const noexcept { return config_.node_id; }
  const SlaveConfig& config() const noexcept { return config_; }
  canopen::NmtState nmtState() const noexcept { return nmt_; }
  const ObjectDictionary& objects() const noexcept { return od_; }
  std::uint8_t errorRegister() const noexcept { return error_register_; }
  bool poweredOff() const noexcept { return was_powered_off_; }
  // Oldest event first; false when none. Service thread only.
  bool popEvent(DriveEvent& out) noexcept;
  SlaveCounters counters() const noexcept;

  // --- for the profile (service thread) ---
  ObjectDictionary& od() noexcept { return od_; }
  // Sets the bits (and the generic bit) in 0x1001, records the code in 0x1003, sends the EMCY.
  void raiseError(std::uint16_t code, std::uint8_t register_bits, std::int64_t now_ns) noexcept;
  // An EMCY with the present error register (code 0x0000: error reset), when NMT allows it.
  void sendEmergency(std::uint16_t code, std::int64_t now_ns) noexcept;
  // The device's errors were reset: 0x1001 back to 0, the RPDO deadlines that expired armed again.
  void resetErrors() noexcept;
  void pushEvent(DriveEvent::Kind k, std::uint32_t a, std::uint32_t b, std::int64_t now_ns) noexcept;

  // --- fault injection (any thread; acted on in service) ---
  // No heartbeats while on (PDOs, SDOs, EMCYs continue).
  void setHeartbeatSilent(bool on) noexcept { heartbeat_silent_.store(on, std::memory_order_relaxed); }
  // Powered off: nothing is sent, received frames are discarded. On power-on the node boots as new:
  // defaults, boot-up message, pre-operational.
  void setPoweredOff(bool off) noexcept { powered_off_.store(off, std::memory_order_relaxed); }
  // Reboot now (as a watchdog reset): boot-up message, dictionary back to defaults, pre-operational.
  void injectReboot() noexcept { inject_reboot_.store(true, std::memory_order_relaxed); }
  // Synchronous TPDOs leave this many SYNCs late (0: on time). At most kMaxTpdoDelaySyncs.
  void setTpdoDelaySyncs(std::uint32_t syncs) noexcept { tpdo_delay_syncs_.store(syncs, std::memory_order_relaxed); }

 private:
  struct PdoRuntime {
    bool valid = false;
    std::uint32_t cob_id = 0;
    std::uint8_t type = 0;
    std::uint16_t inhibit_100us = 0;
    std::uint16_t event_ms = 0;
    std::uint8_t count = 0;
    std::uint8_t bytes = 0;
    std::array<ObjectAddress, ObjectDictionary::kMaxMapped> objects{};
    std::array<std::uint8_t, ObjectDictionary::kMaxMapped> sizes{};
  };
  struct RpdoState {
    std::array<std::uint8_t, 8> latched{};
    bool pending = false;
    bool monitoring = false;  // the event timer runs after the first reception
    bool timed_out = false;
    bool length_error = false;
    std::int64_t last_rx_ns = 0;
  };
  struct TpdoState {
    std::uint32_t sync_count = 0;
    std::array<std::uint8_t, 8> last{};
    bool sent_once = false;
    std::int64_t last_tx_ns = 0;
  };
  struct DelayedFrame {
    CanFrame frame;
    std::uint64_t due_sync = 0;
  };
  struct Consumer {
    bool monitoring = false;
    std::int64_t last_ns = 0;
  };
  // SDO answers held back by SlaveQuirks::sdo_delay_*; sent in order once due.
  struct HeldSdo {
    CanFrame frame;
    std::int64_t due_ns = 0;
  };
  static constexpr std::size_t kMaxHeldSdo = 8;

  void buildCommunicationArea();
  void boot(BootReason why, std::int64_t now_ns) noexcept;
  void handleFrame(const CanFrame& f, std::int64_t now_ns) noexcept;
  void handleNmt(const CanFrame& f, std::int64_t now_ns) noexcept;
  void handleSdo(const CanFrame& f, std::int64_t now_ns) noexcept;
  void handleSync(const CanFrame& f, std::int64_t now_ns) noexcept;
  void handleRpdo(std::size_t k, const CanFrame& f, std::int64_t now_ns) noexcept;
  void handleHeartbeat(const canopen::Heartbeat& hb, std::int64_t now_ns) noexcept;
  void afterSdoWrite(ObjectAddress a, std::int64_t now_ns) noexcept;
  void answerSdo(const CanFrame& f, std::int64_t now_ns) noexcept;
  void sendDueSdo(std::int64_t now_ns) noexcept;
  void rebuildPdos() noexcept;
  void applyRpdo(std::size_t k) noexcept;
  bool packTpdo(std::size_t k, CanFrame& out) const noexcept;
  void sendSyncTpdos(std::int64_t now_ns) noexcept;
  void sendEventTpdos(std::int64_t now_ns) noexcept;
  void runTimers(std::int64_t now_ns) noexcept;
  void setNmt(canopen::NmtState s, std::int64_t now_ns) noexcept;
  void send(const CanFrame& f) noexcept;

  CanBus& bus_;
  SlaveConfig config_;
  SlaveProfile& profile_;
  ObjectDictionary od_;

  // NMT and timers
  bool booted_ = false;
  canopen::NmtState nmt_ = canopen::NmtState::BootUp;
  std::int64_t next_heartbeat_ns_ = 0;
  std::array<Consumer, 2> consumers_{};
  std::array<PdoRuntime, ObjectDictionary::kPdoCount> rpdo_{};
  std::array<PdoRuntime, ObjectDictionary::kPdoCount> tpdo_{};
  std::array<RpdoState, ObjectDictionary::kPdoCount> rpdo_state_{};
  std::array<TpdoState, ObjectDictionary::kPdoCount> tpdo_state_{};
  std::uint32_t pdo_generation_seen_ = ~0u;
  std::array<DelayedFrame, 4 * (kMaxTpdoDelaySyncs + 1)> delayed_{};
  std::size_t delayed_count_ = 0;
  std::array<HeldSdo, kMaxHeldSdo> held_sdo_{};
  std::size_t held_sdo_count_ = 0;
  std::uint64_t jitter_state_ = 1;
  std::uint8_t nmt_resets_missed_ = 0;
  std::uint64_t sync_index_ = 0;

  std::uint8_t error_register_ = 0;

  std::array<DriveEvent, 64> events_{};
  std::size_t event_head_ = 0;
  std::size_t event_count_ = 0;

  // Cross-thread
  std::atomic<bool> heartbeat_silent_{false};
  std::atomic<bool> powered_off_{false};
  std::atomic<bool> inject_reboot_{false};
  std::atomic<std::uint32_t> tpdo_delay_syncs_{0};
  bool was_powered_off_ = false;

  struct AtomicCounters {
    std::atomic<std::uint64_t> frames_handled{0}, malformed{0}, unexpected{0}, ignored{0}, syncs{0}, sdo_requests{0},
        sdo_aborts{0}, tpdos_sent{0}, rpdos_applied{0}, emcys_sent{0}, heartbeats_sent{0}, tx_failed{0};
  } counters_;
};

}  // namespace rrf::hw::simdrive
