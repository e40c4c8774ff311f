#include "footwear/durability_recorder.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <stdexcept>

namespace rrf {
namespace {

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const char* jointWord(Joint j) { return j == Joint::Ankle ? "ankle" : "MTP"; }

// How far from its rule's current level a shoe figure must be to flag its cycle an outlier (its raw
// samples are then kept): 5 baseline SDs, and at least 5 % of the level (a very steady baseline's SD is
// tiny).
constexpr double kOutlierSds = 5.0;
constexpr double kOutlierMinFraction = 0.05;

// A detection's figures as a notice's evidence (JSON).
std::string evidenceJson(const TrendDetection& d) {
  char data[256];
  std::snprintf(data, sizeof data,
                R"({"quantity":"%s","joint":"%s","baseline":%.9g,"level":%.9g,"change":%.6g,"cycle":%llu})",
                cycleQuantityName(d.rule.quantity), d.rule.joint == Joint::Ankle ? "ankle" : "mtp", d.baseline, d.level,
                d.change_fraction, static_cast<unsigned long long>(d.cycle));
  return data;
}

}  // namespace

// The last N cycles' samples, each cycle in its own preallocated slot, oldest first; plus the samples
// of the cycle in progress and the tail after the last counted cycle.
struct DurabilityRecorder::Window {
  struct Slot {
    std::vector<EngineSample> samples;
    std::uint64_t cycle = 0;
    bool keep = false;
  };
  std::vector<Slot> slots;  // ring
  std::size_t head = 0, size = 0;
  std::vector<EngineSample> current;  // the cycle being measured (or the tail)
  std::size_t capacity = 0;

