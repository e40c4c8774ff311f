#pragma once
// Comparing recorded trials in the paper's Table 3 form.
//
// Per trial and joint (enabled joints, samples in the running state only, trial time t_s):
//   steady RMSE       RMSE of error_rad over the steady window t_s >= steady_start_s (Table 3's figure)
//   whole RMSE        RMSE over every running sample (ramp-in included)
//   max |e|           over the steady window
//   % of range        steady RMSE / (max - min of the reference over the steady window) x 100
//   contact / swing   steady-window RMSE over the samples with in_contact = 1 / 0 (NaN when the
//                     reference has no contact phases, i.e. in_contact never 1)
// The steady window start is, in order: ComparisonOptions::steady_start_s, the trial's own
// (config_json "steady_start_s", written by buildTrialMeta), else rrf-trial's default min(5 s, running
// duration / 2). These are exactly TrackingMetricsAccumulator's figures (metrics/tracking_metrics.hpp),
// so the RMSE `rrf-trial run` prints for a trial equals the RMSE compared here.
//
// Groups (by controller, footwear or tag; a trial with several tags is in every tag's group; the
// reserved tag "golden" does not form a group; trials without the grouping key form "(none)"): per
// joint, the mean and sample SD (n - 1; NaN for one trial) of the trials' steady RMSE, like Table 3,
// and % of range = mean RMSE / mean reference range x 100.
//
// Golden baseline: one trial per workspace, stored as the reserved tag "golden" on that trial (no
// schema change; the GUI and CLI see it in TrialSummary::tags). Against it, each other trial gets per
// joint: delta steady RMSE (trial - baseline), and the RMS difference of the tracking error and of the
// measured angle between the two trials aligned by trial time (the common steady window, sample by
// sample at equal t_s: both trials run at the same rate; with different rates the baseline is linearly
// interpolated at the trial's times) and aligned by gait cycle (RMS difference of the two mean cycles on
// the phase grid, gait_cycles.hpp).
//
// What differed: each row carries its trial's setup (trial_setup.hpp: profile, gains, rig, controller),
// and the comparison and each group say in which respects their trials differ, so that a group of
// trials that do not share their profile or gains is flagged rather than averaged silently.
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/joint.hpp"
#include "metrics/tracking_metrics.hpp"
#include "trial/gait_cycles.hpp"
#include "trial/store/trial_store.hpp"
#include "trial/trial_setup.hpp"

