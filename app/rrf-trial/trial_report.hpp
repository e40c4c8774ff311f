#pragma once
// Formats trial results the way the paper reports them (Table 3: one row per trial, then Average,
// % to Max Range and SD, one column per controller), as text for people and JSON for machines.
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/joint.hpp"
#include "trial/sim_trial.hpp"

namespace rrf::cli {

// All trials of one controller on one joint.
struct ReportRow {
  ControllerKind controller = ControllerKind::Pid;
  std::string label;           // the column's name (pid, adaptive, or an ablation variant)
  std::string description;     // what the column's gains are
  std::size_t arm = 0;         // which column of the run
  bool has_bounds = true;      // adaptive: its variant projects the estimates (literal: none)
  bool friction_comp = false;  // the CCM friction feed-forward was on
  Joint joint = Joint::Ankle;
  std::vector<TrackingMetrics> trials;  // in seed order
  std::vector<bool> unstable;
  std::vector<std::string> trip_causes;  // in seed order: what stopped the trial ("" when nothing did)
  std::vector<JointRunFigures> figures;  // in seed order: command, estimates, switching instants
  double reference_range_rad = 0.0;
  std::vector<std::int64_t> trial_ids;  // in seed order, when saved into a workspace
  // The statistics over the trials' steady-state RMSE.
  TrialStatistics stats() const;
  double pctOfRange() const;  // mean RMSE / reference range x 100, as Table 3
};

// A trial saved into the workspace (rrf-trial run --workspace).
struct SavedTrial {
  std::int64_t id = 0;
  std::string controller;
  std::uint64_t seed = 0;
  std::uint64_t samples = 0;
  std::uint64_t events = 0;
};

struct ReportHeader {
  std::string software;
  std::string reference;  // human description of the reference
  std::string twin;       // which twin parameters
  double duration_s = 0.0;
  double steady_start_s = 0.0;
  double control_rate_hz = 0.0;
  std::vector<std::uint64_t> seeds;
  bool is_paper_sine = false;  // print the paper's published row beside ours
  ControlMode mode = ControlMode::Position;
  std::string workspace;  // set: the trials ran on the engine and were saved there
  std::vector<SavedTrial> saved;
};

void writeTable3Text(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows);
// Below the table, per row: the command (rms, share at the clamp); adaptive rows: each estimate's final
// value and share of the steady window at a projection bound; with contact phases: the angle error at
// foot strike and toe-off, the command step at the switches and, in torque and hybrid modes, the
// joint-torque error in contact.
void writeFiguresNote(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows);
// With a workspace: where each trial was saved.
void writeSavedNote(std::ostream& out, const ReportHeader& h);
// The ablation of the adaptive law: one line per column (label), per joint: steady RMSE mean +- SD,
// % of range, contact / swing RMSE, command rms, share at the clamp, psi^ at a bound, unstable trials.
void writeAblationText(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows);
void writeJson(std::ostream& out, const ReportHeader& h, const std::vector<ReportRow>& rows);

}  // namespace rrf::cli
