#pragma once
// rrf-trial's command line: every subcommand and option, parsed by CLI11 into typed values. Each value
// is checked on its own here (a number and its range, a word from its list); what depends on several
// options (--iface needs --bus socketcan, --steady-start before the end of the trial, ...) is checked
// where the trial is planned, and reported the same way, as a UsageError.
#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "control/adaptive_controller.hpp"
#include "durability_command.hpp"
#include "lab_commands.hpp"
#include "rig/rig_factory.hpp"
#include "trial/sim_trial.hpp"
#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_filter.hpp"
#include "workspace_commands.hpp"  // TableFormat

namespace rrf::cli {

// A command line that cannot be run as given; rrf-trial reports it with the subcommand and exits 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// paper and run. An empty optional: the option was not given (defaults can depend on other options).
struct TrialOptions {
  bool ablation = false;
  std::optional<ControllerKind> controller;
  std::optional<ControlMode> mode;
  std::optional<double> contact_torque_Nm, reentry_s;
  std::optional<AdaptationVariant> adaptation;
  std::optional<std::pair<double, double>> psi_bounds;  // multiples of psi_0, MIN <= 1 <= MAX
  std::optional<double> dead_zone_deg_s, delta_scale, boundary_layer_deg_s;
  std::optional<double> command_unit_Nm;
  std::optional<bool> angles_in_degrees, xi_in_degrees;
  std::optional<std::uint64_t> trials, seed;
  std::optional<double> duration_s, steady_start_s, rate_hz, stride_s, ramp_s;
  std::optional<std::string> profile, map, mtp_profile, mtp_map, joint, twin;
  // --reference chirp|multisine: an identification excitation instead of the sine or a profile.
  std::optional<std::string> reference;
  std::optional<std::pair<double, double>> band_hz;  // --band LOW,HIGH
  std::optional<double> amplitude_deg, excitation_period_s, offset_deg;
  bool json = false;
  std::optional<std::string> workspace, operator_name, footwear, notes;
  std::vector<std::string> tags;
  std::optional<hw::RigKind> bus;
  std::optional<std::string> iface, can_log, bring_up_log, drive_config;
  std::optional<std::uint64_t> sdo_timeout_ms, sdo_retries, boot_timeout_ms, nmt_retries;
  // The position laws' CCM friction feed-forward (docs/friction-compensation.md).
  bool friction_comp = false;
  std::optional<std::string> friction_model;  // a twin parameter file: its ccm.* keys
  std::optional<double> friction_comp_gain;   // g in [0, 1]
};

// list, show, compare, export, golden, verify.
struct WorkspaceOptions {
  std::string workspace;
  std::vector<TrialId> ids;
  TableFormat format = TableFormat::Text;
  std::optional<GroupBy> group_by;
  std::optional<TrialId> baseline;
  std::optional<double> steady_start_s;
  std::optional<std::string> units;  // the word as given: its meaning differs between compare and export
  std::optional<std::string> csv, report, mat;
  bool clear = false;
  TrialFilter filter;  // list: which trials
};

// identify: fit the twin's CCM parameters to recorded trials (identify_command.cpp).
struct IdentifyOptions {
  std::string workspace;
  std::vector<TrialId> ids;
  std::optional<TrialId> held_out;
  std::vector<std::string> joints;  // ankle, mtp; empty: both
  std::optional<std::string> twin;  // the prior; default: the twin each trial recorded, else the calibrated one
  std::optional<std::string> out;   // the identified twin file
  std::optional<double> segment_s;
  std::optional<int> max_iterations;
  std::vector<std::string> free, fix;
  bool quiet = false;
};

struct CommandLine {
  std::string command;  // the subcommand
  TrialOptions trial;
  WorkspaceOptions workspace;
  std::vector<std::string> files;    // can-replay: the log
  bool replay_summary = false;       // can-replay --format summary
  std::optional<std::string> twin;   // twin-params --twin
  IdentifyOptions identify;          // identify
  DurabilityOptions durability;      // durability, durability-list, durability-report
  std::string durability_workspace;  // durability-list, durability-report
  LabOptions lab;                    // sync, lab-init, lab-user, rig
};

struct ParseResult {
  std::optional<int> exit_code;  // set: the command line was answered here (help, version, a usage error)
  CommandLine command_line;
};

// Parses args (without the program name). Help and the version go to out, usage errors to err in
// reportUsageError's form.
ParseResult parseCommandLine(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Every usage error reads the same: "rrf-trial <subcommand>: <what is wrong>" and where the help is.
// Returns the usage exit code, 2.
int reportUsageError(std::ostream& err, const std::string& command, const std::string& message);

}  // namespace rrf::cli
