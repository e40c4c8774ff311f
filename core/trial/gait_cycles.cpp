#include "trial/gait_cycles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rrf {
namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

const char* cycleSourceName(CycleSource s) noexcept {
  switch (s) {
    case CycleSource::Period:
      return "period";
    case CycleSource::ContactOnsets:
      return "contact onsets";
    case CycleSource::ReferencePhase:
      return "reference phase";
  }
  return "?";
}

namespace {

struct JointSeries {
  std::vector<double> t, measured, reference, error;
  std::vector<std::uint8_t> contact;
};

// Linear interpolation of y at time x, t increasing; `hint` walks forward across calls.
double interpolate(const std::vector<double>& t, const std::vector<double>& y, double x, std::size_t& hint) {
  if (x <= t.front()) return y.front();
  if (x >= t.back()) return y.back();
  while (hint + 1 < t.size() && t[hint + 1] < x) ++hint;
  const std::size_t i = hint;
  const double span = t[i + 1] - t[i];
  const double w = span > 0.0 ? (x - t[i]) / span : 0.0;
  return y[i] + w * (y[i + 1] - y[i]);
}

std::vector<std::pair<double, double>> consecutive(const std::vector<double>& starts, double start_s) {
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i + 1 < starts.size(); ++i)
    if (starts[i] >= start_s - 1e-12) out.emplace_back(starts[i], starts[i + 1]);
  return out;
}

// Keeps cycles within max_dev of the median length (a missed or spurious onset makes one far off).
void dropOutliers(std::vector<std::pair<double, double>>& cycles, double max_dev) {
  if (cycles.size() < 3) return;
  std::vector<double> len;
  for (const auto& c : cycles) len.push_back(c.second - c.first);
  std::nth_element(len.begin(), len.begin() + static_cast<std::ptrdiff_t>(len.size() / 2), len.end());
  const double median = len[len.size() / 2];
  std::erase_if(cycles, [&](const auto& c) { return std::abs((c.second - c.first) - median) > max_dev * median; });
}

PhaseBand band(const std::vector<GaitCycle>& cycles, std::vector<double> GaitCycle::*field, std::size_t n) {
  PhaseBand b;
  b.mean.assign(n, 0.0);
  b.sd.assign(n, 0.0);
  const double k = static_cast<double>(cycles.size());
  for (const GaitCycle& c : cycles)
    for (std::size_t i = 0; i < n; ++i) b.mean[i] += (c.*field)[i];
  for (double& m : b.mean) m /= k;
  if (cycles.size() < 2) return b;
  for (const GaitCycle& c : cycles)
    for (std::size_t i = 0; i < n; ++i) {
      const double d = (c.*field)[i] - b.mean[i];
      b.sd[i] += d * d;
    }
  for (double& s : b.sd) s = std::sqrt(s / (k - 1.0));
  return b;
}

}  // namespace

