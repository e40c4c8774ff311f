#pragma once
// Tracking accuracy of one joint over a trial, accumulated sample by sample (no storage, no allocation,
// so the engine can keep it live) and reported in the paper's terms: RMSE over the whole trial and
// over the steady-state window, max |error|, RMSE as % of the reference's range (Table 3's "% to Max
// Range": 0.8001 deg / 50 deg = 1.6 %), and contact- and swing-phase RMSE when the reference has
// contact flags.
#include <cstddef>
#include <limits>

namespace rrf {

struct TrackingMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::size_t samples = 0;
  std::size_t steady_samples = 0;
  double rmse_rad = kNaN;
  double steady_rmse_rad = kNaN;
  double max_abs_error_rad = kNaN;    // over the steady-state window
  double range_rad = kNaN;            // max - min of the reference over the steady-state window
  double steady_pct_of_range = kNaN;  // steady RMSE / range x 100
  double contact_rmse_rad = kNaN;     // steady window, contact phase; NaN without contact flags
  double swing_rmse_rad = kNaN;
};

class TrackingMetricsAccumulator {
 public:
  // Samples at t >= steady_start_s count for the steady-state figures.
  explicit TrackingMetricsAccumulator(double steady_start_s = 0.0, bool has_phases = false) noexcept
      : steady_start_s_(steady_start_s), has_phases_(has_phases) {}

  // Real-time safe.
  void add(double t_s, double reference_rad, double measured_rad, bool in_contact) noexcept;
  TrackingMetrics result() const noexcept;

 private:
  double steady_start_s_;
  bool has_phases_;
  std::size_t n_ = 0, n_steady_ = 0, n_contact_ = 0, n_swing_ = 0;
  double sum_sq_ = 0.0, sum_sq_steady_ = 0.0, sum_sq_contact_ = 0.0, sum_sq_swing_ = 0.0;
  double max_abs_ = 0.0;
  double ref_min_ = std::numeric_limits<double>::infinity();
  double ref_max_ = -std::numeric_limits<double>::infinity();
};

// Across trials: mean and sample standard deviation (n - 1), as Table 3 reports.
struct TrialStatistics {
  std::size_t n = 0;
  double mean = TrackingMetrics::kNaN;
  double sd = TrackingMetrics::kNaN;  // NaN for fewer than 2 trials
};

TrialStatistics summarize(const double* values, std::size_t n) noexcept;

}  // namespace rrf
