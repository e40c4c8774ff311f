// rrf-bench-loop: how much the engine adds to a bare absolute-deadline loop's wake-up latency, and how
// long its cycle computes (2 axes, robust adaptive law, digital twin). Both loops run on their own
// thread with SCHED_FIFO where the process may have it, at the same rate, one after the other.
// Prints figures (text or --format json); asserts nothing: on a shared VM the tail is noise, so the
// ratio to the bare loop is the figure to read.
//
// --gui-load (built with the widgets layer): the engine on the workbench's session and rig, alone and
// then beside the workbench's live plots, in one run (gui_load.hpp).
#include <charconv>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "common/version.hpp"
#include "control/paper_presets.hpp"
#include "engine/cycle_clock.hpp"
#include "engine/cycle_stats.hpp"
#include "engine/engine.hpp"
#include "engine/twin_rig_io.hpp"
#include "reference/sine_reference.hpp"

#ifdef RRF_BENCH_GUI_LOAD
#include "gui_load.hpp"
#endif

namespace {

using rrf::LatencyPercentiles;

struct Options {
  double rate_hz = 1000.0;
  double seconds = 5.0;
  bool json = false;
  bool gui_load = false;
  bool seconds_given = false;
  std::string rig = "virtual";
  bool trial = false;
  bool show_plots = true;
  bool grab = false;
#ifdef RRF_BENCH_GUI_LOAD
  rrf::bench::ThreadKnobs knobs;
#endif
};

bool parse(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto number = [&](double& out, double lo, double hi) {
      if (i + 1 >= argc) return false;
      const std::string v = argv[++i];
      const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), out);
      return ec == std::errc() && p == v.data() + v.size() && out >= lo && out <= hi;
    };
    if (a == "--rate") {
      if (!number(o.rate_hz, 100.0, 5000.0)) return false;
    } else if (a == "--seconds") {
      if (!number(o.seconds, 0.5, 600.0)) return false;
      o.seconds_given = true;
    } else if (a == "--gui-load") {
      o.gui_load = true;
    } else if (a == "--rig" && i + 1 < argc) {
      o.rig = argv[++i];
    } else if (a == "--trial") {
      o.trial = true;
    } else if (a == "--hidden-plots") {
      o.show_plots = false;
    } else if (a == "--grab") {
      o.grab = true;
#ifdef RRF_BENCH_GUI_LOAD
    } else if (a == "--engine-cpu" || a == "--gui-cpu" || a == "--engine-nice" || a == "--gui-nice" ||
               a == "--engine-slice-us") {
      double v = 0.0;
      const bool nice = a.find("nice") != std::string::npos;
      if (!number(v, nice ? -20.0 : 0.0, a == "--engine-slice-us" ? 100000.0 : nice ? 19.0 : 1023.0)) return false;
      const int n = static_cast<int>(v);
      if (a == "--engine-cpu") o.knobs.engine_cpu = n;
      if (a == "--gui-cpu") o.knobs.gui_cpu = n;
      if (a == "--engine-nice") o.knobs.engine_nice = n;
      if (a == "--gui-nice") o.knobs.gui_nice = n;
      if (a == "--engine-slice-us") o.knobs.engine_slice_us = n;
#endif
    } else if (a == "--format" && i + 1 < argc) {
      const std::string f = argv[++i];
      if (f != "json" && f != "text") return false;
      o.json = f == "json";
    } else {
      return false;
    }
  }
  return true;
}

// The bare loop: sleep to each absolute deadline, record how late the wake-up was, nothing else.
std::vector<std::int64_t> bareLoop(double rate_hz, std::size_t cycles, rrf::RealtimeSetupReport& report) {
  std::vector<std::int64_t> latency;
  latency.reserve(cycles);
  std::thread t([&] {
    report = rrf::tryEnableRealtime(80, false);
    rrf::RealTimeClock clock;
    const auto period = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
    std::int64_t next = clock.nowNs() + period;
    for (std::size_t i = 0; i < cycles; ++i) {
      latency.push_back(clock.sleepUntilNs(next) - next);
      next += period;
      const std::int64_t now = clock.nowNs();
      if (now > next) next += ((now - next) / period + 1) * period;  // no catch-up burst, as the engine
    }
  });
  t.join();
  return latency;
}

struct EngineRun {
  std::vector<std::int64_t> latency;
  rrf::CycleStatsSnapshot stats;
  std::uint64_t dropped = 0;
};

