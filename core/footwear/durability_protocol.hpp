#pragma once
// A durability protocol: what a long footwear run does over time. The file (JSON, docs/footwear.md
// "Protocol files") is read by rrf-trial and the workbench alike. It names the gait profile (or leaves
// it to the operator's setup), how long the run lasts (cycles or time), the planned pauses with their
// prompts, which cycles keep their raw samples, the trend rules and the maintenance limits.
//
// The setup that drives the joints (gains, the controller, the rig) comes from where the run is
// started: rrf-trial's options or the workbench's panels. The run's record keeps both.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "footwear/cycle_trends.hpp"

namespace rrf {

class DurabilityProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct PlannedPause {
  std::uint64_t every_cycles = 0;  // > 0: after every this many cycles; 0: once, at at_cycle
  std::uint64_t at_cycle = 0;      // the run pauses when this many cycles are done
  std::string prompt;              // what the operator is asked to do ("check the upper for cracks")
};

// Which cycles keep their raw samples (every sample of both joints). Per-cycle figures are always kept.
struct RawRetention {
  bool full = false;                 // every cycle
  std::uint64_t first_cycles = 10;   // the first N cycles of the run
  std::uint64_t every_cycles = 500;  // every Kth cycle (0: none)
  std::uint64_t last_cycles = 10;    // the last N cycles before the run ends or stops (held in memory)
  bool flagged = true;               // any cycle that raised a flag (a detection, a warning, an outlier)
};

// When the rig's transmission needs maintenance: the watched figure's rise over its own baseline.
struct MaintenanceLimits {
  double command_effort_rise = 0.25;  // contact/swing command RMS up this fraction
  double tracking_error_rise = 0.50;  // swing angle RMSE up this fraction
  double friction_rise = 0.25;        // re-identified kappa_eta or nu_c up this fraction over the first fit
};

struct DurabilityProtocol {
  static constexpr int kFormatVersion = 1;
  std::string name;
  // The profile (optional: else the setup's). Paths relative to the protocol file's folder.
  std::string profile_file, profile_map, mtp_profile_file, mtp_profile_map;
  std::optional<double> stride_s;
  std::optional<double> contact_torque_Nm;
  std::string controller;  // "pid" | "adaptive" | "" (the setup's)
  // How long: cycles (counted after the ramp-in) or run time; one of the two.
  std::uint64_t cycles = 0;
  double duration_s = 0.0;
  std::uint64_t ramp_in_cycles = 2;  // cycles run before counting starts in each segment (not measured)
  std::vector<PlannedPause> pauses;
  RawRetention raw;
  std::vector<TrendRule> trends;  // default: kDefaultTrendRules
  MaintenanceLimits maintenance;
  std::uint64_t maintenance_baseline_cycles = 100;
  // The CCM health check (docs/footwear.md "CCM health"): before the first cycle and every this many
  // cycles, a chirp of reidentify_excitation_s per joint, unloaded, and a fit of the CCM's friction to
  // it with at most reidentify_max_iterations iterations. 0: no check.
  std::uint64_t reidentify_every_cycles = 0;
  double reidentify_excitation_s = 20.0;
  int reidentify_max_iterations = 20;

  // The cycles the run lasts given the stride (duration_s / stride when the protocol gives a time).
  std::uint64_t plannedCycles(double stride_s) const;
  // The next planned pause strictly after `done` cycles and before `end`, with its prompt; nothing if none.
  std::optional<std::pair<std::uint64_t, std::string>> nextPause(std::uint64_t done, std::uint64_t end) const;
  // The cycle the segment starting after `done` cycles must end at: the next pause, the next CCM check
  // or the end.
  std::uint64_t segmentEnd(std::uint64_t done, std::uint64_t end, bool with_pauses) const;
  // Keep the raw samples of cycle k (besides the last ones and the flagged ones)?
  bool keepsRaw(std::uint64_t cycle) const noexcept;
};

// The trend rules a protocol gets when it names none: the shoe's stiffness and energy loss at both joints.
std::vector<TrendRule> defaultTrendRules();

// Parses a protocol (throws DurabilityProtocolError naming the key and what is wrong, and `where`, the
// file name, in front). Relative profile paths are resolved against base_dir.
DurabilityProtocol parseDurabilityProtocol(const std::string& json_text, const std::string& where,
                                           const std::filesystem::path& base_dir = {});
DurabilityProtocol loadDurabilityProtocol(const std::filesystem::path& file);

// What the cycles [from, to) of a run will take on disk, before they run (docs/footwear.md "Storage"):
// the raw cycles the protocol keeps (first + planned/K + last, plus 3 % of the cycles for flagged ones)
// x samples per cycle x 328 bytes, one segment's ramp-in, plus 400 bytes of figures per cycle.
// rrf-trial durability and the workbench both show it and refuse a run that does not fit.
struct DurabilityDiskEstimate {
  std::uint64_t raw_cycles = 0;
  double bytes = 0.0;
};
DurabilityDiskEstimate durabilityDiskEstimate(const DurabilityProtocol& p, std::uint64_t from, std::uint64_t to,
                                              double stride_s, double rate_hz);
std::string durabilityProtocolJson(const DurabilityProtocol& p);  // what parse reads back (paths as given)

}  // namespace rrf
