#include "reference/periodic_spline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace rrf {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Deliberately non-uniform knots over [x0, x0 + period): spacing varies by about +-40 %.
std::vector<double> jitteredKnots(std::size_t n, double x0, double period) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = static_cast<double>(i);
    x[i] = x0 + period * (k + 0.4 * std::sin(1.7 * k)) / static_cast<double>(n);
  }
  return x;
}

struct SineCase {
  double x0 = 0.3;
  double period = 0.864;
  double amplitude = 0.4;
  double omega() const { return kTwoPi / period; }
  double f(double x) const { return amplitude * std::sin(omega() * x); }
  double f1(double x) const { return amplitude * omega() * std::cos(omega() * x); }
  double f2(double x) const { return -amplitude * omega() * omega() * std::sin(omega() * x); }
};

PeriodicSpline sampledSine(const SineCase& c, std::size_t n) {
  std::vector<double> x = jitteredKnots(n, c.x0, c.period);
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = c.f(x[i]);
  return PeriodicSpline(x, y, c.period);
}

struct MaxErrors {
  double value = 0, d1 = 0, d2 = 0;
};

MaxErrors errorsAgainst(const SineCase& c, const PeriodicSpline& s) {
  MaxErrors e;
  for (int k = 0; k <= 5000; ++k) {
    const double x = c.x0 + c.period * k / 5000.0;
    const PeriodicSpline::Point p = s.eval(x);
    e.value = std::max(e.value, std::abs(p.value - c.f(x)));
    e.d1 = std::max(e.d1, std::abs(p.d1 - c.f1(x)));
    e.d2 = std::max(e.d2, std::abs(p.d2 - c.f2(x)));
  }
  return e;
}

TEST(PeriodicSpline, PassesThroughEveryKnot) {
  const SineCase c;
  const PeriodicSpline s = sampledSine(c, 37);
  for (std::size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(s.eval(s.knots()[i]).value, s.values()[i], 1e-15);
}

// 100 non-uniform knots per period, the density of a 0..99 % gait file. Bounds are relative to the
// peak of each quantity, about 3x the measured error (4.0e-7, 1.2e-5, 7.3e-4).
TEST(PeriodicSpline, ReproducesSampledSineAndItsDerivatives) {
  const SineCase c;
  const MaxErrors e = errorsAgainst(c, sampledSine(c, 100));
  const double w = c.omega();
  EXPECT_LT(e.value / c.amplitude, 1.2e-6);
  EXPECT_LT(e.d1 / (c.amplitude * w), 3.5e-5);
  EXPECT_LT(e.d2 / (c.amplitude * w * w), 2.2e-3);
}

// A cubic spline's value error falls as h^4: doubling the knots must cut it by well over 8x.
TEST(PeriodicSpline, ValueErrorConvergesAtFourthOrder) {
  const SineCase c;
  const double coarse = errorsAgainst(c, sampledSine(c, 50)).value;
  const double fine = errorsAgainst(c, sampledSine(c, 100)).value;
  EXPECT_GT(coarse / fine, 12.0);
}

TEST(PeriodicSpline, IsC2AtEveryKnotIncludingTheWrap) {
  const SineCase c;
  const PeriodicSpline s = sampledSine(c, 61);
  // "Relative" to each quantity's scale over the cycle: near a zero crossing |value| alone means nothing.
  const double w = c.omega();
  const double scale[3] = {c.amplitude, c.amplitude * w, c.amplitude * w * w};
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t next = (i + 1) % s.size();
    const PeriodicSpline::Point left = s.evalInInterval(i, s.intervalLength(i));
    const PeriodicSpline::Point right = s.evalInInterval(next, 0.0);
    EXPECT_NEAR(left.value, right.value, 1e-9 * scale[0]) << "knot " << next;
    EXPECT_NEAR(left.d1, right.d1, 1e-9 * scale[1]) << "knot " << next;
    EXPECT_NEAR(left.d2, right.d2, 1e-9 * scale[2]) << "knot " << next;
  }
}

// The same C2 check on rough data (no smooth function behind it), where only a correct solve of the
// cyclic system makes d1 continuous.
TEST(PeriodicSpline, IsC2OnRoughDataWithVeryUnevenKnots) {
  std::vector<double> x{0.0, 0.001, 0.5, 0.52, 0.9, 1.7, 1.71, 2.4};
  std::vector<double> y{1.0, -2.0, 3.0, 0.5, 0.0, 4.0, -1.0, 2.0};
  const PeriodicSpline s(x, y, 3.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const std::size_t next = (i + 1) % s.size();
    const PeriodicSpline::Point left = s.evalInInterval(i, s.intervalLength(i));
    const PeriodicSpline::Point right = s.evalInInterval(next, 0.0);
    const double tol1 = 1e-9 * std::max({1.0, std::abs(left.d1), std::abs(right.d1)});
    const double tol2 = 1e-9 * std::max({1.0, std::abs(left.d2), std::abs(right.d2)});
    EXPECT_NEAR(left.value, right.value, 1e-12) << "knot " << next;
    EXPECT_NEAR(left.d1, right.d1, tol1) << "knot " << next;
    EXPECT_NEAR(left.d2, right.d2, tol2) << "knot " << next;
  }
}

