#include "reference/periodic_spline.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace rrf {

namespace {

// Second derivatives M_i at the knots from the periodic spline conditions (continuity of d1 at every
// knot, cyclically):  h_{i-1} M_{i-1} + 2 (h_{i-1} + h_i) M_i + h_i M_{i+1} = 6 (s_i - s_{i-1}),
// s_i = (y_{i+1} - y_i) / h_i. The matrix is cyclic tridiagonal, symmetric and strictly diagonally
// dominant, so the Sherman-Morrison reduction to a plain tridiagonal solve (Thomas, no pivoting) is
// stable and O(n). Needs n >= 3 so the two corner entries are distinct from the band.
std::vector<double> solvePeriodicSecondDerivatives(const std::vector<double>& h, const std::vector<double>& y) {
  const std::size_t n = y.size();
  // The constructor already rejects n < 3; saying it here also spares GCC -Wnull-dereference an empty path.
  if (n < 3) return std::vector<double>(n, 0.0);
  const auto prev = [n](std::size_t i) { return i == 0 ? n - 1 : i - 1; };
  const auto next = [n](std::size_t i) { return i + 1 == n ? 0 : i + 1; };

  // Band of T, right-hand side r, Sherman-Morrison vector u and the Thomas scratch cp.
  std::vector<double> sub(n), diag(n), sup(n), rhs(n), u(n, 0.0), cp(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double hp = h[prev(i)];
    const double hi = h[i];
    sub[i] = hp;
    diag[i] = 2.0 * (hp + hi);
    sup[i] = hi;
    rhs[i] = 6.0 * ((y[next(i)] - y[i]) / hi - (y[i] - y[prev(i)]) / hp);
  }
  // Corners: A[0][n-1] = beta, A[n-1][0] = alpha (both h_{n-1}: the matrix is symmetric).
  const double beta = sub[0];
  const double alpha = sup[n - 1];
  // Write A = T + u v^T with u = (gamma, 0, .., 0, alpha), v = (1, 0, .., 0, beta / gamma); gamma = -diag_0
  // keeps T's first pivot away from zero.
  const double gamma = -diag[0];
  diag[0] -= gamma;
  diag[n - 1] -= alpha * beta / gamma;

  u[0] = gamma;
  u[n - 1] = alpha;

  // Thomas on T for both right-hand sides at once (one elimination, two sweeps).
  double piv = diag[0];
  cp[0] = sup[0] / piv;
  rhs[0] /= piv;
  u[0] /= piv;
  for (std::size_t i = 1; i < n; ++i) {
    piv = diag[i] - sub[i] * cp[i - 1];
    cp[i] = sup[i] / piv;  // unused for i = n - 1 (that entry of sup is the corner alpha)
    rhs[i] = (rhs[i] - sub[i] * rhs[i - 1]) / piv;
    u[i] = (u[i] - sub[i] * u[i - 1]) / piv;
  }
  for (std::size_t i = n - 1; i-- > 0;) {
    rhs[i] -= cp[i] * rhs[i + 1];
    u[i] -= cp[i] * u[i + 1];
  }
  // x = T^-1 r - (v.T^-1 r) / (1 + v.T^-1 u) T^-1 u
  const double factor = (rhs[0] + beta * rhs[n - 1] / gamma) / (1.0 + u[0] + beta * u[n - 1] / gamma);
  for (std::size_t i = 0; i < n; ++i) rhs[i] -= factor * u[i];
  return rhs;
}

}  // namespace

PeriodicSpline::PeriodicSpline(std::vector<double> knots_x, std::vector<double> values_y, double period)
    : x_(std::move(knots_x)), a_(std::move(values_y)), period_(period) {
  const std::size_t n = x_.size();
  if (n < 3) throw std::invalid_argument("periodic spline: needs at least 3 knots, got " + std::to_string(n));
  if (a_.size() != n)
    throw std::invalid_argument("periodic spline: " + std::to_string(n) + " knots but " + std::to_string(a_.size()) +
                                " values");
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x_[i]) || !std::isfinite(a_[i]))
      throw std::invalid_argument("periodic spline: knot " + std::to_string(i) + " is not finite");
    if (i > 0 && !(x_[i] > x_[i - 1]))
      throw std::invalid_argument("periodic spline: knots must be strictly increasing (knot " + std::to_string(i) +
                                  ")");
  }
  if (!std::isfinite(period_) || !(x_.front() + period_ > x_.back()))
    throw std::invalid_argument("periodic spline: period must be finite and longer than the span of the knots");

  h_.resize(n);
  for (std::size_t i = 0; i + 1 < n; ++i) h_[i] = x_[i + 1] - x_[i];
  h_[n - 1] = x_.front() + period_ - x_.back();

  const std::vector<double> m = solvePeriodicSecondDerivatives(h_, a_);
  b_.resize(n);
  c_.resize(n);
  d_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t j = i + 1 == n ? 0 : i + 1;
    const double h = h_[i];
    b_[i] = (a_[j] - a_[i]) / h - h * (2.0 * m[i] + m[j]) / 6.0;
    c_[i] = 0.5 * m[i];
    d_[i] = (m[j] - m[i]) / (6.0 * h);
  }
}

