#include "canopen/canopen_master.hpp"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>

#include "can/can_error_frame.hpp"

namespace rrf::hw::canopen {

namespace {

constexpr std::int64_t msToNs(unsigned ms) noexcept { return static_cast<std::int64_t>(ms) * 1'000'000; }

// "TPDO3" for the COB-ID the start waits for (the node's own first PDO).
void pdoName(std::uint32_t cob_id, char* out, std::size_t cap) noexcept {
  const auto info = classifyCobId(cob_id);
  const unsigned k = info ? pdoNumber(info->function) : 0;
  if (k == 0)
    std::snprintf(out, cap, "PDO 0x%03X", cob_id);
  else
    std::snprintf(out, cap, "%s%u", isTpdo(info->function) ? "TPDO" : "RPDO", k);
}

}  // namespace

const char* bringUpPhaseName(BringUpPhase p) noexcept {
  switch (p) {
    case BringUpPhase::NotStarted:
      return "not started";
    case BringUpPhase::WaitBootUp:
      return "waiting for boot-up";
    case BringUpPhase::ReadObjects:
      return "reading the drive's objects";
    case BringUpPhase::Configure:
      return "configuring";
    case BringUpPhase::Starting:
      return "starting";
    case BringUpPhase::Operational:
      return "operational";
    case BringUpPhase::Failed:
      return "failed";
  }
  return "unknown";
}

CanopenMaster::CanopenMaster(CanBus& bus, const CanopenMasterConfig& config, std::span<NodeDriver* const> drivers)
    : bus_(bus), config_(config) {
  if (drivers.size() > kMaxNodes)
    throw std::invalid_argument("CANopen master: at most " + std::to_string(kMaxNodes) + " nodes, got " +
                                std::to_string(drivers.size()));
  for (std::size_t i = 0; i < drivers.size(); ++i) {
    NodeDriver* d = drivers[i];
    if (d == nullptr) throw std::invalid_argument("CANopen master: node " + std::to_string(i) + " has no driver");
    const NodeId n = d->nodeId();
    if (!validNodeId(n) || n == config_.master_node)
      throw std::invalid_argument("CANopen master: node id " + std::to_string(n) +
                                  " is not valid (1..127, not the master's)");
    for (std::size_t k = 0; k < i; ++k)
      if (nodes_[k].node == n)
        throw std::invalid_argument("CANopen master: node id " + std::to_string(n) + " appears twice");
    d->master_ = this;
    d->index_ = i;
    nodes_[i].node = n;
    nodes_[i].driver = d;
    nodes_[i].sdo = SdoClient(n, msToNs(config_.sdo_timeout_ms));
  }
  node_count_ = drivers.size();
}

const EmcyRecord& CanopenMaster::emcy(std::size_t k) const noexcept {
  const std::size_t n = emcyCount();
  const std::size_t first = emcy_count_ - n;
  return emcy_[(first + k) % kEmcyRing];
}

int CanopenMaster::nodeIndex(NodeId n) const noexcept {
  for (std::size_t i = 0; i < node_count_; ++i)
    if (nodes_[i].node == n) return static_cast<int>(i);
  return -1;
}

void CanopenMaster::latchFault(std::size_t i, std::uint32_t detail, const char* reason) noexcept {
  NodeState& d = nodes_[i];
  if (d.fault != 0) return;
  d.fault = detail;
  std::snprintf(d.reason.data(), d.reason.size(), "%s", reason);
}

void CanopenMaster::fail(std::size_t i, std::uint32_t detail, const char* fmt, ...) noexcept {
  NodeState& d = nodes_[i];
  if (d.fault == 0) {
    d.fault = detail;
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(d.reason.data(), d.reason.size(), fmt, ap);
    va_end(ap);
  }
  const bool bringing_up = d.phase != BringUpPhase::Operational && d.phase != BringUpPhase::Failed;
  d.phase = BringUpPhase::Failed;
  d.sdo.cancel();
  if (bringing_up) d.driver->onBringUpDone(false);
}

void CanopenMaster::logBegin(std::size_t i, BringUpStepKind k, ObjectAddress a, std::uint32_t value,
                             std::int64_t now_ns) noexcept {
  NodeState& d = nodes_[i];
  BringUpStep& s = d.log[d.log_count % kBringUpLogSize];
  s = BringUpStep{k, BringUpStepResult::Running, a, value, 0, 1, now_ns, now_ns};
  ++d.log_count;
  d.step_timeouts_base = d.sdo.timeouts();
}

void CanopenMaster::logEnd(std::size_t i, BringUpStepResult r, std::int64_t now_ns, std::uint32_t value,
                           std::uint32_t abort_code) noexcept {
  NodeState& d = nodes_[i];
  if (d.log_count == 0) return;
  BringUpStep& s = d.log[(d.log_count - 1) % kBringUpLogSize];
  if (s.result != BringUpStepResult::Running) return;
  s.result = r;
  s.end_ns = now_ns;
  if (s.kind == BringUpStepKind::SdoRead) s.value = value;
  s.abort_code = abort_code;
  if (s.kind != BringUpStepKind::ResetCommunication)
    s.tries = static_cast<std::uint8_t>(std::min<std::uint32_t>(255, 1 + d.sdo.timeouts() - d.step_timeouts_base));
}

void CanopenMaster::enterPhase(std::size_t i, BringUpPhase p, std::int64_t now_ns) noexcept {
  nodes_[i].phase = p;
  nodes_[i].phase_since_ns = now_ns;
}

void CanopenMaster::queueNmt(NmtCommand c, NodeId n) noexcept {
  if (nmt_count_ < kTxQueue) nmt_queue_[nmt_count_++] = encodeNmt(c, n);
}

void CanopenMaster::restartBringUp(std::int64_t now_ns) noexcept {
  bus_fault_ = 0;
  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeState& d = nodes_[i];
    d.sdo.cancel();
    d.fault = 0;
    d.reason[0] = '\0';
    d.nmt_known = false;
    d.hb_monitoring = false;
    d.pdo_count = 0;
    d.log_count = 0;
    d.reset_tries = 0;
    d.undisabled_tpdos = 0;
    d.step = 0;
    enterPhase(i, BringUpPhase::WaitBootUp, now_ns);
    queueNmt(NmtCommand::ResetCommunication, d.node);
    logBegin(i, BringUpStepKind::ResetCommunication, {}, 0, now_ns);
  }
  next_heartbeat_ns_ = now_ns;
}

