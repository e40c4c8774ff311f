#pragma once
// Gait-cycle segmentation of a recorded trial: cuts the running part of a trial into cycles, resamples
// each cycle onto a fixed phase grid (0..100 % of the cycle, grid_points points, linear interpolation
// in trial time) and returns every cycle plus the mean and SD bands of the measured angle, the
// reference and the tracking error per joint. The GUI's gait-cycle-locked view draws this; the HTML
// report draws the mean +- SD per joint.
//
// Where a cycle starts, in order of preference:
//   1. Period: the reference's period is known (GaitCycleOptions::period_s, e.g. from the trial's
//      metadata): cycles start at trial time k x period (the references start their cycle at t = 0).
//   2. ContactOnsets: the joint's in_contact flag rises (swing -> contact) at least twice.
//   3. ReferencePhase: the reference angle crosses its mid-range upwards (with hysteresis of 5 % of its
//      range, so vibration cannot make extra crossings); a cycle is then from one crossing to the next.
// Only whole cycles that start at or after start_s (e.g. after the ramp-in) and end within the running
// samples are kept. The SD is the sample SD (n - 1) across cycles at each phase point; 0 with one cycle.
#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "common/joint.hpp"
#include "engine/engine_types.hpp"

namespace rrf {

enum class CycleSource { Period, ContactOnsets, ReferencePhase };
const char* cycleSourceName(CycleSource s) noexcept;  // "period" | "contact onsets" | "reference phase"

struct GaitCycleOptions {
  std::size_t grid_points = 201;   // 0, 0.5, ..., 100 %
  std::optional<double> period_s;  // known reference period: segmentation 1
  double start_s = 0.0;            // ignore cycles that start before this trial time
  // A cycle found by contact onsets or reference phase is dropped when its length differs from the
  // median cycle length by more than this fraction (a missed or spurious onset).
  double max_length_deviation = 0.25;
};

struct PhaseBand {
  std::vector<double> mean;
  std::vector<double> sd;  // sample SD across cycles; 0 with a single cycle
};

struct GaitCycle {
  double start_s = 0.0;  // trial time
  double end_s = 0.0;
  std::vector<double> measured_rad;  // on the phase grid
  std::vector<double> reference_rad;
  std::vector<double> error_rad;  // measured - reference (the sample's error_rad)
};

struct JointGaitCycles {
  Joint joint = Joint::Ankle;
  CycleSource source = CycleSource::Period;
  double mean_period_s = 0.0;
  std::vector<GaitCycle> cycles;
  PhaseBand measured_rad, reference_rad, error_rad;
};

struct GaitCycleSet {
  std::vector<double> phase_pct;                                   // the grid, 0..100
  std::array<std::optional<JointGaitCycles>, kJointCount> joints;  // enabled joints with >= 1 cycle
};

// Uses the samples of the running state (EngineState::Running), in order. Throws std::invalid_argument
// when grid_points < 2 or period_s is given and not > 0.
GaitCycleSet segmentGaitCycles(const std::vector<EngineSample>& samples, const GaitCycleOptions& options = {});

}  // namespace rrf
