#pragma once
// The workbench window over the digital twin for offscreen tests. The engine runs on a simulated clock
// stepped by the test (engine.runCycles), so each test is deterministic; window.frame() is what the
// 30 Hz timer does.
#include <gtest/gtest.h>

#include <QPushButton>
#include <QTest>

#include "panels/control_panel.hpp"
#include "window/main_window.hpp"

namespace rrf::gui {

struct Bench {
  // Engine cycles in one GUI frame (the frame timer's 30 ms at the session's rate).
  int cyclesPerFrame() { return static_cast<int>(0.030 / session.engine().periodS() + 0.5); }
  Bench() : session(options()), window(session, QStringLiteral(RRF_RESOURCES_DIR)) {
    window.resize(1400, 900);
    window.show();
  }
  static SessionOptions options() {
    SessionOptions o;
    o.realtime_thread = false;
    return o;
  }
  // Runs the engine for `cycles` and lets the window draw a frame after every 33 of them.
  void run(int cycles) {
    for (int done = 0; done < cycles; done += 33) {
      session.engine().runCycles(33);
      window.frame();
    }
  }
  void startTrial() {
    QTest::mouseClick(window.controlPanel()->armButton(), Qt::LeftButton);
    run(33);
    ASSERT_EQ(session.engine().status().state, EngineState::Armed) << window.controlPanel()->lastError().toStdString();
    QTest::mouseClick(window.controlPanel()->startButton(), Qt::LeftButton);
    run(33);
    ASSERT_EQ(session.engine().status().state, EngineState::Running);
  }
  WorkbenchSession session;
  MainWindow window;
};

}  // namespace rrf::gui
