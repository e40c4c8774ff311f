#include "trial/trial_comparison.hpp"

#include "trial/trial_metrics_sink.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "trial/trial_metadata.hpp"

namespace rrf {

namespace {

constexpr double kNaN = TrackingMetrics::kNaN;

bool hasTag(const std::vector<std::string>& tags, std::string_view t) {
  return std::find(tags.begin(), tags.end(), t) != tags.end();
}

// Trial time of the last running sample plus one period, and the number of running samples.
std::pair<double, std::size_t> runningSpan(const std::vector<EngineSample>& samples) {
  double first = kNaN, second = kNaN, last = kNaN;
  std::size_t n = 0;
  for (const EngineSample& s : samples) {
    if (s.state != EngineState::Running) continue;
    if (n == 0) first = s.t_s;
    if (n == 1) second = s.t_s;
    last = s.t_s;
    ++n;
  }
  if (n == 0) return {0.0, 0};
  const double dt = n > 1 ? second - first : 0.0;
  return {last + dt, n};
}

double steadyStartFor(const std::vector<EngineSample>& samples, const TrialMeta& meta,
                      std::optional<double> override_s) {
  if (override_s) return *override_s;
  const StoredTrialConfig c = parseStoredTrialConfig(meta.config_json);
  if (c.steady_start_s) return *c.steady_start_s;
  return defaultSteadyStartS(runningSpan(samples).first);
}

struct Series {
  std::vector<double> t, error, angle;
};

Series steadySeries(const std::vector<EngineSample>& samples, std::size_t ji, double from_s) {
  Series s;
  for (const EngineSample& e : samples) {
    if (e.state != EngineState::Running || !e.axes[ji].enabled || e.t_s < from_s) continue;
    s.t.push_back(e.t_s);
    s.error.push_back(e.axes[ji].joint_angle_rad - e.axes[ji].ref_angle_rad);
    s.angle.push_back(e.axes[ji].joint_angle_rad);
  }
  return s;
}

// RMS of a - b over a's times within b's span, b linearly interpolated (exact at equal times).
std::pair<double, double> rmsDifferenceByTime(const Series& a, const Series& b) {
  if (a.t.empty() || b.t.size() < 1) return {kNaN, kNaN};
  double se = 0.0, sa = 0.0;
  std::size_t n = 0, k = 0;
  constexpr double kTimeTol = 1e-9;
  for (std::size_t i = 0; i < a.t.size(); ++i) {
    const double x = a.t[i];
    if (x < b.t.front() - kTimeTol || x > b.t.back() + kTimeTol) continue;
    while (k + 1 < b.t.size() && b.t[k + 1] <= x + kTimeTol) ++k;
    double be = b.error[k], ba = b.angle[k];
    if (std::abs(b.t[k] - x) > kTimeTol && k + 1 < b.t.size()) {
      const double w = (x - b.t[k]) / (b.t[k + 1] - b.t[k]);
      be += w * (b.error[k + 1] - b.error[k]);
      ba += w * (b.angle[k + 1] - b.angle[k]);
    }
    const double de = a.error[i] - be, da = a.angle[i] - ba;
    se += de * de;
    sa += da * da;
    ++n;
  }
  if (n == 0) return {kNaN, kNaN};
  return {std::sqrt(se / static_cast<double>(n)), std::sqrt(sa / static_cast<double>(n))};
}

double rmsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || a.size() != b.size()) return kNaN;
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s / static_cast<double>(a.size()));
}

TrialStatistics summarizeFinite(const std::vector<double>& v) {
  std::vector<double> f;
  for (double x : v)
    if (std::isfinite(x)) f.push_back(x);
  return summarize(f.data(), f.size());
}

std::vector<std::string> groupKeys(const TrialSummary& s, GroupBy g) {
  switch (g) {
    case GroupBy::None:
      return {"all"};
    case GroupBy::Controller:
      return {s.controller.empty() ? std::string("(none)") : s.controller};
    case GroupBy::Footwear:
      return {s.footwear_id.empty() ? std::string("(none)") : s.footwear_id};
    case GroupBy::Tag: {
      std::vector<std::string> keys;
      for (const std::string& t : s.tags)
        if (t != kGoldenTag) keys.push_back(t);
      if (keys.empty()) keys.push_back("(none)");
      return keys;
    }
    case GroupBy::Rig:  // by name, as people know their rigs; a trial recorded before rigs were named: "(none)"
      return {s.rig_name.empty() ? std::string("(none)") : s.rig_name};
    case GroupBy::Operator:
      return {s.operator_name.empty() ? std::string("(none)") : s.operator_name};
  }
  return {"all"};
}

}  // namespace

void setGoldenTrial(TrialStore& store, TrialId id) {
  TrialMeta m = store.meta(id);  // NotFound for an unknown id, before anything changes
  for (const TrialSummary& t : store.listTrials()) {
    if (t.id == id || !hasTag(t.tags, kGoldenTag)) continue;
    std::vector<std::string> tags = t.tags;
    std::erase(tags, std::string(kGoldenTag));
    store.setTags(t.id, tags);
  }
  if (!hasTag(m.tags, kGoldenTag)) {
    m.tags.emplace_back(kGoldenTag);
    store.setTags(id, m.tags);
  }
}

