#pragma once
// Identification of one axis of the rig: the CCM model's parameters (Bouc-Wen friction of Eqs. 4-5,
// inertias, viscous terms, cable stiffness and damping, drive torque lag) fitted to recorded trials by
// nonlinear least squares on the simulation error (output error), with Ceres Solver.
//
// The model fitted is the twin's own plant (twin/ccm_axis_plant.hpp), so the identified parameters are
// a twin parameter set and nothing is lost translating between a fitting model and the twin.
//
// Formulation (docs/identification.md): multiple shooting. Each record is cut into segments of
// segment_s; each segment is simulated open loop from the recorded torque command and speed limit,
// from an initial state (proximal angle and velocity, joint angle and velocity) that is a free
// parameter of that segment; the Bouc-Wen state starts where an observer driven by the recorded
// proximal motion puts it, the actuator torque at the recorded one. Residuals are the simulated minus
// recorded joint angle, proximal angle and (where recorded) actuator torque, each divided by its
// channel's noise level estimated from the record. The global parameters are fitted in log space
// (value = prior x exp(theta)), which keeps them positive and gives every parameter the same scale;
// their bounds are bounds on theta. The segment states are eliminated by the Schur complement.
//
// Uncertainty: the covariance of theta from the Jacobian at the optimum, (J^T J)^-1, scaled by the
// reduced chi-square (2 cost / (m - p)); the value's standard error is value x SD(theta). It assumes
// white residuals, so it is a lower bound when the residuals are coloured (the docs show by how much).
#include <atomic>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/joint.hpp"
#include "twin/ccm_axis_plant.hpp"
#include "twin/twin_params.hpp"

