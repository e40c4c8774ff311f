#include "cia402/can_rig_io.hpp"

#include <cmath>
#include <cstdio>
#include <span>
#include <stdexcept>

#include "canopen/interpolation_period.hpp"

namespace rrf::hw::cia402 {

CanRigIoConfig defaultCanRigConfig(double rate_hz) {
  CanRigIoConfig c;
  c.master.cycle_period_s = 1.0 / rate_hz;
  c.master.master_node = 1;
  c.master.drive_count = 2;
  c.master.drives[0].node = 2;
  c.master.drives[1].node = 3;
  // The twin's drives (twin_params.hpp): ankle gear 8, MTP gear 12; encoders 10000 counts per proximal
  // turn, 30000 (ankle) / 20000 (MTP) per joint turn; transmission 3 (belt) and 1.5.
  c.master.drives[0].gear_ratio = 8.0;
  c.master.drives[1].gear_ratio = 12.0;
  c.drives[0].scaling.gear_ratio = 8.0;
  c.drives[1].scaling.gear_ratio = 12.0;
  c.drives[0].scaling.joint_counts_per_rev = 30000.0;
  c.drives[1].scaling.joint_counts_per_rev = 20000.0;
  c.transmission_ratio = {3.0, 1.5};
  applyCommDeadlines(c, canopen::commDeadlinesFor(c.master.cycle_period_s));
  return c;
}

void applyCommDeadlines(CanRigIoConfig& c, const canopen::CommDeadlines& d) noexcept {
  c.master.master_heartbeat_ms = d.master_heartbeat_ms;
  c.master.drive_heartbeat_ms = d.drive_heartbeat_ms;
  c.master.heartbeat_timeout_ms = d.heartbeat_timeout_ms;
  c.master.drive_consumer_timeout_ms = d.drive_consumer_timeout_ms;
  for (DriveNodeConfig& n : c.master.drives) n.rpdo_timeout_ms = d.rpdo_deadline_ms;
  for (Cia402DriveConfig& drv : c.drives) drv.stale_feedback_s = static_cast<double>(d.stale_feedback_ms) * 1e-3;
  c.deadlines = d;
}

// Checks the configuration before the master sees it, then one driver per joint.
std::array<Cia402Drive, kJointCount> CanRigIo::makeDrives(const CanRigIoConfig& config) {
  if (config.master.drive_count != kJointCount)
    throw std::invalid_argument("CAN rig: needs one drive per joint (2), got " +
                                std::to_string(config.master.drive_count));
  if (!(config.master.cycle_period_s > 0.0)) throw std::invalid_argument("CAN rig: cycle period must be > 0");
  if (!canopen::interpolationPeriodFor(config.master.cycle_period_s))
    throw std::invalid_argument(
        "CANopen master: the drives' interpolation period (0x60C2 = value x 10^exponent s, value 1..255) cannot "
        "hold a cycle of " +
        std::to_string(config.master.cycle_period_s * 1e3) +
        " ms exactly; choose a rate whose period it can (200, 250, 400, 500, 1000, 2000, 2500, 4000 or 5000 Hz)");
  std::array<Cia402Drive, kJointCount> d;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const DriveNodeConfig& n = config.master.drives[i];
    if (n.node == config.master.master_node)
      throw std::invalid_argument("CAN rig: drive node id equals the master's node id");
    const auto pdo_ok = [](unsigned k) { return k >= 1 && k <= 4; };
    if (!pdo_ok(n.command_rpdo) || !pdo_ok(n.feedback_tpdo) || !pdo_ok(n.joint_tpdo) || n.feedback_tpdo == n.joint_tpdo)
      throw std::invalid_argument("CAN rig: drive node " + std::to_string(n.node) +
                                  ": the PDO numbers must be 1..4 and its two TPDOs different (RPDO " +
                                  std::to_string(n.command_rpdo) + ", TPDOs " + std::to_string(n.feedback_tpdo) +
                                  " and " + std::to_string(n.joint_tpdo) + ")");
    for (std::size_t k = 0; k < n.extra_writes.count && k < n.extra_writes.writes.size(); ++k) {
      const unsigned size = n.extra_writes.writes[k].size_bytes;
      if (size != 1 && size != 2 && size != 4)
        throw std::invalid_argument("CAN rig: drive node " + std::to_string(n.node) + ": extra SDO write " +
                                    std::to_string(k + 1) + " has a size of " + std::to_string(size) +
                                    " bytes (expedited writes take 1, 2 or 4)");
    }
    if (n.extra_writes.count > n.extra_writes.writes.size())
      throw std::invalid_argument("CAN rig: drive node " + std::to_string(n.node) + ": more extra SDO writes than " +
                                  std::to_string(n.extra_writes.writes.size()));
    d[i] = Cia402Drive(n, config.drives[i], config.master.cycle_period_s);
  }
  return d;
}

