#include <gtest/gtest.h>

#include <cmath>

#include "metrics/tracking_metrics.hpp"

namespace rrf {
namespace {

TEST(TrackingMetrics, RmseOverWholeTrialAndSteadyWindow) {
  TrackingMetricsAccumulator acc(1.0, false);
  // 0 <= t < 1: error 0.3; t >= 1: error alternating +-0.1, reference spanning [-0.5, 0.5].
  for (int i = 0; i < 100; ++i) acc.add(0.01 * i, 0.0, 0.3, false);
  for (int i = 0; i < 100; ++i)
    acc.add(1.0 + 0.01 * i, i % 2 ? 0.5 : -0.5, (i % 2 ? 0.5 : -0.5) + (i % 2 ? 0.1 : -0.1), false);
  const TrackingMetrics m = acc.result();
  EXPECT_EQ(m.samples, 200u);
  EXPECT_EQ(m.steady_samples, 100u);
  EXPECT_NEAR(m.rmse_rad, std::sqrt((100 * 0.09 + 100 * 0.01) / 200.0), 1e-12);
  EXPECT_NEAR(m.steady_rmse_rad, 0.1, 1e-12);
  EXPECT_NEAR(m.max_abs_error_rad, 0.1, 1e-12);
  EXPECT_NEAR(m.range_rad, 1.0, 1e-12);
  EXPECT_NEAR(m.steady_pct_of_range, 10.0, 1e-9);
  EXPECT_TRUE(std::isnan(m.contact_rmse_rad));  // no phases
}

TEST(TrackingMetrics, PaperPercentOfRange) {
  // Table 3: 0.8001 deg over a 50 deg range is 1.6002 %.
  TrackingMetricsAccumulator acc(0.0);
  acc.add(0.0, -25.0, -25.0 + 0.8001, false);
  acc.add(0.1, 25.0, 25.0 - 0.8001, false);
  EXPECT_NEAR(acc.result().steady_pct_of_range, 1.6002, 1e-9);
}

TEST(TrackingMetrics, ContactAndSwingPhasesAreSeparated) {
  TrackingMetricsAccumulator acc(0.0, true);
  for (int i = 0; i < 10; ++i) acc.add(i, 0.0, 0.2, true);
  for (int i = 0; i < 30; ++i) acc.add(10 + i, 0.0, 0.1, false);
  const TrackingMetrics m = acc.result();
  EXPECT_NEAR(m.contact_rmse_rad, 0.2, 1e-12);
  EXPECT_NEAR(m.swing_rmse_rad, 0.1, 1e-12);
  EXPECT_NEAR(m.steady_rmse_rad, std::sqrt((10 * 0.04 + 30 * 0.01) / 40.0), 1e-12);
}

TEST(TrialStatistics, MeanAndSampleStandardDeviation) {
  const double v[] = {1.0, 2.0, 3.0, 4.0};
  const TrialStatistics s = summarize(v, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-12);  // n - 1 in the denominator
  const TrialStatistics one = summarize(v, 1);
  EXPECT_DOUBLE_EQ(one.mean, 1.0);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(summarize(v, 0).mean));
}

}  // namespace
}  // namespace rrf
