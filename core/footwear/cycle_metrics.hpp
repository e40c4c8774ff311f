#pragma once
// Per-gait-cycle figures of a durability run: what the shoe did in each cycle (its bending stiffness,
// the energy its torque-angle loop dissipated, peak torques and angles, how long the foot was in
// contact) and how well the rig drove it (tracking error and command effort in each phase). The
// formulas, their units and the choices behind them are in docs/footwear.md.
//
// CycleMetricsSink cuts the engine's running samples into cycles at multiples of the reference's
// period (a gait profile starts its cycle at trial time 0) and hands each finished cycle to a
// callback. It keeps no sample beyond the cycle being measured (fixed buffers sized at construction),
// so an 8-hour run costs the same memory as a one-minute one.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "common/joint.hpp"
#include "engine/engine_types.hpp"
#include "engine/sample_hub.hpp"

namespace rrf {

struct JointCycleMetrics {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  std::uint8_t present = 0;  // the joint was enabled throughout the cycle
  double angle_max_rad = kNaN;
  double angle_min_rad = kNaN;
  double torque_max_Nm = kNaN;  // joint torque (AxisSample::joint_torque_est_Nm, referred to the joint)
  double torque_min_Nm = kNaN;
  double contact_duration_s = 0.0;       // time with the reference's contact flag set
  double swing_angle_rmse_rad = kNaN;    // joint angle - reference, swing samples
  double contact_angle_rmse_rad = kNaN;  // the same over contact samples (torque mode there: informative)
  double contact_torque_rmse_Nm = kNaN;  // joint torque - torque reference, contact samples
  double swing_command_rms_Nm = kNaN;    // torque_cmd_Nm, swing samples
  double contact_command_rms_Nm = kNaN;  // torque_cmd_Nm, contact samples
  double energy_loop_J = kNaN;           // closed integral of torque d(angle) over the contact phase
  // The shoe's own stiffness: k of torque = k d + c d' + m d'' + b fitted over the first contact phase,
  // the joint side's inertia (m) and damping (c) taken out of the torque.
  double bending_stiffness_Nm_per_rad = kNaN;
  double stiffness_fit_r2 = kNaN;              // coefficient of determination of that fit
  double dynamic_stiffness_Nm_per_rad = kNaN;  // slope of torque vs angle over the bending part of contact
  std::uint32_t speed_limited_samples = 0;
};

struct CycleMetrics {
  std::uint64_t index = 0;  // 0-based cycle number within the run (continues across a resumed run)
  double start_s = 0.0;     // trial time of the cycle's first sample
  double end_s = 0.0;       // trial time at which the next cycle starts
  std::uint32_t samples = 0;
  std::uint8_t complete = 1;  // every sample of the cycle was running and arrived (no gap)
  std::array<JointCycleMetrics, kJointCount> joints{};
};

struct CycleMetricsOptions {
  double period_s = 0.0;          // the reference's gait cycle (> 0)
  double rate_hz = 1000.0;        // control rate: sizes the per-cycle buffers
  double start_s = 0.0;           // cycles that start before this trial time are not reported (ramp-in)
  std::uint64_t first_index = 0;  // index of the first reported cycle (a resumed run continues)
  // The bending part of the contact phase for the dynamic stiffness, as fractions of the cycle's peak
  // deflection from the angle at touchdown (docs/footwear.md): the loading branch between these fractions.
  double bending_from = 0.2;
  double bending_to = 0.8;
};

class CycleMetricsSink final : public SampleSink {
 public:
  // Throws std::invalid_argument for period_s <= 0, rate_hz <= 0 or a bending window outside
  // 0 <= from < to <= 1.
  CycleMetricsSink(const CycleMetricsOptions& options, std::function<void(const CycleMetrics&)> on_cycle);
  ~CycleMetricsSink() override;
  CycleMetricsSink(const CycleMetricsSink&) = delete;
  CycleMetricsSink& operator=(const CycleMetricsSink&) = delete;

  // The hub's thread. Does not allocate after construction.
  void onSamples(const EngineSample* samples, std::size_t count) override;
  // Reports the cycle in progress when it is complete up to its end (call at the end of a run: a run
  // that stops exactly at a cycle boundary reports its last cycle). Nothing otherwise.
  void finish();

  std::uint64_t cyclesReported() const noexcept;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The same figures for one cycle's samples, offline (tests, the report, re-analysis of raw cycles).
CycleMetrics measureCycle(const EngineSample* samples, std::size_t count, const CycleMetricsOptions& options,
                          std::uint64_t index);

}  // namespace rrf