void clearGoldenTrial(TrialStore& store) {
  for (const TrialSummary& t : store.listTrials()) {
    if (!hasTag(t.tags, kGoldenTag)) continue;
    std::vector<std::string> tags = t.tags;
    std::erase(tags, std::string(kGoldenTag));
    store.setTags(t.id, tags);
  }
}

std::optional<TrialId> goldenTrial(const TrialStore& store) {
  for (const TrialSummary& t : store.listTrials())
    if (hasTag(t.tags, kGoldenTag)) return t.id;
  return std::nullopt;
}

const char* groupByName(GroupBy g) noexcept {
  switch (g) {
    case GroupBy::None:
      return "none";
    case GroupBy::Controller:
      return "controller";
    case GroupBy::Footwear:
      return "footwear";
    case GroupBy::Tag:
      return "tag";
    case GroupBy::Rig:
      return "rig";
    case GroupBy::Operator:
      return "operator";
  }
  return "?";
}

std::optional<GroupBy> parseGroupBy(std::string_view s) noexcept {
  for (GroupBy g :
       {GroupBy::None, GroupBy::Controller, GroupBy::Footwear, GroupBy::Tag, GroupBy::Rig, GroupBy::Operator})
    if (s == groupByName(g)) return g;
  return std::nullopt;
}

double defaultSteadyStartS(double running_duration_s) noexcept { return std::min(5.0, running_duration_s / 2.0); }

TrialMetrics computeTrialMetrics(const std::vector<EngineSample>& samples, double steady_start_s) {
  // The sink a trial's figures are computed with while it runs: one definition of every figure.
  TrialMetricsSink sink(steady_start_s);
  sink.onSamples(samples.data(), samples.size());
  return sink.metrics();
}

TrialMetrics computeTrialMetrics(const std::vector<EngineSample>& samples, const TrialMeta& meta,
                                 std::optional<double> steady_start_override) {
  return computeTrialMetrics(samples, steadyStartFor(samples, meta, steady_start_override));
}

GaitCycleSet trialGaitCycles(const LoadedTrial& trial, std::size_t grid_points,
                             std::optional<double> steady_start_override) {
  GaitCycleOptions o;
  o.grid_points = grid_points;
  o.period_s = parseStoredTrialConfig(trial.meta.config_json).reference_period_s;
  o.start_s = steadyStartFor(trial.samples, trial.meta, steady_start_override);
  return segmentGaitCycles(trial.samples, o);
}

LoadedTrial loadTrial(const TrialStore& store, TrialId id) {
  LoadedTrial t;
  t.meta = store.meta(id);  // NotFound names the trial
  for (TrialSummary& s : store.listTrials())
    if (s.id == id) t.summary = std::move(s);
  t.samples = store.loadSamples(id);
  return t;
}

LoadedTrial loadTrial(const TrialStore& store, TrialId id, std::vector<DamagedBatch>& damaged) {
  LoadedTrial t;
  t.meta = store.meta(id);
  for (TrialSummary& s : store.listTrials())
    if (s.id == id) t.summary = std::move(s);
  CheckedSamples c = store.loadSamplesChecked(id);
  t.samples = std::move(c.samples);
  damaged = std::move(c.damaged);
  return t;
}

