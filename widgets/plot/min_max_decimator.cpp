#include "plot/min_max_decimator.hpp"

#include <algorithm>

namespace rrf::gui {
namespace {

void push(const SignalBuffer& b, std::size_t i, Polyline& out) {
  out.t.push_back(b.t(i));
  out.v.push_back(b.v(i));
}

}  // namespace

void decimateMinMax(const SignalBuffer& buffer, double t0_s, double t1_s, std::size_t columns, Polyline& out) {
  out.clear();
  if (!(t1_s > t0_s) || buffer.empty()) return;
  if (columns == 0) columns = 1;

  // The visible points, widened by one on either side.
  std::size_t first = buffer.lowerBound(t0_s);
  std::size_t last = buffer.upperBound(t1_s);  // exclusive
  if (first > 0) --first;
  if (last < buffer.size()) ++last;
  if (first >= last) return;
  const std::size_t n = last - first;

  if (n <= columns) {
    out.reserve(n);
    for (std::size_t i = first; i < last; ++i) push(buffer, i, out);
    return;
  }
  out.reserve(4 * columns);

  const double scale = static_cast<double>(columns) / (t1_s - t0_s);
  const double max_col = static_cast<double>(columns - 1);
  const auto columnOf = [&](double t) {
    // Clamped before the conversion, so the points either side of the range land in the edge columns.
    const double c = std::clamp((t - t0_s) * scale, 0.0, max_col);
    return static_cast<std::size_t>(c);
  };

  // Emits one column's distinct points, in time order.
  const auto flush = [&](std::size_t i_first, std::size_t i_min, std::size_t i_max, std::size_t i_last) {
    const std::size_t lo = std::min(i_min, i_max);
    const std::size_t hi = std::max(i_min, i_max);
    push(buffer, i_first, out);
    if (lo != i_first) push(buffer, lo, out);
    if (hi != lo && hi != i_first) push(buffer, hi, out);
    if (i_last != hi && i_last != i_first) push(buffer, i_last, out);
  };

  std::size_t col = columnOf(buffer.t(first));
  std::size_t i_first = first;
  std::size_t i_min = first;
  std::size_t i_max = first;
  double v_min = buffer.v(first);
  double v_max = v_min;
  for (std::size_t i = first + 1; i < last; ++i) {
    const std::size_t c = columnOf(buffer.t(i));
    const double v = buffer.v(i);
    if (c != col) {
      flush(i_first, i_min, i_max, i - 1);
      col = c;
      i_first = i_min = i_max = i;
      v_min = v_max = v;
      continue;
    }
    if (v < v_min) {
      v_min = v;
      i_min = i;
    } else if (v > v_max) {
      v_max = v;
      i_max = i;
    }
  }
  flush(i_first, i_min, i_max, last - 1);
}

}  // namespace rrf::gui
