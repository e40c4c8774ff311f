#pragma once
// A trial's configuration, the one function that turns it into the engine's configuration, and a
// trial against the in-process digital twin run through the engine on its simulated clock, as fast as
// the machine allows. There is no second control loop: every trial - rrf-trial, the calibration tests,
// the benchmarks, the workbench - runs Engine::cycle (engine.hpp) through runTrialSequence
// (trial_sequence.hpp); this file only builds the engine, collects what it publishes and summarises it.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/joint.hpp"
#include "control/adaptive_controller.hpp"
#include "control/ccm_friction_observer.hpp"
#include "control/pid_controller.hpp"
#include "control/torque_controller.hpp"
#include "engine/engine.hpp"
#include "metrics/tracking_metrics.hpp"
#include "reference/reference.hpp"
#include "reference/torque_reference.hpp"
#include "trial/trial_metrics_sink.hpp"
#include "twin/twin_params.hpp"

namespace rrf {

enum class ControllerKind { Pid, Adaptive };
std::string_view controllerName(ControllerKind k) noexcept;
std::optional<ControllerKind> parseControllerKind(std::string_view s) noexcept;
std::optional<ControlMode> parseControlMode(std::string_view s) noexcept;  // position | torque | hybrid

struct JointTrialSetup {
  std::shared_ptr<const Reference> reference;
  PidGains pid;
  AdaptiveGains adaptive;
  TorqueGains torque{};
  // Torque and hybrid modes: the joint torque reference (in contact). Empty: none (0 N m).
  std::shared_ptr<const TorqueReference> torque_reference{};
  // The position laws' CCM friction feed-forward (off by default); its model from a twin's parameters
  // (frictionModelFromTwin).
  FrictionCompensation friction{};
};

// The CCM friction model (ccm.* of a twin parameter file) as the friction observer takes it: the one
// place the twin's parameters become the controller's (control/ does not know the twin).
FrictionModel frictionModelFromTwin(const AxisTwinParams& p) noexcept;

struct SimTrialConfig {
  ControllerKind controller = ControllerKind::Pid;  // the position law
  ControlMode mode = ControlMode::Position;
  std::array<std::optional<JointTrialSetup>, kJointCount> joints;  // joints without a setup are not run
  RigTwinParams twin;
  double duration_s = 30.0;  // of the running state
  double control_rate_hz = 1000.0;
  double steady_start_s = 5.0;
  // The engine's ramp-in from the measured angle to the reference (0: none, as the paper's sine).
  double ramp_in_s = 0.0;
  double hybrid_reentry_s = EngineConfig{}.hybrid_reentry_s;  // hybrid: re-entry blend after each toe-off
  std::uint64_t seed = 1;
  bool record_trace = false;
};

// The engine configuration of a trial (the one place a trial's configuration becomes the engine's).
// Every axis, enabled or not, holds gains the rate can run. Throws std::invalid_argument with the
// reason when the engine would refuse it.
EngineConfig engineConfigFor(const SimTrialConfig& cfg);
// The twin of a trial: each run joint stands where its reference starts (the operator homes it there).
RigTwinParams twinFor(const SimTrialConfig& cfg);

struct JointTrace {
  std::vector<double> t_s, reference_rad, measured_rad, torque_cmd_Nm, speed_limit_motor_rad_s;
  std::vector<unsigned char> in_contact;
  std::vector<AdaptiveEstimates> estimates;
};

struct JointTrialResult {
  Joint joint = Joint::Ankle;
  TrackingMetrics metrics;
  JointRunFigures figures;
  // The supervisor stopped the trial (on any joint) or it never ran: no figures to trust.
  bool unstable = false;
  double unstable_at_s = 0.0;
  JointTrace trace;
};

struct SimTrialResult {
  std::vector<JointTrialResult> joints;
  TrialMetrics metrics;
  std::optional<TripRecord> trip;
  std::size_t cycles = 0;  // running cycles
};

// Throws std::invalid_argument (with the reason) for a configuration the engine refuses: gains that
// fail validation, a non-positive duration or rate, no joint to run.
SimTrialResult runSimTrial(const SimTrialConfig& cfg);

// Copies a joint's figures out of a finished trial's sinks into results (shared with rrf-trial).
JointTrialResult jointResultOf(Joint j, const TrialMetrics& m, const TrialMetricsSink& figures,
                               const std::optional<TripRecord>& trip);
// The metrics sink of a trial: its steady window and every joint's bounds and clamp.
TrialMetricsSink metricsSinkFor(const SimTrialConfig& cfg);

}  // namespace rrf
