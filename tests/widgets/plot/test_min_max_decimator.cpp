#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "plot/min_max_decimator.hpp"
#include "plot/signal_buffer.hpp"

namespace rrf::gui {
namespace {

// 1 kHz samples of a noisy sine from t = 0.
SignalBuffer noisySine(std::size_t n, std::size_t capacity = 0) {
  SignalBuffer b(capacity == 0 ? n : capacity);
  std::uint64_t state = 12345;
  for (std::size_t i = 0; i < n; ++i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    const double noise = static_cast<double>(state >> 11) / static_cast<double>(1ULL << 53) - 0.5;
    const double t = static_cast<double>(i) * 1e-3;
    b.append(t, std::sin(2.0 * 3.14159 * 1.157 * t) + 0.1 * noise);
  }
  return b;
}

bool strictlyIncreasing(const std::vector<double>& t) {
  return std::adjacent_find(t.begin(), t.end(), [](double a, double b) { return !(a < b); }) == t.end();
}

TEST(MinMaxDecimator, AOneSampleSpikeSurvives) {
  SignalBuffer b(100'000);
  for (std::size_t i = 0; i < 100'000; ++i) {
    const double v = i == 43'210 ? 5.0 : (i == 70'001 ? -7.0 : 0.0);
    b.append(static_cast<double>(i) * 1e-3, v);
  }
  Polyline out;
  decimateMinMax(b, 0.0, 100.0, 300, out);
  ASSERT_FALSE(out.empty());
  EXPECT_LE(out.size(), 4u * 300u);
  const auto up = std::find(out.v.begin(), out.v.end(), 5.0);
  ASSERT_NE(up, out.v.end());
  EXPECT_DOUBLE_EQ(out.t[static_cast<std::size_t>(up - out.v.begin())], 43.210);
  const auto down = std::find(out.v.begin(), out.v.end(), -7.0);
  ASSERT_NE(down, out.v.end());
  EXPECT_DOUBLE_EQ(out.t[static_cast<std::size_t>(down - out.v.begin())], 70.001);
}

TEST(MinMaxDecimator, AtMostFourPointsPerColumn) {
  const SignalBuffer b = noisySine(60'000);
  Polyline out;
  for (std::size_t w : {1u, 2u, 7u, 100u, 799u, 1920u}) {
    decimateMinMax(b, 5.0, 55.0, w, out);
    EXPECT_LE(out.size(), 4 * w) << "columns " << w;
    EXPECT_GT(out.size(), 0u);
    EXPECT_TRUE(strictlyIncreasing(out.t)) << "columns " << w;
  }
}

TEST(MinMaxDecimator, FewerPointsThanColumnsGivesTheRawPoints) {
  const SignalBuffer b = noisySine(2000);  // t = 0 .. 1.999
  Polyline out;
  // Between samples: 501..900 inside, with 500 and 901 either side, 402 points for 800 columns.
  decimateMinMax(b, 0.5005, 0.9005, 800, out);
  ASSERT_EQ(out.size(), 402u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out.t[i], b.t(500 + i));
    EXPECT_EQ(out.v[i], b.v(500 + i));
  }
}

TEST(MinMaxDecimator, IncludesOnePointEitherSideOfTheRange) {
  SignalBuffer b(1000);
  for (int i = 0; i < 100; ++i) b.append(static_cast<double>(i), static_cast<double>(i % 7));
  Polyline out;
  decimateMinMax(b, 10.5, 20.5, 1000, out);  // raw: 11..20 inside
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.t.front(), 10.0);
  EXPECT_EQ(out.t.back(), 21.0);
  EXPECT_EQ(out.size(), 12u);

  decimateMinMax(b, 10.5, 90.5, 5, out);  // decimated: the outside points land in the edge columns
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.t.front(), 10.0);
  EXPECT_EQ(out.t.back(), 91.0);

  decimateMinMax(b, -50.0, 5.5, 1000, out);  // nothing before the data
  EXPECT_EQ(out.t.front(), 0.0);
  EXPECT_EQ(out.t.back(), 6.0);
  decimateMinMax(b, 95.5, 200.0, 1000, out);  // nothing after it
  EXPECT_EQ(out.t.front(), 95.0);
  EXPECT_EQ(out.t.back(), 99.0);
}

TEST(MinMaxDecimator, ARangeBetweenTwoPointsGivesTheSegmentCrossingIt) {
  SignalBuffer b(10);
  b.append(0.0, 1.0);
  b.append(10.0, 2.0);
  Polyline out;
  decimateMinMax(b, 3.0, 4.0, 500, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.t[0], 0.0);
  EXPECT_EQ(out.t[1], 10.0);
}