void CanopenMaster::startScript(std::size_t i, std::int64_t now_ns) noexcept {
  NodeState& d = nodes_[i];
  d.sdo.cancel();
  d.script.clear();
  d.driver->buildScript(d.script);
  d.step = 0;
  enterPhase(i, BringUpPhase::ReadObjects, now_ns);
}

void CanopenMaster::onBootUp(std::size_t i, std::int64_t now_ns) noexcept {
  NodeState& d = nodes_[i];
  ++counters_.boot_ups;
  d.nmt_known = true;
  d.nmt = NmtState::PreOperational;  // a node enters pre-operational right after its boot-up message
  d.hb_monitoring = false;
  switch (d.phase) {
    case BringUpPhase::WaitBootUp:
    case BringUpPhase::ReadObjects:
    case BringUpPhase::Configure:
    case BringUpPhase::Starting:
      // (Again) from the start: the node has just reset its communication.
      if (d.phase == BringUpPhase::WaitBootUp) logEnd(i, BringUpStepResult::Ok, now_ns);
      startScript(i, now_ns);
      d.driver->onBootUp(false, now_ns);
      break;
    case BringUpPhase::Operational:
      fail(i, packIoFault(IoFaultKind::DriveRebooted, d.node),
           "%s node %u sent a boot-up message while operational: it rebooted and lost its configuration",
           d.driver->nodeKind(), d.node);
      d.driver->onBootUp(true, now_ns);
      break;
    case BringUpPhase::NotStarted:
    case BringUpPhase::Failed:
      d.driver->onBootUp(false, now_ns);
      break;
  }
}