GaitCycleSet segmentGaitCycles(const std::vector<EngineSample>& samples, const GaitCycleOptions& o) {
  if (o.grid_points < 2) throw std::invalid_argument("gait cycles: grid_points must be at least 2");
  if (o.period_s && !(*o.period_s > 0.0 && std::isfinite(*o.period_s)))
    throw std::invalid_argument("gait cycles: period_s must be a positive number");
  GaitCycleSet set;
  const std::size_t n = o.grid_points;
  set.phase_pct.resize(n);
  for (std::size_t i = 0; i < n; ++i) set.phase_pct[i] = 100.0 * static_cast<double>(i) / static_cast<double>(n - 1);

  for (Joint j : kAllJoints) {
    const std::size_t ji = jointIndex(j);
    JointSeries s;
    for (const EngineSample& e : samples) {
      if (e.state != EngineState::Running || !e.axes[ji].enabled) continue;
      const AxisSample& a = e.axes[ji];
      s.t.push_back(e.t_s);
      s.measured.push_back(a.joint_angle_rad);
      s.reference.push_back(a.ref_angle_rad);
      s.error.push_back(a.error_rad);
      s.contact.push_back(a.in_contact);
    }
    if (s.t.size() < 2) continue;
    const double t_end = s.t.back() + 1e-9;

    std::vector<std::pair<double, double>> bounds;
    CycleSource source = CycleSource::Period;
    if (o.period_s) {
      const double p = *o.period_s;
      const double first = std::max(o.start_s, s.t.front());
      for (auto k = static_cast<std::int64_t>(std::ceil(first / p - 1e-9));; ++k) {
        const double a = static_cast<double>(k) * p;
        const double b = a + p;
        if (b > t_end) break;
        bounds.emplace_back(a, b);
      }
    } else {
      std::vector<double> onsets;
      for (std::size_t i = 1; i < s.t.size(); ++i)
        if (s.contact[i] && !s.contact[i - 1]) onsets.push_back(s.t[i]);
      if (onsets.size() >= 2) {
        source = CycleSource::ContactOnsets;
        bounds = consecutive(onsets, o.start_s);
      } else {
        source = CycleSource::ReferencePhase;
        double lo = kInf, hi = -kInf;
        for (std::size_t i = 0; i < s.t.size(); ++i)
          if (s.t[i] >= o.start_s) {
            lo = std::min(lo, s.reference[i]);
            hi = std::max(hi, s.reference[i]);
          }
        if (hi > lo) {
          const double mid = 0.5 * (lo + hi);
          const double h = 0.05 * (hi - lo);
          std::vector<double> crossings;
          bool armed = false;
          for (std::size_t i = 0; i < s.t.size(); ++i) {
            if (s.t[i] < o.start_s) continue;
            if (s.reference[i] < mid - h) armed = true;
            if (armed && i > 0 && s.reference[i] >= mid && s.reference[i - 1] < mid) {
              const double w = (mid - s.reference[i - 1]) / (s.reference[i] - s.reference[i - 1]);
              crossings.push_back(s.t[i - 1] + w * (s.t[i] - s.t[i - 1]));
              armed = false;
            }
          }
          bounds = consecutive(crossings, o.start_s);
        }
      }
      dropOutliers(bounds, o.max_length_deviation);
    }
    if (bounds.empty()) continue;

    JointGaitCycles jc;
    jc.joint = j;
    jc.source = source;
    double total = 0.0;
    for (const auto& [a, b] : bounds) {
      GaitCycle c;
      c.start_s = a;
      c.end_s = b;
      c.measured_rad.resize(n);
      c.reference_rad.resize(n);
      c.error_rad.resize(n);
      std::size_t hint = 0;
      // Start the walk near the cycle (the series is uniform in time, so a binary search is cheap).
      hint = static_cast<std::size_t>(std::lower_bound(s.t.begin(), s.t.end(), a) - s.t.begin());
      hint = hint > 0 ? hint - 1 : 0;
      for (std::size_t i = 0; i < n; ++i) {
        const double x = a + (b - a) * static_cast<double>(i) / static_cast<double>(n - 1);
        std::size_t h1 = hint, h2 = hint, h3 = hint;
        c.measured_rad[i] = interpolate(s.t, s.measured, x, h1);
        c.reference_rad[i] = interpolate(s.t, s.reference, x, h2);
        c.error_rad[i] = interpolate(s.t, s.error, x, h3);
        hint = h1;
      }
      total += b - a;
      jc.cycles.push_back(std::move(c));
    }
    jc.mean_period_s = total / static_cast<double>(jc.cycles.size());
    jc.measured_rad = band(jc.cycles, &GaitCycle::measured_rad, n);
    jc.reference_rad = band(jc.cycles, &GaitCycle::reference_rad, n);
    jc.error_rad = band(jc.cycles, &GaitCycle::error_rad, n);
    set.joints[ji] = std::move(jc);
  }
  return set;
}

}  // namespace rrf
