// The Status panel says missed deadlines in words: how many in the last ten seconds, and whether this
// rig trips on them; nothing when there were none.
#include <gtest/gtest.h>

#include "panel_test_support.hpp"
#include "panels/status_panel.hpp"
#include "support/late_clock.hpp"

namespace rrf::gui {
namespace {

TEST(StatusPanel, NoOverrunsNoWarning) {
  auto engine = test::makeTwinEngine();
  StatusPanel panel(*engine);
  test::startTrial(*engine);
  engine->runCycles(2000);
  panel.refresh();
  EXPECT_EQ(panel.recentOverruns(), 0u);
  EXPECT_TRUE(panel.overrunWarning().isEmpty());
}

TEST(StatusPanel, OverrunsOnALockstepRigAreSaidWithWhatToDo) {
  // Every wake-up 1.5 ms late at 1 kHz from the 100th cycle on: the twin steps with the cycle, so the
  // engine counts them and goes on.
  auto engine = std::move(
      rrf::test::makeTwinEngine(test::sineAnkleConfig(), 1, std::make_unique<rrf::test::LateClock>(100, 1'500'000))
          .engine);
  StatusPanel panel(*engine);
  test::startTrial(*engine);
  engine->runCycles(2000);
  panel.refresh();
  ASSERT_EQ(engine->status().state, EngineState::Running);
  EXPECT_GT(panel.recentOverruns(), 1000u);
  const QString w = panel.overrunWarning();
  EXPECT_TRUE(w.contains(QStringLiteral("missed control deadlines"))) << w.toStdString();
  EXPECT_TRUE(w.contains(QStringLiteral("the trial goes on"))) << w.toStdString();
  EXPECT_TRUE(w.contains(QStringLiteral("docs/engine.md"))) << w.toStdString();
}

}  // namespace
}  // namespace rrf::gui