// The answer (or failure) of the script step the SDO client carried. Real-time safe.
bool CanopenMaster::stepResult(std::size_t i, std::int64_t now_ns) noexcept {
  NodeState& d = nodes_[i];
  const NodeId node = d.node;
  const char* kind = d.driver->nodeKind();
  if (d.step >= d.script.size()) {  // nothing of the script outstanding (a script rebuilt under a transfer)
    d.sdo.take();
    return true;
  }
  const ScriptStep& s = d.script[d.step];
  const bool reading = s.kind == ScriptStepKind::Read;
  if (d.sdo.status() == SdoStatus::Done) {
    d.sdo.take();
    const std::uint32_t value = d.sdo.value().raw;
    logEnd(i, BringUpStepResult::Ok, now_ns, value);
    if (reading) {
      ScriptRefusal why;
      if (!d.driver->onScriptRead(d.script, d.step, value, why)) {
        fail(i, why.fault_detail, "%s", why.reason.data());
        d.log[(d.log_count - 1) % kBringUpLogSize].result = BringUpStepResult::Refused;
        return false;
      }
    }
    ++d.step;
    return true;
  }
  const ObjectAddress a = d.sdo.address();
  const SdoFailure why = d.sdo.failure();
  const std::uint32_t code = d.sdo.abortCode();
  d.sdo.take();
  const bool absent = code == sdo_abort::kNoObject || code == sdo_abort::kNoSubIndex;
  logEnd(i,
         why == SdoFailure::Timeout    ? BringUpStepResult::Timeout
         : why == SdoFailure::Protocol ? BringUpStepResult::Protocol
         : absent                      ? BringUpStepResult::Absent
                                       : BringUpStepResult::Aborted,
         now_ns, 0, code);
  if (reading && why == SdoFailure::Aborted && s.optional) {
    ++d.step;
    return true;
  }
  if (s.kind == ScriptStepKind::DisablePdo && why == SdoFailure::Aborted) {
    // A PDO the node does not have cannot send; one it refuses to disable may, and is counted.
    if (!absent && a.index >= od::kTpdoCommBase && a.index < od::kTpdoCommBase + 4) ++d.undisabled_tpdos;
    ++d.step;
    return true;
  }
  if (why == SdoFailure::Timeout) {
    ++counters_.sdo_timeouts;
    fail(i, packIoFault(IoFaultKind::SdoTimeout, node),
         "%s node %u did not answer the SDO %s of 0x%04X:%02X (%u tries, %u ms each)", kind, node,
         reading ? "read" : "write", a.index, a.sub, config_.sdo_retries + 1u,
         static_cast<unsigned>(config_.sdo_timeout_ms));
  } else if (s.extra) {
    fail(i, packIoFault(IoFaultKind::BringUpFailed, node),
         "%s node %u refused the extra SDO write of the rig configuration, 0x%04X:%02X = 0x%X: %s%08X (%s)", kind, node,
         a.index, a.sub, s.value.raw, why == SdoFailure::Aborted ? "abort 0x" : "protocol error, code 0x", code,
         why == SdoFailure::Aborted ? sdoAbortText(code) : "answer not understood");
  } else {
    fail(i, packIoFault(IoFaultKind::BringUpFailed, node), "%s node %u refused the SDO %s of 0x%04X:%02X: %s", kind,
         node, reading ? "read" : "write", a.index, a.sub,
         why == SdoFailure::Aborted ? sdoAbortText(code) : "answer not understood (protocol error)");
  }
  return false;
}

