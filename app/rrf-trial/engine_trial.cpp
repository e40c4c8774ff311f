#include "engine_trial.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <thread>

#include "engine/engine.hpp"
#include "engine/sample_hub.hpp"
#include "trial/trial_sequence.hpp"

namespace rrf::cli {

namespace {

class CountSink final : public SampleSink {
 public:
  void onSamples(const EngineSample*, std::size_t n) override { samples += n; }
  void onEvents(const EngineEvent*, std::size_t n) override { events += n; }
  std::uint64_t samples = 0;
  std::uint64_t events = 0;
};

}  // namespace

EngineTrialOutcome runEngineTrial(const EngineTrialSpec& spec, TrialStore* store, RecordingFilter* filter) {
  EngineConfig c = engineConfigFor(spec.trial);

  hw::RigSpec rig_spec;
  rig_spec.kind = spec.rig;
  rig_spec.iface = spec.iface;
  rig_spec.twin = twinFor(spec.trial);
  rig_spec.seed = spec.trial.seed;
  rig_spec.rate_hz = c.rate_hz;
  rig_spec.can_log_path = spec.can_log;
  rig_spec.timeouts = spec.master_timeouts;
  rig_spec.bring_up_timeout_s = spec.bring_up_timeout_s;
  rig_spec.drive_config_path = spec.drive_config;
  hw::BuiltRig rig = hw::makeRig(rig_spec);
  c.supervisor.max_stall_s = rig.max_stall_s;
  hw::TrafficTap* const tap = rig.tap;
  // Drives in other processes (or real ones) answer in real time: the engine must run in real time
  // then. The twin and the virtual bus run in simulated time, as fast as the machine allows.
  const bool realtime = spec.rig == hw::RigKind::SocketCan;
  std::unique_ptr<CycleClock> clock;
  if (realtime)
    clock = std::make_unique<RealTimeClock>();
  else
    clock = std::make_unique<SimulatedClock>();
  Engine engine(c, std::move(rig.io), std::move(clock));
  SampleHub hub(engine);
  TrialMetricsSink metrics = metricsSinkFor(spec.trial);
  CountSink counts;
  std::optional<TrialRecorder> recorder;
  if (store) recorder.emplace(*store);
  hub.addSink(&metrics);
  hub.addSink(&counts);
  if (recorder && filter == nullptr) hub.addSink(&*recorder);
  // Advances the engine by n cycles: runs them (simulated time) or waits for them (real time).
  const auto advance = [&](std::uint64_t n) {
    if (!realtime) {
      engine.runCycles(n);
      return;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(static_cast<double>(n) / c.rate_hz));
  };
  struct ThreadStopper {
    Engine& e;
    bool on;
    ~ThreadStopper() {
      if (on) e.stopThread();
    }
  } thread_stopper{engine, realtime};

  TrialContext ctx = spec.context;
  ctx.controller = std::string(controllerName(spec.trial.controller));
  ctx.twin = spec.trial.twin;
  ctx.seed = spec.trial.seed;
  ctx.steady_start_s = spec.trial.steady_start_s;
  EngineTrialOutcome out;
  out.rig_description = rig.description;

  const auto pump = [&] {
    hub.pump();
    if (recorder) recorder->waitForRoom();  // simulated time: never outrun the writer
  };
  // The bring-up is the rig's configure() (a CAN rig: NMT, SDO configuration, PDO mapping, until the
  // drives send process data), before the engine cycles; a rig that does not come up is a setup error.
  const auto bring_up = engine.bringUpRig();
  if (hw::CanRig* const can_rig = rig.can_rig) {
    out.bring_up_s = can_rig->bringUpS();
    out.bring_up_log = can_rig->bringUpLog();
    out.eds_report = can_rig->edsReport();
    if (bring_up) throw hw::RigSetupError(*bring_up);
    ctx.drive_identity = rig.description + " - " + can_rig->identityText();
    if (spec.rig == hw::RigKind::SocketCan) ctx.twin.reset();  // the plant is not (known to be) the twin
  } else if (bring_up) {
    throw hw::RigSetupError(rig.description + ": " + *bring_up);
  }
  // Drives in real time must see the master's cycles at once after their bring-up (their RPDO deadline).
  if (realtime) engine.startThread();
  if (recorder) out.id = recorder->begin(buildTrialMeta(engine.acceptedConfig(), ctx));
  SampleSink* filtered = filter ? &filter->attach(recorder ? &*recorder : nullptr, out.id) : nullptr;
  if (filtered) hub.addSink(filtered);

  TrialSequenceHooks hooks;
  hooks.advance = advance;
  hooks.pump = pump;
  hooks.realtime = realtime;
  // The workspace failed: stop the trial (the recorder says why, below).
  hooks.should_stop = [&] { return (recorder && recorder->stopRequested()) || (filter && filter->shouldStop()); };
  TrialSequenceResult seq;
  try {
    seq = runTrialSequence(engine, static_cast<std::uint64_t>(std::llround(spec.trial.duration_s * c.rate_hz)), hooks);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(rig.description + ": " + e.what());
  }
  if (realtime) {
    engine.stopThread();
    thread_stopper.on = false;
  }
  pump();
  if (filter) {
    hub.removeSink(filtered);
    filter->finish();
  }
  if (recorder) {
    out.recorder = recorder->finish();
    hub.removeSink(&*recorder);
  }
  if (tap != nullptr)
    if (const auto log = tap->stopLog()) {
      out.can_frames_logged = log->written;
      out.can_frames_dropped = log->dropped;
      if (!log->write_error.empty()) throw std::runtime_error("CAN traffic log " + log->path + ": " + log->write_error);
    }
  out.result.trip = seq.trip;
  out.result.metrics = metrics.metrics();
  out.result.cycles = metrics.runningSamples();
  for (Joint j : kAllJoints)
    if (spec.trial.joints[jointIndex(j)])
      out.result.joints.push_back(jointResultOf(j, out.result.metrics, metrics, seq.trip));
  out.samples = counts.samples;
  out.events = counts.events;
  return out;
}

}  // namespace rrf::cli
