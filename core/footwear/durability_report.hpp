#pragma once
// The footwear report of durability runs: per run (one shoe), the shoe's figures at the start and the
// end of the run (mean of the first and the last summary_cycles cycles), their trends (least-squares
// slope per 1000 cycles), the detections and maintenance warnings, the pauses, and the run's conditions
// (protocol, profile, controller, rig, cycles); across runs, the same figures side by side per footwear
// id. HTML (with the trend plots as inline SVG) here; the workbench prints the same HTML to PDF. The
// CSV is the per-cycle table, one row per cycle, both joints' figures (footwear/cycle_fields.hpp) in SI.
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "trial/store/durability_log.hpp"

namespace rrf {

struct DurabilityReportData {
  DurabilityRun run;
  std::vector<DurabilitySegment> segments;
  std::vector<StoredCycle> cycles;
  std::vector<DurabilityNotice> notices;
  std::vector<TrialMeta> segment_trials;  // the segments' trial records (setup: controller, profile, rig)
};

// Reads a run with everything the report shows. trial_store (optional) supplies the segments' records.
DurabilityReportData loadDurabilityReport(const DurabilityLog& log, std::int64_t run,
                                          const TrialStore* trial_store = nullptr);

// One figure at the start and end of a run, and its trend.
struct FigureSummary {
  Joint joint = Joint::Mtp;
  std::size_t field = 0;  // index into kCycleFields
  std::size_t start_n = 0, end_n = 0;
  double start_mean = 0.0, end_mean = 0.0;  // NaN when no cycle had it
  double change_fraction = 0.0;             // end / start - 1
  double slope_per_1000_cycles = 0.0;       // least squares over all cycles
};
std::vector<FigureSummary> summarizeFigures(const DurabilityReportData& d, std::size_t summary_cycles = 100);

void writeDurabilityCsv(std::ostream& out, const DurabilityReportData& d);
void writeDurabilityCsvFile(const std::filesystem::path& file, const DurabilityReportData& d);
std::string durabilityHtml(const std::vector<DurabilityReportData>& runs);
void writeDurabilityHtmlFile(const std::filesystem::path& file, const std::vector<DurabilityReportData>& runs);

}  // namespace rrf
