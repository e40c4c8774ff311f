#pragma once
// An engine over the digital twin for the panel tests (tests/core/support/engine_fixture.hpp:
// TwinRigIo + SimulatedClock, stepped by the test with runCycles), and a temporary folder for files the
// tests write.
#include <gtest/gtest.h>

#include <QDir>
#include <QFile>
#include <QTemporaryDir>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "support/engine_fixture.hpp"

namespace rrf::gui::test {

using rrf::test::drainEvents;
using rrf::test::sineAnkleConfig;

inline std::unique_ptr<Engine> makeTwinEngine(const EngineConfig& c = sineAnkleConfig(), std::uint64_t seed = 1) {
  return std::move(rrf::test::makeTwinEngine(c, seed).engine);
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
