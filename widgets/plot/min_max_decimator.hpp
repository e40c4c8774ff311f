#pragma once
// Min/max decimation of one signal for drawing, done at paint time for the visible range only (Qwt
// 6.1.4 has no FilterPointsAggressive); the stored data stays complete. Plain C++, no Qt.
//
// Per pixel column the polyline keeps the column's first, min, max and last points, in time order, each
// at its own time: a one-sample spike survives, consecutive columns join, and the drawn envelope is the
// same as drawing every point. At most 4 points per column.
#include <cstddef>
#include <vector>

#include "plot/signal_buffer.hpp"

namespace rrf::gui {

// The decimator's output, reused between frames: clear() keeps the capacity, so once warm (reserved
// for 4 x the widest canvas) decimating allocates nothing.
struct Polyline {
  std::vector<double> t;
  std::vector<double> v;

  void clear() noexcept {
    t.clear();
    v.clear();
  }
  void reserve(std::size_t n) {
    t.reserve(n);
    v.reserve(n);
  }
  std::size_t size() const noexcept { return t.size(); }
  bool empty() const noexcept { return t.empty(); }
};

// Replaces out with the polyline of the buffer's points over the visible range [t0_s, t1_s] for a
// canvas `columns` pixels wide. The last point before t0_s and the first after t1_s are included, so
// the line enters and leaves the view (they fall into the first and last column). When the range holds
// no more points than there are columns, out is exactly those points. Otherwise out.size() <= 4 x
// columns. O(points in range). columns == 0 is taken as 1; an empty or inverted range gives no points.
void decimateMinMax(const SignalBuffer& buffer, double t0_s, double t1_s, std::size_t columns, Polyline& out);

}  // namespace rrf::gui
