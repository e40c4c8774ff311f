#pragma once
// A headless closed-loop trial against the digital twin, as fast as the machine allows: for every
// control period, read the encoders -> evaluate the reference -> controller step -> advance the twin.
// This is the batch path used by rrf-trial and the calibration tests; the real-time engine runs the
// same cycle on its own thread.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/joint.hpp"
#include "control/adaptive_controller.hpp"
#include "control/pid_controller.hpp"
#include "metrics/tracking_metrics.hpp"
#include "reference/reference.hpp"
#include "twin/twin_params.hpp"

namespace rrf {

enum class ControllerKind { Pid, Adaptive };
std::string_view controllerName(ControllerKind k) noexcept;
std::optional<ControllerKind> parseControllerKind(std::string_view s) noexcept;

struct JointTrialSetup {
  std::shared_ptr<const Reference> reference;
  PidGains pid;
  AdaptiveGains adaptive;
};

struct SimTrialConfig {
  ControllerKind controller = ControllerKind::Pid;
  std::array<std::optional<JointTrialSetup>, kJointCount> joints;  // joints without a setup are not run
  RigTwinParams twin;
  double duration_s = 30.0;
  double control_rate_hz = 1000.0;
  double steady_start_s = 5.0;
  std::uint64_t seed = 1;
  bool record_trace = false;
  // A trial whose |error| exceeds this is stopped and reported unstable (the engine's supervisor
  // does the same on the rig).
  double abort_error_rad = 0.7854;  // 45 deg
};

struct JointTrace {
  std::vector<double> t_s, reference_rad, measured_rad, torque_cmd_Nm, speed_limit_motor_rad_s;
  std::vector<unsigned char> in_contact;
  std::vector<AdaptiveEstimates> estimates;  // adaptive only
};

struct JointTrialResult {
  Joint joint = Joint::Ankle;
  TrackingMetrics metrics;
  bool unstable = false;
  double unstable_at_s = 0.0;
  AdaptiveEstimates final_estimates;
  double psi_at_upper_bound_fraction = 0.0;  // adaptive only
  JointTrace trace;
};

struct SimTrialResult {
  std::vector<JointTrialResult> joints;
  std::size_t cycles = 0;
};

// Throws std::invalid_argument (with the reason) for a configuration the loop must not run:
// gains that fail validation, a non-positive duration or rate, no joint to run.
SimTrialResult runSimTrial(const SimTrialConfig& cfg);

}  // namespace rrf