TEST(MinMaxDecimator, KeepsEveryColumnsEnvelopeAndEnds) {
  const SignalBuffer b = noisySine(30'000);
  const double t0 = 3.0;
  const double t1 = 23.0;
  const std::size_t w = 640;
  Polyline out;
  decimateMinMax(b, t0, t1, w, out);
  const auto columnOf = [&](double t) {
    return static_cast<std::size_t>(
        std::clamp((t - t0) * static_cast<double>(w) / (t1 - t0), 0.0, static_cast<double>(w - 1)));
  };
  std::vector<double> raw_min(w, std::numeric_limits<double>::infinity());
  std::vector<double> raw_max(w, -std::numeric_limits<double>::infinity());
  std::vector<double> raw_first_t(w, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> raw_last_t(w, std::numeric_limits<double>::quiet_NaN());
  const std::size_t first = b.lowerBound(t0) - 1;
  const std::size_t last = b.upperBound(t1) + 1;
  for (std::size_t i = first; i < last; ++i) {
    const std::size_t c = columnOf(b.t(i));
    raw_min[c] = std::min(raw_min[c], b.v(i));
    raw_max[c] = std::max(raw_max[c], b.v(i));
    if (std::isnan(raw_first_t[c])) raw_first_t[c] = b.t(i);
    raw_last_t[c] = b.t(i);
  }
  std::vector<double> out_min(w, std::numeric_limits<double>::infinity());
  std::vector<double> out_max(w, -std::numeric_limits<double>::infinity());
  std::vector<double> out_first_t(w, std::numeric_limits<double>::quiet_NaN());
  std::vector<double> out_last_t(w, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t c = columnOf(out.t[i]);
    out_min[c] = std::min(out_min[c], out.v[i]);
    out_max[c] = std::max(out_max[c], out.v[i]);
    if (std::isnan(out_first_t[c])) out_first_t[c] = out.t[i];
    out_last_t[c] = out.t[i];
  }
  for (std::size_t c = 0; c < w; ++c) {
    EXPECT_EQ(out_min[c], raw_min[c]) << "column " << c;
    EXPECT_EQ(out_max[c], raw_max[c]) << "column " << c;
    EXPECT_EQ(out_first_t[c], raw_first_t[c]) << "column " << c;
    EXPECT_EQ(out_last_t[c], raw_last_t[c]) << "column " << c;
  }
}

TEST(MinMaxDecimator, WorksOnAWrappedRing) {
  const SignalBuffer b = noisySine(25'000, 10'000);  // t = 15 .. 24.999, wrapped
  Polyline out;
  decimateMinMax(b, 14.0, 30.0, 200, out);
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.t.front(), 15.0);
  EXPECT_EQ(out.t.back(), b.latestT());
  EXPECT_LE(out.size(), 800u);
  EXPECT_TRUE(strictlyIncreasing(out.t));
}

TEST(MinMaxDecimator, EmptyBufferOrRangeGivesNothing) {
  const SignalBuffer empty(100);
  const SignalBuffer b = noisySine(1000);
  Polyline out;
  out.t = {1.0};
  out.v = {1.0};
  decimateMinMax(empty, 0.0, 1.0, 100, out);
  EXPECT_TRUE(out.empty());
  decimateMinMax(b, 0.5, 0.5, 100, out);
  EXPECT_TRUE(out.empty());
  decimateMinMax(b, 0.7, 0.2, 100, out);
  EXPECT_TRUE(out.empty());
  decimateMinMax(b, 0.0, 1.0, 0, out);  // zero columns: one
  EXPECT_GT(out.size(), 0u);
  EXPECT_LE(out.size(), 4u);
}

TEST(MinMaxDecimator, DoesNotReallocateOnceWarm) {
  const SignalBuffer b = noisySine(60'000);
  Polyline out;
  decimateMinMax(b, 0.0, 10.0, 1200, out);
  const double* t_data = out.t.data();
  const double* v_data = out.v.data();
  for (int frame = 0; frame < 50; ++frame) {
    const double t0 = 0.1 * frame;
    decimateMinMax(b, t0, t0 + 10.0, 1200, out);
    decimateMinMax(b, t0, t0 + 0.5, 1200, out);  // fewer points than columns: the raw copy
  }
  EXPECT_EQ(out.t.data(), t_data);
  EXPECT_EQ(out.v.data(), v_data);
}

}  // namespace
}  // namespace rrf::gui