CanRigIo::CanRigIo(CanBus& bus, const CanRigIoConfig& config)
    : config_(config),
      drives_(makeDrives(config)),
      driver_ptrs_{&drives_[0], &drives_[1]},
      master_(bus, config.master, std::span<canopen::NodeDriver* const>(driver_ptrs_)),
      period_ns_(static_cast<std::int64_t>(std::llround(config.master.cycle_period_s * 1e9))) {
  std::snprintf(description_.data(), description_.size(), "CiA 402 drives on %s", bus.describe());
  computeLoad(0);
  keep_alive_.reserve(8);
  publish();
}

// Real-time safe (fixed arrays, arithmetic only).
void CanRigIo::computeLoad(std::size_t extra_pdos) noexcept {
  std::array<std::uint8_t, 3 * kMaxDrives + 8 * kMaxDrives + 1> lengths{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < config_.master.drive_count; ++i)
    for (const canopen::PdoMapping& m : canopen::kRigPdos) lengths[n++] = m.bytes();
  for (std::size_t k = 0; k < extra_pdos && n + 1 < lengths.size(); ++k) lengths[n++] = 8;
  lengths[n++] = 0;  // SYNC
  layout_load_ = busLoad(std::span<const std::uint8_t>(lengths.data(), n), config_.bitrate_bps,
                         1.0 / config_.master.cycle_period_s);
  extra_pdos_ = extra_pdos;
}

void CanRigIo::addPeer(InProcessPeer& peer) {
  if (peer_count_ >= kMaxPeers) throw std::length_error("CAN rig: too many in-process peers");
  peers_[peer_count_++] = &peer;
}

void CanRigIo::addGroundContactSink(GroundContactFn fn, void* context) {
  if (ground_sink_count_ >= kMaxPeers) throw std::length_error("CAN rig: too many ground-contact sinks");
  ground_sinks_[ground_sink_count_++] = {fn, context};
}

void CanRigIo::read(RigReading& out) noexcept {
  const std::int64_t now = nowNs();
  if (!started_ || (!power_requested_ && bring_up_request_.exchange(false, std::memory_order_acq_rel))) {
    const bool again = started_;
    started_ = true;
    master_.restartBringUp(now);
    for (Cia402Drive& d : drives_) d.reset(again);
  }
  master_.receive(now);  // ends with each drive's per-cycle update (Cia402Drive::onCycle)
  std::size_t extra = 0;
  for (std::size_t i = 0; i < master_.nodeCount(); ++i) extra += master_.node(i).undisabled_tpdos;
  if (extra != extra_pdos_) computeLoad(extra);

  for (std::size_t i = 0; i < kJointCount; ++i) {
    AxisReading& r = out.axes[i];
    drives_[i].fill(r);
    const canopen::NodeState& node = master_.node(i);
    std::uint32_t fault = master_.busFault();
    if (fault == 0) fault = node.fault;
    if (fault == 0 && node.phase != canopen::BringUpPhase::Operational)
      fault = packIoFault(IoFaultKind::DriveNotReady, node.node);
    r.ok = fault == 0;
    r.fault_detail = fault;
  }
}

void CanRigIo::write(const RigCommand& cmd) noexcept {
  const std::int64_t now = nowNs();
  bool power = false;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    power = power || cmd.axes[i].power_enabled;
    last_power_[i] = cmd.axes[i].power_enabled;
    const bool allowed = master_.busFault() == 0 && master_.node(i).fault == 0;
    drives_[i].command(cmd.axes[i], allowed);  // queued with the master, sent by transmit()
  }
  power_requested_ = power;
  for (std::size_t k = 0; k < ground_sink_count_; ++k)
    ground_sinks_[k].first(ground_sinks_[k].second, cmd.ground_contact);
  master_.transmit(now);
  for (std::size_t k = 0; k < peer_count_; ++k) peers_[k]->service(now);
  publish();
  ++cycle_;
}

