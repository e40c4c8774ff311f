// Trial comparison: per-trial figures against hand-computed ones on synthetic trials, Table 3 groups
// (mean and sample SD), the golden baseline and every trial's deviation from it.
#include <gtest/gtest.h>

#include <cmath>

#include "store/store_test_support.hpp"
#include "synthetic_trial.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_metadata.hpp"

namespace rrf {
namespace {

using test::syntheticTrial;
using test::SyntheticTrialSpec;

constexpr double kTol = 1e-12;

LoadedTrial loaded(std::int64_t id, const std::string& controller, const std::vector<EngineSample>& s,
                   double steady_start_s = 2.0, std::string footwear = "", std::vector<std::string> tags = {},
                   std::optional<double> period = 0.8) {
  LoadedTrial t;
  t.summary.id = TrialId{id};
  t.summary.controller = controller;
  t.summary.footwear_id = footwear;
  t.summary.tags = tags;
  t.meta.controller = controller;
  TrialContext ctx;
  ctx.steady_start_s = steady_start_s;
  ctx.reference_period_s = period;
  t.meta.config_json = trialConfigJson(EngineConfig{}, ctx);
  t.samples = s;
  return t;
}

// Constant error `steady` from t = 2 s, `ramp` before it.
std::vector<EngineSample> constantErrorTrial(double ramp, double steady) {
  SyntheticTrialSpec sp;
  sp.error = [=](double t, bool) { return t < 2.0 ? ramp : steady; };
  return syntheticTrial(sp);
}

TEST(TrialComparison, PerTrialFiguresMatchHandComputedOnes) {
  SyntheticTrialSpec sp;
  // Contact phases: error 3 mrad in contact, -1 mrad in swing after 2 s; 10 mrad before.
  sp.error = [](double t, bool contact) { return t < 2.0 ? 0.010 : (contact ? 0.003 : -0.001); };
  const auto samples = syntheticTrial(sp);
  const TrialMetrics m = computeTrialMetrics(samples, 2.0);
  const TrialJointMetrics& a = m.joints[0];
  ASSERT_TRUE(a.present);
  EXPECT_FALSE(m.joints[1].present);
  EXPECT_EQ(m.running_samples, 10000u);
  EXPECT_NEAR(m.running_duration_s, 10.0, 1e-9);

  // Count the steady samples in contact by the same rule the generator used.
  std::size_t contact = 0, swing = 0;
  for (std::size_t i = 2000; i < 10000; ++i) (samples[i].axes[0].in_contact ? contact : swing) += 1;
  ASSERT_EQ(contact + swing, 8000u);
  EXPECT_NEAR(static_cast<double>(contact) / 8000.0, 0.4, 0.01);
  const double nc = static_cast<double>(contact), ns = static_cast<double>(swing);
  const double steady = std::sqrt((nc * 9e-6 + ns * 1e-6) / 8000.0);
  const double whole = std::sqrt((2000 * 1e-4 + nc * 9e-6 + ns * 1e-6) / 10000.0);
  EXPECT_NEAR(a.metrics.steady_rmse_rad, steady, kTol);
  EXPECT_NEAR(a.metrics.rmse_rad, whole, kTol);
  EXPECT_NEAR(a.metrics.max_abs_error_rad, 0.003, kTol);  // steady window only: the 10 mrad ramp is excluded
  EXPECT_NEAR(a.metrics.contact_rmse_rad, 0.003, kTol);
  EXPECT_NEAR(a.metrics.swing_rmse_rad, 0.001, kTol);
  EXPECT_NEAR(a.metrics.range_rad, 0.8, 1e-9);  // the sine's peaks fall on samples (1.25 Hz at 1 kHz)
  EXPECT_NEAR(a.metrics.steady_pct_of_range, 100.0 * steady / 0.8, 1e-9);
  EXPECT_EQ(a.metrics.steady_samples, 8000u);
}

TEST(TrialComparison, WithoutContactPhasesContactAndSwingAreNotANumber) {
  SyntheticTrialSpec sp;
  sp.contact_from = 1.0;  // never in contact
  sp.error = [](double, bool) { return 0.002; };
  const TrialMetrics m = computeTrialMetrics(syntheticTrial(sp), 2.0);
  EXPECT_NEAR(m.joints[0].metrics.steady_rmse_rad, 0.002, kTol);
  EXPECT_TRUE(std::isnan(m.joints[0].metrics.contact_rmse_rad));
  EXPECT_TRUE(std::isnan(m.joints[0].metrics.swing_rmse_rad));
}

TEST(TrialComparison, SteadyStartComesFromTheTrialThenTheDefault) {
  const auto s = constantErrorTrial(0.01, 0.001);
  LoadedTrial with = loaded(1, "pid", s, 2.0);
  EXPECT_DOUBLE_EQ(computeTrialMetrics(s, with.meta).steady_start_s, 2.0);
  EXPECT_DOUBLE_EQ(computeTrialMetrics(s, with.meta, 3.0).steady_start_s, 3.0);
  TrialMeta bare;  // no config_json: rrf-trial's min(5 s, duration / 2)
  EXPECT_DOUBLE_EQ(computeTrialMetrics(s, bare).steady_start_s, 5.0);
  const std::vector<EngineSample> short_trial(s.begin(), s.begin() + 6000);
  EXPECT_DOUBLE_EQ(computeTrialMetrics(short_trial, bare).steady_start_s, 3.0);
  EXPECT_DOUBLE_EQ(defaultSteadyStartS(30.0), 5.0);
}

TEST(TrialComparison, NonRunningSamplesDoNotCount) {
  auto s = constantErrorTrial(0.001, 0.001);
  // Idle samples before and stopping samples after, with huge errors and t_s = 0 / beyond.
  std::vector<EngineSample> v(500);
  for (auto& x : v) {
    x.state = EngineState::Armed;
    x.axes[0].enabled = 1;
    x.axes[0].joint_angle_rad = 1.0;
  }
  s.insert(s.begin(), v.begin(), v.end());
  for (auto& x : v) x.state = EngineState::Stopping;
  s.insert(s.end(), v.begin(), v.end());
  const TrialMetrics m = computeTrialMetrics(s, 2.0);
  EXPECT_EQ(m.running_samples, 10000u);
  EXPECT_NEAR(m.joints[0].metrics.rmse_rad, 0.001, kTol);
}

TEST(TrialComparison, GroupsHaveTable3MeanAndSampleSd) {
  std::vector<LoadedTrial> trials;
  trials.push_back(loaded(1, "pid", constantErrorTrial(0.05, 0.001), 2.0, "shoeA", {"dry", "morning"}));
  trials.push_back(loaded(2, "pid", constantErrorTrial(0.05, 0.002), 2.0, "shoeB", {"dry"}));
  trials.push_back(loaded(3, "adaptive", constantErrorTrial(0.05, 0.004), 2.0, "shoeA", {"wet", "golden"}));
  trials.push_back(loaded(4, "pid", constantErrorTrial(0.05, 0.003), 2.0, "", {}));
  trials.push_back(loaded(5, "adaptive", constantErrorTrial(0.05, 0.006), 2.0, "shoeB", {"wet"}));

  ComparisonOptions o;
  o.group_by = GroupBy::Controller;
  TrialComparison c = compareLoadedTrials(trials, o, nullptr);
  ASSERT_EQ(c.rows.size(), 5u);
  ASSERT_EQ(c.groups.size(), 2u);
  EXPECT_EQ(c.groups[0].key, "pid");  // order of first appearance
  EXPECT_EQ(c.groups[0].rows, (std::vector<std::size_t>{0, 1, 3}));
  const auto& pid = c.groups[0].joints[0];
  EXPECT_EQ(pid.steady_rmse_rad.n, 3u);
  EXPECT_NEAR(pid.steady_rmse_rad.mean, 0.002, kTol);
  EXPECT_NEAR(pid.steady_rmse_rad.sd, 0.001, kTol);  // sample SD (n - 1) of 1, 2, 3 mrad
  EXPECT_NEAR(pid.pct_of_range, 100.0 * 0.002 / 0.8, 1e-9);
  const auto& ad = c.groups[1].joints[0];
  EXPECT_NEAR(ad.steady_rmse_rad.mean, 0.005, kTol);
  EXPECT_NEAR(ad.steady_rmse_rad.sd, std::sqrt(2.0) * 0.001, kTol);
  EXPECT_EQ(c.groups[0].joints[1].steady_rmse_rad.n, 0u);  // no MTP

  o.group_by = GroupBy::Footwear;
  c = compareLoadedTrials(trials, o, nullptr);
  ASSERT_EQ(c.groups.size(), 3u);
  EXPECT_EQ(c.groups[0].key, "shoeA");
  EXPECT_EQ(c.groups[1].key, "shoeB");
  EXPECT_EQ(c.groups[2].key, "(none)");
  EXPECT_NEAR(c.groups[0].joints[0].steady_rmse_rad.mean, 0.0025, kTol);
  EXPECT_TRUE(std::isnan(c.groups[2].joints[0].steady_rmse_rad.sd));  // one trial: no SD

  o.group_by = GroupBy::Tag;  // a trial is in each of its tags' groups; "golden" is not a group
  c = compareLoadedTrials(trials, o, nullptr);
  std::vector<std::string> keys;
  for (const auto& g : c.groups) keys.push_back(g.key);
  EXPECT_EQ(keys, (std::vector<std::string>{"dry", "morning", "wet", "(none)"}));
  EXPECT_EQ(c.groups[0].rows, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(c.groups[2].rows, (std::vector<std::size_t>{2, 4}));

  o.group_by = GroupBy::None;
  c = compareLoadedTrials(trials, o, nullptr);
  ASSERT_EQ(c.groups.size(), 1u);
  EXPECT_EQ(c.groups[0].rows.size(), 5u);
  EXPECT_NEAR(c.groups[0].joints[0].steady_rmse_rad.mean, 0.0032, kTol);
}

TEST(TrialComparison, DeviationFromTheBaseline) {
  std::vector<LoadedTrial> trials;
  trials.push_back(loaded(1, "pid", constantErrorTrial(0.0, 0.001)));
  trials.push_back(loaded(2, "pid", constantErrorTrial(0.0, 0.004)));
  // A trial whose error is a sine of amplitude 2 mrad: its RMS difference from a 1 mrad constant is
  // sqrt(1e-6 + 2e-6) (mean square of 2 mrad sin is 2e-6; the cross term averages out over whole cycles).
  SyntheticTrialSpec sp;
  sp.error = [](double t, bool) { return 0.002 * std::sin(2.0 * std::numbers::pi * 1.25 * t); };
  trials.push_back(loaded(3, "adaptive", syntheticTrial(sp)));
  ComparisonOptions o;
  const TrialComparison c = compareLoadedTrials(trials, o, &trials[0]);
  ASSERT_EQ(c.baseline, TrialId{1});
  EXPECT_TRUE(c.rows[0].is_baseline);
  EXPECT_FALSE(c.rows[1].is_baseline);

  const auto& self = *c.rows[0].deviation[0];
  EXPECT_NEAR(self.delta_steady_rmse_rad, 0.0, kTol);
  EXPECT_NEAR(self.rms_error_diff_time_rad, 0.0, kTol);
  EXPECT_NEAR(self.rms_error_diff_cycle_rad, 0.0, kTol);

  const auto& d = *c.rows[1].deviation[0];
  EXPECT_NEAR(d.delta_steady_rmse_rad, 0.003, kTol);
  EXPECT_NEAR(d.rms_error_diff_time_rad, 0.003, kTol);
  EXPECT_NEAR(d.rms_angle_diff_time_rad, 0.003, kTol);
  EXPECT_NEAR(d.rms_error_diff_cycle_rad, 0.003, 1e-9);
  EXPECT_NEAR(d.rms_angle_diff_cycle_rad, 0.003, 1e-9);
  EXPECT_FALSE(c.rows[1].deviation[1].has_value());  // no MTP in either

  const auto& s = *c.rows[2].deviation[0];
  EXPECT_NEAR(s.delta_steady_rmse_rad, 0.002 / std::sqrt(2.0) - 0.001, 1e-9);
  EXPECT_NEAR(s.rms_error_diff_time_rad, std::sqrt(3e-6), 1e-8);
  // By gait cycle: the mean cycles differ by 2 mrad sin(phase) - 1 mrad, RMS sqrt(2e-6 + 1e-6) on the
  // phase grid (201 points over a whole cycle: the end point repeats the start, so within 1 %).
  EXPECT_NEAR(s.rms_error_diff_cycle_rad, std::sqrt(3e-6), 0.01 * std::sqrt(3e-6));
}

TEST(TrialComparison, BaselineAtAnotherRateIsInterpolated) {
  std::vector<LoadedTrial> trials;
  trials.push_back(loaded(1, "pid", constantErrorTrial(0.0, 0.002)));
  SyntheticTrialSpec sp;
  sp.rate_hz = 500.0;
  sp.error = [](double t, bool) { return t < 2.0 ? 0.0 : 0.0005; };
  LoadedTrial base = loaded(9, "pid", syntheticTrial(sp));
  const TrialComparison c = compareLoadedTrials(trials, ComparisonOptions{}, &base);
  EXPECT_FALSE(c.rows[0].is_baseline);
  EXPECT_NEAR(c.rows[0].deviation[0]->rms_error_diff_time_rad, 0.0015, 1e-9);
  // The angle: both follow the same sine, the baseline interpolated linearly between its 2 ms samples.
  EXPECT_NEAR(c.rows[0].deviation[0]->rms_angle_diff_time_rad, 0.0015, 1e-4);
}

TEST(TrialComparison, GoldenTrialIsOnePerWorkspaceAndIsTheDefaultBaseline) {
  test::TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  std::vector<TrialId> ids;
  for (double e : {0.001, 0.002, 0.003}) {
    TrialContext ctx;
    ctx.steady_start_s = 2.0;
    ctx.reference_period_s = 0.8;
    ctx.tags = {"x"};
    const TrialId id = store.beginTrial(buildTrialMeta(EngineConfig{}, ctx));
    const auto s = constantErrorTrial(0.0, e);
    store.appendSamples(id, s.data(), s.size());
    store.finishTrial(id);
    ids.push_back(id);
  }
  EXPECT_FALSE(goldenTrial(store).has_value());
  setGoldenTrial(store, ids[1]);
  EXPECT_EQ(goldenTrial(store), ids[1]);
  setGoldenTrial(store, ids[2]);  // moves: only one golden trial
  EXPECT_EQ(goldenTrial(store), ids[2]);
  EXPECT_EQ(store.meta(ids[1]).tags, (std::vector<std::string>{"x"}));
  EXPECT_EQ(store.meta(ids[2]).tags, (std::vector<std::string>{"golden", "x"}));
  EXPECT_THROW(setGoldenTrial(store, TrialId{999}), TrialStoreError);
  EXPECT_EQ(goldenTrial(store), ids[2]);  // unchanged by the failed call

  // The golden trial is the baseline when none is given, even when not among the compared ids.
  const TrialComparison c = compareTrials(store, {ids[0], ids[1]});
  ASSERT_EQ(c.baseline, ids[2]);
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_NEAR(c.rows[0].deviation[0]->delta_steady_rmse_rad, -0.002, kTol);
  ComparisonOptions explicit_base;
  explicit_base.baseline = ids[0];
  EXPECT_EQ(compareTrials(store, {ids[1]}, explicit_base).baseline, ids[0]);
  ComparisonOptions none;
  none.use_golden_as_baseline = false;
  EXPECT_FALSE(compareTrials(store, {ids[1]}, none).baseline.has_value());
  clearGoldenTrial(store);
  EXPECT_FALSE(goldenTrial(store).has_value());

  try {
    compareTrials(store, {ids[0], TrialId{77}});
    FAIL() << "an unknown id must be refused";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), TrialStoreError::Kind::NotFound);
    EXPECT_NE(std::string(e.what()).find("77"), std::string::npos) << e.what();
  }
  EXPECT_THROW(compareTrials(store, {}), std::invalid_argument);
}

}  // namespace
}  // namespace rrf