  Window(std::size_t n, std::size_t cycle_capacity) : slots(n), capacity(cycle_capacity) {
    for (Slot& s : slots) s.samples.reserve(cycle_capacity);
    current.reserve(cycle_capacity);
  }
};

std::vector<TrendRule> DurabilityRecorder::maintenanceRules(const DurabilityProtocol& p) {
  std::vector<TrendRule> r;
  for (Joint j : kAllJoints) {
    for (CycleQuantity q : {CycleQuantity::SwingCommandRms, CycleQuantity::ContactCommandRms}) {
      TrendRule t;
      t.joint = j;
      t.quantity = q;
      t.direction = 1;
      t.limit_fraction = p.maintenance.command_effort_rise;
      t.baseline_cycles = p.maintenance_baseline_cycles;
      r.push_back(t);
    }
    TrendRule e;
    e.joint = j;
    e.quantity = CycleQuantity::SwingAngleRmse;
    e.direction = 1;
    e.limit_fraction = p.maintenance.tracking_error_rise;
    e.baseline_cycles = p.maintenance_baseline_cycles;
    r.push_back(e);
  }
  return r;
}

DurabilityRecorder::DurabilityRecorder(const DurabilityProtocol& protocol, const DurabilitySegmentPlan& plan,
                                       DurabilityLog& log, SampleSink* recorder)
    : protocol_(protocol), plan_(plan), log_(log), recorder_(recorder) {
  if (!(plan.period_s > 0.0) || !(plan.rate_hz > 0.0))
    throw std::invalid_argument("durability segment: the gait cycle and the rate must be > 0");
  if (plan.end_cycle <= plan.first_cycle)
    throw std::invalid_argument("durability segment: it ends (cycle " + std::to_string(plan.end_cycle) +
                                ") where it starts (" + std::to_string(plan.first_cycle) + ")");
  if (plan_.log_batch_cycles == 0) plan_.log_batch_cycles = 1;
  CycleMetricsOptions o;
  o.period_s = plan.period_s;
  o.rate_hz = plan.rate_hz;
  o.start_s = static_cast<double>(protocol.ramp_in_cycles) * plan.period_s;
  o.first_index = plan.first_cycle;
  metrics_ = std::make_unique<CycleMetricsSink>(o, [this](const CycleMetrics& m) { onCycle(m); });
  trends_ = std::make_unique<CycleTrendMonitor>(protocol.trends);
  maintenance_ = std::make_unique<CycleTrendMonitor>(maintenanceRules(protocol));
  // The run's baselines: replay the cycles stored so far (a resumed run measures change from its start).
  stored_ = log.cyclesDone(plan.run);
  if (stored_ != plan.first_cycle)
    throw std::invalid_argument("durability segment: the run has " + std::to_string(stored_) +
                                " stored cycles, the segment starts at " + std::to_string(plan.first_cycle));
  constexpr std::uint64_t kReplayChunk = 4096;
  for (std::uint64_t from = 0; from < stored_; from += kReplayChunk)
    for (const StoredCycle& c : log.cycles(plan.run, from, from + kReplayChunk)) {
      trends_->add(c.metrics);
      maintenance_->add(c.metrics);
    }
  const auto per_cycle = static_cast<std::size_t>(std::ceil(plan.period_s * plan.rate_hz)) + 16;
  window_ = std::make_unique<Window>(static_cast<std::size_t>(protocol.raw.last_cycles), per_cycle);
  batch_.reserve(plan_.log_batch_cycles);
  batch_started_wall_s_ = wallSeconds();
}

DurabilityRecorder::~DurabilityRecorder() = default;

std::uint64_t DurabilityRecorder::cyclesDone() const noexcept { return stored_ + batch_.size(); }

std::optional<CycleMetrics> DurabilityRecorder::lastCycle() const { return last_; }

void DurabilityRecorder::forward(const EngineSample* s, std::size_t n) {
  if (recorder_ != nullptr && n > 0) recorder_->onSamples(s, n);
}

void DurabilityRecorder::onEvents(const EngineEvent* events, std::size_t count) {
  if (recorder_ != nullptr) recorder_->onEvents(events, count);
}

void DurabilityRecorder::onSamples(const EngineSample* samples, std::size_t count) {
  const double start_s = static_cast<double>(protocol_.ramp_in_cycles) * plan_.period_s;
  for (std::size_t i = 0; i < count; ++i) {
    const EngineSample& s = samples[i];
    const bool running = s.state == EngineState::Running;
    if (!counting_) {
      if (!(running && s.t_s >= start_s - 0.5 / plan_.rate_hz)) {
        forward(&s, 1);  // arming, the ramp-in
        continue;
      }
      counting_ = true;
    }
    // One sample at a time: the sink reports a cycle when the first sample of the next one arrives,
    // before that sample joins the window's current buffer, so the buffer holds exactly that cycle.
    if (running && cyclesDone() < plan_.end_cycle) metrics_->onSamples(&s, 1);
    Window& w = *window_;
    if (w.current.size() == w.capacity) {  // a tail longer than a cycle (the engine idles): write it
      forward(w.current.data(), w.current.size());
      w.current.clear();
    }
    w.current.push_back(s);
  }
  if (batch_.size() >= plan_.log_batch_cycles || (!batch_.empty() && wallSeconds() - batch_started_wall_s_ > 1.0))
    flushLog();
}

void DurabilityRecorder::onCycle(const CycleMetrics& m) {
  if (m.index >= plan_.end_cycle) return;
  Window& w = *window_;
  StoredCycle sc;
  sc.metrics = m;
  sc.segment = plan_.segment;
  if (!m.complete) sc.flags |= kCycleIncomplete;
  if (first_of_segment_) sc.flags |= kCycleSegmentEdge;
  first_of_segment_ = false;
  // Outliers against the shoe rules' baselines (before this cycle joins them).
  for (std::size_t r = 0; r < trends_->rules().size(); ++r) {
    const TrendRule& rule = trends_->rules()[r];
    const TrendState st = trends_->state(r);
    if (st.baseline_n < rule.baseline_cycles) continue;
    // Against the rule's current level (the window's mean), not the baseline: a shoe that has softened
    // by 20 % is a trend, not every one of its cycles an outlier (which would keep every cycle's samples).
    const double x = cycleQuantityValue(m.joints[jointIndex(rule.joint)], rule.quantity);
    const double centre = std::isfinite(st.level) ? st.level : st.baseline_mean;
    const double tol = std::max(kOutlierSds * st.baseline_sd, kOutlierMinFraction * std::abs(centre));
    if (std::isfinite(x) && std::abs(x - centre) > tol) sc.flags |= kCycleOutlier;
  }
  for (const TrendDetection& d : trends_->add(m)) {
    sc.flags |= kCycleDetection;
    const std::string data = evidenceJson(d);
    notices_.push_back(DurabilityNotice{m.index + 1, {}, NoticeKind::Detection, d.describe(), data});
  }
  for (const TrendDetection& d : maintenance_->add(m)) {
    sc.flags |= kCycleMaintenance;
    const std::string data = evidenceJson(d);
    notices_.push_back(
        DurabilityNotice{m.index + 1,
                         {},
                         NoticeKind::Maintenance,
                         std::string("CCM maintenance due (") + jointWord(d.rule.joint) + "): " + d.describe(),
                         data});
  }
  const bool keep = protocol_.keepsRaw(m.index) || (protocol_.raw.flagged && sc.flags != 0 &&
                                                    (sc.flags & ~(kCycleSegmentEdge | kCycleIncomplete)) != 0);
  if (w.slots.empty()) {
    if (keep) {
      forward(w.current.data(), w.current.size());
      ++raw_kept_;
    }
    sc.raw_kept = keep;
    w.current.clear();
  } else {
    if (w.size == w.slots.size()) leaveWindow();
    Window::Slot& slot = w.slots[(w.head + w.size) % w.slots.size()];
    slot.samples.swap(w.current);  // both keep their reserved capacity
    w.current.clear();
    slot.cycle = m.index;
    slot.keep = keep;
    ++w.size;
    sc.raw_kept = keep;  // a cycle still in the window is kept at the end in any case (see finish)
  }
  last_ = m;
  batch_.push_back(sc);
  if (observer_) observer_(sc);
}

void DurabilityRecorder::leaveWindow() {
  Window& w = *window_;
  Window::Slot& old = w.slots[w.head];
  if (old.keep) {
    forward(old.samples.data(), old.samples.size());
    ++raw_kept_;
  }
  old.samples.clear();
  w.head = (w.head + 1) % w.slots.size();
  --w.size;
}

void DurabilityRecorder::flushLog() {
  if (batch_.empty()) return;
  try {
    log_.appendCycles(plan_.run, batch_.data(), batch_.size());
    for (const DurabilityNotice& n : notices_)
      if (n.cycle > stored_ && n.cycle <= stored_ + batch_.size()) log_.addNotice(plan_.run, n);
  } catch (const TrialStoreError& e) {
    log_error_ = e.what();
    throw;
  }
  stored_ += batch_.size();
  batch_.clear();
  batch_started_wall_s_ = wallSeconds();
}

void DurabilityRecorder::finish() {
  metrics_->finish();
  Window& w = *window_;
  // The last N cycles are kept whatever the rules said; they are the state of the shoe at the end.
  std::uint64_t first_kept = UINT64_MAX, last_kept = 0;
  while (w.size > 0) {
    Window::Slot& s = w.slots[w.head];
    if (!s.keep) {
      first_kept = std::min(first_kept, s.cycle);
      last_kept = std::max(last_kept, s.cycle);
    }
    s.keep = true;
    leaveWindow();
  }
  forward(w.current.data(), w.current.size());  // the tail: stopping, idle
  w.current.clear();
  if (!batch_.empty()) batch_.back().flags |= kCycleSegmentEdge;
  for (StoredCycle& c : batch_)
    if (c.metrics.index >= first_kept && c.metrics.index <= last_kept) c.raw_kept = true;
  flushLog();
  if (first_kept <= last_kept) log_.markRawKept(plan_.run, first_kept, last_kept);
}

}  // namespace rrf