EngineRun engineLoop(double rate_hz, std::size_t cycles) {
  rrf::EngineConfig c;
  c.rate_hz = rate_hz;
  c.lock_memory = false;
  c.supervisor.max_stall_s = 0.0;  // measure, do not trip, on a noisy VM
  for (rrf::Joint j : rrf::kAllJoints) {
    auto& a = c.axes[rrf::jointIndex(j)];
    a.enabled = true;
    a.law = rrf::PositionLaw::Adaptive;
    a.reference = std::make_shared<rrf::SineReference>(
        j == rrf::Joint::Ankle ? rrf::paperSine() : rrf::SineParams{rrf::degToRad(15.0), 1.157, rrf::degToRad(10.0)});
  }
  auto io = std::make_unique<rrf::TwinRigIo>(rrf::RigTwinParams{}, 1, 1.0 / rate_hz);
  rrf::Engine e(c, std::move(io), std::make_unique<rrf::RealTimeClock>());
  if (auto why = e.bringUpRig()) throw std::runtime_error(*why);
  (void)e.arm();
  e.startThread();
  while (e.status().state != rrf::EngineState::Armed) std::this_thread::sleep_for(std::chrono::microseconds(200));
  (void)e.start();
  EngineRun run;
  run.latency.reserve(cycles + 1024);
  rrf::EngineSample s;
  while (run.latency.size() < cycles) {
    while (e.samples().tryPop(s))
      if (s.state == rrf::EngineState::Running) run.latency.push_back(s.wake_latency_ns);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  e.stopThread();
  run.latency.resize(cycles);
  run.stats = e.cycleStats();
  run.dropped = e.status().samples_dropped;
  return run;
}

double us(std::int64_t ns) { return static_cast<double>(ns) / 1000.0; }

nlohmann::json toJson(const LatencyPercentiles& p) {
  return {{"p50_us", us(p.p50_ns)}, {"p99_us", us(p.p99_ns)}, {"p999_us", us(p.p99_9_ns)}, {"max_us", us(p.max_ns)}};
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (!parse(argc, argv, o)) {
    std::cerr << "usage: rrf-bench-loop [--rate HZ (100-5000)] [--seconds S (0.5-600)] [--format text|json]\n"
                 "       rrf-bench-loop --gui-load [--rig virtual|twin] [--trial] [--seconds S per half (default 10)]\n"
                 "                      [--rate HZ] [--hidden-plots] [--grab] [--format text|json]\n"
                 "                      [--engine-cpu N] [--gui-cpu N] [--engine-nice N] [--gui-nice N]\n"
                 "                      [--engine-slice-us US]\n";
    return 2;
  }
  if (o.gui_load) {
#ifdef RRF_BENCH_GUI_LOAD
    rrf::bench::GuiLoadOptions g;
    g.rate_hz = o.rate_hz;
    g.seconds = o.seconds_given ? o.seconds : 10.0;
    g.rig = o.rig;
    g.trial = o.trial;
    g.json = o.json;
    g.show_plots = o.show_plots;
    g.grab = o.grab;
    g.knobs = o.knobs;
    int qt_argc = 1;  // Qt sees only the program name: the options above are ours
    return rrf::bench::runGuiLoad(g, qt_argc, argv);
#else
    std::cerr << "rrf-bench-loop: --gui-load needs the widgets layer (Qt 5 and Qwt), which this build lacks\n";
    return 2;
#endif
  }
  const auto cycles = static_cast<std::size_t>(o.rate_hz * o.seconds);
  rrf::RealtimeSetupReport rt;
  const LatencyPercentiles bare = rrf::percentilesOf(bareLoop(o.rate_hz, cycles, rt));
  const EngineRun er = engineLoop(o.rate_hz, cycles);
  const LatencyPercentiles eng = rrf::percentilesOf(er.latency);

  nlohmann::json j;
  j["software"] = std::string("RRF Workbench ") + rrf::kVersion;
  j["rate_hz"] = o.rate_hz;
  j["cycles"] = cycles;
  j["bare"] = toJson(bare);
  j["engine"] = toJson(eng);
  j["compute_us"] = {
      {"p50", us(er.stats.compute.p50_ns)}, {"p99", us(er.stats.compute.p99_ns)}, {"max", us(er.stats.compute.max_ns)}};
  j["engine_added_p99_us"] = us(eng.p99_ns - bare.p99_ns);
  j["p99_ratio"] = bare.p99_ns > 0 ? static_cast<double>(eng.p99_ns) / static_cast<double>(bare.p99_ns) : 0.0;
  j["engine_overruns"] = er.stats.overruns;
  j["samples_dropped"] = er.dropped;
  j["realtime"] = {{"fifo", rt.fifo_ok}, {"warning", rt.warning}};
  if (o.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::cout << "rrf-bench-loop: " << cycles << " cycles at " << o.rate_hz << " Hz, SCHED_FIFO "
            << (rt.fifo_ok ? "on" : "off") << "\n";
  if (!rt.warning.empty()) std::cout << "  warning: " << rt.warning << "\n";
  auto row = [](const char* name, const LatencyPercentiles& p) {
    std::cout << "  " << name << " wake-up latency (us): p50 " << us(p.p50_ns) << "  p99 " << us(p.p99_ns) << "  p99.9 "
              << us(p.p99_9_ns) << "  max " << us(p.max_ns) << "\n";
  };
  row("bare  ", bare);
  row("engine", eng);
  std::cout << "  engine adds " << j["engine_added_p99_us"].get<double>() << " us to p99 (target <= 10)\n";
  std::cout << "  engine compute (us): p50 " << us(er.stats.compute.p50_ns) << "  p99 " << us(er.stats.compute.p99_ns)
            << " (target < 20)  overruns " << er.stats.overruns << "  dropped " << er.dropped << "\n";
  return 0;
}
