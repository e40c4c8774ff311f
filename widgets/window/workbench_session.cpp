#include "window/workbench_session.hpp"

#include "control/paper_presets.hpp"
#include "reference/sine_reference.hpp"
#include "reference/torque_reference.hpp"
#include "trial/sim_trial.hpp"

namespace rrf::gui {

WorkbenchSession::WorkbenchSession(const SessionOptions& o) : options_(o) {
  EngineConfig c;
  c.rate_hz = o.rate_hz;
  // The paper's experiment by default: its sine on the ankle, Table 2 PID. The MTP is enabled with a
  // gentler sine so both joints show; the torque reference is a synthetic constant plantarflexion
  // moment of 3 N m (torque mode on the twin's ground load) until a profile with contact phases brings
  // its own.
  c.axes[0].enabled = true;
  c.axes[0].reference = std::make_shared<SineReference>(paperSine());
  c.axes[1].enabled = true;
  c.axes[1].reference = std::make_shared<SineReference>(defaultMtpSine());
  for (auto& a : c.axes) {
    a.torque_reference = std::make_shared<ConstantTorque>(-3.0);
    a.pid = withFiltersForRate(a.pid, c.rate_hz);
    a.adaptive = withFiltersForRate(a.adaptive, c.rate_hz);
  }
  // The friction compensation (off until the operator switches it on) models the calibrated twin's CCM.
  for (Joint j : kAllJoints) {
    FrictionCompensation& f = c.axes[jointIndex(j)].friction;
    f.model = frictionModelFromTwin(RigTwinParams{}.axis(j));
    f = withFiltersForRate(f, c.rate_hz);
  }
  std::unique_ptr<CycleClock> clock;
  if (o.realtime_thread)
    clock = std::make_unique<RealTimeClock>();
  else
    clock = std::make_unique<SimulatedClock>();
  hw::BuiltRig built = hw::makeRig(rigSpecFor(o.rig, o.iface, o.can_log));
  adopt(built);
  c.supervisor.max_stall_s = built.max_stall_s;
  engine_ = std::make_unique<Engine>(c, std::move(built.io), std::move(clock));
  hub_ = std::make_unique<SampleHub>(*engine_);  // samples and events
  data_ = std::make_unique<PlotDataModel>(o.rate_hz);
  events_ = std::make_unique<EventCollector>();
  hub_->addSink(data_.get());
  hub_->addSink(events_.get());
  // The bring-up (a CAN rig's drives: NMT, SDO configuration, PDO mapping) before the loop runs; a rig
  // that does not come up is kept, not active: the window says why and the operator may retry.
  if (auto why = engine_->bringUpRig()) bring_up_failure_ = *why;
  if (o.realtime_thread) engine_->startThread();
}

hw::RigSpec WorkbenchSession::rigSpecFor(hw::RigKind kind, const std::string& iface, const std::string& can_log) const {
  hw::RigSpec rig;
  rig.kind = kind;
  rig.iface = iface;
  rig.twin = options_.twin;
  rig.seed = options_.seed;
  rig.rate_hz = options_.rate_hz;
  rig.can_log_path = can_log;
  rig.virtual_rig = options_.virtual_rig;
  if (kind != hw::RigKind::Twin) rig.drive_config_path = options_.drive_config;
  return rig;
}

void WorkbenchSession::adopt(const hw::BuiltRig& built) {
  can_ = built.can;
  can_rig_ = built.can_rig;
  virtual_rig_ = built.virtual_rig;
  tap_ = built.tap;
  rig_description_ = built.description;
}

std::vector<std::string> WorkbenchSession::edsReport() const {
  return can_rig_ != nullptr ? can_rig_->edsReport() : std::vector<std::string>{};
}

std::optional<std::string> WorkbenchSession::bringUpRig() {
  auto why = engine_->bringUpRig();
  bring_up_failure_ = why.value_or(std::string());
  return why;
}

std::optional<std::string> WorkbenchSession::switchRig(hw::RigKind kind, const std::string& iface) {
  hw::BuiltRig built;
  try {
    built = hw::makeRig(rigSpecFor(kind, iface, {}));
  } catch (const hw::RigSetupError& e) {
    return std::string(e.what());
  }
  const RigIo* const incoming = built.io.get();
  auto why = engine_->replaceRig(std::move(built.io), built.max_stall_s);
  if (&engine_->io() != incoming) return why;  // refused: the engine keeps the rig it had
  adopt(built);
  options_.rig = kind;
  options_.iface = iface;
  options_.can_log.clear();
  bring_up_failure_ = why.value_or(std::string());
  return why;
}

WorkbenchSession::~WorkbenchSession() {
  engine_->stopThread();
  hub_->removeSink(events_.get());
  hub_->removeSink(data_.get());
}

}  // namespace rrf::gui