TEST(PeriodicSpline, WrapsModuloThePeriodInBothDirections) {
  const SineCase c;
  const PeriodicSpline s = sampledSine(c, 40);
  for (const double x : {0.3, 0.31, 0.77, 1.0, 1.15}) {
    const PeriodicSpline::Point p = s.eval(x);
    for (const int k : {-3, -1, 1, 2, 10}) {
      const PeriodicSpline::Point q = s.eval(x + k * c.period);
      EXPECT_NEAR(q.value, p.value, 1e-12) << "x " << x << " k " << k;
      EXPECT_NEAR(q.d1, p.d1, 1e-10) << "x " << x << " k " << k;
      EXPECT_NEAR(q.d2, p.d2, 1e-8) << "x " << x << " k " << k;
    }
  }
  // The closing interval reaches x0 + period, which is the first knot again.
  EXPECT_NEAR(s.evalInInterval(s.size() - 1, s.intervalLength(s.size() - 1)).value, s.values().front(), 1e-15);
  EXPECT_NEAR(s.eval(c.x0 + c.period).value, s.values().front(), 1e-12);
}

TEST(PeriodicSpline, ExtremaAreExactAndBoundDenseSampling) {
  const SineCase c;
  const PeriodicSpline s = sampledSine(c, 23);  // coarse, so the extrema fall between knots
  const PeriodicSpline::Extremum lo = s.minValue(), hi = s.maxValue();
  const PeriodicSpline::Extremum v = s.maxAbsD1(), a = s.maxAbsD2();
  for (const auto* e : {&lo, &hi, &v, &a}) {
    EXPECT_GE(e->x, c.x0);
    EXPECT_LT(e->x, c.x0 + c.period);
  }
  double dense_lo = 1e300, dense_hi = -1e300, dense_v = 0, dense_a = 0;
  for (int k = 0; k < 200000; ++k) {
    const PeriodicSpline::Point p = s.eval(c.x0 + c.period * k / 200000.0);
    dense_lo = std::min(dense_lo, p.value);
    dense_hi = std::max(dense_hi, p.value);
    dense_v = std::max(dense_v, std::abs(p.d1));
    dense_a = std::max(dense_a, std::abs(p.d2));
  }
  // Never beaten by sampling, and attained where reported.
  EXPECT_LE(lo.value, dense_lo);
  EXPECT_GE(hi.value, dense_hi);
  EXPECT_GE(std::abs(v.value), dense_v);
  EXPECT_GE(std::abs(a.value), dense_a);
  EXPECT_NEAR(lo.value, dense_lo, 1e-9);
  EXPECT_NEAR(hi.value, dense_hi, 1e-9);
  EXPECT_NEAR(std::abs(v.value), dense_v, 1e-6);
  EXPECT_NEAR(s.eval(hi.x).value, hi.value, 1e-12);
  EXPECT_NEAR(s.eval(v.x).d1, v.value, 1e-9);
  // The sine's peak lies near a quarter period from x = 0, and its steepest point near x = 0 (mod P).
  EXPECT_NEAR(hi.value, c.amplitude, 1e-3 * c.amplitude);
  EXPECT_NEAR(std::abs(v.value), c.amplitude * c.omega(), 1e-2 * c.amplitude * c.omega());
}

TEST(PeriodicSpline, NearestKnotRoundsToTheCloserEndAndWraps) {
  const PeriodicSpline s({0.0, 1.0, 2.0, 3.0}, {0.0, 1.0, 0.0, -1.0}, 4.0);
  EXPECT_EQ(s.nearestKnot(1, 0.2), 1u);
  EXPECT_EQ(s.nearestKnot(1, 0.8), 2u);
  EXPECT_EQ(s.nearestKnot(3, 0.9), 0u);
}

TEST(PeriodicSpline, HundredThousandKnotsBuildAndStayAccurate) {
  const SineCase c;
  const PeriodicSpline s = sampledSine(c, 100000);
  EXPECT_EQ(s.size(), 100000u);
  for (const double x : {0.3001, 0.5, 0.9, 1.1}) {
    EXPECT_NEAR(s.eval(x).value, c.f(x), 1e-12);
    EXPECT_NEAR(s.eval(x).d1, c.f1(x), 1e-7 * c.amplitude * c.omega());
  }
}

TEST(PeriodicSpline, RejectsBadInput) {
  const std::vector<double> y3{0.0, 1.0, 0.0};
  EXPECT_THROW(PeriodicSpline({0.0, 1.0}, {0.0, 1.0}, 2.0), std::invalid_argument);            // too few
  EXPECT_THROW(PeriodicSpline({0.0, 1.0, 2.0}, {0.0, 1.0}, 3.0), std::invalid_argument);       // sizes
  EXPECT_THROW(PeriodicSpline({0.0, 1.0, 1.0}, y3, 3.0), std::invalid_argument);               // not increasing
  EXPECT_THROW(PeriodicSpline({0.0, 2.0, 1.0}, y3, 3.0), std::invalid_argument);               // decreasing
  EXPECT_THROW(PeriodicSpline({0.0, 1.0, 2.0}, y3, 2.0), std::invalid_argument);               // period too short
  EXPECT_THROW(PeriodicSpline({0.0, 1.0, 2.0}, {0.0, std::numeric_limits<double>::quiet_NaN(), 0.0}, 3.0), std::invalid_argument);  // NaN value
  EXPECT_THROW(PeriodicSpline({0.0, 1.0, 2.0}, y3, std::numeric_limits<double>::infinity()), std::invalid_argument);          // period
  EXPECT_NO_THROW(PeriodicSpline({0.0, 1.0, 2.0}, y3, 2.5));
}

}  // namespace
}  // namespace rrf
