#pragma once
// What one workbench window runs: the engine on its real-time thread over a rig (the digital twin by
// default), the hub that serves its samples and events (it is the engine's only reader of both
// queues), the plot data model all plots read, and the event log's sink. The trial recorder attaches
// to the same hub, so it and the GUI see every sample and every event.
#include <QString>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/units.hpp"
#include "engine/engine.hpp"
#include "engine/sample_hub.hpp"
#include "plot/plot_data_model.hpp"
#include "reference/sine_reference.hpp"
#include "rig/rig_factory.hpp"
#include "twin/twin_params.hpp"

namespace rrf::gui {

struct SessionOptions {
  double rate_hz = 1000.0;
  std::uint64_t seed = 1;
  RigTwinParams twin;
  bool realtime_thread = true;  // false: simulated clock, stepped by the caller (tests)
  // The rig (hw/rig/rig_factory.hpp): the in-process twin by default here (tests); rrf-workbench
  // defaults to the twin over a virtual CAN bus. A rig that cannot be built throws hw::RigSetupError.
  hw::RigKind rig = hw::RigKind::Twin;
  std::string iface = "can0";
  std::string can_log;                  // candump -L traffic log of a CAN rig, from the start
  std::string drive_config;             // the per-drive configuration file of CAN rigs (hw::RigSpec::drive_config_path)
  hw::VirtualRigOptions virtual_rig{};  // the virtual CAN rig's variants (tests: no drives, slow drives)
};

// The engine's events as the hub delivers them, kept until the event log takes them (GUI thread).
class EventCollector final : public SampleSink {
 public:
  void onSamples(const EngineSample*, std::size_t) override {}
  void onEvents(const EngineEvent* events, std::size_t count) override {
    events_.insert(events_.end(), events, events + count);
  }
  // The events since the last call, in the engine's order.
  std::vector<EngineEvent> take() { return std::exchange(events_, {}); }

 private:
  std::vector<EngineEvent> events_;
};

class WorkbenchSession {
 public:
  explicit WorkbenchSession(const SessionOptions& o = {});
  ~WorkbenchSession();

  Engine& engine() { return *engine_; }
  SampleHub& hub() { return *hub_; }
  PlotDataModel& data() { return *data_; }
  EventCollector& events() { return *events_; }
  const SessionOptions& options() const noexcept { return options_; }
  // The CAN rig inside the engine, when the rig is one (null on the in-process twin).
  hw::cia402::CanRigIo* canRig() noexcept { return can_; }
  const std::string& rigDescription() const noexcept { return rig_description_; }
  // The simulated drives and their hub, on the twin over virtual CAN (fault injection in tests).
  hw::simdrive::VirtualCanRig* virtualCanRig() noexcept { return virtual_rig_; }
  // The CAN rig's traffic tap (start/stop a candump -L recording); null on the in-process twin.
  hw::TrafficTap* trafficTap() noexcept { return tap_; }
  // The MTP's reference the session starts with (the ankle starts with the paper's sine).
  static SineParams defaultMtpSine() { return SineParams{degToRad(15.0), 1.157, degToRad(10.0)}; }
  // Why the latest bring-up of the rig failed (empty when it came up): the session keeps a rig that did
  // not come up, not active, so the window can say why and the operator can try again.
  const std::string& bringUpFailure() const noexcept { return bring_up_failure_; }
  // After a bring-up, each configured drive against its EDS (hw::CanRig::edsReport); empty without.
  std::vector<std::string> edsReport() const;
  // Brings the rig up again (Engine::bringUpRig: deactivate, configure, activate), blocking for the
  // bring-up. Only while idle or faulted. Returns why it failed or was refused.
  std::optional<std::string> bringUpRig();
  // Runs on another rig from now on, without a restart (Engine::replaceRig); the plots, the recorder and
  // the panels stay. Only while idle or faulted. Returns why it failed: when the rig could not be built
  // or the engine refused it, the old rig stays; when it was built but did not come up, it is the
  // session's rig now, not active (bringUpFailure()).
  std::optional<std::string> switchRig(hw::RigKind kind, const std::string& iface);
  // Moves what the engine published into the plots, the event log and the recorder (GUI thread, from
  // the window's timer).
  std::size_t pump() { return hub_->pump(); }

 private:
  hw::RigSpec rigSpecFor(hw::RigKind kind, const std::string& iface, const std::string& can_log) const;
  void adopt(const hw::BuiltRig& built);

  SessionOptions options_;
  hw::cia402::CanRigIo* can_ = nullptr;  // owned by the engine
  hw::CanRig* can_rig_ = nullptr;        // the rig of can_, owned by the engine
  std::string rig_description_;
  std::string bring_up_failure_;
  hw::simdrive::VirtualCanRig* virtual_rig_ = nullptr;  // owned by the engine's rig
  hw::TrafficTap* tap_ = nullptr;                       // owned by the engine's rig
  std::unique_ptr<Engine> engine_;
  std::unique_ptr<SampleHub> hub_;
  std::unique_ptr<PlotDataModel> data_;
  std::unique_ptr<EventCollector> events_;
};

}  // namespace rrf::gui