namespace rrf {

// What a fit needs of one recorded trial, per joint, at the control rate. All SI.
struct AxisRecord {
  std::string label;                            // "trial 12", for messages
  double period_s = 1e-3;                       // control period
  std::vector<double> torque_cmd_Nm;            // u_c sent to the drive (at the proximal pulley)
  std::vector<double> speed_limit_motor_rad_s;  // u_V
  std::vector<double> joint_angle_rad;          // joint encoder
  std::vector<double> proximal_angle_rad;       // proximal encoder
  std::vector<double> actuator_torque_Nm;       // the drive's actual torque; empty when the rig has none
  std::size_t size() const noexcept { return torque_cmd_Nm.size(); }
};

// One parameter the fit may estimate: its key in the twin parameter file ("ccm.kappa_eta_Nm").
// Log: value = prior x exp(theta), bounded to [lower x prior, upper x prior] (prior must be > 0).
// Linear: value = prior + theta x (upper - lower) / 10, bounded to [lower, upper] (absolute).
enum class FitScale { Log, Linear };
struct FitParameterSpec {
  const char* key;
  const char* unit;
  FitScale scale;
  double lower;
  double upper;
};
// Every parameter the fit knows, in order; default_free says which it estimates by default (the others
// are not identifiable from an excitation trial, docs/identification.md says why).
struct FitCandidate {
  FitParameterSpec spec;
  bool default_free;
  const char* why_fixed;  // when not default_free
};
const std::vector<FitCandidate>& fitCandidates();

enum class ParameterStatus {
  Identified,        // estimated, relative standard error <= poorly_determined_rel_sd
  PoorlyDetermined,  // estimated, but its standard error is large: the excitation says little about it
  Fixed,             // held at its prior (not identifiable, or fixed by the user)
};
std::string_view parameterStatusName(ParameterStatus s) noexcept;

struct IdentifiedParameter {
  std::string key;
  std::string unit;
  double prior = 0.0;
  double value = 0.0;
  double std_error = 0.0;  // 0 when fixed
  ParameterStatus status = ParameterStatus::Fixed;
  std::string note;  // why fixed, or what it correlates with
};

struct ChannelFit {
  double nrmse = 0.0;      // RMS(sim - recorded) / RMS(recorded - its mean)
  double rms_error = 0.0;  // in the channel's unit (rad or N m)
  double noise_sd = 0.0;   // the noise level the residuals were weighted by
};

struct RecordFit {
  std::string label;
  ChannelFit joint_angle;
  ChannelFit proximal_angle;
  std::optional<ChannelFit> actuator_torque;
};

struct FitProgress {
  Joint joint = Joint::Ankle;
  int iteration = 0;
  int max_iterations = 0;
  double cost = 0.0;
  double elapsed_s = 0.0;
};

struct FitOptions {
  double segment_s = 1.0;
  int threads = 1;
  int max_iterations = 40;
  double poorly_determined_rel_sd = 0.25;
  // Estimate, per segment, a friction scale and an offset change (the CCM's drift), each pulled to 0
  // by a prior; predictions never do.
  bool follow_drift = true;
  // Keys to estimate beyond the default free set, and keys to hold at their prior.
  std::vector<std::string> also_free;
  std::vector<std::string> also_fixed;
  // Called after each iteration (from the fitting thread); cancel is polled there too.
  std::function<void(const FitProgress&)> on_progress;
  const std::atomic<bool>* cancel = nullptr;
};

struct JointFit {
  Joint joint = Joint::Ankle;
  std::vector<IdentifiedParameter> params;       // fitCandidates() order
  std::vector<std::vector<double>> correlation;  // among the estimated ones, in params order
  std::vector<RecordFit> records;                // the records fitted
  AxisTwinParams identified;                     // the prior with the estimates in
  int iterations = 0;
  double initial_cost = 0.0;  // of the last stage (its segments), at its start
  double final_cost = 0.0;
  double seconds = 0.0;
  bool cancelled = false;
  std::string solver_report;  // Ceres' one-line summary
};

// Thrown for records that cannot be fitted (too short, mismatched lengths, non-finite samples), with
// the record and the sample named.
class IdentificationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Fits one joint's parameters to the records (one or more trials), starting from and regularised
// towards nothing but the bounds around the prior. Throws IdentificationError.
JointFit fitJoint(Joint joint, const std::vector<AxisRecord>& records, const AxisTwinParams& prior,
                  const FitOptions& options = {});

// How well a parameter set predicts a record it was not fitted to: the same segmented simulation, with
// only the segments' initial states estimated (the parameters held), as System Identification tools
// compare a model with data ("initial condition: estimate").
RecordFit predictRecord(const AxisRecord& record, const AxisTwinParams& params, const FitOptions& options = {});

// The open-loop simulation every fit is made of: samples [begin, end) of the record from the plant
// state x0 at begin, driven by the recorded commands (delayed as the drive delays them); per sample,
// what the sensors would read before that sample's command acts.
struct SimulatedChannels {
  std::vector<double> joint_angle_rad, proximal_angle_rad, actuator_torque_Nm, friction_torque_Nm;
};
SimulatedChannels simulateOpenLoop(const AxisRecord& record, const AxisTwinParams& params, std::size_t begin,
                                   std::size_t end, const PlantState& x0);

// The hysteresis of the transmission in a record: per sample, the joint displacement, the joint
// velocity, the transmission error (proximal angle / n - joint angle, referred to the joint) measured,
// and the same simulated with params (the segmented simulation of predictRecord), plus the CCM
// friction torque the model puts at the proximal pulley. Unlike predictRecord it follows the CCM's drift
// (options.follow_drift) segment by segment, so the loop is the model's under the drift the record had.
struct HysteresisSeries {
  std::vector<double> t_s;
  std::vector<double> joint_angle_rad;
  std::vector<double> joint_velocity_rad_s;  // smoothed central difference of the record
  std::vector<double> transmission_error_measured_rad;
  std::vector<double> transmission_error_model_rad;
  std::vector<double> friction_torque_model_Nm;
};
HysteresisSeries hysteresisOf(const AxisRecord& record, const AxisTwinParams& params, const FitOptions& options = {});

}  // namespace rrf
