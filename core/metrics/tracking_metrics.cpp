#include "metrics/tracking_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

void TrackingMetricsAccumulator::add(double t_s, double reference_rad, double measured_rad, bool in_contact) noexcept {
  const double e = measured_rad - reference_rad;
  const double e2 = e * e;
  ++n_;
  sum_sq_ += e2;
  if (t_s < steady_start_s_) return;
  ++n_steady_;
  sum_sq_steady_ += e2;
  max_abs_ = std::max(max_abs_, std::abs(e));
  ref_min_ = std::min(ref_min_, reference_rad);
  ref_max_ = std::max(ref_max_, reference_rad);
  if (!has_phases_) return;
  if (in_contact) {
    ++n_contact_;
    sum_sq_contact_ += e2;
  } else {
    ++n_swing_;
    sum_sq_swing_ += e2;
  }
}

TrackingMetrics TrackingMetricsAccumulator::result() const noexcept {
  auto rms = [](double s, std::size_t n) { return n ? std::sqrt(s / static_cast<double>(n)) : TrackingMetrics::kNaN; };
  TrackingMetrics m;
  m.samples = n_;
  m.steady_samples = n_steady_;
  m.rmse_rad = rms(sum_sq_, n_);
  m.steady_rmse_rad = rms(sum_sq_steady_, n_steady_);
  if (n_steady_) {
    m.max_abs_error_rad = max_abs_;
    m.range_rad = ref_max_ - ref_min_;
    if (m.range_rad > 0.0) m.steady_pct_of_range = 100.0 * m.steady_rmse_rad / m.range_rad;
  }
  if (has_phases_) {
    m.contact_rmse_rad = rms(sum_sq_contact_, n_contact_);
    m.swing_rmse_rad = rms(sum_sq_swing_, n_swing_);
  }
  return m;
}

TrialStatistics summarize(const double* values, std::size_t n) noexcept {
  TrialStatistics s;
  s.n = n;
  if (n == 0) return s;
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += values[i];
  s.mean = sum / static_cast<double>(n);
  if (n < 2) return s;
  double ss = 0.0;
  for (std::size_t i = 0; i < n; ++i) ss += (values[i] - s.mean) * (values[i] - s.mean);
  s.sd = std::sqrt(ss / static_cast<double>(n - 1));
  return s;
}

}  // namespace rrf
