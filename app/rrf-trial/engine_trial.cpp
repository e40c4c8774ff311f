#include "engine_trial.hpp"

#include <cmath>
#include <stdexcept>

#include "control/paper_presets.hpp"
#include "engine/engine.hpp"
#include "engine/sample_hub.hpp"
#include "engine/twin_rig_io.hpp"

namespace rrf::cli {

namespace {

// Keeps every sample for the figures printed at the end (the recorder writes the same ones).
class KeepSink final : public SampleSink {
 public:
  void onSamples(const EngineSample* s, std::size_t n) override { samples.insert(samples.end(), s, s + n); }
  void onEvents(const EngineEvent*, std::size_t n) override { events += n; }
  std::vector<EngineSample> samples;
  std::uint64_t events = 0;
};

constexpr std::uint64_t kChunkCycles = 1000;

}  // namespace

EngineTrialOutcome runEngineTrial(const EngineTrialSpec& spec, TrialStore& store) {
  EngineConfig c;
  c.rate_hz = spec.rate_hz;
  c.mode = ControlMode::Position;
  c.ramp_in_s = 0.0;      // the references carry rrf-trial's own ramp (RampIn), as in the batch path
  c.lock_memory = false;  // simulated time: nothing to protect from paging
  RigTwinParams twin = spec.twin;
  for (Joint j : kAllJoints) {
    const auto& r = spec.references[jointIndex(j)];
    if (!r) continue;
    AxisConfig& a = c.axes[jointIndex(j)];
    a.enabled = true;
    a.law = spec.controller == ControllerKind::Pid ? PositionLaw::Pid : PositionLaw::Adaptive;
    a.pid = pidFromPaper();
    a.adaptive = adaptiveFromPaper();
    a.adaptive.boundary_layer_rad_s = spec.boundary_layer_rad_s;
    a.reference = r;
    // The joint stands where the reference starts (the operator homes it there), as in the batch path.
    twin.axis(j).initial_angle_rad = r->at(0.0).angle_rad;
  }
  if (auto why = validate(c)) throw std::invalid_argument(*why);

  Engine engine(c, std::make_unique<TwinRigIo>(twin, spec.seed, 1.0 / c.rate_hz), std::make_unique<SimulatedClock>());
  SampleHub hub(engine);
  KeepSink keep;
  TrialRecorder recorder(store);
  hub.addSink(&keep);
  hub.addSink(&recorder);

  TrialContext ctx = spec.context;
  ctx.controller = std::string(controllerName(spec.controller));
  ctx.twin = spec.twin;
  ctx.seed = spec.seed;
  ctx.steady_start_s = spec.steady_start_s;
  EngineTrialOutcome out;
  out.id = recorder.begin(buildTrialMeta(c, ctx));

  const auto pump = [&] {
    hub.pump();
    recorder.waitForRoom();  // simulated time: never outrun the writer
  };
  const auto abort = [&](const char* why) { throw std::runtime_error(std::string("the engine refused to ") + why); };
  if (engine.arm()) abort("arm");
  engine.runCycles(1);
  if (engine.start()) abort("start");
  const auto running_cycles = static_cast<std::uint64_t>(std::llround(spec.duration_s * spec.rate_hz));
  // The start is applied in the next cycle: that one is the trial's first (t = 0).
  for (std::uint64_t done = 0; done < running_cycles;) {
    const std::uint64_t k = std::min(kChunkCycles, running_cycles - done);
    engine.runCycles(k);
    done += k;
    pump();
    if (recorder.stopRequested()) break;                       // the workspace failed: stop the trial (below)
    if (engine.status().state != EngineState::Running) break;  // tripped
  }
  if (engine.status().state == EngineState::Running) {
    (void)engine.stop();
    engine.runCycles(1);  // the stop is applied at the next cycle boundary
  }
  // Stopping -> idle (or faulted after a trip) within the supervisor's stop timeout.
  const auto settle = static_cast<std::uint64_t>(std::ceil((c.supervisor.stop_timeout_s + 0.5) * spec.rate_hz));
  for (std::uint64_t i = 0; i < settle && engine.status().state == EngineState::Stopping; i += 100)
    engine.runCycles(100);
  pump();
  out.recorder = recorder.finish();
  hub.removeSink(&recorder);
  out.trip = engine.status().last_trip;

  out.metrics = computeTrialMetrics(keep.samples, spec.steady_start_s);
  out.samples = keep.samples.size();
  out.events = keep.events;
  for (Joint j : kAllJoints) {
    const std::size_t ji = jointIndex(j);
    std::uint64_t running = 0, at_upper = 0;
    for (const EngineSample& s : keep.samples) {
      if (s.state != EngineState::Running || !s.axes[ji].enabled) continue;
      ++running;
      out.final_estimates[ji] = s.axes[ji].estimates;
      if (s.axes[ji].estimates.psi >= c.axes[ji].adaptive.upper.psi) ++at_upper;
    }
    out.psi_at_upper_bound_fraction[ji] = running ? static_cast<double>(at_upper) / static_cast<double>(running) : 0.0;
  }
  return out;
}

}  // namespace rrf::cli