namespace rrf {

inline constexpr std::string_view kGoldenTag = "golden";

// Marks the trial golden (adds the tag "golden" to it and removes it from every other trial). Throws
// TrialStoreError (NotFound for an unknown id).
void setGoldenTrial(TrialStore& store, TrialId id);
void clearGoldenTrial(TrialStore& store);
std::optional<TrialId> goldenTrial(const TrialStore& store);

enum class GroupBy { None, Controller, Footwear, Tag, Rig, Operator };
// "none" | "controller" | "footwear" | "tag" | "rig" | "operator"
const char* groupByName(GroupBy g) noexcept;
std::optional<GroupBy> parseGroupBy(std::string_view s) noexcept;

// The steady window start rrf-trial uses when a trial does not say: min(5 s, duration / 2).
double defaultSteadyStartS(double running_duration_s) noexcept;

// One trial's figures from its samples (pure; the CLI's `run` and `compare` both call it).
struct TrialJointMetrics {
  Joint joint = Joint::Ankle;
  bool present = false;     // the joint was enabled in the trial
  TrackingMetrics metrics;  // steady_rmse_rad, rmse_rad (whole), max_abs_error_rad, range_rad, pct, contact, swing
  // Share (0-1) of the steady window's running samples in which the drive's speed limiter cut the torque
  // (AxisSample::speed_limited; 0 for trials recorded before the flag existed); NaN without samples there.
  double speed_limited_fraction = TrackingMetrics::kNaN;
};
struct TrialMetrics {
  double steady_start_s = 0.0;
  double running_duration_s = 0.0;  // trial time of the last running sample + one period
  std::size_t running_samples = 0;
  std::array<TrialJointMetrics, kJointCount> joints;
  // Share (0-1) of the steady window's running samples in which the speed limiter of any present joint
  // was active; NaN without samples there.
  double speed_limited_fraction = TrackingMetrics::kNaN;
};
TrialMetrics computeTrialMetrics(const std::vector<EngineSample>& samples, double steady_start_s);
// With the steady start from options / config_json / the default, as documented above.
TrialMetrics computeTrialMetrics(const std::vector<EngineSample>& samples, const TrialMeta& meta,
                                 std::optional<double> steady_start_override = std::nullopt);

struct BaselineDeviation {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double delta_steady_rmse_rad = kNaN;    // trial - baseline
  double rms_error_diff_time_rad = kNaN;  // aligned by trial time
  double rms_angle_diff_time_rad = kNaN;
  double rms_error_diff_cycle_rad = kNaN;  // mean cycle vs mean cycle
  double rms_angle_diff_cycle_rad = kNaN;
};

struct ComparisonRow {
  TrialSummary summary;  // id, controller, footwear, tags, status, ...
  TrialMetrics metrics;
  TrialSetup setup;  // from the trial's record
  bool is_baseline = false;
  std::array<std::optional<BaselineDeviation>, kJointCount>
      deviation;  // when a baseline is set and both have the joint
};

struct GroupJointStatistics {
  TrialStatistics steady_rmse_rad;  // n, mean, sample SD over the group's trials
  TrialStatistics whole_rmse_rad;
  TrialStatistics contact_rmse_rad;  // over the trials that have contact phases
  TrialStatistics swing_rmse_rad;
  double mean_range_rad = TrackingMetrics::kNaN;
  double pct_of_range = TrackingMetrics::kNaN;  // mean steady RMSE / mean range x 100
};

struct ComparisonGroup {
  std::string key;                // controller name, footwear id, tag, or "(none)"; "all" for GroupBy::None
  std::vector<std::size_t> rows;  // indices into TrialComparison::rows, in the order given
  std::array<GroupJointStatistics, kJointCount> joints;
  std::vector<SetupAspect> differs_in;  // the respects in which the group's trials differ (none: all alike)
};

struct ComparisonOptions {
  GroupBy group_by = GroupBy::Controller;
  std::optional<TrialId> baseline;  // none: the workspace's golden trial, if any
  bool use_golden_as_baseline = true;
  std::optional<double> steady_start_s;  // override every trial's own
  std::size_t cycle_grid_points = 201;
  // A trial with damaged sample batches (DamagedBatch, trial_store.hpp): false, compareTrials throws
  // TrialStoreError (Corrupt, naming the batch); true, the trial is left out of the rows and groups and
  // listed in TrialComparison::left_out, so that the others are still compared (figures over a trial
  // with a hole in it would read as a real result). A damaged baseline is left out the same way: the
  // comparison then has no baseline.
  bool skip_damaged = false;
};

// A trial compareTrials left out because some of its sample batches are damaged.
struct LeftOutTrial {
  TrialId id;
  bool was_baseline = false;
  std::vector<DamagedBatch> damaged;  // its damaged batches, each naming its time range
};

struct TrialComparison {
  GroupBy group_by = GroupBy::Controller;
  std::optional<TrialId> baseline;
  std::vector<ComparisonRow> rows;      // in the order the ids were given
  std::vector<ComparisonGroup> groups;  // in order of first appearance
  std::vector<SetupAspect> differs_in;  // the respects in which the compared trials differ
  std::vector<LeftOutTrial> left_out;   // with ComparisonOptions::skip_damaged, in the order given
};

// Loads each trial's committed samples and compares them. Throws TrialStoreError (NotFound naming the
// id) for an unknown id, std::invalid_argument for an empty list. The baseline may be any trial of the
// store: when it is not among the ids it is loaded for the deviations but not added as a row. With
// skip_damaged and every given trial damaged, the result has no rows (only left_out).
TrialComparison compareTrials(const TrialStore& store, const std::vector<TrialId>& ids,
                              const ComparisonOptions& options = {});

// The same on trials already in memory (tests, the GUI's cache); baseline may be null or point into trials.
struct LoadedTrial {
  TrialSummary summary;
  TrialMeta meta;
  std::vector<EngineSample> samples;
};
TrialComparison compareLoadedTrials(const std::vector<LoadedTrial>& trials, const ComparisonOptions& options,
                                    const LoadedTrial* baseline);

// The gait cycles of a stored trial: period from config_json when recorded, start at its steady start.
GaitCycleSet trialGaitCycles(const LoadedTrial& trial, std::size_t grid_points = 201,
                             std::optional<double> steady_start_override = std::nullopt);
LoadedTrial loadTrial(const TrialStore& store, TrialId id);
// The same around damaged batches: samples holds the batches that check out, damaged the others.
LoadedTrial loadTrial(const TrialStore& store, TrialId id, std::vector<DamagedBatch>& damaged);

}  // namespace rrf
