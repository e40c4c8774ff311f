#pragma once
// The durability runs of a workspace: each run's protocol and setup, its segments (the trials it was
// recorded in: one per start or resume), one row of figures per gait cycle and joint, and its notices
// (pauses with their prompts, resumes, detections, maintenance warnings, interruptions). Tables in
// core/trial/store/README.md; the figures are footwear/cycle_metrics.hpp's.
//
// It works beside the TrialStore of the same file through its own connection (the workspace is in WAL
// mode: the recorder's batches and the run's rows do not wait on each other beyond a commit). Open the
// TrialStore first: it creates or migrates the schema. A run the process left 'running' (it died) reads
// 'interrupted' after the next TrialStore::open; it can be resumed from its last stored cycle.
//
// Every write is one transaction: a killed process leaves each run with whole cycles only.
// Thread safety: one thread at a time per DurabilityLog (the durability runner's).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "footwear/cycle_metrics.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {

enum class RunStatus : std::uint8_t { Running, Paused, Completed, Stopped, Failed, Interrupted };
std::string_view runStatusName(RunStatus s) noexcept;  // "running", "paused", ... as stored

enum class NoticeKind : std::uint8_t {
  Start,
  Pause,  // a planned pause (text: the prompt) or the operator's
  Resume,
  Stop,              // the operator stopped the run
  End,               // the run reached its planned end
  Detection,         // a trend rule confirmed a change (footwear/cycle_trends.hpp)
  Maintenance,       // the CCM needs maintenance: effort, tracking error or friction past its limit
  Operator,          // a note the operator wrote
  Reidentification,  // the CCM's friction re-identified from the run's raw cycles
  Interrupted,       // the run's process died; found on resume
  Failure,           // the run could not go on (a trip, a store failure): text says why
};
std::string_view noticeKindName(NoticeKind k) noexcept;

// Bits of StoredCycle::flags: why a cycle is marked (its raw samples are kept when the protocol keeps
// flagged cycles).
enum CycleFlag : std::uint32_t {
  kCycleOutlier = 1u << 0,      // a figure far outside its baseline (docs/footwear.md)
  kCycleDetection = 1u << 1,    // a trend rule confirmed a change at this cycle
  kCycleMaintenance = 1u << 2,  // a maintenance limit was crossed at this cycle
  kCycleIncomplete = 1u << 3,   // not every sample arrived or ran
  kCycleSegmentEdge = 1u << 4,  // the first cycle after a start or resume, or the last before a pause/stop
};

struct StoredCycle {
  CycleMetrics metrics;
  std::int64_t segment = 0;
  std::uint32_t flags = 0;
  bool raw_kept = false;  // the cycle's raw samples are in the segment's trial
};

struct DurabilityNotice {
  std::uint64_t cycle = 0;  // cycles done when it was raised
  std::string utc;          // filled by addNotice when empty
  NoticeKind kind = NoticeKind::Operator;
  std::string text;
  std::string data_json = "{}";  // the evidence (figures), as JSON
};

struct DurabilitySegment {
  std::int64_t seq = 0;
  std::optional<TrialId> trial;  // empty when that trial was deleted
  std::uint64_t first_cycle = 0;
  std::string started_utc;
};

struct DurabilityRun {
  std::int64_t id = 0;
  std::string run_uid;  // globally unique ("run-" + time + random)
  std::string name;     // the protocol's name
  std::string footwear_id;
  std::string operator_name;
  std::string created_utc, updated_utc;
  RunStatus status = RunStatus::Running;
  std::string status_reason;
  std::uint64_t planned_cycles = 0;
  double stride_s = 0.0;
  std::string protocol_json;      // durabilityProtocolJson of the protocol it runs
  std::string setup_json;         // how it was started (to resume it the same way)
  std::uint64_t cycles_done = 0;  // stored cycles (read back; createRun ignores it)
};

class DurabilityLog {
 public:
  // Opens the workspace's durability tables (the file must be a workspace of schema >= 3: open it with
  // TrialStore::open first). Throws TrialStoreError.
  static DurabilityLog open(const std::filesystem::path& workspace);
  DurabilityLog(DurabilityLog&&) noexcept;
  DurabilityLog& operator=(DurabilityLog&&) noexcept;
  ~DurabilityLog();

  // A new run, 'running'. Fills run_uid and the times when empty; returns its id.
  std::int64_t createRun(const DurabilityRun& run);
  // A segment of the run recorded in `trial`, from cycle first_cycle; returns its seq (0, 1, ...).
  std::int64_t beginSegment(std::int64_t run, TrialId trial, std::uint64_t first_cycle);
  // Appends cycles (consecutive, continuing the run's; InvalidArgument when one is already stored).
  void appendCycles(std::int64_t run, const StoredCycle* cycles, std::size_t n);
  void markRawKept(std::int64_t run, std::uint64_t first_cycle, std::uint64_t last_cycle);
  void addNotice(std::int64_t run, const DurabilityNotice& notice);
  void setStatus(std::int64_t run, RunStatus status, std::string_view reason = {});

  std::vector<DurabilityRun> listRuns() const;
  DurabilityRun run(std::int64_t id) const;  // NotFound for an unknown id
  std::vector<DurabilitySegment> segments(std::int64_t run) const;
  // Cycles [from, to) of the run, in order.
  std::vector<StoredCycle> cycles(std::int64_t run, std::uint64_t from = 0, std::uint64_t to = UINT64_MAX) const;
  std::vector<DurabilityNotice> notices(std::int64_t run) const;
  std::uint64_t cyclesDone(std::int64_t run) const;  // the number of stored cycles (the next index)

 private:
  struct Impl;
  explicit DurabilityLog(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rrf
