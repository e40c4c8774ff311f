// rrf-bench-core: cost of one controller step, one twin control period, and a whole 30 s trial.
// Targets: controller steps < 1 us; a 30 s trial at 1 kHz >= 500x real time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "control/adaptive_controller.hpp"
#include "control/paper_presets.hpp"
#include "control/pid_controller.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"
#include "twin/axis_twin.hpp"

namespace rrf {
namespace {

ControlInput inputAt(int i) {
  static const SineReference ref(paperSine());
  ControlInput in;
  const double t = i * 1e-3;
  in.ref = ref.at(t);
  in.joint_angle_rad = in.ref.angle_rad + 0.01 * std::sin(50.0 * t);
  in.proximal_angle_rad = 3.0 * in.joint_angle_rad;
  in.dt_s = 1e-3;
  return in;
}

void BM_PidStep(benchmark::State& state) {
  PidController c(pidFromPaper());
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(inputAt(i++ & 1023)));
  }
}
BENCHMARK(BM_PidStep);

void BM_AdaptiveStep(benchmark::State& state) {
  AdaptiveController c(adaptiveFromPaper());
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(c.step(inputAt(i++ & 1023)));
  }
}
BENCHMARK(BM_AdaptiveStep);

// One 1 ms control period of one axis: sensor read + 4 RK4 substeps + drift.
void BM_TwinAxisControlPeriod(benchmark::State& state) {
  AxisTwin twin(defaultAnkleTwin(), 1);
  int i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(twin.read());
    twin.advance(AxisCommand{0.5 * std::sin(0.01 * i++), 300.0, 0.0}, 1e-3);
  }
}
BENCHMARK(BM_TwinAxisControlPeriod);

// A whole paper trial through the engine (runSimTrial: Engine::cycle on the simulated clock, the hub,
// the metrics sink): 30 s at 1 kHz. The counter x_real_time is simulated seconds per wall-clock second.
void BM_Trial30s(benchmark::State& state) {
  SimTrialConfig cfg;
  cfg.controller = state.range(0) == 0 ? ControllerKind::Pid : ControllerKind::Adaptive;
  cfg.joints[0] = JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(), adaptiveFromPaper()};
  cfg.duration_s = 30.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(runSimTrial(cfg));
  }
  state.counters["x_real_time"] =
      benchmark::Counter(30.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.SetLabel(cfg.controller == ControllerKind::Pid ? "pid, ankle" : "adaptive, ankle");
}
BENCHMARK(BM_Trial30s)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// Both joints, as a gait profile trial would run.
void BM_Trial30sTwoAxes(benchmark::State& state) {
  SimTrialConfig cfg;
  cfg.controller = ControllerKind::Adaptive;
  for (Joint j : kAllJoints)
    cfg.joints[jointIndex(j)] =
        JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(), adaptiveFromPaper()};
  cfg.duration_s = 30.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(runSimTrial(cfg));
  }
  state.counters["x_real_time"] =
      benchmark::Counter(30.0 * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Trial30sTwoAxes)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rrf
