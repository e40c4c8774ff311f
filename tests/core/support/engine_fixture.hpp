#pragma once
// Builds engines on the digital twin for the engine tests, and drains what they publish.
#include <memory>
#include <stdexcept>
#include <vector>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "engine/engine.hpp"
#include "engine/twin_rig_io.hpp"
#include "reference/sine_reference.hpp"

namespace rrf::test {

inline EngineConfig sineAnkleConfig(PositionLaw law = PositionLaw::Pid) {
  EngineConfig c;
  c.axes[0].enabled = true;
  c.axes[0].law = law;
  c.axes[0].reference = std::make_shared<SineReference>(paperSine());
  c.lock_memory = false;  // tests must not lock the sanitizers' shadow memory
  return c;
}

struct TwinEngine {
  TwinRigIo* twin = nullptr;  // owned by the engine
  std::unique_ptr<Engine> engine;
};

inline TwinEngine makeTwinEngine(const EngineConfig& c, std::uint64_t seed = 1,
                                 std::unique_ptr<CycleClock> clock = std::make_unique<SimulatedClock>(),
                                 const RigTwinParams& twin = RigTwinParams{}) {
  auto io = std::make_unique<TwinRigIo>(twin, seed, 1.0 / c.rate_hz);
  TwinEngine t;
  t.twin = io.get();
  t.engine = std::make_unique<Engine>(c, std::move(io), std::move(clock));
  if (auto why = t.engine->bringUpRig()) throw std::runtime_error("test twin did not come up: " + *why);
  return t;
}

inline std::vector<EngineSample> drainSamples(Engine& e) {
  std::vector<EngineSample> out;
  EngineSample s;
  while (e.samples().tryPop(s)) out.push_back(s);
  return out;
}

inline std::vector<EngineEvent> drainEvents(Engine& e) {
  std::vector<EngineEvent> out;
  EngineEvent ev;
  while (e.events().tryPop(ev)) out.push_back(ev);
  return out;
}

// The twin without encoder vibration: switching tests look at the laws, not at the noise they amplify.
inline RigTwinParams quietTwin() {
  RigTwinParams p;
  for (Joint j : kAllJoints) p.axis(j).encoder.joint_noise_rad = p.axis(j).encoder.proximal_noise_rad = 0.0;
  return p;
}

// Arms and starts on the next cycle boundary (both changes are applied in the same cycle).
// Arms, then starts as soon as the rig takes torque (at once on the twin; a CAN rig's drives enable
// and confirm their mode first, a few cycles).
inline void armAndStart(Engine& e) {
  ASSERT_FALSE(e.arm().has_value());
  e.runCycles(1);
  for (int k = 0; k < 2000; ++k) {
    const auto refused = e.start();
    if (!refused) return;
    ASSERT_NE(refused->find("do not take torque yet"), std::string::npos) << *refused;
    e.runCycles(1);
  }
  FAIL() << "the rig did not take torque within 2000 cycles of arming";
}

}  // namespace rrf::test
