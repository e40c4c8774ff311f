#include "rig/can_rig.hpp"

#include <cmath>
#include <cstdio>

#include "canopen/bring_up_log.hpp"
#include "canopen/eds_check.hpp"
#include "engine/io_fault.hpp"
#include "simdrive/virtual_can_rig.hpp"

namespace rrf::hw {

CanRig::CanRig(std::unique_ptr<SocketCanBus> socket_bus, std::shared_ptr<simdrive::VirtualCanRig> virtual_rig,
               std::unique_ptr<TrafficTap> tap, std::unique_ptr<cia402::CanRigIo> io, std::string description,
               const CanRigLifecycleOptions& options, std::optional<DriveConfigFile> drive_config)
    : socket_bus_(std::move(socket_bus)),
      virtual_rig_(std::move(virtual_rig)),
      tap_(std::move(tap)),
      io_(std::move(io)),
      description_(std::move(description)),
      options_(options),
      drive_config_(std::move(drive_config)) {}

CanRig::~CanRig() = default;

void CanRig::idleCycle() {
  RigReading reading;
  const RigCommand idle{};  // no axis asked for power, no ground contact
  io_->read(reading);
  io_->write(idle);
  if (options_.paced) {
    const auto period_ns = static_cast<std::int64_t>(std::llround(io_->config().master.cycle_period_s * 1e9));
    next_pace_ns_ += period_ns;
    const std::int64_t woke = pace_clock_.sleepUntilNs(next_pace_ns_);
    // Late by more than a period (this thread is not a real-time one): start a new schedule rather than
    // send the missed cycles' SYNCs back to back.
    if (woke - next_pace_ns_ > period_ns) next_pace_ns_ = woke;
  }
}

bool CanRig::anyDriveFailed() const noexcept {
  const cia402::RigStatus st = io_->status();
  for (std::size_t i = 0; i < st.drive_count; ++i)
    if (st.drives[i].phase == canopen::BringUpPhase::Failed) return true;
  return false;
}

bool CanRig::anyDriveEnabled() const noexcept {
  const cia402::RigStatus st = io_->status();
  for (std::size_t i = 0; i < st.drive_count; ++i)
    if (st.drives[i].state == cia402::State::OperationEnabled) return true;
  return false;
}

std::optional<std::string> CanRig::onConfigure() {
  // A rig that has cycled before is brought up afresh: reset communication, reconfigure, fault reset.
  if (io_->cycle() > 0) io_->requestBringUp();
  const double period_s = io_->config().master.cycle_period_s;
  const auto limit = static_cast<std::uint64_t>(std::ceil(options_.bring_up_timeout_s / period_s));
  next_pace_ns_ = pace_clock_.nowNs();
  const std::uint64_t first = io_->cycle();
  bool done = false;
  for (std::uint64_t k = 0; k < limit && !done; ++k) {
    idleCycle();
    // A refused drive is said at once rather than after the timeout.
    done = io_->ready() || anyDriveFailed();
  }
  bring_up_s_ = static_cast<double>(io_->cycle() - first) * period_s;
  std::string failure;
  if (!io_->ready()) {
    const cia402::RigStatus st = io_->status();
    char head[128];
    if (anyDriveFailed())
      std::snprintf(head, sizeof head, "the drives did not come up (a drive failed after %.3g s):", bring_up_s_);
    else
      std::snprintf(head, sizeof head, "the drives did not come up within %.3g s:", options_.bring_up_timeout_s);
    failure = description_ + ": " + head;
    if (st.bus_fault_detail != 0) failure += "\n  bus: " + describeIoFault(st.bus_fault_detail);
    for (std::size_t i = 0; i < st.drive_count; ++i) {
      const auto& d = st.drives[i];
      failure += "\n  node " + std::to_string(d.node) + ": " + canopen::bringUpPhaseName(d.phase);
      if (d.reason[0] != '\0') failure += " - " + std::string(d.reason.data());
    }
    failure += "\nbring-up log:\n" + bringUpLog();
  }
  if (failure.empty()) checkEds();
  std::lock_guard lock(failure_mutex_);
  last_failure_ = failure;
  if (!failure.empty()) return failure;
  return std::nullopt;
}

void CanRig::checkEds() {
  eds_report_.clear();
  if (!drive_config_) return;
  const cia402::CanRigIoConfig& c = io_->config();
  for (Joint j : kAllJoints) {
    const DriveFileEntry* e = drive_config_->forJoint(j);
    if (e == nullptr || !e->eds) continue;
    const cia402::DriveNodeConfig& d = c.master.drives[jointIndex(j)];
    canopen::RigDriveAccessParams p;
    p.node = d.node;
    p.master_node = c.master.master_node;
    p.cycle_period_s = c.master.cycle_period_s;
    p.drive_heartbeat_ms = c.master.drive_heartbeat_ms;
    p.drive_consumer_timeout_ms = c.master.drive_consumer_timeout_ms;
    p.error_behaviour = c.master.error_behaviour;
    p.abort_connection_option = d.abort_connection_option;
    p.rpdo_timeout_ms = d.rpdo_timeout_ms;
    p.prefer_cyclic_sync_torque = d.prefer_cyclic_sync_torque;
    p.max_proximal_torque_Nm = d.max_proximal_torque_Nm;
    p.gear_ratio = d.gear_ratio;
    p.command_rpdo = d.command_rpdo;
    p.feedback_tpdo = d.feedback_tpdo;
    p.joint_tpdo = d.joint_tpdo;
    const std::vector<std::string> diffs = canopen::checkDriveAgainstEds(
        *e->eds, canopen::identityFacts(io_->drive(j).identity()), p,
        std::span<const canopen::ExtraSdoWrite>(d.extra_writes.writes.data(), d.extra_writes.count));
    const std::string who = "node " + std::to_string(d.node) + " (" + std::string(jointName(j)) + "), EDS " +
                            e->eds_path.filename().string();
    if (diffs.empty()) eds_report_.push_back(who + ": the drive matches its EDS");
    for (const std::string& why : diffs) eds_report_.push_back(who + ": " + why);
  }
}

std::optional<std::string> CanRig::onActivate() {
  if (io_->ready()) return std::nullopt;
  std::string why = description_ + ": the drives are no longer ready: " + io_->notReadyReason();
  std::lock_guard lock(failure_mutex_);
  last_failure_ = why;
  return why;
}

std::optional<std::string> CanRig::onDeactivate() {
  const double period_s = io_->config().master.cycle_period_s;
  const auto limit = static_cast<std::uint64_t>(std::ceil(options_.power_down_timeout_s / period_s));
  next_pace_ns_ = pace_clock_.nowNs();
  // At least one cycle, so the drives see "no power" even when the status has not caught up yet.
  std::uint64_t k = 0;
  do idleCycle();
  while (++k < limit && anyDriveEnabled());
  if (anyDriveEnabled()) return description_ + ": a drive stayed in operation enabled after power was withdrawn";
  return std::nullopt;
}

std::string CanRig::notReadyReason() const {
  std::string why = io_->notReadyReason();
  std::lock_guard lock(failure_mutex_);
  if (!last_failure_.empty() && lifecycleState() != RigLifecycle::Active) {
    if (!why.empty()) why += "; ";
    // The first line of the failure: the full log is in the bring-up report.
    why += last_failure_.substr(0, last_failure_.find("\nbring-up log:"));
  }
  return why;
}

std::string CanRig::bringUpLog() const {
  std::string log;
  const canopen::CanopenMaster& m = io_->master();
  for (std::size_t i = 0; i < m.driveCount(); ++i) log += canopen::formatBringUpLog(m.drive(i));
  return log;
}

std::string CanRig::identityText() const {
  std::string text;
  const cia402::RigStatus st = io_->status();
  for (std::size_t i = 0; i < st.drive_count; ++i) {
    const auto& id = st.drives[i].identity;
    char buf[160];
    std::snprintf(buf, sizeof buf, "%snode %u: vendor 0x%08X product 0x%08X revision 0x%08X serial %u", i ? "; " : "",
                  st.drives[i].node, id.vendor, id.product, id.revision, id.serial);
    text += buf;
  }
  return text;
}

}  // namespace rrf::hw
