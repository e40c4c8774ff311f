// Trend and change detection over per-cycle figures: steps and ramps of known size at known cycles are
// detected where the rule's window and confirmation put them, a stationary noisy series is not, the
// direction filter, skipped cycles, the slope, the description and the rule checks.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "footwear/cycle_trends.hpp"
#include "support/allocation_counter.hpp"

namespace rrf {
namespace {

constexpr std::size_t kMtp = jointIndex(Joint::Mtp);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

CycleMetrics cycleWith(std::uint64_t index, double stiffness_Nm_per_rad) {
  CycleMetrics c;
  c.index = index;
  c.complete = 1;
  c.joints[kMtp].present = 1;
  c.joints[kMtp].bending_stiffness_Nm_per_rad = stiffness_Nm_per_rad;
  return c;
}

struct Outcome {
  std::optional<TrendDetection> detection;
  std::uint64_t reported_at = 0;  // the cycle whose add() returned it
  TrendState state;
};

// Feeds x(i) for i in [0, n) to a monitor with one rule and returns the (first) detection.
template <class F>
Outcome feed(const TrendRule& rule, std::uint64_t n, F&& x) {
  CycleTrendMonitor m({rule});
  Outcome o;
  for (std::uint64_t i = 0; i < n; ++i) {
    const auto found = m.add(cycleWith(i, x(i)));
    if (!found.empty() && !o.detection) {
      EXPECT_EQ(found.size(), 1u);
      o.detection = found.front();
      o.reported_at = i;
    }
  }
  o.state = m.state(0);
  return o;
}

// Default rule: limit 10 %, baseline 100 cycles, window 50, 20 confirmations.
TrendRule stiffnessRule(int direction = 0) {
  TrendRule r;
  r.direction = direction;
  return r;
}

// A step of s (a fraction, |s| > L) at cycle c0 carries the window mean past the limit L once m of the
// window's W values are after the step, m = floor(W L / |s|) + 1 (for a step that does not hit the
// limit exactly); the run of confirmations starts there and is reported confirm_cycles - 1 later.
std::uint64_t stepDetectionCycle(std::uint64_t c0, double s, const TrendRule& r) {
  const auto m =
      static_cast<std::uint64_t>(std::floor(static_cast<double>(r.window_cycles) * r.limit_fraction / std::abs(s))) + 1;
  return c0 + m - 1;
}

TEST(CycleTrend, StepDropIsDetectedWhereTheWindowPutsIt) {
  const TrendRule rule = stiffnessRule();
  const std::uint64_t c0 = 1000;
  const double step = -0.3;
  const auto o = feed(rule, 3000, [&](std::uint64_t i) { return i < c0 ? 150.0 : 150.0 * (1.0 + step); });
  ASSERT_TRUE(o.detection.has_value());
  const std::uint64_t expected = stepDetectionCycle(c0, step, rule);  // 1016
  EXPECT_EQ(expected, 1016u);
  EXPECT_EQ(o.detection->cycle, expected);
  EXPECT_EQ(o.reported_at, expected + rule.confirm_cycles - 1);
  EXPECT_DOUBLE_EQ(o.detection->baseline, 150.0);
  // At the report the window holds 36 cycles after the step: level 150 (1 - 0.3 x 36 / 50).
  EXPECT_NEAR(o.detection->level, 150.0 * (1.0 - 0.3 * 36.0 / 50.0), 1e-9);
  EXPECT_NEAR(o.detection->change_fraction, -0.3 * 36.0 / 50.0, 1e-12);
  // Detected once; the state keeps following the series.
  ASSERT_TRUE(o.state.detection.has_value());
  EXPECT_EQ(o.state.detection->cycle, expected);
  EXPECT_NEAR(o.state.change_fraction, step, 1e-12);
  EXPECT_NEAR(o.state.level, 105.0, 1e-9);
  EXPECT_EQ(o.state.baseline_n, 100u);
  EXPECT_NEAR(o.state.baseline_sd, 0.0, 1e-12);
}

TEST(CycleTrend, NoisyStepIsDetectedWithinFiveCycles) {
  // 2 % noise: the window mean's SD is 2 % / sqrt(50) = 0.28 %, the baseline's 0.2 %; the change grows
  // by 0.3 / 50 = 0.6 % a cycle after the step, so the crossing moves by ~0.6 cycles (SD): 5 cycles is
  // 8 SD.
  const TrendRule rule = stiffnessRule();
  std::mt19937_64 rng(20240611);
  std::normal_distribution<double> noise(0.0, 0.02);
  const std::uint64_t c0 = 2513;
  const auto o = feed(rule, 4000, [&](std::uint64_t i) { return 150.0 * (i < c0 ? 1.0 : 0.7) * (1.0 + noise(rng)); });
  ASSERT_TRUE(o.detection.has_value());
  const auto expected = static_cast<double>(stepDetectionCycle(c0, -0.3, rule));
  EXPECT_NEAR(static_cast<double>(o.detection->cycle), expected, 5.0);
  EXPECT_LT(o.detection->change_fraction, -0.1);
  EXPECT_NEAR(o.state.baseline_mean, 150.0, 150.0 * 0.02 * 5.0 / 10.0);  // 5 SD of a 100-cycle mean
  EXPECT_NEAR(o.state.baseline_sd, 150.0 * 0.02, 150.0 * 0.02 * 0.4);    // sample SD of 100: +-7 % (1 SD)
}

TEST(CycleTrend, RampDropIsDetectedWhereTheLaggingWindowCrossesTheLimit) {
  // x = 150 (1 - r (i - c0)) after c0: once the window lies on the ramp its mean lags the ramp by
  // (W - 1) / 2 = 24.5 cycles, so the change -r (i - c0 - 24.5) passes -10 % at i = c0 + 0.1 / r + 24.5,
  // the first whole cycle after it: c0 + 225 for r = 5e-4 / cycle.
  const TrendRule rule = stiffnessRule();
  const std::uint64_t c0 = 500;
  const double r = 5e-4;
  const auto ramp = [&](std::uint64_t i) { return i < c0 ? 150.0 : 150.0 * (1.0 - r * static_cast<double>(i - c0)); };
  auto o = feed(rule, 2000, ramp);
  ASSERT_TRUE(o.detection.has_value());
  EXPECT_EQ(o.detection->cycle, c0 + 225);
  // The least-squares line through the flat 500 cycles and the ramp's 1500 (-75 per 1000 on the ramp):
  // -63.26 per 1000 cycles, from the series' moments.
  EXPECT_NEAR(o.state.slope_per_1000_cycles, -63.26, 0.01);
  // With 2 % noise: the level's SD (0.35 % with the baseline's) over the ramp's 0.05 % per cycle is
  // 7 cycles; tolerance 30 cycles (over 4 SD).
  std::mt19937_64 rng(99);
  std::normal_distribution<double> noise(0.0, 0.02);
  o = feed(rule, 2000, [&](std::uint64_t i) { return ramp(i) * (1.0 + noise(rng)); });
  ASSERT_TRUE(o.detection.has_value());
  EXPECT_NEAR(static_cast<double>(o.detection->cycle), static_cast<double>(c0 + 225), 30.0);
}

TEST(CycleTrend, StationaryNoiseRaisesNoAlarmOver20000Cycles) {
  // Limit 10 % against 2 % cycle-to-cycle noise: the change's SD is ~0.35 %, the limit 29 SD away.
  const TrendRule rule = stiffnessRule();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 0.02);
  CycleTrendMonitor m({rule});
  double worst = 0.0;
  for (std::uint64_t i = 0; i < 20000; ++i) {
    EXPECT_TRUE(m.add(cycleWith(i, 150.0 * (1.0 + noise(rng)))).empty()) << "cycle " << i;
    const double c = m.state(0).change_fraction;
    if (std::isfinite(c)) worst = std::max(worst, std::abs(c));
  }
  const TrendState s = m.state(0);
  EXPECT_FALSE(s.detection.has_value());
  EXPECT_LT(worst, 0.025);  // ~7 SD of the change: far from the limit
  // Least squares over 20 000 cycles with 3 N m/rad noise: slope SD 3 / sqrt(N^3 / 12) = 3.7e-6 per
  // cycle = 0.0037 per 1000 cycles; bound 0.02 (over 5 SD).
  EXPECT_NEAR(s.slope_per_1000_cycles, 0.0, 0.02);
}

TEST(CycleTrend, DirectionFilter) {
  const auto up = [](std::uint64_t i) { return i < 1000 ? 150.0 : 195.0; };    // +30 %
  const auto down = [](std::uint64_t i) { return i < 1000 ? 150.0 : 105.0; };  // -30 %
  EXPECT_FALSE(feed(stiffnessRule(-1), 2000, up).detection.has_value());
  EXPECT_FALSE(feed(stiffnessRule(+1), 2000, down).detection.has_value());
  const auto rise = feed(stiffnessRule(+1), 2000, up);
  ASSERT_TRUE(rise.detection.has_value());
  EXPECT_EQ(rise.detection->cycle, 1016u);
  EXPECT_GT(rise.detection->change_fraction, 0.1);
  EXPECT_TRUE(feed(stiffnessRule(0), 2000, up).detection.has_value());
  EXPECT_TRUE(feed(stiffnessRule(-1), 2000, down).detection.has_value());
  // A change too small for the limit is no change.
  EXPECT_FALSE(feed(stiffnessRule(0), 2000, [](std::uint64_t i) { return i < 1000 ? 150.0 : 140.0; }).detection);
}

TEST(CycleTrend, CyclesWithoutTheFigureAreSkipped) {
  // Every third cycle has no stiffness (NaN), every seventh is incomplete with a wild value: neither
  // counts for the baseline, the window or the confirmations, nor breaks a run.
  const TrendRule rule = stiffnessRule();
  CycleTrendMonitor m({rule});
  std::vector<std::uint64_t> valued;
  std::optional<TrendDetection> found;
  const std::uint64_t c0 = 1500;
  for (std::uint64_t i = 0; i < 3000; ++i) {
    CycleMetrics c = cycleWith(i, i < c0 ? 150.0 : 105.0);
    if (i % 3 == 0) c.joints[kMtp].bending_stiffness_Nm_per_rad = kNaN;
    if (i % 7 == 0) {
      c.complete = 0;
      c.joints[kMtp].bending_stiffness_Nm_per_rad = 1.0;
    }
    const bool counts = c.complete && std::isfinite(c.joints[kMtp].bending_stiffness_Nm_per_rad);
    if (counts) valued.push_back(i);
    if (i == 300) {
      // 300 cycles in, 100 of the 172 valued ones make the baseline.
      EXPECT_EQ(m.state(0).baseline_n, 100u);
      EXPECT_DOUBLE_EQ(m.state(0).baseline_mean, 150.0);
    }
    for (const auto& d : m.add(c)) found = d;
  }
  ASSERT_TRUE(found.has_value());
  // The 17th valued cycle at or after the step (m = 17 for a 30 % step in a 50-cycle window).
  std::size_t k = 0;
  while (valued[k] < c0) ++k;
  EXPECT_EQ(found->cycle, valued[k + 16]);
  // A joint that is absent has no figure either.
  CycleMetrics absent = cycleWith(0, 150.0);
  absent.joints[kMtp].present = 0;
  EXPECT_TRUE(std::isnan(cycleQuantityValue(absent.joints[kMtp], CycleQuantity::ContactDuration)));
}

TEST(CycleTrend, SlopePerThousandCycles) {
  // x = 100 + 0.002 i: 2 per 1000 cycles, also at a resumed run's large indices (centred sums).
  for (std::uint64_t first : {std::uint64_t{0}, std::uint64_t{5'000'000}}) {
    CycleTrendMonitor m({stiffnessRule()});
    EXPECT_TRUE(std::isnan(m.state(0).slope_per_1000_cycles));
    for (std::uint64_t i = first; i < first + 5000; ++i)
      m.add(cycleWith(i, 100.0 + 0.002 * static_cast<double>(i - first)));
    EXPECT_NEAR(m.state(0).slope_per_1000_cycles, 2.0, 1e-9) << first;
  }
}

TEST(CycleTrend, SeveralRulesOnOneMonitor) {
  TrendRule energy;
  energy.quantity = CycleQuantity::EnergyLoop;
  energy.limit_fraction = 0.2;
  TrendRule ankle = stiffnessRule();
  ankle.joint = Joint::Ankle;
  CycleTrendMonitor m({stiffnessRule(), energy, ankle});
  std::vector<TrendDetection> all;
  for (std::uint64_t i = 0; i < 2000; ++i) {
    CycleMetrics c = cycleWith(i, i < 1000 ? 150.0 : 105.0);
    c.joints[kMtp].energy_loop_J = 0.25;  // steady
    for (const auto& d : m.add(c)) all.push_back(d);
  }
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].rule.quantity, CycleQuantity::BendingStiffness);
  EXPECT_EQ(m.state(2).baseline_n, 0u);  // the ankle was never present
  EXPECT_TRUE(std::isnan(m.state(2).level));
  EXPECT_NEAR(m.state(1).level, 0.25, 1e-12);
}

