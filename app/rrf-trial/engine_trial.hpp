#pragma once
// rrf-trial --workspace: one trial on the real-time engine (simulated clock, as fast as the machine
// allows) against the digital twin, recorded through a SampleHub and a TrialRecorder into the workspace -
// the same path, and the same recorded format, as a trial the GUI records. The figures printed for it are
// computed from the engine's samples by computeTrialMetrics, the function `rrf-trial compare` uses on the
// stored samples, so both print the same RMSE.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/engine_types.hpp"
#include "reference/reference.hpp"
#include "trial/recorder.hpp"
#include "trial/sim_trial.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_metadata.hpp"
#include "twin/twin_params.hpp"

namespace rrf::cli {

struct EngineTrialSpec {
  ControllerKind controller = ControllerKind::Pid;
  std::array<std::shared_ptr<const Reference>, kJointCount> references{};
  RigTwinParams twin;
  double boundary_layer_rad_s = 0.0;
  double duration_s = 30.0;  // of the running state
  double steady_start_s = 5.0;
  double rate_hz = 1000.0;
  std::uint64_t seed = 1;
  TrialContext context;  // operator, footwear, notes, tags, profile; the rest is filled in here
};

struct EngineTrialOutcome {
  TrialId id;
  TrialMetrics metrics;
  RecorderStatus recorder;
  std::optional<TripRecord> trip;  // the supervisor stopped the trial
  std::array<AdaptiveEstimates, kJointCount> final_estimates{};
  std::array<double, kJointCount> psi_at_upper_bound_fraction{};
  std::uint64_t samples = 0;
  std::uint64_t events = 0;
};

// Throws std::invalid_argument for a configuration the engine refuses, TrialStoreError when the
// workspace refuses the trial; a write failure during the trial stops it and is reported in
// outcome.recorder (state Failed, error).
EngineTrialOutcome runEngineTrial(const EngineTrialSpec& spec, TrialStore& store);

}  // namespace rrf::cli
