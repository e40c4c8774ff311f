#pragma once
// The scheduling knobs rrf-bench-loop --gui-load can turn to test what keeps the engine on time beside
// the GUI: CPU affinity and nice of the engine's and the GUI's threads, and the engine thread's EEVDF
// slice. For measurements only; the engine's own set-up is tryEnableRealtime (engine/cycle_clock.hpp).
#include <sys/types.h>
#include <optional>
#include <string>

namespace rrf::bench {

struct ThreadKnobs {
  std::optional<int> engine_cpu;  // pin the engine's thread to this CPU
  std::optional<int> gui_cpu;     // pin the GUI thread to this CPU
  std::optional<int> engine_nice;
  std::optional<int> gui_nice;
  std::optional<int> engine_slice_us;  // sched_setattr(SCHED_OTHER, sched_runtime) of the engine thread
  bool any() const noexcept { return engine_cpu || gui_cpu || engine_nice || gui_nice || engine_slice_us; }
};

// The engine's control thread among this process's threads: the one (not the caller) that has
// switched context voluntarily most often (it sleeps once per cycle). -1 when there is none.
pid_t findEngineThread();

// Applies the knobs (engine ones to engine_tid, GUI ones to the calling thread). Returns what was done
// and what failed, in words; empty when nothing was asked.
std::string applyKnobs(const ThreadKnobs& k, pid_t engine_tid);

}  // namespace rrf::bench
