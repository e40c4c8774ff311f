#pragma once
// The one way a trial runs on the engine, whoever starts it (rrf-trial, the calibration tests, the
// benchmarks): bring the rig up unless it is active (Engine::bringUpRig) -> arm -> wait until the rig applies torque ->
// start -> the planned running time -> stop -> settle to idle (or faulted after a trip). The operator's buttons in the
// workbench send the same commands at the same cycle boundaries (Arm, then Start once the rig takes torque).
//
// The sequence knows nothing of the rig or the clock: the caller says how the engine advances (a
// simulated clock runs the cycles in the caller's thread; a real-time engine is waited for) and what to
// do between chunks of cycles (pump the sample hub, keep a recorder's writer ahead).
#include <cstdint>
#include <functional>
#include <optional>

#include "engine/engine.hpp"

namespace rrf {

struct TrialSequenceHooks {
  // Advances the engine by n cycles: engine.runCycles(n) on a simulated clock, or waits n periods.
  std::function<void(std::uint64_t)> advance;
  // Called after every chunk of cycles (pump the hub). May be empty.
  std::function<void()> pump;
  // Asked after every chunk of running cycles: true stops the trial early (e.g. the recorder failed).
  std::function<bool()> should_stop;
  // A real-time engine applies commands on its own thread: wait for the state to follow.
  bool realtime = false;
};

struct TrialSequenceResult {
  bool started = false;              // the engine reached Running
  std::uint64_t running_cycles = 0;  // cycles advanced while running (the planned count unless stopped)
  std::optional<TripRecord> trip;    // the supervisor stopped the trial (or tripped while armed)
};

// Cycles per chunk between pumps: small enough for the hub's queue (16 s at 1 kHz), large enough to
// keep the per-chunk cost out of the figures.
inline constexpr std::uint64_t kTrialChunkCycles = 1000;

// Runs one trial of running_cycles cycles. Throws std::runtime_error with the engine's reason when it
// refuses to arm or start (the rig is not ready). Non-real-time (the caller's thread).
TrialSequenceResult runTrialSequence(Engine& engine, std::uint64_t running_cycles, const TrialSequenceHooks& hooks,
                                     double enable_timeout_s = 2.0);

}  // namespace rrf
