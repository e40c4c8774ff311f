// A session as an operator runs it: keys for Arm, Start and Stop; quitting during a trial asks first and
// then stops the trial properly; the Rig menu shows the rig the window runs on, never one refused;
// File > New workspace makes a new file only.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QMessageBox>
#include <QPushButton>
#include <QTemporaryDir>
#include <QTest>

#include "trial/store/trial_outcome.hpp"
#include "trials/trial_recording.hpp"
#include "window/window_test_support.hpp"

namespace rrf::gui {
namespace {

QAction* action(MainWindow& w, const char* name) { return w.findChild<QAction*>(QString::fromUtf8(name)); }

TEST(OperatorSession, FunctionKeysArmStartAndStopAndTheTooltipsSaySo) {
  Bench b;
  QApplication::setActiveWindow(&b.window);
  ASSERT_TRUE(QTest::qWaitForWindowActive(&b.window));
  ControlPanel* c = b.window.controlPanel();
  EXPECT_TRUE(c->armButton()->toolTip().contains(QStringLiteral("F5")));
  EXPECT_TRUE(c->startButton()->toolTip().contains(QStringLiteral("F6")));
  EXPECT_TRUE(c->stopButton()->toolTip().contains(QStringLiteral("F7")));
  QTest::keyClick(&b.window, Qt::Key_F6);  // Start before Arm: the button is disabled, the key does nothing
  b.run(33);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  QTest::keyClick(&b.window, Qt::Key_F5);
  b.run(33);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Armed) << c->lastError().toStdString();
  QTest::keyClick(&b.window, Qt::Key_F6);
  b.run(33);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
  b.run(300);
  QTest::keyClick(&b.window, Qt::Key_F7);
  b.run(3000);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  EXPECT_FALSE(b.session.engine().status().last_trip.has_value());
}

// Starts a trial, runs it a little and closes the window: the close is refused and the question shown.
QMessageBox* quitDuringATrial(Bench& b) {
  b.startTrial();
  b.run(300);
  EXPECT_FALSE(b.window.close());
  return b.window.findChild<QMessageBox*>(QStringLiteral("quit-during-trial"));
}

TEST(OperatorSession, QuittingDuringATrialAsksAndKeepsRunningWhenTheOperatorSaysSo) {
  Bench b;
  QMessageBox* box = quitDuringATrial(b);
  ASSERT_NE(box, nullptr);
  EXPECT_TRUE(box->isVisible());
  EXPECT_FALSE(box->isModal() && box->windowModality() == Qt::ApplicationModal);
  box->reject();  // "Keep running"
  b.run(300);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
  EXPECT_TRUE(b.window.isVisible());
}

TEST(OperatorSession, QuitConfirmedStopsTheTrialProperlyAndThenCloses) {
  Bench b;
  QMessageBox* box = quitDuringATrial(b);
  ASSERT_NE(box, nullptr);
  auto* confirm = box->findChild<QPushButton*>(QStringLiteral("quit-confirm"));
  ASSERT_NE(confirm, nullptr);
  confirm->click();
  // The engine ramps down (a normal stop, no trip), the recorder writes the trial, then the window closes.
  for (int i = 0; i < 400 && b.window.isVisible(); ++i) {
    b.run(33);
    QTest::qWait(1);
  }
  EXPECT_FALSE(b.window.isVisible());
  ASSERT_TRUE(b.window.recording().lastEnd().has_value());
  EXPECT_EQ(b.window.recording().lastEnd()->outcome, TrialOutcome::Quit);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  EXPECT_FALSE(b.session.engine().status().last_trip.has_value());
  EXPECT_FALSE(b.window.recording().recording());
}

TEST(OperatorSession, ATrialThatReachesItsPlannedLengthStopsAndIsRecordedCompleted) {
  Bench b;
  b.window.controlPanel()->setLengthS(2.0);
  b.startTrial();
  b.run(1500);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
  EXPECT_NEAR(b.window.controlPanel()->trialTimeS(), 1.5, 0.1);
  b.run(2500);  // past 2 s, and the controlled stop after it
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  EXPECT_FALSE(b.session.engine().status().last_trip.has_value());
  ASSERT_TRUE(b.window.recording().lastEnd().has_value());
  EXPECT_EQ(b.window.recording().lastEnd()->outcome, TrialOutcome::Completed);
  // A trial the operator stops before its length is recorded as stopped.
  b.startTrial();
  b.run(500);
  b.window.controlPanel()->stopButton()->click();
  b.run(2500);
  ASSERT_TRUE(b.window.recording().lastEnd().has_value());
  EXPECT_EQ(b.window.recording().lastEnd()->outcome, TrialOutcome::Stopped);
}

TEST(OperatorSession, ATripWhileArmedIsSaidInOperateWithWhatToDo) {
  Bench b;
  b.window.controlPanel()->armButton()->click();
  b.run(66);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Armed);
  b.session.engine().eStop();
  b.run(66);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Faulted);
  const QString said = b.window.controlPanel()->lastError();
  EXPECT_TRUE(said.contains(QStringLiteral("E-stop"))) << said.toStdString();
  EXPECT_TRUE(said.contains(QStringLiteral("Reset"))) << said.toStdString();
  EXPECT_FALSE(b.window.controlPanel()->startButton()->isEnabled());
}

TEST(OperatorSession, TheRigMenuNeverShowsARefusedRig) {
  Bench b;
  b.startTrial();
  QAction* twin = action(b.window, "action-rig-twin");
  QAction* virt = action(b.window, "action-rig-virtual-can");
  ASSERT_NE(twin, nullptr);
  ASSERT_NE(virt, nullptr);
  ASSERT_TRUE(twin->isChecked());  // the test session runs on the in-process twin
  virt->trigger();                 // refused: a trial is running
  EXPECT_TRUE(twin->isChecked());
  EXPECT_FALSE(virt->isChecked());
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
}

TEST(OperatorSession, ATrialRecordNamesTheCanRigItRanOn) {
  Bench twin;
  EXPECT_TRUE(twin.window.trialContext().drive_identity.empty());  // told by its stored twin parameters
  SessionOptions o;
  o.realtime_thread = false;
  o.rig = hw::RigKind::VirtualCan;
  WorkbenchSession session(o);
  MainWindow window(session, QStringLiteral(RRF_RESOURCES_DIR));
  const TrialContext c = window.trialContext();
  EXPECT_NE(c.drive_identity.find("virtual CAN"), std::string::npos) << c.drive_identity;
  EXPECT_TRUE(c.twin.has_value());  // the simulated drives' twin is stored too
}

TEST(OperatorSession, NewWorkspaceMakesANewFileAndRefusesAnExistingOne) {
  Bench b;
  QTemporaryDir dir;
  const QString fresh = dir.filePath(QStringLiteral("session-2.rrfw"));
  EXPECT_EQ(b.window.newWorkspace(fresh), std::nullopt);
  EXPECT_EQ(b.window.workspace().path(), fresh);
  const auto again = b.window.newWorkspace(fresh);
  ASSERT_TRUE(again.has_value());
  EXPECT_TRUE(again->contains(QStringLiteral("already exists")));
  EXPECT_EQ(b.window.workspace().path(), fresh);
}

}  // namespace
}  // namespace rrf::gui
