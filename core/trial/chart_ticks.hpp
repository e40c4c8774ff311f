#pragma once
// Round axis ticks for the charts the reports draw: steps of 1, 2 or 5 x 10^n, the axis widened to
// whole steps, labels with as many decimals as the step needs (0.2 -> "0.6", never "0.6000000000000001").
#include <string>
#include <vector>

namespace rrf {

struct ChartAxis {
  double lo = 0.0, hi = 1.0;  // widened to multiples of step (lo <= the data's lo, hi >= its hi)
  double step = 0.2;
  int decimals = 1;           // for the labels
  std::vector<double> ticks;  // lo, lo + step, ..., hi
};

// The 1-2-5 step nearest above range / target_intervals (target_intervals >= 1).
double niceTickStep(double range, int target_intervals = 5) noexcept;
// An axis over [lo, hi] with about target_intervals steps. A degenerate or non-finite range is widened
// to something drawable (a flat series at v: v - 1 .. v + 1).
ChartAxis niceAxis(double lo, double hi, int target_intervals = 5);
// "0.6", "-5", "1.25e-05" never: fixed with the axis's decimals; -0 prints as 0.
std::string tickLabel(double v, const ChartAxis& axis);

}  // namespace rrf
