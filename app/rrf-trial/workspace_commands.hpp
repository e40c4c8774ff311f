#pragma once
// rrf-trial's workspace commands: list, show, compare, export and golden on a workspace file (the one
// the GUI uses). Each opens the workspace, which must exist (they never create one), and reports what
// is wrong and where: a missing file, a file that is not a workspace, an unknown trial id.
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_export.hpp"

namespace rrf::cli {

enum class TableFormat { Text, Json, Csv };

// Opens an existing workspace; throws std::runtime_error naming the file when it does not exist and
// TrialStoreError when it is not a workspace.
TrialStore openExistingWorkspace(const std::filesystem::path& file);

void listTrials(const TrialStore& store, TableFormat format, std::ostream& out);
void showTrial(const TrialStore& store, TrialId id, TableFormat format, std::ostream& out);
// Table 3 layout in text (per joint: one column per group, one line per trial, then Average, % to Max
// Range, SD, contact and swing RMSE), then a line per trial with every figure and the deviation from
// the baseline.
void writeComparisonText(const TrialComparison& c, std::ostream& out);
// The gait cycles of every compared trial, for the report's charts.
std::vector<ReportTrialCycles> reportCycles(const TrialStore& store, const TrialComparison& c);

}  // namespace rrf::cli