TrialComparison compareLoadedTrials(const std::vector<LoadedTrial>& trials, const ComparisonOptions& options,
                                    const LoadedTrial* baseline) {
  if (trials.empty()) throw std::invalid_argument("comparing trials: no trial given");
  TrialComparison c;
  c.group_by = options.group_by;
  if (baseline) c.baseline = baseline->summary.id;

  TrialMetrics base_metrics;
  GaitCycleSet base_cycles;
  std::array<Series, kJointCount> base_series;
  if (baseline) {
    base_metrics = computeTrialMetrics(baseline->samples, baseline->meta, options.steady_start_s);
    base_cycles = trialGaitCycles(*baseline, options.cycle_grid_points, options.steady_start_s);
    for (std::size_t ji = 0; ji < kJointCount; ++ji)
      base_series[ji] = steadySeries(baseline->samples, ji, base_metrics.steady_start_s);
  }

  for (const LoadedTrial& t : trials) {
    ComparisonRow row;
    row.summary = t.summary;
    row.metrics = computeTrialMetrics(t.samples, t.meta, options.steady_start_s);
    row.setup = trialSetup(t.meta);
    row.is_baseline = baseline && baseline->summary.id == t.summary.id;
    if (baseline) {
      const GaitCycleSet cycles = trialGaitCycles(t, options.cycle_grid_points, options.steady_start_s);
      for (std::size_t ji = 0; ji < kJointCount; ++ji) {
        if (!row.metrics.joints[ji].present || !base_metrics.joints[ji].present) continue;
        BaselineDeviation d;
        d.delta_steady_rmse_rad =
            row.metrics.joints[ji].metrics.steady_rmse_rad - base_metrics.joints[ji].metrics.steady_rmse_rad;
        const Series s = steadySeries(t.samples, ji, row.metrics.steady_start_s);
        std::tie(d.rms_error_diff_time_rad, d.rms_angle_diff_time_rad) = rmsDifferenceByTime(s, base_series[ji]);
        if (cycles.joints[ji] && base_cycles.joints[ji]) {
          d.rms_error_diff_cycle_rad =
              rmsDifference(cycles.joints[ji]->error_rad.mean, base_cycles.joints[ji]->error_rad.mean);
          d.rms_angle_diff_cycle_rad =
              rmsDifference(cycles.joints[ji]->measured_rad.mean, base_cycles.joints[ji]->measured_rad.mean);
        }
        row.deviation[ji] = d;
      }
    }
    c.rows.push_back(std::move(row));
  }

  for (std::size_t r = 0; r < c.rows.size(); ++r) {
    for (const std::string& key : groupKeys(c.rows[r].summary, options.group_by)) {
      auto it = std::find_if(c.groups.begin(), c.groups.end(), [&](const ComparisonGroup& g) { return g.key == key; });
      if (it == c.groups.end()) {
        c.groups.push_back(ComparisonGroup{key, {}, {}, {}});
        it = c.groups.end() - 1;
      }
      it->rows.push_back(r);
    }
  }
  {
    std::vector<const TrialSetup*> all;
    for (const ComparisonRow& r : c.rows) all.push_back(&r.setup);
    c.differs_in = setupDifferences(all);
  }
  for (ComparisonGroup& g : c.groups) {
    std::vector<const TrialSetup*> members;
    for (std::size_t r : g.rows) members.push_back(&c.rows[r].setup);
    g.differs_in = setupDifferences(members);
    for (std::size_t ji = 0; ji < kJointCount; ++ji) {
      std::vector<double> steady, whole, contact, swing, range;
      for (std::size_t r : g.rows) {
        const TrialJointMetrics& jm = c.rows[r].metrics.joints[ji];
        if (!jm.present) continue;
        steady.push_back(jm.metrics.steady_rmse_rad);
        whole.push_back(jm.metrics.rmse_rad);
        contact.push_back(jm.metrics.contact_rmse_rad);
        swing.push_back(jm.metrics.swing_rmse_rad);
        range.push_back(jm.metrics.range_rad);
      }
      GroupJointStatistics& st = g.joints[ji];
      st.steady_rmse_rad = summarizeFinite(steady);
      st.whole_rmse_rad = summarizeFinite(whole);
      st.contact_rmse_rad = summarizeFinite(contact);
      st.swing_rmse_rad = summarizeFinite(swing);
      st.mean_range_rad = summarizeFinite(range).mean;
      if (st.mean_range_rad > 0.0) st.pct_of_range = 100.0 * st.steady_rmse_rad.mean / st.mean_range_rad;
    }
  }
  return c;
}

TrialComparison compareTrials(const TrialStore& store, const std::vector<TrialId>& ids,
                              const ComparisonOptions& options) {
  if (ids.empty()) throw std::invalid_argument("comparing trials: no trial given");
  std::optional<TrialId> base = options.baseline;
  if (!base && options.use_golden_as_baseline) base = goldenTrial(store);
  std::vector<LeftOutTrial> left_out;
  // Loads a trial; with skip_damaged, a damaged one is recorded in left_out instead (nullopt).
  const auto load = [&](TrialId id) -> std::optional<LoadedTrial> {
    if (!options.skip_damaged) return loadTrial(store, id);
    std::vector<DamagedBatch> damaged;
    LoadedTrial t = loadTrial(store, id, damaged);
    if (damaged.empty()) return t;
    left_out.push_back(LeftOutTrial{id, base && *base == id, std::move(damaged)});
    return std::nullopt;
  };
  std::vector<LoadedTrial> trials;
  trials.reserve(ids.size());
  for (TrialId id : ids)
    if (auto t = load(id)) trials.push_back(std::move(*t));
  const bool base_left_out =
      base && std::any_of(left_out.begin(), left_out.end(), [&](const LeftOutTrial& l) { return l.id == *base; });
  const LoadedTrial* baseline = nullptr;
  LoadedTrial outside;
  if (base && !base_left_out) {
    for (const LoadedTrial& t : trials)
      if (t.summary.id == *base) baseline = &t;
    if (!baseline) {
      if (auto t = load(*base)) {
        outside = std::move(*t);
        baseline = &outside;
      }
    }
  }
  if (trials.empty() && !left_out.empty()) {
    TrialComparison c;
    c.group_by = options.group_by;
    c.left_out = std::move(left_out);
    return c;
  }
  TrialComparison c = compareLoadedTrials(trials, options, baseline);
  c.left_out = std::move(left_out);
  return c;
}

}  // namespace rrf
