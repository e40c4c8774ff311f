#include "engine_trial.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <thread>

#include "canopen/bring_up_log.hpp"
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

EngineTrialOutcome runEngineTrial(const EngineTrialSpec& spec, TrialStore* store) {
  EngineConfig c = engineConfigFor(spec.trial);

  hw::RigSpec rig_spec;
  rig_spec.kind = spec.rig;
  rig_spec.iface = spec.iface;
  rig_spec.twin = twinFor(spec.trial);
  rig_spec.seed = spec.trial.seed;
  rig_spec.rate_hz = c.rate_hz;
  rig_spec.can_log_path = spec.can_log;
  rig_spec.timeouts = spec.master_timeouts;
  hw::BuiltRig rig = hw::makeRig(rig_spec);
  c.supervisor.max_stall_s = rig.max_stall_s;
  hw::cia402::CanRigIo* const can = rig.can;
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
  if (recorder) hub.addSink(&*recorder);
  if (realtime) engine.startThread();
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
  // A CAN rig first brings its drives up (NMT, SDO configuration, PDO mapping) while the engine idles.
  if (can != nullptr) {
    const auto limit = static_cast<std::uint64_t>(std::ceil(spec.bring_up_timeout_s * c.rate_hz));
    std::uint64_t waited = 0;
    const auto anyFailed = [&] {
      const hw::cia402::RigStatus st = can->status();
      for (std::size_t i = 0; i < st.drive_count; ++i)
        if (st.drives[i].phase == hw::canopen::BringUpPhase::Failed) return true;
      return false;
    };
    while (!can->ready() && waited < limit && !anyFailed()) {  // a refused drive is said at once
      advance(10);
      waited += 10;
      pump();
    }
    out.bring_up_s = static_cast<double>(waited) / c.rate_hz;
    // The status snapshot (a seqlock: acquire) orders the log's writes before these reads; the log is
    // written only while a drive is being brought up, and every drive is now either up or failed.
    const hw::cia402::RigStatus after_bring_up = can->status();
    for (std::size_t i = 0; i < after_bring_up.drive_count; ++i)
      out.bring_up_log += hw::canopen::formatBringUpLog(can->master().drive(i));
    if (!can->ready()) {
      const hw::cia402::RigStatus st = can->status();
      std::string why =
          rig.description + ": the drives did not come up within " + std::to_string(spec.bring_up_timeout_s) + " s:";
      for (std::size_t i = 0; i < st.drive_count; ++i) {
        const auto& d = st.drives[i];
        why += "\n  node " + std::to_string(d.node) + ": " + hw::canopen::bringUpPhaseName(d.phase);
        if (d.reason[0] != '\0') why += " - " + std::string(d.reason.data());
      }
      why += "\nbring-up log:\n" + out.bring_up_log;
      throw hw::RigSetupError(why);
    }
    std::string identity;
    const hw::cia402::RigStatus st = can->status();
    for (std::size_t i = 0; i < st.drive_count; ++i) {
      const auto& id = st.drives[i].identity;
      char buf[160];
      std::snprintf(buf, sizeof buf, "%snode %u: vendor 0x%08X product 0x%08X revision 0x%08X serial %u", i ? "; " : "",
                    st.drives[i].node, id.vendor, id.product, id.revision, id.serial);
      identity += buf;
    }
    ctx.drive_identity = rig.description + " - " + identity;
    if (spec.rig == hw::RigKind::SocketCan) ctx.twin.reset();  // the plant is not (known to be) the twin
  }
  if (recorder) out.id = recorder->begin(buildTrialMeta(engine.acceptedConfig(), ctx));

  TrialSequenceHooks hooks;
  hooks.advance = advance;
  hooks.pump = pump;
  hooks.realtime = realtime;
  // The workspace failed: stop the trial (the recorder says why, below).
  hooks.should_stop = [&] { return recorder && recorder->stopRequested(); };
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
