#include "trial/trial_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rrf {

TrialSequenceResult runTrialSequence(Engine& engine, std::uint64_t running_cycles, const TrialSequenceHooks& hooks,
                                     double enable_timeout_s) {
  const auto pump = [&] {
    if (hooks.pump) hooks.pump();
  };
  const double rate_hz = 1.0 / engine.periodS();
  TrialSequenceResult out;

  // Bring-up first where nobody did: the rig's configure() and activate() (a CAN rig's drives up).
  if (engine.io().lifecycleState() != RigLifecycle::Active)
    if (auto why = engine.bringUpRig()) throw std::runtime_error(*why);
  if (auto why = engine.arm()) throw std::runtime_error(*why);
  hooks.advance(1);
  if (hooks.realtime)  // the arm is applied at a cycle boundary of the engine's own thread
    for (int i = 0; i < 100 && engine.status().state != EngineState::Armed; ++i) hooks.advance(1);
  // Armed: the drives enable and confirm their mode (on a CAN rig an SDO read, up to the SDO timeout of
  // a slow drive). The trial starts once they take torque, so its t = 0 is with the torque on. The twin
  // takes torque at once: its trials start one cycle after the arm.
  const auto enable_limit = static_cast<std::uint64_t>(std::ceil(enable_timeout_s * rate_hz));
  for (std::uint64_t i = 0; i < enable_limit && !engine.io().torqueApplied(); i += 10) {
    hooks.advance(10);
    pump();
    if (engine.status().state != EngineState::Armed) break;  // tripped while enabling
  }
  // A trip while armed (the supervisor watches from arming on) ends the trial before it starts.
  const bool still_armed = engine.status().state == EngineState::Armed;
  if (still_armed)
    if (auto why = engine.start()) throw std::runtime_error(*why);
  // The start is applied in the next cycle: that one is the trial's first (t = 0).
  for (std::uint64_t done = 0; still_armed && done < running_cycles;) {
    const std::uint64_t k = std::min(kTrialChunkCycles, running_cycles - done);
    hooks.advance(k);
    done += k;
    out.running_cycles = done;
    out.started = true;
    pump();
    if (hooks.should_stop && hooks.should_stop()) break;
    if (engine.status().state != EngineState::Running) break;  // tripped
  }
  if (engine.status().state == EngineState::Running) {
    (void)engine.stop();
    hooks.advance(1);  // the stop is applied at the next cycle boundary
  }
  // Stopping -> idle (or faulted after a trip) within the supervisor's stop timeout.
  const auto settle =
      static_cast<std::uint64_t>(std::ceil((engine.acceptedConfig().supervisor.stop_timeout_s + 0.5) * rate_hz));
  for (std::uint64_t i = 0; i < settle && engine.status().state == EngineState::Stopping; i += 100) hooks.advance(100);
  pump();
  out.trip = engine.status().last_trip;
  return out;
}

}  // namespace rrf
