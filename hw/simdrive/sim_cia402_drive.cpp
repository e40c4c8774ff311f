#include "simdrive/sim_cia402_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>

#include "canopen/emcy.hpp"
#include "canopen/sdo_codec.hpp"

namespace rrf::hw::simdrive {

using canopen::NmtState;
using cia402::State;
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

// EMCY codes this drive raises (docs/canopen-cia402.md section 1.4).
constexpr std::uint16_t kEmcyOverCurrent = 0x2310;
constexpr std::uint16_t kEmcyEncoder = 0x7305;
constexpr std::uint16_t kEmcyHeartbeat = 0x8130;
constexpr std::uint16_t kEmcyPdoLength = 0x8210;
constexpr std::uint16_t kEmcyPdoTooLong = 0x8220;
constexpr std::uint16_t kEmcySyncLength = 0x8240;
constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;
constexpr std::uint16_t kEmcyDeviceSoftware = 0x6000;  // the simulated plant left its valid range
// Error register bits (0x1001).
constexpr std::uint8_t kErrGeneric = 0x01;
constexpr std::uint8_t kErrCurrent = 0x02;
constexpr std::uint8_t kErrCommunication = 0x10;
constexpr std::uint8_t kErrProfile = 0x20;

constexpr std::int8_t kModeProfileTorque = static_cast<std::int8_t>(canopen::OperationMode::ProfileTorque);
constexpr std::int8_t kModeCst = static_cast<std::int8_t>(canopen::OperationMode::CyclicSyncTorque);
constexpr double kNoSpeedLimit = 1e9;  // a disabled power stage makes no torque, not even the limiter's

// The device control commands of docs/canopen-cia402.md section 2.1 (bit 7 must be 0 for all of them).
enum class Command : std::uint8_t { None, Shutdown, SwitchOn, EnableOperation, DisableVoltage, QuickStop };
Command decodeCommand(std::uint16_t cw) noexcept {
  if ((cw & 0x0082u) == 0x0000u) return Command::DisableVoltage;
  if ((cw & 0x0086u) == 0x0002u) return Command::QuickStop;
  if ((cw & 0x0087u) == 0x0006u) return Command::Shutdown;
  if ((cw & 0x008Fu) == 0x0007u) return Command::SwitchOn;  // also "disable operation"
  if ((cw & 0x008Fu) == 0x000Fu) return Command::EnableOperation;
  return Command::None;
}

std::uint32_t modeBit(std::int8_t mode) noexcept {
  switch (mode) {
    case 1:
      return 1u << 0;
    case 2:
      return 1u << 1;
    case 3:
      return 1u << 2;
    case 4:
      return 1u << 3;
    case 6:
      return 1u << 5;
    case 7:
      return 1u << 6;
    case 8:
      return 1u << 7;
    case 9:
      return 1u << 8;
    case 10:
      return 1u << 9;
    default:
      return 0;
  }
}

bool powerStageOn(State s) noexcept {
  return s == State::OperationEnabled || s == State::QuickStopActive || s == State::FaultReactionActive;
}

std::int32_t countsFromRad(double angle_rad, double counts_per_rev) noexcept {
  if (!std::isfinite(angle_rad)) return 0;  // never a NaN cast to an integer (the drive faults, below)
  const double c = std::round(angle_rad * counts_per_rev / (2.0 * std::numbers::pi));
  return static_cast<std::int32_t>(std::clamp(c, -2147483648.0, 2147483647.0));
}

void bump(std::atomic<std::uint64_t>& c) noexcept { c.fetch_add(1, std::memory_order_relaxed); }

cia402::DriveScaling scalingFor(const AxisTwinParams& p, const DriveIdentity& id) noexcept {
  cia402::DriveScaling s;
  s.rated_torque_mNm = static_cast<double>(id.rated_torque_mNm);
  s.gear_ratio = p.drive.gear_ratio;
  s.position_counts_per_rev = p.encoder.proximal_counts_per_rev;
  s.joint_counts_per_rev = p.encoder.joint_counts_per_rev;
  return s;
}

}  // namespace