void CanRigIo::publish() noexcept {
  RigStatus& s = scratch_;
  s.cycle = cycle_;
  s.now_ns = nowNs();
  s.drive_count = static_cast<std::uint8_t>(master_.nodeCount());
  bool ready = master_.busFault() == 0;
  for (std::size_t i = 0; i < master_.nodeCount(); ++i) {
    const canopen::NodeState& n = master_.node(i);
    const Cia402Drive& d = drives_[i];
    DriveStatus& ds = s.drives[i];
    ds.node = n.node;
    ds.phase = n.phase;
    ds.nmt_known = n.nmt_known;
    ds.nmt = n.nmt;
    ds.state = d.state();
    ds.statusword = d.statusword();
    ds.mode_requested = static_cast<std::int8_t>(d.mode());
    ds.mode_display = d.modeDisplay();
    ds.mode_verified = d.modeVerified();
    ds.torque_permitted = d.torquePermitted();
    ds.torque_cmd_permille = d.lastCommand().target_torque_permille;
    ds.speed_limit_rpm = d.lastCommand().max_motor_speed_rpm;
    ds.controlword = d.lastCommand().controlword;
    ds.identity = d.identity();
    ds.last_emcy_code = n.last_emcy_code;
    ds.last_emcy_register = n.last_emcy_register;
    ds.emcy_count = n.emcy_count;
    ds.tpdo_frames = n.tpdo_frames;
    ds.stale_cycles = d.staleCycles();
    ds.fault_detail = n.fault;
    ds.reason = n.reason;
    ready = ready && n.phase == canopen::BringUpPhase::Operational && n.fault == 0;
  }
  s.ready = ready;
  bool applied = power_requested_;
  for (std::size_t i = 0; i < master_.nodeCount(); ++i)
    applied = applied && (!last_power_[i] || drives_[i].torquePermitted());
  torque_applied_.store(applied, std::memory_order_release);
  s.bring_up_requested = bring_up_request_.load(std::memory_order_relaxed);
  s.bus_state = master_.busState();
  s.bus_fault_detail = master_.busFault();
  s.bus = master_.bus().counters();
  s.master = master_.counters();
  s.tx_frames_last_cycle = master_.txFramesLastCycle();
  s.rx_frames_last_cycle = master_.rxFramesLastCycle();
  s.layout_load = layout_load_;
  s.undisabled_pdos = static_cast<std::uint8_t>(extra_pdos_);
  s.deadlines = config_.deadlines;
  const std::size_t ne = master_.emcyCount();
  const std::size_t first = ne > s.recent_emcy.size() ? ne - s.recent_emcy.size() : 0;
  s.recent_emcy_count = static_cast<std::uint8_t>(ne - first);
  for (std::size_t k = first; k < ne; ++k) s.recent_emcy[k - first] = master_.emcy(k);
  status_.store(s);
  ready_.store(ready, std::memory_order_release);
}

std::string CanRigIo::notReadyReason() const {
  const RigStatus s = status();
  std::string why;
  if (s.bus_fault_detail != 0) why = describeIoFault(s.bus_fault_detail);
  for (std::size_t i = 0; i < s.drive_count; ++i) {
    const DriveStatus& d = s.drives[i];
    if (d.phase == canopen::BringUpPhase::Operational && d.fault_detail == 0 && (!s.ready || d.torque_permitted))
      continue;
    if (!why.empty()) why += "; ";
    why += "drive node " + std::to_string(d.node) + " " + canopen::bringUpPhaseName(d.phase);
    if (d.reason[0] != '\0')
      why += ": " + std::string(d.reason.data());
    else if (d.phase == canopen::BringUpPhase::Operational && !d.torque_permitted)
      why += ", enabling";
  }
  return why.empty() ? std::string("no drive reported yet") : why;
}

}  // namespace rrf::hw::cia402
