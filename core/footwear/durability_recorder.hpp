#pragma once
// What a durability run puts between the sample hub and the trial recorder, for one segment of the run
// (one trial: from a start or resume to a pause, the end, a stop or a trip):
//
//   hub --> DurabilityRecorder --> CycleMetricsSink --> per-cycle figures --> DurabilityLog (every cycle)
//                              |                    \-> trend rules, maintenance rules --> notices, flags
//                              \-> raw samples of the cycles the protocol keeps --> TrialRecorder
//
// Raw samples: everything before the first counted cycle (arming, the ramp-in) and after the last one
// (stopping) is recorded; of the counted cycles, those the protocol keeps (the first N, every Kth, the
// flagged ones) plus the last N of the segment. A cycle's fate is decided when it leaves a window of
// the last N cycles held in memory, so the recorded samples stay in time order; a process killed
// mid-run loses at most those N cycles' raw samples (never their figures, which are stored as each
// cycle ends). The window's buffers are allocated once, at construction.
//
// Figures are written to the log in batches of at most log_batch_cycles cycles or one second, each
// batch one transaction, so a crash loses at most that batch; the resumed run continues after the
// last stored cycle.
//
// The hub's thread (the GUI thread in the workbench, the caller's in rrf-trial). Not real-time: it
// writes to the log on that thread (a few ms per batch); the engine's queues absorb it.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/sample_hub.hpp"
#include "footwear/cycle_metrics.hpp"
#include "footwear/cycle_trends.hpp"
#include "footwear/durability_protocol.hpp"
#include "trial/store/durability_log.hpp"

namespace rrf {

struct DurabilitySegmentPlan {
  std::int64_t run = 0;           // DurabilityLog run id
  std::int64_t segment = 0;       // its seq
  std::uint64_t first_cycle = 0;  // cycles the run had done before this segment
  std::uint64_t end_cycle = 0;    // the segment ends when this many cycles are done (a pause or the end)
  double period_s = 0.0;          // the gait cycle
  double rate_hz = 1000.0;
  std::size_t log_batch_cycles = 64;
};

// The run's own baselines and detections carry over a resume: the figures of the cycles already stored
// are replayed into the rules (CycleTrendMonitor is rebuilt from the log), so a change is measured from
// the run's first cycles, not the segment's.
class DurabilityRecorder final : public SampleSink {
 public:
  // recorder may be null (figures only, no raw samples). Throws std::invalid_argument for a bad plan.
  DurabilityRecorder(const DurabilityProtocol& protocol, const DurabilitySegmentPlan& plan, DurabilityLog& log,
                     SampleSink* recorder);
  ~DurabilityRecorder() override;

  void onSamples(const EngineSample* samples, std::size_t count) override;
  void onEvents(const EngineEvent* events, std::size_t count) override;

  // Ends the segment: reports a cycle that ended exactly at the last sample, writes the window of the
  // last cycles and the tail, stores the figures still batched. Call after the engine stopped and the
  // hub was pumped, before the recorder's finish(). Throws TrialStoreError when the log cannot be written.
  void finish();

  std::uint64_t cyclesDone() const noexcept;  // the run's, including this segment's stored and batched
  bool endReached() const noexcept { return cyclesDone() >= plan_.end_cycle; }
  // Notices raised so far in this segment (detections, maintenance), for the caller to print/show.
  const std::vector<DurabilityNotice>& notices() const noexcept { return notices_; }
  // The last cycle's figures and the rules' state, for a live view.
  std::optional<CycleMetrics> lastCycle() const;
  const CycleTrendMonitor& trends() const noexcept { return *trends_; }
  const CycleTrendMonitor& maintenance() const noexcept { return *maintenance_; }
  std::uint64_t rawCyclesKept() const noexcept { return raw_kept_; }
  // Called with every counted cycle as it is measured (before it is stored), on the hub's thread: a
  // live view appends it to its own series instead of reading the log.
  void setCycleObserver(std::function<void(const StoredCycle&)> observer) { observer_ = std::move(observer); }
  // A log write failed: the message (the run stops; what was stored stays).
  const std::string& logError() const noexcept { return log_error_; }

  // The maintenance rules a protocol implies (command effort and tracking error per joint and phase).
  static std::vector<TrendRule> maintenanceRules(const DurabilityProtocol& protocol);

 private:
  struct Window;
  void onCycle(const CycleMetrics& m);
  void leaveWindow();
  void flushLog();
  void forward(const EngineSample* s, std::size_t n);

  DurabilityProtocol protocol_;
  DurabilitySegmentPlan plan_;
  DurabilityLog& log_;
  SampleSink* recorder_;
  std::unique_ptr<CycleMetricsSink> metrics_;
  std::unique_ptr<CycleTrendMonitor> trends_;
  std::unique_ptr<CycleTrendMonitor> maintenance_;
  std::unique_ptr<Window> window_;
  std::vector<StoredCycle> batch_;
  std::vector<DurabilityNotice> notices_;
  std::optional<CycleMetrics> last_;
  std::uint64_t stored_ = 0;  // cycles in the log (run-wide)
  std::uint64_t raw_kept_ = 0;
  bool counting_ = false;  // the first counted cycle has started
  bool first_of_segment_ = true;
  std::string log_error_;
  double batch_started_wall_s_ = 0.0;
  std::function<void(const StoredCycle&)> observer_;
};

}  // namespace rrf
