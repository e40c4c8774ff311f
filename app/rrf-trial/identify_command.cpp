#include "identify_command.hpp"

#include <atomic>
#include <csignal>
#include <fstream>
#include <iomanip>

#include "identify/trial_identification.hpp"
#include "twin/twin_params_file.hpp"
#include "workspace_commands.hpp"

namespace rrf::cli {
namespace {

// Ctrl-C during a fit cancels it (at the end of the solver's iteration); a second Ctrl-C kills.
std::atomic<bool> g_cancel{false};
extern "C" void onInterrupt(int) {
  g_cancel.store(true);
  std::signal(SIGINT, SIG_DFL);
}

}  // namespace

int identifyCommand(const IdentifyOptions& o, std::ostream& out, std::ostream& err) {
  IdentificationRequest req;
  req.fit_trials = o.ids;
  req.held_out = o.held_out;
  if (!o.joints.empty()) {
    req.joints.clear();
    for (const auto& j : o.joints) req.joints.push_back(j == "ankle" ? Joint::Ankle : Joint::Mtp);
  }
  if (o.twin) {
    req.prior = loadTwinParamsFile(*o.twin);
    req.prior_given = true;
  }
  if (o.segment_s) req.options.segment_s = *o.segment_s;
  if (o.max_iterations) req.options.max_iterations = *o.max_iterations;
  req.options.also_free = o.free;
  req.options.also_fixed = o.fix;
  if (!o.quiet)
    req.options.on_progress = [&out](const FitProgress& p) {
      out << jointName(p.joint) << ": iteration " << p.iteration << "/" << p.max_iterations << ", cost "
          << std::setprecision(6) << p.cost << ", " << std::fixed << std::setprecision(1) << p.elapsed_s << " s\n"
          << std::defaultfloat << std::flush;
    };
  g_cancel.store(false);
  req.options.cancel = &g_cancel;
  const auto previous = std::signal(SIGINT, onInterrupt);
  const TrialStore store = openExistingWorkspace(o.workspace);
  IdentificationResult result;
  try {
    result = identifyTrials(store, req);
  } catch (const IdentificationError& e) {
    std::signal(SIGINT, previous);
    err << "rrf-trial identify: " << e.what() << "\n";
    return 1;
  }
  std::signal(SIGINT, previous);
  out << identificationReportText(result);
  if (result.cancelled) {
    err << "rrf-trial identify: cancelled" << (o.out ? "; " + *o.out + " not written" : std::string()) << "\n";
    return 130;
  }
  if (o.out) {
    std::ofstream f(*o.out, std::ios::binary | std::ios::trunc);
    f << identifiedTwinJson(result);
    f.close();
    if (!f) {
      err << "rrf-trial identify: cannot write " << *o.out << "\n";
      return 1;
    }
    out << "wrote " << *o.out << " (run it with --twin " << *o.out << ")\n";
  }
  return 0;
}

}  // namespace rrf::cli