void CanopenMaster::stepBringUp(std::size_t i, std::int64_t now_ns) noexcept {
  NodeState& d = nodes_[i];
  const NodeId node = d.node;
  switch (d.phase) {
    case BringUpPhase::WaitBootUp:
      if (now_ns - d.phase_since_ns > msToNs(config_.boot_timeout_ms)) {
        if (d.reset_tries < config_.nmt_reset_retries) {
          // Some nodes miss the first NMT command after power-on, or boot slowly: ask again.
          ++d.reset_tries;
          d.phase_since_ns = now_ns;
          queueNmt(NmtCommand::ResetCommunication, node);
          d.log[(d.log_count - 1) % kBringUpLogSize].tries = static_cast<std::uint8_t>(d.reset_tries + 1);
          return;
        }
        logEnd(i, BringUpStepResult::Timeout, now_ns);
        fail(i, packIoFault(IoFaultKind::NoDrive, node),
             "no boot-up from %s node %u after %u reset-communication commands, %u ms each (not powered, "
             "wrong node id or bitrate?)",
             d.driver->nodeKind(), node, d.reset_tries + 1u, static_cast<unsigned>(config_.boot_timeout_ms));
      }
      return;
    case BringUpPhase::ReadObjects:
    case BringUpPhase::Configure: {
      // A result from the previous request first, then the next request in the same cycle.
      if (d.sdo.status() == SdoStatus::Done || d.sdo.status() == SdoStatus::Failed) {
        if (!stepResult(i, now_ns)) return;
      }
      if (d.sdo.status() != SdoStatus::Idle) return;
      if (d.step >= d.script.size()) {
        const std::span<const std::uint32_t> pdos = d.driver->tpdoCobIds();
        queueNmt(NmtCommand::Start, node);
        enterPhase(i, BringUpPhase::Starting, now_ns);
        logBegin(i, BringUpStepKind::NmtStart, {}, pdos.empty() ? 0u : pdos[0], now_ns);
        return;
      }
      const ScriptStep& s = d.script[d.step];
      if (s.kind == ScriptStepKind::Read) {
        d.sdo.startUpload(s.address, config_.sdo_retries);
        logBegin(i, BringUpStepKind::SdoRead, s.address, 0, now_ns);
        return;
      }
      if (d.phase == BringUpPhase::ReadObjects) enterPhase(i, BringUpPhase::Configure, now_ns);
      d.sdo.startDownload(s.address, s.value, config_.sdo_retries);
      logBegin(i, s.kind == ScriptStepKind::DisablePdo ? BringUpStepKind::DisablePdo : BringUpStepKind::SdoWrite,
               s.address, s.value.raw, now_ns);
      return;
    }
    case BringUpPhase::Starting:
      if (now_ns - d.phase_since_ns > msToNs(config_.start_timeout_ms)) {
        const std::span<const std::uint32_t> pdos = d.driver->tpdoCobIds();
        char pdo[16];
        pdoName(pdos.empty() ? 0u : pdos[0], pdo, sizeof pdo);
        logEnd(i, BringUpStepResult::Timeout, now_ns);
        fail(i, packIoFault(IoFaultKind::StaleFeedback, node),
             "%s node %u sent no process data (%s) within %u ms of the NMT start", d.driver->nodeKind(), node, pdo,
             static_cast<unsigned>(config_.start_timeout_ms));
      }
      return;
    case BringUpPhase::NotStarted:
    case BringUpPhase::Operational:
    case BringUpPhase::Failed:
      return;
  }
}

// A PDO (any of the eight PDO function codes): to the driver of its node if the driver takes it.
void CanopenMaster::dispatchPdo(const CanFrame& f, int ni, std::int64_t now_ns) noexcept {
  if (ni < 0) {
    ++counters_.unexpected_pdo;
    return;
  }
  const auto i = static_cast<std::size_t>(ni);
  NodeState& d = nodes_[i];
  const std::span<const std::uint32_t> ids = d.driver->tpdoCobIds();
  bool taken = false;
  for (const std::uint32_t id : ids) taken = taken || id == f.id;
  if (!taken || (d.phase != BringUpPhase::Operational && d.phase != BringUpPhase::Starting)) {
    ++counters_.unexpected_pdo;  // RPDOs of our nodes (another master?), PDOs the drivers do not use
    return;
  }
  if (!d.driver->onTpdo(f, now_ns)) {
    ++counters_.malformed_pdo;
    return;
  }
  if (d.phase == BringUpPhase::Starting && f.id == ids[0]) {
    d.phase = BringUpPhase::Operational;
    logEnd(i, BringUpStepResult::Ok, now_ns);
    d.driver->onBringUpDone(true);
  }
  ++d.tpdo_frames;
}