SimCia402Drive::SimCia402Drive(CanBus& bus, const SimDriveConfig& config, std::unique_ptr<AxisTwin> twin)
    : bus_(bus),
      config_(config),
      owned_twin_(std::move(twin)),
      twin_(owned_twin_.get()),
      od_(config.node_id, config.identity),
      ground_(config.ground) {
  if (!twin_) throw std::invalid_argument("SimCia402Drive: no twin");
  init(twin_->plant().params());
}

SimCia402Drive::SimCia402Drive(CanBus& bus, const SimDriveConfig& config, AxisTwin& twin)
    : bus_(bus), config_(config), twin_(&twin), od_(config.node_id, config.identity), ground_(config.ground) {
  init(twin_->plant().params());
}

SimCia402Drive::~SimCia402Drive() = default;

void SimCia402Drive::init(const AxisTwinParams& p) {
  if (!canopen::validNodeId(config_.node_id))
    throw std::invalid_argument("SimCia402Drive: node id " + std::to_string(config_.node_id) + " is not in 1..127");
  if (config_.identity.rated_torque_mNm == 0) throw std::invalid_argument("SimCia402Drive: rated torque 0x6076 is 0");
  jitter_state_ = config_.quirks.jitter_seed * 0x9E3779B97F4A7C15ull | 1u;
  scaling_ = scalingFor(p, config_.identity);
  if (auto why = validateForRate(p, 1.0 / periodS()))
    throw std::invalid_argument("SimCia402Drive node " + std::to_string(config_.node_id) + ": " + *why);
}

double SimCia402Drive::periodS() const noexcept {
  const std::uint32_t us = od_.raw({0x1006, 0});
  if (us > 0) return static_cast<double>(us) * 1e-6;
  const auto v = static_cast<double>(od_.raw(od::kInterpolationPeriodValue));
  const auto e = static_cast<int>(od_.value(od::kInterpolationPeriodExponent));
  const double p = v * std::pow(10.0, e);
  return p > 0.0 ? p : 1e-3;
}

