#include "trial/chart_ticks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rrf {

double niceTickStep(double range, int target_intervals) noexcept {
  if (!(range > 0.0) || !std::isfinite(range)) return 1.0;
  const double raw = range / static_cast<double>(std::max(1, target_intervals));
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  const double nice = f <= 1.0 + 1e-9 ? 1.0 : f <= 2.0 + 1e-9 ? 2.0 : f <= 5.0 + 1e-9 ? 5.0 : 10.0;
  return nice * magnitude;
}

ChartAxis niceAxis(double lo, double hi, int target_intervals) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = 0.0;
    hi = 1.0;
  }
  if (hi < lo) std::swap(lo, hi);
  if (!(hi > lo)) {
    lo -= 1.0;
    hi += 1.0;
  }
  ChartAxis a;
  a.step = niceTickStep(hi - lo, target_intervals);
  // Whole steps, with a tolerance so that a bound already on a tick is not widened by rounding noise.
  const double first = std::floor(lo / a.step + 1e-9);
  const double last = std::ceil(hi / a.step - 1e-9);
  a.lo = first * a.step;
  a.hi = last * a.step;
  a.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(a.step) + 1e-9)));
  for (double k = first; k <= last + 0.5; k += 1.0) a.ticks.push_back(k * a.step);
  return a;
}

std::string tickLabel(double v, const ChartAxis& axis) {
  const double snapped = std::round(v / axis.step) * axis.step;
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*f", axis.decimals, snapped == 0.0 ? 0.0 : snapped);
  std::string s = buf;
  if (s.find_first_not_of("-0.") == std::string::npos)
    s = axis.decimals > 0 ? "0." + std::string(static_cast<std::size_t>(axis.decimals), '0') : "0";
  return s;
}

}  // namespace rrf
