#include "simdrive/canopen_slave.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "canopen/emcy.hpp"
#include "canopen/sdo_codec.hpp"

namespace rrf::hw::simdrive {

using canopen::NmtState;
namespace od = canopen::od;

const char* driveEventKindName(DriveEvent::Kind k) noexcept {
  switch (k) {
    case DriveEvent::Kind::BootUp:
      return "boot-up";
    case DriveEvent::Kind::NmtState:
      return "NMT state";
    case DriveEvent::Kind::Cia402State:
      return "CiA 402 state";
    case DriveEvent::Kind::Emergency:
      return "emergency";
    case DriveEvent::Kind::ModeDisplay:
      return "mode display";
    case DriveEvent::Kind::HeartbeatLost:
      return "heartbeat lost";
    case DriveEvent::Kind::RpdoTimeout:
      return "RPDO timeout";
    case DriveEvent::Kind::PoweredOff:
      return "powered off";
    case DriveEvent::Kind::PoweredOn:
      return "powered on";
  }
  return "unknown";
}

namespace {

// EMCY codes of the communication layer (docs/canopen-cia402.md section 1.4).
constexpr std::uint16_t kEmcyHeartbeat = 0x8130;
constexpr std::uint16_t kEmcyPdoLength = 0x8210;
constexpr std::uint16_t kEmcyPdoTooLong = 0x8220;
constexpr std::uint16_t kEmcySyncLength = 0x8240;
constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;
constexpr std::uint8_t kErrGeneric = error_register::kGeneric;
constexpr std::uint8_t kErrCommunication = error_register::kCommunication;

void bump(std::atomic<std::uint64_t>& c) noexcept { c.fetch_add(1, std::memory_order_relaxed); }

}  // namespace

CanopenSlave::CanopenSlave(CanBus& bus, const SlaveConfig& config, SlaveProfile& profile)
    : bus_(bus), config_(config), profile_(profile), od_(config.node_id) {
  if (!canopen::validNodeId(config_.node_id))
    throw std::invalid_argument("CANopen slave: node id " + std::to_string(config_.node_id) + " is not in 1..127");
  jitter_state_ = config_.quirks.jitter_seed * 0x9E3779B97F4A7C15ull | 1u;
  buildCommunicationArea();
  profile_.addObjects(od_);
  od_.seal();
}

void CanopenSlave::buildCommunicationArea() {
  using T = OdType;
  using A = OdAccess;
  using Range = ObjectDictionary::Range;
  constexpr bool kMap = true;
  constexpr bool kNoMap = false;
  constexpr std::size_t kMaxMapped = ObjectDictionary::kMaxMapped;
  const std::uint32_t n = config_.node_id;
  const SlaveIdentity& id = config_.identity;
  ObjectDictionary& d = od_;
  d.add({0x1000, 0}, T::U32, A::Ro, kNoMap, id.device_type);
  d.add({0x1001, 0}, T::U8, A::Ro, kMap, 0);
  d.add({0x1003, 0}, T::U8, A::Rw, kNoMap, 0, Range{0, 0});  // only 0 may be written: clears the history
  for (std::uint8_t s = 1; s <= 8; ++s) d.add({0x1003, s}, T::U32, A::Ro, kNoMap, 0);
  d.add({0x1005, 0}, T::U32, A::Rw, kNoMap, 0x80);
  d.add({0x1006, 0}, T::U32, A::Rw, kNoMap, 0);  // 0: the profile decides the period
  d.add({0x1007, 0}, T::U32, A::Rw, kNoMap, 0);
  d.add({0x1014, 0}, T::U32, A::Rw, kNoMap, 0x80 + n);
  d.add({0x1015, 0}, T::U16, A::Rw, kNoMap, 0);
  d.add({0x1016, 0}, T::U8, A::Ro, kNoMap, 2);
  d.add({0x1016, 1}, T::U32, A::Rw, kNoMap, 0);
  d.add({0x1016, 2}, T::U32, A::Rw, kNoMap, 0);
  d.add({0x1017, 0}, T::U16, A::Rw, kNoMap, 0);
  d.add({0x1018, 0}, T::U8, A::Ro, kNoMap, 4);
  d.add({0x1018, 1}, T::U32, A::Ro, kNoMap, id.vendor_id);
  d.add({0x1018, 2}, T::U32, A::Ro, kNoMap, id.product_code);
  d.add({0x1018, 3}, T::U32, A::Ro, kNoMap, id.revision);
  d.add({0x1018, 4}, T::U32, A::Ro, kNoMap, id.serial);
  d.add({0x1019, 0}, T::U8, A::Rw, kNoMap, 0, Range{0, 240});
  d.add({0x1029, 0}, T::U8, A::Ro, kNoMap, 1);
  d.add({0x1029, 1}, T::U8, A::Rw, kNoMap, 0, Range{0, 2});
  // PDO communication and mapping parameters, at the predefined connection set's identifiers; what is
  // mapped and enabled from the factory comes from the configuration (the profile's choice).
  constexpr std::array<std::uint32_t, 4> kRpdoBase{0x200, 0x300, 0x400, 0x500};
  constexpr std::array<std::uint32_t, 4> kTpdoBase{0x180, 0x280, 0x380, 0x480};
  auto addPdo = [&](std::uint16_t comm, std::uint32_t cob_base, std::uint8_t type, const PdoDefault& def) {
    const std::uint32_t invalid = def.enabled ? 0 : od::kPdoCobIdInvalid;
    d.add({comm, 0}, T::U8, A::Ro, kNoMap, 5);
    d.add({comm, 1}, T::U32, A::Rw, kNoMap, cob_base + n + invalid);
    d.add({comm, 2}, T::U8, A::Rw, kNoMap, type);
    d.add({comm, 3}, T::U16, A::Rw, kNoMap, 0);
    d.add({comm, 5}, T::U16, A::Rw, kNoMap, 0);
    const auto map = static_cast<std::uint16_t>(comm + 0x200u);
    const std::uint8_t count = std::min<std::uint8_t>(def.count, kMaxMapped);
    d.add({map, 0}, T::U8, A::Rw, kNoMap, count, Range{0, kMaxMapped});
    for (std::uint8_t s = 1; s <= kMaxMapped; ++s)
      d.add({map, s}, T::U32, A::Rw, kNoMap, s <= count ? def.entries[s - 1u] : 0);
  };
  for (std::uint16_t k = 0; k < ObjectDictionary::kPdoCount; ++k)
    addPdo(static_cast<std::uint16_t>(od::kRpdoCommBase + k), kRpdoBase[k], 255, config_.pdos.rpdo[k]);
  for (std::uint16_t k = 0; k < ObjectDictionary::kPdoCount; ++k)
    addPdo(static_cast<std::uint16_t>(od::kTpdoCommBase + k), kTpdoBase[k], 1, config_.pdos.tpdo[k]);
}

SlaveCounters CanopenSlave::counters() const noexcept {
  auto g = [](const std::atomic<std::uint64_t>& c) { return c.load(std::memory_order_relaxed); };
  SlaveCounters c;
  c.frames_handled = g(counters_.frames_handled);
  c.malformed = g(counters_.malformed);
  c.unexpected = g(counters_.unexpected);
  c.ignored = g(counters_.ignored);
  c.syncs = g(counters_.syncs);
  c.sdo_requests = g(counters_.sdo_requests);
  c.sdo_aborts = g(counters_.sdo_aborts);
  c.tpdos_sent = g(counters_.tpdos_sent);
  c.rpdos_applied = g(counters_.rpdos_applied);
  c.emcys_sent = g(counters_.emcys_sent);
  c.heartbeats_sent = g(counters_.heartbeats_sent);
  c.tx_failed = g(counters_.tx_failed);
  return c;
}

// ---------------------------------------------------------------------------------------------------
// service

void CanopenSlave::service(std::int64_t now_ns) noexcept {
  std::array<CanFrame, 32> buf;
  if (powered_off_.load(std::memory_order_relaxed)) {
    if (!was_powered_off_) {
      was_powered_off_ = true;
      profile_.onPowerOff(now_ns);
      pushEvent(DriveEvent::Kind::PoweredOff, 0, 0, now_ns);
    }
    while (bus_.receive(buf) > 0) {
    }
    profile_.onPoweredOffService(now_ns);
    return;
  }
  if (was_powered_off_) {
    was_powered_off_ = false;
    pushEvent(DriveEvent::Kind::PoweredOn, 0, 0, now_ns);
    boot(BootReason::PowerOn, now_ns);
  }
  if (!booted_) boot(BootReason::PowerOn, now_ns);
  if (inject_reboot_.exchange(false, std::memory_order_relaxed)) boot(BootReason::Injected, now_ns);
  if (pdo_generation_seen_ != od_.pdoConfigGeneration()) rebuildPdos();
  profile_.onServiceBegin(now_ns);

  for (;;) {
    const std::size_t n = bus_.receive(buf);
    for (std::size_t i = 0; i < n; ++i) handleFrame(buf[i], now_ns);
    if (n < buf.size()) break;
  }
  sendDueSdo(now_ns);
  runTimers(now_ns);
  profile_.onServiceEnd(now_ns);
  if (nmt_ == NmtState::Operational) sendEventTpdos(now_ns);
}

void CanopenSlave::boot(BootReason why, std::int64_t now_ns) noexcept {
  if (why == BootReason::ResetCommunication) {
    od_.resetCommunication();
  } else {
    od_.resetAll();
    profile_.onApplicationReset(now_ns);
    error_register_ = 0;
  }
  error_register_ &= static_cast<std::uint8_t>(~kErrCommunication);
  od_.setInternal(od::kErrorRegister, error_register_);
  rpdo_state_ = {};
  tpdo_state_ = {};
  consumers_ = {};
  delayed_count_ = 0;
  rebuildPdos();
  booted_ = true;
  // The boot-up message, then pre-operational (CiA 301).
  nmt_ = NmtState::BootUp;
  held_sdo_count_ = 0;
  if (!(why == BootReason::PowerOn && config_.quirks.silent_power_on))
    send(canopen::encodeHeartbeat(config_.node_id, NmtState::BootUp));
  pushEvent(DriveEvent::Kind::BootUp, static_cast<std::uint32_t>(why), 0, now_ns);
  setNmt(NmtState::PreOperational, now_ns);
  const auto hb_ms = od_.raw(od::kProducerHeartbeat);
  next_heartbeat_ns_ = now_ns + static_cast<std::int64_t>(hb_ms) * 1'000'000;
  profile_.onBooted(now_ns);
}

void CanopenSlave::handleFrame(const CanFrame& f, std::int64_t now_ns) noexcept {
  if (f.isError() || f.isExtended()) {
    bump(counters_.ignored);
    return;
  }
  const NodeId me = config_.node_id;
  if (f.id == canopen::kNmtCobId) return handleNmt(f, now_ns);
  if (f.id == (od_.raw(od::kSyncCobId) & CanFrame::kSffMask)) return handleSync(f, now_ns);
  if (f.id == canopen::cobId(canopen::FunctionCode::SdoRx, me)) return handleSdo(f, now_ns);
  for (std::size_t k = 0; k < rpdo_.size(); ++k)
    if (rpdo_[k].valid && f.id == rpdo_[k].cob_id) return handleRpdo(k, f, now_ns);
  const auto info = canopen::classifyCobId(f.id);
  if (info && info->function == canopen::FunctionCode::Heartbeat) {
    const auto hb = canopen::decodeHeartbeat(f);
    if (!hb) {
      bump(counters_.malformed);
      return;
    }
    if (hb->node == me) {  // another node with our id: a configuration error on the bus
      bump(counters_.unexpected);
      return;
    }
    handleHeartbeat(*hb, now_ns);
    return;
  }
  // Frames with identifiers this node transmits on, sent by somebody else: an id collision.
  if (info && info->node == me &&
      (info->function == canopen::FunctionCode::SdoTx || info->function == canopen::FunctionCode::Emcy ||
       info->function == canopen::FunctionCode::Tpdo1 || info->function == canopen::FunctionCode::Tpdo2 ||
       info->function == canopen::FunctionCode::Tpdo3 || info->function == canopen::FunctionCode::Tpdo4)) {
    bump(counters_.unexpected);
    return;
  }
  if (info && info->node == me) {  // e.g. an RPDO on a disabled PDO's default identifier
    bump(counters_.unexpected);
    return;
  }
  bump(counters_.ignored);
}

// ---------------------------------------------------------------------------------------------------
// NMT and heartbeat

void CanopenSlave::setNmt(NmtState s, std::int64_t now_ns) noexcept {
  if (s == nmt_) return;
  const NmtState old = nmt_;
  nmt_ = s;
  pushEvent(DriveEvent::Kind::NmtState, static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(old), now_ns);
  profile_.onNmtStateChange(old, s, now_ns);
  if (old == NmtState::Operational) {
    for (auto& r : rpdo_state_) r = RpdoState{};
  }
}

void CanopenSlave::handleNmt(const CanFrame& f, std::int64_t now_ns) noexcept {
  const auto req = canopen::decodeNmt(f);
  if (!req) {
    bump(counters_.malformed);
    return;
  }
  if (req->node != 0 && req->node != config_.node_id) {
    bump(counters_.ignored);
    return;
  }
  bump(counters_.frames_handled);
  switch (req->command) {
    case canopen::NmtCommand::Start:
      setNmt(NmtState::Operational, now_ns);
      break;
    case canopen::NmtCommand::Stop:
      setNmt(NmtState::Stopped, now_ns);
      break;
    case canopen::NmtCommand::EnterPreOperational:
      setNmt(NmtState::PreOperational, now_ns);
      break;
    case canopen::NmtCommand::ResetNode:
      boot(BootReason::ResetNode, now_ns);
      break;
    case canopen::NmtCommand::ResetCommunication:
      if (nmt_resets_missed_ < config_.quirks.missed_nmt_resets) {
        ++nmt_resets_missed_;
        break;
      }
      setNmt(NmtState::PreOperational, now_ns);  // leaves Operational first (drops the power stage)
      boot(BootReason::ResetCommunication, now_ns);
      break;
  }
}

void CanopenSlave::handleHeartbeat(const canopen::Heartbeat& hb, std::int64_t now_ns) noexcept {
  bump(counters_.frames_handled);
  for (std::uint8_t s = 1; s <= consumers_.size(); ++s) {
    const std::uint32_t v = od_.raw({0x1016, s});
    if ((v & 0xFFFFu) == 0 || ((v >> 16) & 0xFFu) != hb.node) continue;
    Consumer& c = consumers_[s - 1u];
    if (hb.state == NmtState::BootUp) {
      c.monitoring = false;  // the producer restarted: monitoring resumes with its next heartbeat
    } else {
      c.monitoring = true;
      c.last_ns = now_ns;
    }
  }
}

void CanopenSlave::runTimers(std::int64_t now_ns) noexcept {
  // Heartbeat producer.
  const auto hb_ms = static_cast<std::int64_t>(od_.raw(od::kProducerHeartbeat));
  if (hb_ms > 0 && now_ns >= next_heartbeat_ns_) {
    if (!heartbeat_silent_.load(std::memory_order_relaxed)) {
      send(canopen::encodeHeartbeat(config_.node_id, nmt_));
      bump(counters_.heartbeats_sent);
    }
    next_heartbeat_ns_ += hb_ms * 1'000'000;
    if (next_heartbeat_ns_ <= now_ns) next_heartbeat_ns_ = now_ns + hb_ms * 1'000'000;  // we fell behind
  }
  // Heartbeat consumer.
  for (std::uint8_t s = 1; s <= consumers_.size(); ++s) {
    Consumer& c = consumers_[s - 1u];
    const std::uint32_t v = od_.raw({0x1016, s});
    const auto timeout_ns = static_cast<std::int64_t>(v & 0xFFFFu) * 1'000'000;
    if (!c.monitoring || timeout_ns == 0) continue;
    if (now_ns - c.last_ns > timeout_ns) {
      c.monitoring = false;
      pushEvent(DriveEvent::Kind::HeartbeatLost, (v >> 16) & 0xFFu, 0, now_ns);
      raiseError(kEmcyHeartbeat, kErrCommunication, now_ns);
      // 0x1029:1 NMT reaction, after the profile's reaction so a fault is not masked by the NMT change.
      profile_.onCommunicationError(kEmcyHeartbeat, now_ns);
      switch (od_.raw(od::kErrorBehaviourComm)) {
        case 0:
          if (nmt_ == NmtState::Operational) setNmt(NmtState::PreOperational, now_ns);
          break;
        case 2:
          setNmt(NmtState::Stopped, now_ns);
          break;
        default:
          break;
      }
    }
  }
  // RPDO deadline monitoring (event timer of a received PDO).
  if (nmt_ != NmtState::Operational) return;
  for (std::size_t k = 0; k < rpdo_.size(); ++k) {
    RpdoState& r = rpdo_state_[k];
    const auto timer_ns = static_cast<std::int64_t>(rpdo_[k].event_ms) * 1'000'000;
    if (!rpdo_[k].valid || timer_ns == 0 || !r.monitoring || r.timed_out) continue;
    if (now_ns - r.last_rx_ns > timer_ns) {
      r.timed_out = true;
      r.monitoring = false;
      pushEvent(DriveEvent::Kind::RpdoTimeout, static_cast<std::uint32_t>(k + 1), 0, now_ns);
      raiseError(kEmcyRpdoTimeout, kErrCommunication, now_ns);
      profile_.onCommunicationError(kEmcyRpdoTimeout, now_ns);
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// Errors and EMCY

void CanopenSlave::raiseError(std::uint16_t code, std::uint8_t register_bits, std::int64_t now_ns) noexcept {
  error_register_ = static_cast<std::uint8_t>(error_register_ | register_bits | kErrGeneric);
  od_.setInternal(od::kErrorRegister, error_register_);
  // Pre-defined error field 0x1003: newest in sub1.
  for (std::uint8_t s = 8; s > 1; --s)
    od_.setInternal({0x1003, s}, od_.raw({0x1003, static_cast<std::uint8_t>(s - 1)}));
  od_.setInternal({0x1003, 1}, code);
  od_.setInternal({0x1003, 0}, std::min<std::uint32_t>(8, od_.raw({0x1003, 0}) + 1));
  sendEmergency(code, now_ns);
}

void CanopenSlave::resetErrors() noexcept {
  error_register_ = 0;
  od_.setInternal(od::kErrorRegister, 0);
  for (auto& r : rpdo_state_) r.timed_out = false;
}

void CanopenSlave::sendEmergency(std::uint16_t code, std::int64_t now_ns) noexcept {
  pushEvent(DriveEvent::Kind::Emergency, code, error_register_, now_ns);
  if (nmt_ != NmtState::PreOperational && nmt_ != NmtState::Operational) return;
  const std::uint32_t cob = od_.raw({0x1014, 0});
  if (cob & od::kPdoCobIdInvalid) return;
  canopen::Emergency e;
  e.node = config_.node_id;
  e.code = code;
  e.error_register = error_register_;
  CanFrame f = canopen::encodeEmergency(e);
  f.id = cob & CanFrame::kSffMask;
  send(f);
  bump(counters_.emcys_sent);
}

void CanopenSlave::send(const CanFrame& f) noexcept {
  if (bus_.send(f) != TxResult::Ok) bump(counters_.tx_failed);
}

void CanopenSlave::pushEvent(DriveEvent::Kind k, std::uint32_t a, std::uint32_t b, std::int64_t now_ns) noexcept {
  const std::size_t slot = (event_head_ + event_count_) % events_.size();
  events_[slot] = DriveEvent{k, a, b, now_ns};
  if (event_count_ < events_.size())
    ++event_count_;
  else
    event_head_ = (event_head_ + 1) % events_.size();  // overwrote the oldest
}

bool CanopenSlave::popEvent(DriveEvent& out) noexcept {
  if (event_count_ == 0) return false;
  out = events_[event_head_];
  event_head_ = (event_head_ + 1) % events_.size();
  --event_count_;
  return true;
}

// ---------------------------------------------------------------------------------------------------
// SDO server

void CanopenSlave::handleSdo(const CanFrame& f, std::int64_t now_ns) noexcept {
  if (nmt_ == NmtState::Stopped) {  // no SDO in Stopped (CiA 301)
    bump(counters_.unexpected);
    return;
  }
  const auto req = canopen::decodeSdoRequest(f, config_.node_id);
  if (!req) {
    bump(counters_.malformed);
    return;
  }
  bump(counters_.frames_handled);
  bump(counters_.sdo_requests);
  const NodeId me = config_.node_id;
  const std::uint32_t tx = canopen::cobId(canopen::FunctionCode::SdoTx, me);
  std::uint32_t abort_code = 0;
  switch (req->kind) {
    case canopen::SdoRequest::Kind::Abort:
      if ((f.data[0] >> 5) == 4) return;  // the client aborted; expedited transfers keep no state
      abort_code = req->abort_code;       // a command specifier this server does not implement
      break;
    case canopen::SdoRequest::Kind::Upload: {
      canopen::SdoValue v;
      abort_code = od_.read(req->address, v);
      if (abort_code == 0) {
        answerSdo(canopen::encodeSdoUploadResponse(me, req->address, v), now_ns);
        return;
      }
      break;
    }
    case canopen::SdoRequest::Kind::Download: {
      const bool size_indicated = (f.data[0] & 0x01u) != 0;
      const std::uint16_t ix = req->address.index;
      const bool mapping = (ix >= 0x1600 && ix <= 0x17FF) || (ix >= 0x1A00 && ix <= 0x1BFF);
      if (config_.quirks.refuse_pdo_remap && mapping) {
        abort_code = canopen::sdo_abort::kReadOnly;
        break;
      }
      if (config_.quirks.refuse_tpdo34_disable && (ix == 0x1802 || ix == 0x1803) && req->address.sub == 1 &&
          (req->value.raw & canopen::od::kPdoCobIdInvalid) != 0) {
        abort_code = 0x08000020u;  // data cannot be transferred or stored
        break;
      }
      abort_code = od_.write(req->address, req->value, size_indicated);
      if (abort_code == 0) {
        afterSdoWrite(req->address, now_ns);
        answerSdo(canopen::encodeSdoDownloadResponse(me, req->address), now_ns);
        return;
      }
      break;
    }
  }
  bump(counters_.sdo_aborts);
  answerSdo(canopen::encodeSdoAbort(tx, req->address, abort_code), now_ns);
}

void CanopenSlave::answerSdo(const CanFrame& f, std::int64_t now_ns) noexcept {
  const SlaveQuirks& q = config_.quirks;
  if (q.sdo_delay_max_ms == 0 && held_sdo_count_ == 0) {
    send(f);
    return;
  }
  // xorshift64: a seeded, allocation-free jitter.
  jitter_state_ ^= jitter_state_ << 13;
  jitter_state_ ^= jitter_state_ >> 7;
  jitter_state_ ^= jitter_state_ << 17;
  const std::uint32_t span = q.sdo_delay_max_ms > q.sdo_delay_min_ms ? q.sdo_delay_max_ms - q.sdo_delay_min_ms : 0;
  const std::uint64_t ms = q.sdo_delay_min_ms + (span ? jitter_state_ % (span + 1u) : 0);
  std::int64_t due = now_ns + static_cast<std::int64_t>(ms) * 1'000'000;
  if (held_sdo_count_ > 0) due = std::max(due, held_sdo_[held_sdo_count_ - 1].due_ns);  // in order
  if (held_sdo_count_ == kMaxHeldSdo) {  // a client that floods requests: the oldest goes now
    send(held_sdo_[0].frame);
    for (std::size_t k = 1; k < held_sdo_count_; ++k) held_sdo_[k - 1] = held_sdo_[k];
    --held_sdo_count_;
  }
  held_sdo_[held_sdo_count_++] = HeldSdo{f, due};
}

void CanopenSlave::sendDueSdo(std::int64_t now_ns) noexcept {
  std::size_t sent = 0;
  while (sent < held_sdo_count_ && held_sdo_[sent].due_ns <= now_ns) send(held_sdo_[sent++].frame);
  for (std::size_t k = sent; k < held_sdo_count_; ++k) held_sdo_[k - sent] = held_sdo_[k];
  held_sdo_count_ -= sent;
}

void CanopenSlave::afterSdoWrite(ObjectAddress a, std::int64_t now_ns) noexcept {
  if (a == od::kProducerHeartbeat) {
    next_heartbeat_ns_ = now_ns + static_cast<std::int64_t>(od_.raw(od::kProducerHeartbeat)) * 1'000'000;
  } else if (a.index == 0x1016 && a.sub >= 1 && a.sub <= consumers_.size()) {
    consumers_[a.sub - 1u] = Consumer{};
  }
  if (pdo_generation_seen_ != od_.pdoConfigGeneration()) rebuildPdos();
}

// ---------------------------------------------------------------------------------------------------
// PDO engine

void CanopenSlave::rebuildPdos() noexcept {
  pdo_generation_seen_ = od_.pdoConfigGeneration();
  auto build = [&](std::uint16_t comm, PdoRuntime& p) {
    const std::uint32_t cob = od_.raw({comm, 1});
    const auto map = static_cast<std::uint16_t>(comm + 0x200u);
    const bool was_valid = p.valid;
    const std::uint32_t old_cob = p.cob_id;
    p = PdoRuntime{};
    p.cob_id = cob & CanFrame::kSffMask;
    p.type = static_cast<std::uint8_t>(od_.raw({comm, 2}));
    p.inhibit_100us = static_cast<std::uint16_t>(od_.raw({comm, 3}));
    p.event_ms = static_cast<std::uint16_t>(od_.raw({comm, 5}));
    p.count = static_cast<std::uint8_t>(std::min<std::uint32_t>(od_.raw({map, 0}), ObjectDictionary::kMaxMapped));
    unsigned bytes = 0;
    bool ok = (cob & od::kPdoCobIdInvalid) == 0 && p.count > 0;
    for (std::uint8_t i = 0; i < p.count && ok; ++i) {
      const std::uint32_t e = od_.raw({map, static_cast<std::uint8_t>(i + 1)});
      p.objects[i] = ObjectAddress{static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>((e >> 8) & 0xFFu)};
      p.sizes[i] = static_cast<std::uint8_t>((e & 0xFFu) / 8);
      bytes += p.sizes[i];
      ok = od_.find(p.objects[i]) != nullptr && bytes <= 8;
    }
    p.valid = ok;
    p.bytes = static_cast<std::uint8_t>(ok ? bytes : 0);
    return !(was_valid == p.valid && old_cob == p.cob_id);
  };
  for (std::uint16_t k = 0; k < ObjectDictionary::kPdoCount; ++k) {
    if (build(static_cast<std::uint16_t>(od::kRpdoCommBase + k), rpdo_[k])) rpdo_state_[k] = RpdoState{};
    if (build(static_cast<std::uint16_t>(od::kTpdoCommBase + k), tpdo_[k])) tpdo_state_[k] = TpdoState{};
  }
}

void CanopenSlave::handleRpdo(std::size_t k, const CanFrame& f, std::int64_t now_ns) noexcept {
  if (nmt_ != NmtState::Operational || f.isRtr()) {
    bump(counters_.unexpected);
    return;
  }
  RpdoState& r = rpdo_state_[k];
  const PdoRuntime& p = rpdo_[k];
  if (f.len != p.bytes) {
    bump(counters_.malformed);
    if (!r.length_error) {  // one EMCY per episode, not one per frame
      r.length_error = true;
      raiseError(f.len < p.bytes ? kEmcyPdoLength : kEmcyPdoTooLong, kErrCommunication, now_ns);
    }
    return;
  }
  bump(counters_.frames_handled);
  r.length_error = false;
  r.latched = f.data;
  r.monitoring = true;
  r.last_rx_ns = now_ns;
  if (p.type <= 240) {
    r.pending = true;  // synchronous: applied at the next SYNC
  } else {
    r.pending = true;
    applyRpdo(k);
  }
}

void CanopenSlave::applyRpdo(std::size_t k) noexcept {
  RpdoState& r = rpdo_state_[k];
  if (!r.pending) return;
  const PdoRuntime& p = rpdo_[k];
  unsigned off = 0;
  for (std::uint8_t i = 0; i < p.count; ++i) {
    od_.setInternal(p.objects[i], canopen::readLe(&r.latched[off], p.sizes[i]));
    off += p.sizes[i];
  }
  r.pending = false;
  bump(counters_.rpdos_applied);
}

bool CanopenSlave::packTpdo(std::size_t k, CanFrame& out) const noexcept {
  const PdoRuntime& p = tpdo_[k];
  if (!p.valid) return false;
  out = CanFrame{};
  out.id = p.cob_id;
  out.len = p.bytes;
  unsigned off = 0;
  for (std::uint8_t i = 0; i < p.count; ++i) {
    canopen::writeLe(&out.data[off], od_.raw(p.objects[i]), p.sizes[i]);
    off += p.sizes[i];
  }
  return true;
}

void CanopenSlave::sendSyncTpdos(std::int64_t now_ns) noexcept {
  const std::uint32_t delay = std::min(tpdo_delay_syncs_.load(std::memory_order_relaxed), kMaxTpdoDelaySyncs);
  for (std::size_t k = 0; k < tpdo_.size(); ++k) {
    const PdoRuntime& p = tpdo_[k];
    if (!p.valid || p.type > 240) continue;
    TpdoState& t = tpdo_state_[k];
    CanFrame f;
    if (!packTpdo(k, f)) continue;
    bool due = false;
    if (p.type == 0) {
      due = !t.sent_once || !std::equal(f.data.begin(), f.data.begin() + f.len, t.last.begin());
    } else if (++t.sync_count >= p.type) {
      t.sync_count = 0;
      due = true;
    }
    if (!due) continue;
    t.last = f.data;
    t.sent_once = true;
    t.last_tx_ns = now_ns;
    if (delay == 0) {
      send(f);
      bump(counters_.tpdos_sent);
    } else if (delayed_count_ < delayed_.size()) {
      delayed_[delayed_count_++] = DelayedFrame{f, sync_index_ + delay};
    } else {
      bump(counters_.tx_failed);  // the delay queue is full: the frame is lost
    }
  }
}

void CanopenSlave::sendEventTpdos(std::int64_t now_ns) noexcept {
  for (std::size_t k = 0; k < tpdo_.size(); ++k) {
    const PdoRuntime& p = tpdo_[k];
    if (!p.valid || p.type < 254) continue;
    TpdoState& t = tpdo_state_[k];
    CanFrame f;
    if (!packTpdo(k, f)) continue;
    const bool changed = !t.sent_once || !std::equal(f.data.begin(), f.data.begin() + f.len, t.last.begin());
    const bool inhibit_over =
        !t.sent_once || now_ns - t.last_tx_ns >= static_cast<std::int64_t>(p.inhibit_100us) * 100'000;
    const bool timer_due =
        p.event_ms > 0 && t.sent_once && now_ns - t.last_tx_ns >= static_cast<std::int64_t>(p.event_ms) * 1'000'000;
    if (!((changed && inhibit_over) || timer_due)) continue;
    t.last = f.data;
    t.sent_once = true;
    t.last_tx_ns = now_ns;
    send(f);
    bump(counters_.tpdos_sent);
  }
}

// ---------------------------------------------------------------------------------------------------
// SYNC: the profile samples -> TPDOs -> apply RPDOs -> deadlines -> the profile acts

void CanopenSlave::handleSync(const CanFrame& f, std::int64_t now_ns) noexcept {
  if (!canopen::isSync(f)) {
    bump(counters_.malformed);
    return;
  }
  if (nmt_ == NmtState::Stopped) {
    bump(counters_.unexpected);
    return;
  }
  const bool want_counter = od_.raw({0x1019, 0}) != 0;
  if ((f.len == 1) != want_counter) {
    bump(counters_.malformed);
    raiseError(kEmcySyncLength, kErrCommunication, now_ns);
    return;
  }
  bump(counters_.frames_handled);
  bump(counters_.syncs);
  ++sync_index_;
  // TPDOs held back by the delay hook that are due now go first, as a late drive would send them.
  std::size_t keep = 0;
  for (std::size_t i = 0; i < delayed_count_; ++i) {
    if (delayed_[i].due_sync <= sync_index_) {
      send(delayed_[i].frame);
      bump(counters_.tpdos_sent);
    } else {
      delayed_[keep++] = delayed_[i];
    }
  }
  delayed_count_ = keep;

  profile_.onSyncSample(now_ns);
  if (nmt_ == NmtState::Operational) {
    sendSyncTpdos(now_ns);
    for (std::size_t k = 0; k < rpdo_.size(); ++k)
      if (rpdo_[k].valid && rpdo_[k].type <= 240) applyRpdo(k);
  }
  // Deadlines (heartbeat consumer, RPDO timer) are checked at the SYNC too, after the frames that came
  // before it, so a lost connection already takes this period's output away.
  runTimers(now_ns);
  profile_.onSync(now_ns);
}

}  // namespace rrf::hw::simdrive
