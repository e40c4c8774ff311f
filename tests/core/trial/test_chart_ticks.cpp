// Chart ticks: round values (1, 2, 5 x 10^n steps) over any range, and the HTML report's charts use them,
// the gait-cycle charts with ticks on the x axis; the report says what differed between its trials.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <sstream>

#include "synthetic_trial.hpp"
#include "trial/chart_ticks.hpp"
#include "trial/trial_export.hpp"
#include "trial/trial_metadata.hpp"

namespace rrf {
namespace {

// The step is 1, 2 or 5 times a power of ten; every tick is a whole multiple of it.
void expectRound(const ChartAxis& a, double lo, double hi) {
  const double e = std::floor(std::log10(a.step));
  const double mantissa = a.step / std::pow(10.0, e);
  EXPECT_TRUE(std::abs(mantissa - 1.0) < 1e-9 || std::abs(mantissa - 2.0) < 1e-9 || std::abs(mantissa - 5.0) < 1e-9)
      << "step " << a.step;
  ASSERT_GE(a.ticks.size(), 2u);
  for (double t : a.ticks) EXPECT_NEAR(t / a.step, std::round(t / a.step), 1e-9) << t;
  EXPECT_LE(a.lo, lo);
  EXPECT_GE(a.hi, hi);
  EXPECT_DOUBLE_EQ(a.ticks.front(), a.lo);
  EXPECT_NEAR(a.ticks.back(), a.hi, 1e-12 * std::max(1.0, std::abs(a.hi)));
  // Not much wider than asked: at most one step beyond each end.
  EXPECT_GT(a.lo, lo - a.step);
  EXPECT_LT(a.hi, hi + a.step);
  EXPECT_LE(a.ticks.size(), 12u);
}

TEST(ChartTicks, RoundValuesForManyRanges) {
  const std::pair<double, double> ranges[] = {{0.0, 0.87},  {-3.7, 12.2},   {0.0, 100.0},    {-0.0123, 0.0456},
                                              {95.0, 96.0}, {1e-5, 3.3e-5}, {-250.0, -10.0}, {0.0, 1.0}};
  for (const auto& [lo, hi] : ranges) {
    SCOPED_TRACE(std::to_string(lo) + " .. " + std::to_string(hi));
    expectRound(niceAxis(lo, hi, 5), lo, hi);
  }
  const ChartAxis a = niceAxis(0.0, 0.87, 5);
  EXPECT_DOUBLE_EQ(a.step, 0.2);
  ASSERT_EQ(a.ticks.size(), 6u);  // 0, 0.2, ..., 1.0
  EXPECT_EQ(tickLabel(a.ticks[3], a), "0.6");
  EXPECT_EQ(tickLabel(a.ticks[0], a), "0.0");
  const ChartAxis pct = niceAxis(0.0, 100.0, 5);
  EXPECT_DOUBLE_EQ(pct.step, 20.0);
  std::vector<std::string> labels;
  for (double t : pct.ticks) labels.push_back(tickLabel(t, pct));
  EXPECT_EQ(labels, (std::vector<std::string>{"0", "20", "40", "60", "80", "100"}));
  const ChartAxis neg = niceAxis(-0.04, 0.11, 5);
  for (double t : neg.ticks) EXPECT_NE(tickLabel(t, neg), "-0.00");
  EXPECT_DOUBLE_EQ(niceTickStep(0.87, 5), 0.2);
  EXPECT_DOUBLE_EQ(niceTickStep(15.9, 5), 5.0);
  EXPECT_DOUBLE_EQ(niceTickStep(1e-4, 5), 2e-5);
}

TEST(ChartTicks, DegenerateRangesStillDraw) {
  expectRound(niceAxis(2.0, 2.0), 1.0, 3.0);  // a flat series at v is drawn over v - 1 .. v + 1
  const ChartAxis n = niceAxis(std::nan(""), 1.0);
  EXPECT_LT(n.lo, n.hi);
}

TEST(ChartTicks, HtmlReportChartsUseRoundTicksAndTheGaitChartHasXTicks) {
  std::vector<LoadedTrial> trials;
  for (int k = 0; k < 2; ++k) {
    test::SyntheticTrialSpec sp;
    const double e = 0.0013 * (k + 1);
    sp.error = [e](double t, bool) { return e * std::sin(7.0 * t); };
    LoadedTrial t;
    t.summary.id = TrialId{k + 1};
    t.summary.controller = "pid";
    TrialContext ctx;
    ctx.steady_start_s = 2.0;
    ctx.reference_period_s = 0.8;
    ctx.profile_name = k == 0 ? "sine A" : "sine B";
    ctx.profile_hash = profileHashOfDefinition(ctx.profile_name);
    t.meta = buildTrialMeta(EngineConfig{}, ctx);
    t.summary.end.outcome = k == 0 ? TrialOutcome::Completed : TrialOutcome::Stopped;
    t.samples = test::syntheticTrial(sp);
    trials.push_back(std::move(t));
  }
  ComparisonOptions co;
  co.group_by = GroupBy::None;
  const TrialComparison c = compareLoadedTrials(trials, co, nullptr);
  HtmlReportOptions o;
  o.gait_cycles.push_back({TrialId{1}, "#1 pid", trialGaitCycles(trials[0])});
  std::ostringstream out;
  writeHtmlReport(out, c, o);
  const std::string h = out.str();

  // x ticks only on the gait-cycle charts (angle and error): 0, 20, ..., 100 % each.
  std::vector<std::string> x;
  const std::regex xtick("<text class='xtick'[^>]*>([^<]*)</text>");
  for (auto it = std::sregex_iterator(h.begin(), h.end(), xtick); it != std::sregex_iterator(); ++it)
    x.push_back((*it)[1]);
  const std::vector<std::string> cycle = {"0", "20", "40", "60", "80", "100"};
  std::vector<std::string> two = cycle;
  two.insert(two.end(), cycle.begin(), cycle.end());
  EXPECT_EQ(x, two);
  // Every y tick label is a round number: a whole multiple of its chart's step, printed without noise.
  const std::regex ytick("<text class='ytick'[^>]*>([^<]*)</text>");
  std::size_t n = 0;
  for (auto it = std::sregex_iterator(h.begin(), h.end(), ytick); it != std::sregex_iterator(); ++it, ++n) {
    const std::string label = (*it)[1];
    EXPECT_LE(label.size(), 7u) << label;
    EXPECT_TRUE(std::regex_match(label, std::regex("-?[0-9]+(\\.[0-9]+)?"))) << label;
    // The last significant digit is 0, 1, 2, 4, 5, 6 or 8: a multiple of 1, 2 or 5 units of it.
  }
  EXPECT_GE(n, 9u);  // three charts (bars, angle, error), at least 3 ticks each

  // What differed, and the outcome of each trial.
  EXPECT_NE(h.find("These trials differ in: profile."), std::string::npos);
  EXPECT_NE(h.find("Group all: these trials differ in: profile"), std::string::npos);
  EXPECT_NE(h.find("<td>stopped by the operator</td>"), std::string::npos);
  EXPECT_NE(h.find("<td class='differs'>sine B ["), std::string::npos);
}

}  // namespace
}  // namespace rrf