SimDriveCounters SimCia402Drive::counters() const noexcept {
  auto g = [](const std::atomic<std::uint64_t>& c) { return c.load(std::memory_order_relaxed); };
  SimDriveCounters c;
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

void SimCia402Drive::service(std::int64_t now_ns) noexcept {
  std::array<CanFrame, 32> buf;
  if (powered_off_.load(std::memory_order_relaxed)) {
    if (!was_powered_off_) {
      was_powered_off_ = true;
      demand_permille_ = 0.0;
      pushEvent(DriveEvent::Kind::PoweredOff, 0, 0, now_ns);
    }
    while (bus_.receive(buf) > 0) {
    }
    // The joint coasts with the power stage off; the physics keeps the communication period.
    if (physics_clock_started_) {
      const auto period_ns = static_cast<std::int64_t>(std::llround(periodS() * 1e9));
      for (int i = 0; i < 1000 && now_ns - last_physics_ns_ >= period_ns; ++i) {
        stepPhysics(periodS());
        last_physics_ns_ += period_ns;
      }
    }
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
  checkHooks(now_ns);

  for (;;) {
    const std::size_t n = bus_.receive(buf);
    for (std::size_t i = 0; i < n; ++i) handleFrame(buf[i], now_ns);
    if (n < buf.size()) break;
  }
  sendDueSdo(now_ns);
  runTimers(now_ns);
  stepStateMachine(now_ns);
  if (nmt_ == NmtState::Operational) sendEventTpdos(now_ns);
  updateStatusword();
}

void SimCia402Drive::checkHooks(std::int64_t now_ns) noexcept {
  if (inject_over_current_.exchange(false, std::memory_order_relaxed))
    raiseFault(kEmcyOverCurrent, kErrCurrent, now_ns);
  const bool enc = encoder_fault_.load(std::memory_order_relaxed);
  if (enc && !encoder_fault_active_) {
    encoder_fault_active_ = true;
    raiseFault(kEmcyEncoder, kErrProfile, now_ns);
  } else if (!enc) {
    encoder_fault_active_ = false;  // the Fault stays until the master resets it
  }
}

void SimCia402Drive::boot(BootReason why, std::int64_t now_ns) noexcept {
  if (why == BootReason::ResetCommunication) {
    od_.resetCommunication();
  } else {
    od_.resetAll();
    setFsa(State::NotReadyToSwitchOn, now_ns);
    demand_permille_ = 0.0;
    last_controlword_ = 0;
    error_register_ = 0;
    encoder_fault_active_ = false;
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
  updateStatusword();
}

void SimCia402Drive::handleFrame(const CanFrame& f, std::int64_t now_ns) noexcept {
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

void SimCia402Drive::setNmt(NmtState s, std::int64_t now_ns) noexcept {
  if (s == nmt_) return;
  const NmtState old = nmt_;
  nmt_ = s;
  pushEvent(DriveEvent::Kind::NmtState, static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(old), now_ns);
  if (old == NmtState::Operational) {
    // Without PDOs the master has no control any more: a powered drive drops to switch on disabled.
    if (fsa_ == State::OperationEnabled || fsa_ == State::QuickStopActive) {
      demand_permille_ = 0.0;
      setFsa(State::SwitchOnDisabled, now_ns);
    }
    for (auto& r : rpdo_state_) r = RpdoState{};
  }
}

void SimCia402Drive::handleNmt(const CanFrame& f, std::int64_t now_ns) noexcept {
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

void SimCia402Drive::handleHeartbeat(const canopen::Heartbeat& hb, std::int64_t now_ns) noexcept {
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

void SimCia402Drive::runTimers(std::int64_t now_ns) noexcept {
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
      // 0x1029:1 NMT reaction, after the CiA 402 reaction so a fault is not masked by the NMT change.
      connectionLost(kEmcyHeartbeat, now_ns);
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
      connectionLost(kEmcyRpdoTimeout, now_ns);
    }
  }
}

// The CiA 402 reaction to a lost connection, 0x6007: 0 none, 1 fault, 2 disable voltage, 3 quick stop.
void SimCia402Drive::connectionLost(std::uint16_t code, std::int64_t now_ns) noexcept {
  switch (od_.value(od::kAbortConnectionOption)) {
    case 1:
      if (fsa_ != State::Fault && fsa_ != State::FaultReactionActive) {
        od_.setInternal(od::kErrorCode, code);
        setFsa(State::FaultReactionActive, now_ns);
        if (od_.value({0x605E, 0}) == 0) demand_permille_ = 0.0;
      }
      break;
    case 2:
      if (fsa_ != State::Fault && fsa_ != State::FaultReactionActive && fsa_ != State::NotReadyToSwitchOn) {
        demand_permille_ = 0.0;
        setFsa(State::SwitchOnDisabled, now_ns);
      }
      break;
    case 3:
      if (fsa_ == State::OperationEnabled) {
        setFsa(State::QuickStopActive, now_ns);
        if (od_.value({0x605A, 0}) == 0) demand_permille_ = 0.0;
      } else if (fsa_ == State::ReadyToSwitchOn || fsa_ == State::SwitchedOn) {
        setFsa(State::SwitchOnDisabled, now_ns);
      }
      break;
    default:
      break;
  }
}

// ---------------------------------------------------------------------------------------------------
// Errors and EMCY

void SimCia402Drive::raiseError(std::uint16_t code, std::uint8_t register_bits, std::int64_t now_ns) noexcept {
  error_register_ = static_cast<std::uint8_t>(error_register_ | register_bits | kErrGeneric);
  od_.setInternal(od::kErrorRegister, error_register_);
  // Pre-defined error field 0x1003: newest in sub1.
  for (std::uint8_t s = 8; s > 1; --s)
    od_.setInternal({0x1003, s}, od_.raw({0x1003, static_cast<std::uint8_t>(s - 1)}));
  od_.setInternal({0x1003, 1}, code);
  od_.setInternal({0x1003, 0}, std::min<std::uint32_t>(8, od_.raw({0x1003, 0}) + 1));
  sendEmergency(code, now_ns);
}

void SimCia402Drive::raiseFault(std::uint16_t code, std::uint8_t register_bits, std::int64_t now_ns) noexcept {
  raiseError(code, register_bits, now_ns);
  if (fsa_ == State::Fault || fsa_ == State::FaultReactionActive) return;
  od_.setInternal(od::kErrorCode, code);
  setFsa(State::FaultReactionActive, now_ns);
  // Over-current and encoder faults cut the power stage at once whatever 0x605E says.
  demand_permille_ = 0.0;
}

void SimCia402Drive::sendEmergency(std::uint16_t code, std::int64_t now_ns) noexcept {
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

void SimCia402Drive::send(const CanFrame& f) noexcept {
  if (bus_.send(f) != TxResult::Ok) bump(counters_.tx_failed);
}

void SimCia402Drive::pushEvent(DriveEvent::Kind k, std::uint32_t a, std::uint32_t b, std::int64_t now_ns) noexcept {
  const std::size_t slot = (event_head_ + event_count_) % events_.size();
  events_[slot] = DriveEvent{k, a, b, now_ns};
  if (event_count_ < events_.size())
    ++event_count_;
  else
    event_head_ = (event_head_ + 1) % events_.size();  // overwrote the oldest
}

bool SimCia402Drive::popEvent(DriveEvent& out) noexcept {
  if (event_count_ == 0) return false;
  out = events_[event_head_];
  event_head_ = (event_head_ + 1) % events_.size();
  --event_count_;
  return true;
}

// ---------------------------------------------------------------------------------------------------
// SDO server

void SimCia402Drive::handleSdo(const CanFrame& f, std::int64_t now_ns) noexcept {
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

void SimCia402Drive::answerSdo(const CanFrame& f, std::int64_t now_ns) noexcept {
  const SimDriveQuirks& q = config_.quirks;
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

void SimCia402Drive::sendDueSdo(std::int64_t now_ns) noexcept {
  std::size_t sent = 0;
  while (sent < held_sdo_count_ && held_sdo_[sent].due_ns <= now_ns) send(held_sdo_[sent++].frame);
  for (std::size_t k = sent; k < held_sdo_count_; ++k) held_sdo_[k - sent] = held_sdo_[k];
  held_sdo_count_ -= sent;
}

void SimCia402Drive::afterSdoWrite(ObjectAddress a, std::int64_t now_ns) noexcept {
  if (a == od::kProducerHeartbeat) {
    next_heartbeat_ns_ = now_ns + static_cast<std::int64_t>(od_.raw(od::kProducerHeartbeat)) * 1'000'000;
  } else if (a.index == 0x1016 && a.sub >= 1 && a.sub <= consumers_.size()) {
    consumers_[a.sub - 1u] = Consumer{};
  }
  if (pdo_generation_seen_ != od_.pdoConfigGeneration()) rebuildPdos();
}

// ---------------------------------------------------------------------------------------------------
// PDO engine

void SimCia402Drive::rebuildPdos() noexcept {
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

void SimCia402Drive::handleRpdo(std::size_t k, const CanFrame& f, std::int64_t now_ns) noexcept {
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

void SimCia402Drive::applyRpdo(std::size_t k) noexcept {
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

bool SimCia402Drive::packTpdo(std::size_t k, CanFrame& out) const noexcept {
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

void SimCia402Drive::sendSyncTpdos(std::int64_t now_ns) noexcept {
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

void SimCia402Drive::sendEventTpdos(std::int64_t now_ns) noexcept {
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
// SYNC: sample -> TPDOs -> apply RPDOs -> state machine -> physics

void SimCia402Drive::handleSync(const CanFrame& f, std::int64_t now_ns) noexcept {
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

  sampleSensors();
  updateStatusword();
  if (nmt_ == NmtState::Operational) {
    sendSyncTpdos(now_ns);
    for (std::size_t k = 0; k < rpdo_.size(); ++k)
      if (rpdo_[k].valid && rpdo_[k].type <= 240) applyRpdo(k);
  }
  // Deadlines (heartbeat consumer, RPDO timer) are checked at the SYNC too, after the frames that came
  // before it, so a lost connection already takes this period's torque away.
  runTimers(now_ns);
  stepStateMachine(now_ns);
  const double dt = periodS();
  updateTorqueDemand(dt);
  stepPhysics(dt);
  // A plant that left any physical range (a step the model cannot take, a bad parameter) is a drive
  // fault, as a real drive faults on an implausible encoder: EMCY 0x6000 and Fault, not numbers that
  // overflow the position objects.
  const PlantState& x = twin_->truth();
  if (!plant_diverged_ && !(std::isfinite(x.joint_angle_rad) && std::isfinite(x.proximal_angle_rad) &&
                            std::abs(x.joint_angle_rad) < kMaxPlausibleAngleRad &&
                            std::abs(x.proximal_angle_rad) < kMaxPlausibleAngleRad * 10.0)) {
    plant_diverged_ = true;
    raiseFault(kEmcyDeviceSoftware, kErrGeneric, now_ns);
  }
  last_physics_ns_ = now_ns;
  physics_clock_started_ = true;
  updateStatusword();
}

void SimCia402Drive::sampleSensors() noexcept {
  const AxisMeasurement m = twin_->read();
  if (!encoder_fault_active_) {  // a failed encoder's values freeze
    const std::int32_t pos = countsFromRad(m.proximal_angle_rad, scaling_.position_counts_per_rev);
    od_.setInternalSigned(od::kPositionActual, pos);
    od_.setInternalSigned({0x6063, 0}, pos);
    od_.setInternalSigned(od::kJointPositionActual, countsFromRad(m.joint_angle_rad, scaling_.joint_counts_per_rev));
  }
  od_.setInternalSigned(od::kVelocityActual, std::llround(cia402::DriveScaling::rpmFromRadS(m.motor_velocity_rad_s)));
  const std::int16_t torque = scaling_.permilleFromTorqueNm(m.actuator_torque_Nm);
  od_.setInternalSigned(od::kTorqueActual, torque);
  od_.setInternalSigned({0x6078, 0}, torque);  // current follows torque in this model
}

// Any period the master sets (0x60C2, up to 10 ms at 100 Hz) is one advance of the twin, which
// substeps it finely enough to stay stable (axis_twin.cpp); a plant that still leaves its range faults.
void SimCia402Drive::stepPhysics(double dt_s) noexcept {
  if (plant_diverged_) return;
  AxisCommand cmd;
  const bool powered = !was_powered_off_ && powerStageOn(fsa_);
  cmd.torque_cmd_Nm = powered ? scaling_.torqueNmFromPermille(demand_permille_) : 0.0;
  cmd.speed_limit_motor_rad_s =
      powered ? cia402::DriveScaling::radSFromRpm(static_cast<double>(od_.raw(od::kMaxMotorSpeed))) : kNoSpeedLimit;
  const PlantState& x = twin_->truth();
  cmd.load_torque_Nm =
      ground_.loadTorqueNm(ground_contact_.load(std::memory_order_relaxed), x.joint_angle_rad, x.joint_velocity_rad_s);
  twin_->advance(cmd, dt_s);
  last_cmd_ = cmd;
  // The speed limiter is an internal limit whenever the twin's drive model let it cap the torque during
  // the period just simulated (its regulator: a proportional speed loop with 0x6080 as set-point,
  // ccm_axis_plant.cpp); the statusword the next SYNC's TPDO carries says so.
  if (powered && fsa_ == State::OperationEnabled && twin_->speedLimited()) limit_active_ = true;
}

// ---------------------------------------------------------------------------------------------------
// CiA 402

bool SimCia402Drive::modeSupported(std::int8_t mode) const noexcept {
  const std::uint32_t bit = modeBit(mode);
  return bit != 0 && (od_.raw(od::kSupportedDriveModes) & bit) != 0;
}

void SimCia402Drive::setFsa(State s, std::int64_t now_ns) noexcept {
  if (s == fsa_) return;
  const State old = fsa_;
  fsa_ = s;
  if (!powerStageOn(s)) demand_permille_ = 0.0;
  pushEvent(DriveEvent::Kind::Cia402State, static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(old), now_ns);
  updateStatusword();
}

void SimCia402Drive::stepStateMachine(std::int64_t now_ns) noexcept {
  const auto cw = static_cast<std::uint16_t>(od_.raw(od::kControlword));
  const bool reset_edge =
      (cw & cia402::controlword::kFaultResetBit) != 0 && (last_controlword_ & cia402::controlword::kFaultResetBit) == 0;
  last_controlword_ = cw;
  const Command c = decodeCommand(cw);
  const auto quick_stop_option = od_.value({0x605A, 0});
  switch (fsa_) {
    case State::NotReadyToSwitchOn:
      setFsa(State::SwitchOnDisabled, now_ns);
      break;  // 1: self-test done
    case State::SwitchOnDisabled:
      if (c == Command::Shutdown) setFsa(State::ReadyToSwitchOn, now_ns);  // 2
      break;
    case State::ReadyToSwitchOn:
      if (c == Command::SwitchOn)
        setFsa(State::SwitchedOn, now_ns);       // 3
      else if (c == Command::EnableOperation) {  // 3 + 4
        setFsa(State::SwitchedOn, now_ns);
        setFsa(State::OperationEnabled, now_ns);
      } else if (c == Command::DisableVoltage || c == Command::QuickStop)
        setFsa(State::SwitchOnDisabled, now_ns);  // 7
      break;
    case State::SwitchedOn:
      if (c == Command::EnableOperation)
        setFsa(State::OperationEnabled, now_ns);  // 4
      else if (c == Command::Shutdown)
        setFsa(State::ReadyToSwitchOn, now_ns);  // 6
      else if (c == Command::DisableVoltage || c == Command::QuickStop)
        setFsa(State::SwitchOnDisabled, now_ns);  // 10
      break;
    case State::OperationEnabled:
      if (c == Command::SwitchOn)
        setFsa(State::SwitchedOn, now_ns);  // 5
      else if (c == Command::Shutdown)
        setFsa(State::ReadyToSwitchOn, now_ns);  // 8
      else if (c == Command::DisableVoltage)
        setFsa(State::SwitchOnDisabled, now_ns);  // 9
      else if (c == Command::QuickStop) {         // 11
        setFsa(State::QuickStopActive, now_ns);
        if (quick_stop_option == 0) demand_permille_ = 0.0;
      }
      break;
    case State::QuickStopActive:
      if (c == Command::DisableVoltage)
        setFsa(State::SwitchOnDisabled, now_ns);  // 12
      else if (c == Command::EnableOperation && quick_stop_option >= 5)
        setFsa(State::OperationEnabled, now_ns);  // 16
      else if (demand_permille_ == 0.0 && quick_stop_option < 5)
        setFsa(State::SwitchOnDisabled, now_ns);  // 12: the quick stop is complete
      break;
    case State::FaultReactionActive:
      if (demand_permille_ == 0.0) setFsa(State::Fault, now_ns);  // 14
      break;
    case State::Fault:
      if (reset_edge && !encoder_fault_active_) {  // 15, only while the cause is gone
        od_.setInternal(od::kErrorCode, 0);
        error_register_ = 0;
        od_.setInternal(od::kErrorRegister, 0);
        for (auto& r : rpdo_state_) r.timed_out = false;
        sendEmergency(0x0000, now_ns);  // error reset
        setFsa(State::SwitchOnDisabled, now_ns);
      }
      break;
    case State::Unknown:
      setFsa(State::SwitchOnDisabled, now_ns);
      break;
  }
  // 0x6061 follows 0x6060 once operation is enabled, and only for modes in 0x6502.
  if (fsa_ == State::OperationEnabled) {
    const auto requested = static_cast<std::int8_t>(od_.value(od::kModesOfOperation));
    const std::int8_t shown = modeSupported(requested) ? requested : std::int8_t{0};
    const auto display = static_cast<std::int8_t>(od_.value(od::kModesOfOperationDisplay));
    if (shown != display) {
      od_.setInternalSigned(od::kModesOfOperationDisplay, shown);
      pushEvent(DriveEvent::Kind::ModeDisplay, static_cast<std::uint8_t>(shown), static_cast<std::uint8_t>(requested),
                now_ns);
    }
  }
  updateStatusword();
}

void SimCia402Drive::updateTorqueDemand(double dt_s) noexcept {
  const auto mode = static_cast<std::int8_t>(od_.value(od::kModesOfOperationDisplay));
  const double slope = static_cast<double>(od_.raw(od::kTorqueSlope)) * dt_s;  // per mille this period
  auto rampTo = [&](double target) {
    const double d = target - demand_permille_;
    demand_permille_ = std::fabs(d) <= slope ? target : demand_permille_ + std::copysign(slope, d);
  };
  limit_active_ = false;
  target_reached_ = false;
  switch (fsa_) {
    case State::OperationEnabled: {
      if (mode != kModeCst && mode != kModeProfileTorque) {
        demand_permille_ = 0.0;
        break;
      }
      const double max = static_cast<double>(od_.raw(od::kMaxTorque));
      const double pos = std::min(max, static_cast<double>(od_.raw({0x60E0, 0})));
      const double neg = std::min(max, static_cast<double>(od_.raw({0x60E1, 0})));
      double target = static_cast<double>(od_.value(od::kTargetTorque));
      if (mode == kModeCst) target += static_cast<double>(od_.value({0x60B2, 0}));
      const double clamped = std::clamp(target, -neg, pos);
      limit_active_ = clamped != target;
      if (mode == kModeCst) {
        demand_permille_ = clamped;  // CST follows without a ramp
      } else {
        const bool halt = (od_.raw(od::kControlword) & 0x0100u) != 0;
        rampTo(halt ? 0.0 : clamped);
        target_reached_ = std::fabs(demand_permille_ - (halt ? 0.0 : clamped)) < 1.0;
      }
      break;
    }
    case State::QuickStopActive:
      if (od_.value({0x605A, 0}) == 0)
        demand_permille_ = 0.0;
      else
        rampTo(0.0);
      break;
    case State::FaultReactionActive:
      if (od_.value({0x605E, 0}) == 0)
        demand_permille_ = 0.0;
      else
        rampTo(0.0);
      break;
    default:
      demand_permille_ = 0.0;
      break;
  }
  od_.setInternalSigned({0x6074, 0}, std::llround(demand_permille_));
  // The speed limiter's share of the internal limit is added by stepPhysics(), from the twin's drive
  // model as it advances over this period.
}

std::uint16_t SimCia402Drive::statusword() const noexcept {
  return static_cast<std::uint16_t>(od_.raw(od::kStatusword));
}

void SimCia402Drive::updateStatusword() noexcept {
  namespace sw = cia402::statusword;
  std::uint16_t w = 0;
  switch (fsa_) {
    case State::NotReadyToSwitchOn:
      w = 0x0000;
      break;
    case State::SwitchOnDisabled:
      w = sw::kSwitchOnDisabled;
      break;
    case State::ReadyToSwitchOn:
      w = sw::kReadyToSwitchOn | sw::kQuickStop | sw::kVoltageEnabled;
      break;
    case State::SwitchedOn:
      w = sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kQuickStop | sw::kVoltageEnabled;
      break;
    case State::OperationEnabled:
      w = sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kQuickStop | sw::kVoltageEnabled;
      break;
    case State::QuickStopActive:
      w = sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kVoltageEnabled;
      break;
    case State::FaultReactionActive:
      w = sw::kReadyToSwitchOn | sw::kSwitchedOn | sw::kOperationEnabled | sw::kFault | sw::kVoltageEnabled;
      break;
    case State::Fault:
      w = sw::kFault;
      break;
    case State::Unknown:
      w = 0;
      break;
  }
  w = static_cast<std::uint16_t>(w | sw::kRemote);
  const bool fault_state = fsa_ == State::Fault || fsa_ == State::FaultReactionActive;
  if (error_register_ != 0 && !fault_state) w = static_cast<std::uint16_t>(w | sw::kWarning);
  if (fsa_ == State::OperationEnabled) {
    const auto mode = static_cast<std::int8_t>(od_.value(od::kModesOfOperationDisplay));
    if (limit_active_) w = static_cast<std::uint16_t>(w | sw::kInternalLimit);
    if (mode == kModeCst) w = static_cast<std::uint16_t>(w | (1u << 12));  // following the target torque
    if (mode == kModeProfileTorque && target_reached_) w = static_cast<std::uint16_t>(w | sw::kTargetReached);
  }
  od_.setInternal(od::kStatusword, w);
}

}  // namespace rrf::hw::simdrive