void CanopenMaster::dispatch(const CanFrame& f, std::int64_t now_ns) noexcept {
  if (f.isError()) {
    ++counters_.error_frames;
    bus_state_ = busStateAfter(bus_state_, f);
    return;
  }
  if (f.isRtr() || f.isExtended()) {
    ++counters_.unknown_cob_id;
    return;
  }
  const auto info = classifyCobId(f.id);
  if (!info) {
    ++counters_.unknown_cob_id;
    return;
  }
  const int ni = info->node ? nodeIndex(info->node) : -1;
  switch (info->function) {
    case FunctionCode::Nmt:
      ++counters_.foreign_master;
      return;
    case FunctionCode::Emcy: {  // == Sync (0x080): node 0 is SYNC
      if (info->node == 0) {
        ++counters_.foreign_master;
        return;
      }
      const auto e = decodeEmergency(f);
      if (!e) {
        ++counters_.malformed_other;
        return;
      }
      ++counters_.emergencies;
      emcy_[emcy_count_ % kEmcyRing] = EmcyRecord{e->node, e->code, e->error_register, now_ns};
      ++emcy_count_;
      if (ni < 0) return;
      NodeState& d = nodes_[static_cast<std::size_t>(ni)];
      d.last_emcy_code = e->code;
      d.last_emcy_register = e->error_register;
      ++d.emcy_count;
      d.driver->onEmcy(*e, now_ns);
      return;
    }
    case FunctionCode::SdoTx: {
      const auto r = decodeSdoResponse(f, info->node);
      if (!r || r->kind == SdoResponse::Kind::Unsupported) ++counters_.malformed_sdo;
      if (!r) return;
      if (ni < 0 || !nodes_[static_cast<std::size_t>(ni)].sdo.onResponse(f)) ++counters_.unexpected_sdo;
      return;
    }
    case FunctionCode::SdoRx:
      ++counters_.foreign_master;
      return;
    case FunctionCode::Heartbeat: {
      if (info->node == config_.master_node) {
        ++counters_.foreign_master;
        return;
      }
      const auto hb = decodeHeartbeat(f);
      if (!hb) {
        ++counters_.malformed_other;
        return;
      }
      if (ni < 0) return;  // another node on the bus: not ours to watch
      const auto i = static_cast<std::size_t>(ni);
      if (hb->state == NmtState::BootUp) {
        onBootUp(i, now_ns);
        return;
      }
      NodeState& d = nodes_[i];
      d.nmt_known = true;
      d.nmt = hb->state;
      if (d.phase == BringUpPhase::Operational || d.phase == BringUpPhase::Starting) {
        d.hb_monitoring = true;
        d.last_hb_ns = now_ns;
      }
      d.driver->onHeartbeat(hb->state, now_ns);
      return;
    }
    default:  // the eight PDOs
      dispatchPdo(f, ni, now_ns);
      return;
  }
}

