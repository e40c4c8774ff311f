#include "trial/trial_metrics_sink.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {

void AbsStats::add(double x) noexcept {
  ++n;
  sum_sq += x * x;
  sum_abs += std::abs(x);
  max_abs = std::max(max_abs, std::abs(x));
}
double AbsStats::rms() const noexcept { return n ? std::sqrt(sum_sq / static_cast<double>(n)) : TrackingMetrics::kNaN; }
double AbsStats::meanAbs() const noexcept { return n ? sum_abs / static_cast<double>(n) : TrackingMetrics::kNaN; }
double AbsStats::maxAbs() const noexcept { return n ? max_abs : TrackingMetrics::kNaN; }

TrialMetricsSink::TrialMetricsSink(double steady_start_s,
                                   const std::array<std::optional<AdaptiveGains>, kJointCount>& adaptive,
                                   const std::array<double, kJointCount>& clamp_Nm)
    : steady_start_s_(steady_start_s), adaptive_(adaptive), clamp_Nm_(clamp_Nm) {
  // Phases are always accumulated; a joint whose reference never reported contact has none (NaN), as
  // computeTrialMetrics decides after a first pass over the stored samples.
  for (JointState& j : joints_) j.tracking = TrackingMetricsAccumulator(steady_start_s, true);
}

void TrialMetricsSink::onSamples(const EngineSample* samples, std::size_t count) {
  for (std::size_t k = 0; k < count; ++k) {
    const EngineSample& s = samples[k];
    if (s.state != EngineState::Running) continue;
    if (running_ == 0) first_t_ = s.t_s;
    if (running_ == 1) second_t_ = s.t_s;
    last_t_ = s.t_s;
    ++running_;
    const bool steady = s.t_s >= steady_start_s_;
    bool any_enabled = false, any_limited = false;
    for (Joint jt : kAllJoints) {
      const std::size_t i = jointIndex(jt);
      const AxisSample& a = s.axes[i];
      if (!a.enabled) continue;
      JointState& j = joints_[i];
      JointRunFigures& f = figures_[i];
      j.present = true;
      j.any_contact = j.any_contact || a.in_contact != 0;
      j.tracking.add(s.t_s, a.ref_angle_rad, a.joint_angle_rad, a.in_contact != 0);
      f.final_estimates = a.estimates;
      const double e = a.joint_angle_rad - a.ref_angle_rad;
      if (j.have_previous && a.in_contact != j.previous_contact) {
        // The last sample of the phase that ends: at a strike the position law's error as the torque law
        // takes over; at a toe-off how far from the angle reference the contact phase left the joint
        // (the reference there is the profile's: a hybrid re-entry blend starts after it).
        (a.in_contact ? f.strike_error_rad : f.toe_off_error_rad).add(j.previous_error_rad);
        f.switch_step_Nm.add(a.torque_cmd_Nm - j.previous_cmd_Nm);
      }
      j.have_previous = true;
      j.previous_contact = a.in_contact;
      j.previous_cmd_Nm = a.torque_cmd_Nm;
      j.previous_error_rad = e;
      if (!steady) continue;
      any_enabled = true;
      any_limited = any_limited || a.speed_limited != 0;
      ++j.steady;
      j.speed_limited += a.speed_limited != 0 ? 1u : 0u;
      j.cmd_sum_sq += a.torque_cmd_Nm * a.torque_cmd_Nm;
      if (clamp_Nm_[i] > 0.0 && std::abs(a.torque_cmd_Nm) >= 0.999 * clamp_Nm_[i]) ++j.cmd_at_clamp;
      if (a.in_contact) f.contact_torque_error_Nm.add(a.joint_torque_est_Nm - a.torque_ref_Nm);
      if (adaptive_[i]) {
        const auto at = estimatesAtBound(a.estimates, *adaptive_[i]);
        for (std::size_t b = 0; b < at.size(); ++b) j.at_bound[b] += at[b] ? 1u : 0u;
      }
    }
    if (any_enabled) {
      ++steady_any_;
      steady_any_limited_ += any_limited ? 1u : 0u;
    }
  }
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const JointState& j = joints_[i];
    JointRunFigures& f = figures_[i];
    if (j.steady == 0) continue;
    const auto n = static_cast<double>(j.steady);
    f.command_rms_Nm = std::sqrt(j.cmd_sum_sq / n);
    f.command_at_clamp_fraction = static_cast<double>(j.cmd_at_clamp) / n;
    for (std::size_t b = 0; b < j.at_bound.size(); ++b) f.at_bound_fraction[b] = static_cast<double>(j.at_bound[b]) / n;
  }
}

TrialMetrics TrialMetricsSink::metrics() const {
  TrialMetrics m;
  m.steady_start_s = steady_start_s_;
  m.running_samples = running_;
  if (running_ > 0) m.running_duration_s = last_t_ + (running_ > 1 ? second_t_ - first_t_ : 0.0);
  if (steady_any_ > 0)
    m.speed_limited_fraction = static_cast<double>(steady_any_limited_) / static_cast<double>(steady_any_);
  for (Joint jt : kAllJoints) {
    const std::size_t i = jointIndex(jt);
    TrialJointMetrics& jm = m.joints[i];
    jm.joint = jt;
    jm.present = joints_[i].present;
    if (!jm.present) continue;
    jm.metrics = joints_[i].tracking.result();
    if (joints_[i].steady > 0)
      jm.speed_limited_fraction =
          static_cast<double>(joints_[i].speed_limited) / static_cast<double>(joints_[i].steady);
    if (!joints_[i].any_contact) jm.metrics.contact_rmse_rad = jm.metrics.swing_rmse_rad = TrackingMetrics::kNaN;
  }
  return m;
}

}  // namespace rrf
