#pragma once
// rrf-trial identify: fits the twin's CCM parameters to a workspace's trials and reports them.
#include <ostream>

#include "trial_options.hpp"

namespace rrf::cli {

// Prints the fit's progress (a line per iteration unless quiet) and its report to out; writes the
// identified twin to --out. Returns the exit code; throws UsageError for bad arguments.
int identifyCommand(const IdentifyOptions& o, std::ostream& out, std::ostream& err);

}  // namespace rrf::cli