void CanopenMaster::receive(std::int64_t now_ns) noexcept {
  tx_last_cycle_ = tx_this_cycle_;
  tx_this_cycle_ = 0;
  std::size_t total = 0;
  for (;;) {
    const std::size_t n = bus_.receive(std::span<CanFrame>(rx_));
    for (std::size_t k = 0; k < n; ++k) dispatch(rx_[k], now_ns);
    total += n;
    if (n < rx_.size()) break;
    if (total >= kMaxRxPerCycle) {
      ++counters_.rx_overrun_cycles;
      break;
    }
  }
  counters_.rx_frames += total;
  rx_last_cycle_ = static_cast<std::uint32_t>(total);

  const BusState s = bus_.state();
  if (s == BusState::BusOff || s == BusState::Down)
    bus_state_ = s;
  else if (bus_state_ == BusState::BusOff || bus_state_ == BusState::Down)
    bus_state_ = s;
  if (bus_fault_ == 0 && bus_state_ == BusState::BusOff) bus_fault_ = packIoFault(IoFaultKind::BusOff);
  if (bus_fault_ == 0 && bus_state_ == BusState::Down) bus_fault_ = packIoFault(IoFaultKind::BusDown);

  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeState& d = nodes_[i];
    const std::uint32_t timeouts_before = d.sdo.timeouts();
    d.sdo.poll(now_ns);
    if (d.phase == BringUpPhase::Operational && d.sdo.timeouts() != timeouts_before) ++counters_.sdo_timeouts;
    if (d.hb_monitoring && d.phase == BringUpPhase::Operational &&
        now_ns - d.last_hb_ns > msToNs(config_.heartbeat_timeout_ms)) {
      d.hb_monitoring = false;
      char why[160];
      std::snprintf(why, sizeof why, "no heartbeat from %s node %u for more than %u ms", d.driver->nodeKind(), d.node,
                    static_cast<unsigned>(config_.heartbeat_timeout_ms));
      latchFault(i, packIoFault(IoFaultKind::HeartbeatLost, d.node), why);
      d.driver->onHeartbeatLost(now_ns);
    }
    stepBringUp(i, now_ns);
  }
  for (std::size_t i = 0; i < node_count_; ++i) nodes_[i].driver->onCycle(now_ns);
}

void CanopenMaster::queuePdo(std::size_t i, const CanFrame& f) noexcept {
  if (i >= node_count_) return;
  NodeState& d = nodes_[i];
  if (d.pdo_count < NodeState::kPdoQueue) d.pdo_queue[d.pdo_count++] = f;
}

bool CanopenMaster::send(const CanFrame& f) noexcept {
  const TxResult r = bus_.send(f);
  switch (r) {
    case TxResult::Ok:
      ++counters_.tx_frames;
      ++tx_this_cycle_;
      return true;
    case TxResult::Busy:
      ++counters_.tx_busy;
      return false;
    case TxResult::Down:
    case TxResult::Error:
      ++counters_.tx_failed;
      return false;
  }
  return false;
}

void CanopenMaster::transmit(std::int64_t now_ns) noexcept {
  for (std::size_t i = 0; i < node_count_; ++i) {
    NodeState& d = nodes_[i];
    if (d.phase == BringUpPhase::Operational)
      for (std::size_t k = 0; k < d.pdo_count; ++k) send(d.pdo_queue[k]);
    d.pdo_count = 0;
  }
  send(encodeSync());
  if (now_ns >= next_heartbeat_ns_) {
    send(encodeHeartbeat(config_.master_node, NmtState::Operational));
    next_heartbeat_ns_ = now_ns + msToNs(config_.master_heartbeat_ms);
  }
  std::size_t sent_nmt = 0;
  while (sent_nmt < nmt_count_ && send(nmt_queue_[sent_nmt])) ++sent_nmt;
  for (std::size_t k = sent_nmt; k < nmt_count_; ++k) nmt_queue_[k - sent_nmt] = nmt_queue_[k];  // keep the rest
  nmt_count_ -= sent_nmt;
  for (std::size_t i = 0; i < node_count_; ++i) {
    SdoClient& c = nodes_[i].sdo;
    for (int k = 0; k < 2; ++k) {  // at most the client's abort and its next request
      const auto f = c.request();
      if (!f || !send(*f)) break;
      c.sent(now_ns);
    }
  }
}

}  // namespace rrf::hw::canopen
