#pragma once
// Exporting trials: samples as CSV, the comparison table as CSV or JSON, and a self-contained HTML
// report (the comparison table, the caller's plot images, and optional inline SVG charts drawn here:
// RMSE per trial as bars, and the gait-cycle mean +- SD of each joint per trial) - no Qt needed.
//
// Sample CSV: one header line naming each column with its unit, then one line per sample, every channel
// of EngineSample (per joint prefixed "ankle_" / "mtp_"):
//   cycle, t_s, state, mode, wake_latency_ns, compute_ns, then per joint
//   ref_angle_rad, ref_velocity_rad_s, ref_accel_rad_s2, torque_ref_Nm, joint_angle_rad,
//   proximal_angle_rad, motor_velocity_rad_s, joint_torque_est_Nm, torque_cmd_Nm,
//   speed_limit_motor_rad_s, error_rad, est_psi, est_b, est_H, est_theta1, est_theta2, est_theta3,
//   in_contact, active, enabled, io_ok
// state/mode/active as their numeric codes (documented in engine_types.hpp). With ExportUnit::Degrees
// the angle channels (angle, velocity, acceleration, error; motor velocity and speed limit) are in deg,
// deg/s, deg/s^2 and the names say so (ref_angle_deg, motor_velocity_deg_s, ...). Doubles are printed
// with 17 significant digits (round trip exact in SI).
#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "trial/gait_cycles.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf {

// The unit of angles in an export. (Not named AngleUnit: reference/profile_csv.hpp has rrf::AngleUnit.)
enum class ExportUnit { Si, Degrees };

std::vector<std::string> sampleCsvColumns(ExportUnit unit = ExportUnit::Si);
void writeSamplesCsv(std::ostream& out, const std::vector<EngineSample>& samples, ExportUnit unit = ExportUnit::Si);
// Reads what writeSamplesCsv wrote (either unit; the header says which). Throws std::runtime_error naming
// the line and column of the first malformed value or an unexpected header.
std::vector<EngineSample> readSamplesCsv(std::istream& in);
// A stored trial to a file (committed samples). Throws TrialStoreError, or std::runtime_error when the
// file cannot be written (naming it).
void exportTrialCsv(const TrialStore& store, TrialId id, const std::filesystem::path& file,
                    ExportUnit unit = ExportUnit::Si);

// One line per trial and joint, then one per group and joint (row_kind "trial" | "group"):
//   row_kind, group, trial_id, controller, footwear_id, tags, status, joint, steady_start_s,
//   steady_rmse_<u>, whole_rmse_<u>, max_abs_error_<u>, range_<u>, pct_of_range, contact_rmse_<u>,
//   swing_rmse_<u>, n, sd_steady_rmse_<u>, delta_steady_rmse_<u>, rms_error_diff_time_<u>,
//   rms_angle_diff_time_<u>, rms_error_diff_cycle_<u>, rms_angle_diff_cycle_<u>, is_baseline
// <u> is rad or deg. Empty cells for what does not apply (NaN).
void writeComparisonCsv(std::ostream& out, const TrialComparison& c, ExportUnit unit = ExportUnit::Si);
// The same content as a JSON object {"group_by", "baseline", "rows": [...], "groups": [...]} in SI.
void writeComparisonJson(std::ostream& out, const TrialComparison& c);

struct ReportImage {
  std::string path;  // as the report should reference it (relative to the report, or absolute)
  std::string caption;
};

struct ReportTrialCycles {
  TrialId id;
  std::string label;  // e.g. "#3 pid"
  GaitCycleSet cycles;
};

struct HtmlReportOptions {
  std::string title = "RRF Workbench trial comparison";
  ExportUnit unit = ExportUnit::Degrees;       // the table's and charts' unit
  std::vector<ReportImage> images;             // the caller's plots (the GUI's PNG/SVG)
  bool rmse_bar_chart = true;                  // inline SVG: steady RMSE per trial and joint
  std::vector<ReportTrialCycles> gait_cycles;  // inline SVG: mean +- SD per joint, one chart per trial
  std::string workspace;                       // shown in the header
};

// A complete HTML5 document; text is escaped, no external resources except the images given.
void writeHtmlReport(std::ostream& out, const TrialComparison& c, const HtmlReportOptions& options);
// Writes to a file (std::runtime_error naming it when it cannot be written).
void writeHtmlReportFile(const std::filesystem::path& file, const TrialComparison& c, const HtmlReportOptions& options);

}  // namespace rrf
