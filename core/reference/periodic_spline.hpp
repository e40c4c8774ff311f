#pragma once
// A closed-loop (periodic) C2 cubic spline through non-uniform knots. A looped gait cycle needs exactly
// this: the controllers consume the reference's first and second derivatives, and a natural or clamped
// spline would put a velocity or acceleration step at every cycle boundary.
#include <cstddef>
#include <vector>

namespace rrf {

class PeriodicSpline {
 public:
  // d1 = dy/dx, d2 = d2y/dx2; interval is the index i of the knot at or before x (the cubic used).
  struct Point {
    double value;
    double d1;
    double d2;
    std::size_t interval;
  };
  // Where a quantity peaks over one period: x in [x_0, x_0 + period), dx from the interval's left knot.
  struct Extremum {
    double x;
    double value;
    std::size_t interval;
    double dx;
  };

  // knots_x strictly increasing and finite (at least 3), values_y finite and the same size, and
  // period > x_{n-1} - x_0: the last interval runs from x_{n-1} to x_0 + period, closing onto the first
  // knot. Throws std::invalid_argument otherwise. O(n) time and memory.
  PeriodicSpline(std::vector<double> knots_x, std::vector<double> values_y, double period);

  // Any x, wrapped modulo the period. O(log n), no allocation. A NaN x evaluates at x_0.
  Point eval(double x) const noexcept;
  // The cubic of one interval at dx from its left knot, dx in [0, intervalLength(interval)]: gives the
  // exact one-sided limits at a knot (dx = length is the left limit at the next knot).
  Point evalInInterval(std::size_t interval, double dx) const noexcept;

  std::size_t size() const noexcept { return x_.size(); }
  double period() const noexcept { return period_; }
  double intervalLength(std::size_t interval) const noexcept { return h_[interval]; }
  const std::vector<double>& knots() const noexcept { return x_; }
  const std::vector<double>& values() const noexcept { return a_; }

  // Exact extrema over one period, from the roots of each interval's polynomial rather than sampling,
  // so an overshoot between knots cannot slip past a limit check. O(n).
  Extremum minValue() const noexcept;
  Extremum maxValue() const noexcept;
  Extremum maxAbsD1() const noexcept;  // value is the signed d1 where |d1| peaks
  Extremum maxAbsD2() const noexcept;  // value is the signed d2 where |d2| peaks (always at a knot)
  // The knot closest to a point given as (interval, dx); wraps to 0 past the last knot.
  std::size_t nearestKnot(std::size_t interval, double dx) const noexcept;

 private:
  Extremum extremeValue(bool want_max) const noexcept;

  std::vector<double> x_;  // knots
  std::vector<double> h_;  // interval lengths; h_[n-1] is the closing interval x_{n-1} -> x_0 + period
  // Interval i: y = a_i + b_i dx + c_i dx^2 + d_i dx^3 with dx = x - x_i (a_i are the knot values).
  std::vector<double> a_, b_, c_, d_;
  double period_;
};

}  // namespace rrf