TEST(CycleTrend, AddDoesNotAllocateWithoutADetection) {
  CycleTrendMonitor m({stiffnessRule(), stiffnessRule(-1)});
  test::CountAllocations count;
  for (std::uint64_t i = 0; i < 5000; ++i) (void)m.add(cycleWith(i, 150.0 + static_cast<double>(i % 5)));
  (void)m.state(0);
  EXPECT_EQ(count.count(), 0u);
}

TEST(CycleTrend, DescribeReadsAsASentence) {
  TrendDetection d;
  d.rule = stiffnessRule();
  d.cycle = 2513;
  d.baseline = 150.2;
  d.level = 134.6;
  d.change_fraction = 134.6 / 150.2 - 1.0;
  EXPECT_EQ(d.describe(),
            "MTP bending stiffness down 10.4 % from its first 100 cycles (from 150.2 to 134.6 N m/rad) at cycle 2513");
  d.rule.joint = Joint::Ankle;
  d.rule.quantity = CycleQuantity::EnergyLoop;
  d.rule.baseline_cycles = 200;
  d.baseline = 0.25;
  d.level = 0.3;
  d.change_fraction = 0.2;
  d.cycle = 7;
  EXPECT_EQ(d.describe(), "Ankle energy loop up 20.0 % from its first 200 cycles (from 0.25 to 0.3 J) at cycle 7");
}

