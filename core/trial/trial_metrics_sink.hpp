#pragma once
// A trial's figures computed while it runs, from the engine's samples as the hub serves them (no
// sample kept, so a trial of any length costs a few hundred bytes). computeTrialMetrics (trial_
// comparison.hpp) runs stored samples through this same sink, so `rrf-trial run` prints exactly what
// `rrf-trial compare` later reports for the same trial.
//
// Beyond Table 3, per joint over the running samples:
// - the command: rms of torque_cmd_Nm over the steady window, and the share of it at the law's clamp;
// - the adaptive estimates: final values, and the share of the steady window each sat at a projection
//   bound (estimatesAtBound with the bounds the trial ran with);
// - hybrid mode's switching instants (the reference's contact flag changing): the angle error at each
//   foot strike (swing -> contact) and each toe-off (contact -> swing), taken on the last sample before
//   the switch, and the command step across each switch (|u_k - u_k-1| at the switch cycle); the joint-torque tracking
//   RMSE in contact (torque_ref_Nm vs joint_torque_est_Nm, steady window).
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "control/adaptive_controller.hpp"
#include "engine/sample_hub.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf {

// Running statistics of one quantity: count, rms, mean |x|, max |x|.
struct AbsStats {
  std::size_t n = 0;
  double sum_sq = 0.0;
  double sum_abs = 0.0;
  double max_abs = 0.0;
  void add(double x) noexcept;
  double rms() const noexcept;
  double meanAbs() const noexcept;
  double maxAbs() const noexcept;  // NaN when empty
};

struct JointRunFigures {
  double command_rms_Nm = TrackingMetrics::kNaN;  // steady window
  double command_at_clamp_fraction = 0.0;         // steady window, |u| >= 0.999 x clamp
  AdaptiveEstimates final_estimates;              // the last running sample's
  // Share of the steady window each estimate sat at a projection bound: psi, b, H, theta_1..3.
  std::array<double, 6> at_bound_fraction{};
  // Hybrid: the switching instants (also counted in position mode when the reference has contact flags).
  AbsStats strike_error_rad;         // angle error at each foot strike (swing -> contact)
  AbsStats toe_off_error_rad;        // at each toe-off (contact -> swing)
  AbsStats switch_step_Nm;           // |u_k - u_k-1| across each switch
  AbsStats contact_torque_error_Nm;  // steady window, in contact: joint torque estimate - torque reference
  // Share of the steady window the drive's speed limiter (Eq. 10's u_V) cut the torque: a copy of
  // TrialJointMetrics::speed_limited_fraction for the report.
  double speed_limited_fraction = TrackingMetrics::kNaN;
};

class TrialMetricsSink final : public SampleSink {
 public:
  // adaptive[j]: the adaptive gains joint j ran with (their bounds), or nothing when its law had none.
  // clamp_Nm[j]: the driving law's output limit.
  TrialMetricsSink(double steady_start_s, const std::array<std::optional<AdaptiveGains>, kJointCount>& adaptive = {},
                   const std::array<double, kJointCount>& clamp_Nm = {});

  void onSamples(const EngineSample* samples, std::size_t count) override;

  TrialMetrics metrics() const;
  const JointRunFigures& figures(Joint j) const noexcept { return figures_[jointIndex(j)]; }
  std::size_t runningSamples() const noexcept { return running_; }

 private:
  struct JointState {
    bool present = false;
    bool any_contact = false;
    TrackingMetricsAccumulator tracking;
    std::size_t steady = 0;
    std::size_t speed_limited = 0;
    double cmd_sum_sq = 0.0;
    std::size_t cmd_at_clamp = 0;
    std::array<std::size_t, 6> at_bound{};
    bool have_previous = false;
    std::uint8_t previous_contact = 0;
    double previous_cmd_Nm = 0.0;
    double previous_error_rad = 0.0;
  };
  double steady_start_s_;
  std::array<std::optional<AdaptiveGains>, kJointCount> adaptive_;
  std::array<double, kJointCount> clamp_Nm_;
  std::array<JointState, kJointCount> joints_;
  std::array<JointRunFigures, kJointCount> figures_;
  std::size_t running_ = 0;
  std::size_t steady_any_ = 0, steady_any_limited_ = 0;  // steady samples with an enabled joint / limited
  double first_t_ = 0.0, second_t_ = 0.0, last_t_ = 0.0;
};

}  // namespace rrf
