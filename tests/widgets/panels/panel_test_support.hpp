#pragma once
// An engine over the digital twin for the panel tests, as tests/core/support/engine_fixture.hpp builds
// one (TwinRigIo + SimulatedClock, stepped by the test with runCycles), and a temporary folder for
// files the tests write.
#include <gtest/gtest.h>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "engine/engine.hpp"
#include "engine/twin_rig_io.hpp"
#include "reference/sine_reference.hpp"

namespace rrf::gui::test {

// The paper's sine on the ankle, PID (Table 2, the engine's default gains); the MTP axis off.
inline EngineConfig sineAnkleConfig() {
  EngineConfig c;
  c.axes[0].enabled = true;
  c.axes[0].reference = std::make_shared<SineReference>(paperSine());
  c.lock_memory = false;
  return c;
}

inline std::unique_ptr<Engine> makeTwinEngine(const EngineConfig& c = sineAnkleConfig(), std::uint64_t seed = 1) {
  auto io = std::make_unique<TwinRigIo>(RigTwinParams{}, seed, 1.0 / c.rate_hz);
  return std::make_unique<Engine>(c, std::move(io), std::make_unique<SimulatedClock>());
}

inline std::vector<EngineEvent> drainEvents(Engine& e) {
  std::vector<EngineEvent> out;
  EngineEvent ev;
  while (e.events().tryPop(ev)) out.push_back(ev);
  return out;
}

inline bool hasParamsApplied(const std::vector<EngineEvent>& events, ParamKind kind, Joint j) {
  for (const EngineEvent& e : events)
    if (e.kind == EventKind::ParamsApplied && e.a == static_cast<std::uint32_t>(kind) && e.joint == j) return true;
  return false;
}

// Arms and starts the engine (each command applied at the next cycle boundary).
inline void startTrial(Engine& e) {
  ASSERT_FALSE(e.arm().has_value());
  e.runCycles(1);
  ASSERT_FALSE(e.start().has_value());
  e.runCycles(1);
  ASSERT_EQ(e.status().state, EngineState::Running);
}

// A temporary folder removed with the test.
struct TempDir {
  QTemporaryDir dir;
  QString path(const char* name) const { return dir.filePath(QString::fromUtf8(name)); }
  QString write(const char* name, const std::string& text) const {
    const QString p = path(name);
    std::ofstream(p.toStdString(), std::ios::binary) << text;
    return p;
  }
};

}  // namespace rrf::gui::test