TEST(CycleTrend, QuantityNamesUnitsAndValues) {
  std::vector<std::string> names;
  JointCycleMetrics j;
  j.present = 1;
  j.bending_stiffness_Nm_per_rad = 1, j.energy_loop_J = 2, j.torque_max_Nm = 3, j.angle_max_rad = 4;
  j.contact_duration_s = 5, j.swing_angle_rmse_rad = 6, j.contact_torque_rmse_Nm = 7;
  j.swing_command_rms_Nm = 8, j.contact_command_rms_Nm = 9;
  for (std::size_t q = 0; q < kCycleQuantityCount; ++q) {
    const auto cq = static_cast<CycleQuantity>(q);
    names.emplace_back(cycleQuantityName(cq));
    EXPECT_NE(std::string(cycleQuantityUnit(cq)), "");
    EXPECT_EQ(cycleQuantityValue(j, cq), static_cast<double>(q + 1)) << names.back();
  }
  for (std::size_t a = 0; a < names.size(); ++a)
    for (std::size_t b = a + 1; b < names.size(); ++b) EXPECT_NE(names[a], names[b]);
  EXPECT_STREQ(cycleQuantityName(CycleQuantity::BendingStiffness), "bending_stiffness");
  EXPECT_STREQ(cycleQuantityUnit(CycleQuantity::BendingStiffness), "N m/rad");
  EXPECT_STREQ(cycleQuantityUnit(CycleQuantity::EnergyLoop), "J");
  EXPECT_STREQ(cycleQuantityUnit(CycleQuantity::ContactDuration), "s");
}

TEST(CycleTrend, RejectsBadRules) {
  const auto bad = [](auto change) {
    TrendRule r;
    change(r);
    return std::vector<TrendRule>{r};
  };
  EXPECT_THROW(CycleTrendMonitor(bad([](TrendRule& r) { r.window_cycles = 0; })), std::invalid_argument);
  EXPECT_THROW(CycleTrendMonitor(bad([](TrendRule& r) { r.baseline_cycles = 0; })), std::invalid_argument);
  EXPECT_THROW(CycleTrendMonitor(bad([](TrendRule& r) { r.confirm_cycles = 0; })), std::invalid_argument);
  EXPECT_THROW(CycleTrendMonitor(bad([](TrendRule& r) { r.limit_fraction = 0.0; })), std::invalid_argument);
  EXPECT_THROW(CycleTrendMonitor(bad([](TrendRule& r) { r.limit_fraction = kNaN; })), std::invalid_argument);
  EXPECT_THROW(CycleTrendMonitor(bad([](TrendRule& r) { r.direction = 2; })), std::invalid_argument);
  EXPECT_NO_THROW(CycleTrendMonitor(std::vector<TrendRule>{}));
}

}  // namespace
}  // namespace rrf
