#pragma once
// rrf-trial's workspace commands: list, show, compare, export, golden and verify on a workspace file
// (the one the GUI uses). Each opens the workspace, which must exist (they never create one), and reports
// what is wrong and where: a missing file, a file that is not a workspace, an unknown trial id, a damaged
// sample batch (named with its trial and time range; compare and export --report go on with the other
// trials and exit 1).
#include <filesystem>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_export.hpp"
#include "trial/trial_filter.hpp"

namespace rrf::cli {

enum class TableFormat { Text, Json, Csv };
struct WorkspaceOptions;  // trial_options.hpp

// Runs list, show, compare, export, golden or verify. Returns the exit code (0, or 1 when something is
// damaged); throws UsageError for a command line that cannot be run, TrialStoreError for a workspace
// that cannot be read.
int workspaceCommand(const std::string& command, const WorkspaceOptions& o, std::ostream& out, std::ostream& err);

// Opens an existing workspace; throws std::runtime_error naming the file when it does not exist and
// TrialStoreError when it is not a workspace.
TrialStore openExistingWorkspace(const std::filesystem::path& file);

// The trials that match filter (all of them by default).
void listTrials(const TrialStore& store, TableFormat format, std::ostream& out, const TrialFilter& filter = {});
// Returns false when the trial has damaged sample batches (it says so; its figures leave them out).
bool showTrial(const TrialStore& store, TrialId id, TableFormat format, std::ostream& out);
// rrf-trial verify: every problem TrialStore::verify finds, one a line, then its summary. Returns the
// exit code: 0 intact, 1 otherwise (also when the file is too damaged to open).
int verifyWorkspace(const std::filesystem::path& file, TableFormat format, std::ostream& out);
// The trials as a MAT file (level 5, zlib-compressed: what Matlab calls -v7), one struct per trial named
// trial_<id> (signals as column vectors with their units in their names, the metadata as fields), the
// comparison table as `comparison` (a struct of columns) and its settings as `comparison_options`. The
// layout is in docs/trials.md. Written to a temporary file beside `file`, then renamed over it. Throws
// TrialStoreError (a damaged trial is not exported) or std::runtime_error naming the file.
void exportTrialsMat(const TrialStore& store, const std::vector<TrialId>& ids, const ComparisonOptions& options,
                     const std::filesystem::path& file);
// Table 3 layout in text (per joint: one column per group, one line per trial, then Average, % to Max
// Range, SD, contact and swing RMSE), then a line per trial with every figure and the deviation from
// the baseline.
void writeComparisonText(const TrialComparison& c, std::ostream& out);
// The gait cycles of every compared trial, for the report's charts.
std::vector<ReportTrialCycles> reportCycles(const TrialStore& store, const TrialComparison& c);

}  // namespace rrf::cli
