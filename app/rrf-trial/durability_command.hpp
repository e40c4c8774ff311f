#pragma once
// rrf-trial durability, durability-list, durability-report: a footwear durability run on the engine
// (docs/footwear.md). A run is started from a protocol file and the usual trial options, and goes on
// segment by segment (one trial each) until its planned pauses, its end, a stop (Ctrl-C: at the end of
// the cycle in progress) or a trip; `durability --resume RUN` continues it from its last stored cycle,
// also after a crash or a power cut.
#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "engine_trial.hpp"

namespace rrf::cli {

struct DurabilityOptions {
  std::optional<std::string> protocol;             // a new run
  std::optional<std::int64_t> resume;              // continue this run
  std::vector<std::int64_t> runs;                  // durability-report (one or more)
  bool through_pauses = false;                     // planned pauses are noted, not waited for (unattended runs)
  std::optional<std::uint64_t> stop_after_cycles;  // stop as an operator would after this many cycles (this invocation)
  std::optional<std::string> csv, html;            // durability-report
  bool quiet = false;
};

// What the trial options make of a command line: the engine trial of one segment, before the run
// sets its length, seed and twin wear state. Supplied by trial_cli.cpp (it owns the option planning).
using SegmentSpecFor = std::function<EngineTrialSpec(const std::vector<std::string>& trial_args)>;

// args without the options named: with_value ones with their value (also as --opt=value), flags alone.
std::vector<std::string> withoutOptions(const std::vector<std::string>& args,
                                        const std::vector<std::string>& with_value,
                                        const std::vector<std::string>& flags = {});

// `durability`: args are the subcommand's own arguments (what the run stores to resume the same way).
int durabilityCommand(const DurabilityOptions& o, const std::string& workspace, const std::vector<std::string>& args,
                      const SegmentSpecFor& spec_for, std::ostream& out, std::ostream& err);
int durabilityListCommand(const std::string& workspace, std::ostream& out);
int durabilityReportCommand(const DurabilityOptions& o, const std::string& workspace, std::ostream& out);

}  // namespace rrf::cli
