#pragma once
// The workbench window over the digital twin on a simulated clock (stepped by the test), recording into
// a workspace in a temporary folder, and a sink that keeps a copy of every sample the hub delivers.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QListWidget>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>
#include <cstring>
#include <vector>

#include "engine/sample_hub.hpp"
#include "panels/control_panel.hpp"
#include "panels/status_panel.hpp"
#include "trials/trial_info_panel.hpp"
#include "trials/trials_view.hpp"
#include "window/main_window.hpp"

namespace rrf::gui::test {

// Every sample and event the hub hands its sinks, as they came.
struct CopySink final : SampleSink {
  void onSamples(const EngineSample* s, std::size_t n) override { samples.insert(samples.end(), s, s + n); }
  void onEvents(const EngineEvent* e, std::size_t n) override { events.insert(events.end(), e, e + n); }
  std::vector<EngineSample> samples;
  std::vector<EngineEvent> events;
};

// The samples of one trial as the engine produced them: from the first running sample to the one in
// which the engine left Running/Stopping (the last with a trial time), found in what the hub delivered
// from `from` on.
inline std::vector<EngineSample> trialSamplesOf(const std::vector<EngineSample>& all, std::size_t from = 0) {
  std::size_t i = from;
  while (i < all.size() && all[i].state != EngineState::Running) ++i;
  std::size_t end = i;
  while (end < all.size() && (all[end].state == EngineState::Running || all[end].state == EngineState::Stopping)) ++end;
  if (end < all.size()) ++end;
  return {all.begin() + static_cast<std::ptrdiff_t>(i), all.begin() + static_cast<std::ptrdiff_t>(end)};
}

inline bool sameBytes(const EngineSample& a, const EngineSample& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct TrialsBench {
  explicit TrialsBench(const TrialStoreOptions& store_options = {}, const QString& workspace_file = {})
      : session(options()),
        workspace_path(workspace_file.isEmpty() ? dir.filePath(QStringLiteral("workspace.rrfw")) : workspace_file),
        window(session, QStringLiteral(RRF_RESOURCES_DIR), workspace_path, store_options) {
    window.resize(1400, 900);
    window.show();
    session.hub().addSink(&copy);
  }
  ~TrialsBench() { session.hub().removeSink(&copy); }
  static SessionOptions options() {
    SessionOptions o;
    o.realtime_thread = false;
    return o;
  }
  // Runs the engine for `cycles`, a frame after every `chunk` (the recorder's writer keeps up).
  void run(int cycles, int chunk = 500) {
    for (int done = 0; done < cycles; done += chunk) {
      session.engine().runCycles(static_cast<std::uint64_t>(chunk));
      window.frame();
      window.recording().waitForRoom();
    }
  }
  void setLaw(PositionLaw law) {
    QComboBox* box = window.controlPanel()->lawBox();
    const int i = box->findData(static_cast<int>(law));
    box->setCurrentIndex(i);
    Q_EMIT box->activated(i);  // as a user choosing it
    run(50, 50);
  }
  void setInfo(const QString& op, const QString& shoe, const QStringList& tags, const QString& notes = {}) {
    window.trialInfoPanel()->setInfo(TrialInfo{op, shoe, tags, notes});
  }
  // Arm, start, run for seconds, stop, run until the engine is idle and the trial is written.
  void runTrial(double seconds) {
    QTest::mouseClick(window.controlPanel()->armButton(), Qt::LeftButton);
    run(50, 50);
    ASSERT_EQ(session.engine().status().state, EngineState::Armed)
        << window.controlPanel()->lastError().toStdString()
        << (session.engine().status().last_trip ? describeTrip(*session.engine().status().last_trip).toStdString()
                                                : std::string());
    QTest::mouseClick(window.controlPanel()->startButton(), Qt::LeftButton);
    run(static_cast<int>(seconds * 1000.0));
    if (session.engine().status().state == EngineState::Running)
      QTest::mouseClick(window.controlPanel()->stopButton(), Qt::LeftButton);
    for (int i = 0; i < 40 && (session.engine().status().state != EngineState::Idle || window.recording().recording());
         ++i)
      run(250, 250);
    run(50, 50);
  }
  std::shared_ptr<TrialStore> store() { return window.workspace().store(); }

  QTemporaryDir dir;
  WorkbenchSession session;
  QString workspace_path;
  MainWindow window;
  CopySink copy;
};

}  // namespace rrf::gui::test