PeriodicSpline::Point PeriodicSpline::evalInInterval(std::size_t i, double dx) const noexcept {
  return Point{a_[i] + dx * (b_[i] + dx * (c_[i] + dx * d_[i])), b_[i] + dx * (2.0 * c_[i] + 3.0 * dx * d_[i]),
               2.0 * c_[i] + 6.0 * d_[i] * dx, i};
}

PeriodicSpline::Point PeriodicSpline::eval(double x) const noexcept {
  double u = x - x_.front();
  u -= period_ * std::floor(u / period_);
  // Rounding in the wrap can land exactly on the period (which is x_0 again); NaN goes to x_0 too.
  if (!(u >= 0.0 && u < period_)) u = 0.0;
  const double xq = x_.front() + u;
  // Last knot <= xq; xq >= x_0, so the search never returns begin().
  const auto it = std::upper_bound(x_.begin() + 1, x_.end(), xq);
  const auto i = static_cast<std::size_t>(it - x_.begin()) - 1;
  return evalInInterval(i, xq - x_[i]);
}

PeriodicSpline::Extremum PeriodicSpline::extremeValue(bool want_max) const noexcept {
  const double sign = want_max ? 1.0 : -1.0;
  Extremum best{x_.front(), a_.front(), 0, 0.0};
  const auto consider = [&](std::size_t i, double dx) {
    const double v = evalInInterval(i, dx).value;
    if (sign * v > sign * best.value) best = Extremum{x_[i] + dx, v, i, dx};
  };
  for (std::size_t i = 0; i < x_.size(); ++i) {
    consider(i, 0.0);  // the right end is the next interval's left end
    // Interior stationary points: roots of d1 = b + 2 c dx + 3 d dx^2 inside (0, h).
    const double h = h_[i], b = b_[i], c = c_[i], d = d_[i];
    const auto try_root = [&](double dx) {
      if (dx > 0.0 && dx < h) consider(i, dx);
    };
    if (d == 0.0) {
      if (c != 0.0) try_root(-b / (2.0 * c));
      continue;
    }
    const double disc = c * c - 3.0 * b * d;
    if (disc < 0.0) continue;
    const double q = -(c + std::copysign(std::sqrt(disc), c));  // cancellation-free quadratic roots
    try_root(q / (3.0 * d));
    if (q != 0.0) try_root(b / q);
  }
  return best;
}

PeriodicSpline::Extremum PeriodicSpline::minValue() const noexcept { return extremeValue(false); }
PeriodicSpline::Extremum PeriodicSpline::maxValue() const noexcept { return extremeValue(true); }

PeriodicSpline::Extremum PeriodicSpline::maxAbsD1() const noexcept {
  Extremum best{x_.front(), b_.front(), 0, 0.0};
  const auto consider = [&](std::size_t i, double dx) {
    const double v = evalInInterval(i, dx).d1;
    if (std::abs(v) > std::abs(best.value)) best = Extremum{x_[i] + dx, v, i, dx};
  };
  for (std::size_t i = 0; i < x_.size(); ++i) {
    consider(i, 0.0);
    // d1 is a parabola per interval: its vertex (d2 = 0) is the only interior candidate.
    if (d_[i] != 0.0) {
      const double dx = -c_[i] / (3.0 * d_[i]);
      if (dx > 0.0 && dx < h_[i]) consider(i, dx);
    }
  }
  return best;
}

PeriodicSpline::Extremum PeriodicSpline::maxAbsD2() const noexcept {
  // d2 is linear per interval and continuous, so it peaks at a knot.
  Extremum best{x_.front(), 2.0 * c_.front(), 0, 0.0};
  for (std::size_t i = 1; i < x_.size(); ++i)
    if (std::abs(2.0 * c_[i]) > std::abs(best.value)) best = Extremum{x_[i], 2.0 * c_[i], i, 0.0};
  return best;
}

std::size_t PeriodicSpline::nearestKnot(std::size_t interval, double dx) const noexcept {
  if (dx <= 0.5 * h_[interval]) return interval;
  return interval + 1 == x_.size() ? 0 : interval + 1;
}

}  // namespace rrf
