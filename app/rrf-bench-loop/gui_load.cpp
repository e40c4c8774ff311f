#include "gui_load.hpp"

#include <unistd.h>
#include <QApplication>
#include <QColor>
#include <QElapsedTimer>
#include <QPixmap>
#include <QScrollArea>
#include <QSplitter>
#include <QTimer>
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "common/version.hpp"
#include "engine/cycle_stats.hpp"
#include "plot/live_curves.hpp"
#include "plot/live_plot.hpp"
#include "window/workbench_session.hpp"

namespace rrf::bench {
namespace {

using gui::LivePlot;
using gui::PlotChannel;

constexpr int kFrameMs = 30;          // MainWindow's frame timer
constexpr double kSettleS = 2.0;      // before the first half: bring-up, arming, first pages touched
constexpr double kPlotSettleS = 1.0;  // plots shown, before the second half: first layout and paint
constexpr int kLiveTabWidth = 1100;   // the Live tab of the workbench's 1500 x 950 window with its
constexpr int kLiveTabHeight = 850;   // docks (operate 330 px) beside it

// CPU time, in s, of the whole machine (every CPU, busy only) and of this process, from /proc: what
// the rest of the machine used during a half, which the figures depend on (on a shared VM, a
// compiler or a fuzzer on the other core changes them more than the plots do).
double machineBusyS() {
  std::ifstream stat("/proc/stat");
  std::string cpu;
  double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0;
  stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq;
  return (user + nice + system + irq + softirq) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double processCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double threadCpuS() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Every sample's wake-up latency and compute time while a half is being recorded (GUI thread, from the
// hub; preallocated, so recording does not allocate while measuring).
class LatencyRecorder final : public SampleSink {
 public:
  explicit LatencyRecorder(std::size_t expected) {
    latency_ns_.reserve(expected);
    compute_ns_.reserve(expected);
  }
  void onSamples(const EngineSample* samples, std::size_t count) override {
    if (!recording_) return;
    for (std::size_t i = 0; i < count; ++i) {
      latency_ns_.push_back(samples[i].wake_latency_ns);
      compute_ns_.push_back(samples[i].compute_ns);
    }
  }
  void start() {
    latency_ns_.clear();
    compute_ns_.clear();
    recording_ = true;
  }
  void stop() { recording_ = false; }
  const std::vector<std::int64_t>& latency() const noexcept { return latency_ns_; }
  const std::vector<std::int64_t>& compute() const noexcept { return compute_ns_; }

 private:
  bool recording_ = false;
  std::vector<std::int64_t> latency_ns_;
  std::vector<std::int64_t> compute_ns_;
};

struct HalfFigures {
  double seconds = 0.0;
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;      // deadlines missed (CycleStats), over the half
  std::uint64_t late_wakeups = 0;  // samples whose wake-up came more than one period late
  LatencyPercentiles latency;
  LatencyPercentiles compute;
  double gui_cpu_percent = 0.0;      // of one core
  double process_cpu_percent = 0.0;  // this process (engine, GUI, ...), of one core
  double other_cpu_percent = 0.0;    // every other process on the machine, of one core
  std::uint64_t frames = 0;
  LatencyPercentiles frame;  // the GUI's frame callback, ns
  double overrunsPerMinute() const { return seconds > 0.0 ? 60.0 * static_cast<double>(overruns) / seconds : 0.0; }
};

double us(std::int64_t ns) { return static_cast<double>(ns) / 1000.0; }
double ratio(double with, double alone) { return alone > 0.0 ? with / alone : (with > 0.0 ? -1.0 : 1.0); }

nlohmann::json toJson(const HalfFigures& h) {
  return {{"seconds", h.seconds},
          {"cycles", h.cycles},
          {"overruns", h.overruns},
          {"overruns_per_min", h.overrunsPerMinute()},
          {"late_wakeups", h.late_wakeups},
          {"wake_us",
           {{"p50", us(h.latency.p50_ns)},
            {"p99", us(h.latency.p99_ns)},
            {"p999", us(h.latency.p99_9_ns)},
            {"max", us(h.latency.max_ns)}}},
          {"compute_us", {{"p50", us(h.compute.p50_ns)}, {"p99", us(h.compute.p99_ns)}, {"max", us(h.compute.max_ns)}}},
          {"gui_thread_cpu_percent", h.gui_cpu_percent},
          {"process_cpu_percent", h.process_cpu_percent},
          {"other_processes_cpu_percent", h.other_cpu_percent},
          {"frames", h.frames},
          {"frame_ms", {{"p50", us(h.frame.p50_ns) / 1000.0}, {"p99", us(h.frame.p99_ns) / 1000.0}}}};
}

// The Live tab as MainWindow::buildPlots lays it out: five plots in a vertical splitter in a scroll
// area, with the same curves (addLiveCurves).
struct LiveTab {
  std::unique_ptr<QScrollArea> area;
  std::array<LivePlot*, 5> plots{};
};

LiveTab buildLiveTab(const gui::PlotDataModel& model) {
  LiveTab tab;
  tab.area = std::make_unique<QScrollArea>();
  auto* split = new QSplitter(Qt::Vertical);
  for (auto& p : tab.plots) {
    p = new LivePlot(model, split);
    p->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
    split->addWidget(p);
  }
  gui::addLiveCurves(tab.plots);
  auto& pl = tab.plots;
  for (auto* p : pl) p->setWindowSeconds(10.0);
  tab.area->setWidgetResizable(true);
  tab.area->setFrameShape(QFrame::NoFrame);
  tab.area->setWidget(split);
  tab.area->resize(kLiveTabWidth, kLiveTabHeight);
  return tab;
}

// The run: settle, the engine alone, the plots on, done. Driven by the Qt event loop.
class GuiLoadRun {
 public:
  GuiLoadRun(const GuiLoadOptions& o, gui::WorkbenchSession& session)
      : o_(o),
        session_(session),
        recorder_(static_cast<std::size_t>(o.rate_hz * (o.seconds + 2.0))),
        tab_(buildLiveTab(session.data())) {
    session_.hub().addSink(&recorder_);
    frame_ns_.reserve(static_cast<std::size_t>(o.seconds * 1000.0 / kFrameMs) + 64);
    QObject::connect(&frame_timer_, &QTimer::timeout, [this] { frame(); });
    frame_timer_.start(kFrameMs);
    if (o_.trial) {
      QObject::connect(&starter_, &QTimer::timeout, [this] { startTrial(); });
      starter_.start(10);
    }
    QTimer::singleShot(static_cast<int>(kSettleS * 1000.0), [this] { beginHalf(); });
  }
  ~GuiLoadRun() { session_.hub().removeSink(&recorder_); }

  const HalfFigures& alone() const noexcept { return halves_[0]; }
  const HalfFigures& withPlots() const noexcept { return halves_[1]; }
  bool trialRunning() const noexcept { return trial_running_; }

 private:
  void startTrial() {
    Engine& e = session_.engine();
    const EngineState s = e.status().state;
    if (s == EngineState::Idle) {
      (void)e.arm();
    } else if (s == EngineState::Armed) {
      if (!e.start()) trial_running_ = true;
    } else {
      starter_.stop();
    }
  }

  void frame() {
    QElapsedTimer t;
    t.start();
    session_.pump();
    if (plots_on_) {
      for (auto* p : tab_.plots) p->refresh();
      if (o_.grab) (void)tab_.area->grab();
    }
    if (measuring_) frame_ns_.push_back(t.nsecsElapsed());
  }

  void beginHalf() {
    const CycleStatsSnapshot s = session_.engine().cycleStats();
    start_overruns_ = s.overruns;
    start_cycles_ = s.cycles;
    start_cpu_s_ = threadCpuS();
    start_process_s_ = processCpuS();
    start_machine_s_ = machineBusyS();
    wall_.start();
    frame_ns_.clear();
    recorder_.start();
    measuring_ = true;
    QTimer::singleShot(static_cast<int>(o_.seconds * 1000.0), [this] { endHalf(); });
  }

  void endHalf() {
    session_.pump();  // what the engine published up to now belongs to this half
    measuring_ = false;
    recorder_.stop();
    HalfFigures& h = halves_[half_];
    const CycleStatsSnapshot s = session_.engine().cycleStats();
    h.seconds = static_cast<double>(wall_.nsecsElapsed()) * 1e-9;
    h.cycles = s.cycles - start_cycles_;
    h.overruns = s.overruns - start_overruns_;
    h.gui_cpu_percent = 100.0 * (threadCpuS() - start_cpu_s_) / h.seconds;
    const double process_s = processCpuS() - start_process_s_;
    h.process_cpu_percent = 100.0 * process_s / h.seconds;
    h.other_cpu_percent = std::max(0.0, 100.0 * (machineBusyS() - start_machine_s_ - process_s) / h.seconds);
    h.frames = frame_ns_.size();
    h.frame = percentilesOf(frame_ns_);
    const auto period_ns = static_cast<std::int64_t>(1e9 / o_.rate_hz);
    h.late_wakeups = static_cast<std::uint64_t>(std::count_if(recorder_.latency().begin(), recorder_.latency().end(),
                                                              [&](std::int64_t l) { return l > period_ns; }));
    h.latency = percentilesOf(recorder_.latency());
    h.compute = percentilesOf(recorder_.compute());
    if (++half_ == 1) {
      // The plots go on; their first layout and paint settle before the second half is measured.
      if (o_.show_plots) tab_.area->show();
      plots_on_ = true;
      QTimer::singleShot(static_cast<int>(kPlotSettleS * 1000.0), [this] { beginHalf(); });
    } else {
      QApplication::quit();
    }
  }

  const GuiLoadOptions& o_;
  gui::WorkbenchSession& session_;
  LatencyRecorder recorder_;
  LiveTab tab_;
  QTimer frame_timer_;
  QTimer starter_;
  QElapsedTimer wall_;
  bool plots_on_ = false;
  bool measuring_ = false;
  bool trial_running_ = false;
  std::size_t half_ = 0;
  std::array<HalfFigures, 2> halves_{};
  std::vector<std::int64_t> frame_ns_;
  std::uint64_t start_overruns_ = 0;
  std::uint64_t start_cycles_ = 0;
  double start_cpu_s_ = 0.0;
  double start_process_s_ = 0.0;
  double start_machine_s_ = 0.0;
};

void printText(const GuiLoadOptions& o, const gui::WorkbenchSession& session, const RealtimeSetupReport& rt,
               const HalfFigures& a, const HalfFigures& b) {
  std::cout << "rrf-bench-loop --gui-load: " << o.rate_hz << " Hz, " << session.rigDescription() << ", engine "
            << (o.trial ? "running a trial" : "idle") << ", 2 x " << o.seconds << " s; SCHED_FIFO "
            << (rt.fifo_ok ? "on" : "off") << ", memory " << (rt.memory_locked ? "locked" : "not locked") << "\n";
  if (!rt.warning.empty()) std::cout << "  warning: " << rt.warning << "\n";
  auto row = [](const char* name, const HalfFigures& h) {
    std::cout << "  " << name << " overruns " << h.overruns << " (" << h.overrunsPerMinute() << "/min), late wake-ups "
              << h.late_wakeups << "; wake-up latency (us) p50 " << us(h.latency.p50_ns) << "  p99 "
              << us(h.latency.p99_ns) << "  p99.9 " << us(h.latency.p99_9_ns) << "  max " << us(h.latency.max_ns)
              << "; compute p99 " << us(h.compute.p99_ns) << " us; GUI thread " << h.gui_cpu_percent
              << " % of a core, frame p50 " << us(h.frame.p50_ns) / 1000.0 << " ms p99 " << us(h.frame.p99_ns) / 1000.0
              << " ms; other processes " << h.other_cpu_percent << " % of a core\n";
  };
  row("engine alone    ", a);
  row("with live plots ", b);
  std::cout << "  ratio (with / alone): overruns per minute " << ratio(b.overrunsPerMinute(), a.overrunsPerMinute())
            << ", wake-up p99 " << ratio(us(b.latency.p99_ns), us(a.latency.p99_ns)) << ", compute p99 "
            << ratio(us(b.compute.p99_ns), us(a.compute.p99_ns)) << " (goal: within 10 %)\n";
}

}  // namespace

int runGuiLoad(const GuiLoadOptions& o, int argc, char** argv) {
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  QApplication app(argc, argv);
  gui::SessionOptions so;
  so.rate_hz = o.rate_hz;
  const auto kind = hw::parseRigKind(o.rig);
  if (!kind || *kind == hw::RigKind::SocketCan) {
    std::cerr << "rrf-bench-loop: --rig: expected virtual or twin, got '" << o.rig << "'\n";
    return 2;
  }
  so.rig = *kind;
  std::unique_ptr<gui::WorkbenchSession> session;
  try {
    session = std::make_unique<gui::WorkbenchSession>(so);
  } catch (const std::exception& e) {
    std::cerr << "rrf-bench-loop: the rig could not be set up: " << e.what() << "\n";
    return 2;
  }
  const RealtimeSetupReport rt = session->engine().realtimeReport();
  std::string knobs;
  if (o.knobs.any()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the engine's thread has cycled by then
    knobs = applyKnobs(o.knobs, findEngineThread());
  }
  HalfFigures alone, with;
  bool trial_running = false;
  {
    GuiLoadRun run(o, *session);
    QApplication::exec();
    alone = run.alone();
    with = run.withPlots();
    trial_running = run.trialRunning();
  }
  const EngineStatus status = session->engine().status();
  if (o.trial && !trial_running) std::cerr << "rrf-bench-loop: warning: the trial did not start\n";
  if (status.last_trip) std::cerr << "rrf-bench-loop: warning: the engine tripped during the run\n";

  if (o.json) {
    nlohmann::json j;
    j["software"] = std::string("RRF Workbench ") + kVersion;
    j["mode"] = "gui-load";
    j["rate_hz"] = o.rate_hz;
    j["rig"] = session->rigDescription();
    j["engine_state"] = o.trial ? "running" : "idle";
    j["realtime"] = {{"fifo", rt.fifo_ok}, {"memory_locked", rt.memory_locked}, {"warning", rt.warning}};
    j["knobs"] = knobs;
    j["engine_alone"] = toJson(alone);
    j["with_live_plots"] = toJson(with);
    j["ratio"] = {{"overruns_per_min", ratio(with.overrunsPerMinute(), alone.overrunsPerMinute())},
                  {"wake_p99", ratio(us(with.latency.p99_ns), us(alone.latency.p99_ns))},
                  {"compute_p99", ratio(us(with.compute.p99_ns), us(alone.compute.p99_ns))}};
    j["samples_dropped"] = status.samples_dropped;
    std::cout << j.dump(2) << "\n";
  } else {
    printText(o, *session, rt, alone, with);
    if (!knobs.empty()) std::cout << "  scheduling knobs: " << knobs << "\n";
  }
  return 0;
}

}  // namespace rrf::bench
