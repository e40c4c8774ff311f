// How a trial run from the workbench ended is recorded with it and shown in the Trials table: stopped by
// the operator, E-stop, trip (with the workbench's own description), quit (the window stops the trial
// when it is closed), incomplete (a trial left open by a process that died).
#include <gtest/gtest.h>

#include "trials/trial_list_model.hpp"
#include "trials_test_support.hpp"

namespace rrf::gui {
namespace {

using test::TrialsBench;

void armAndStart(TrialsBench& b) {
  QTest::mouseClick(b.window.controlPanel()->armButton(), Qt::LeftButton);
  b.run(50, 50);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Armed);
  QTest::mouseClick(b.window.controlPanel()->startButton(), Qt::LeftButton);
  b.run(1500);
  ASSERT_TRUE(b.window.recording().recording());
}

// Runs until the trial is written (the engine left the trial and the recorder finished).
void settle(TrialsBench& b) {
  for (int i = 0; i < 40 && b.window.recording().recording(); ++i) b.run(250, 250);
  b.run(50, 50);
  ASSERT_FALSE(b.window.recording().recording());
}

QString outcomeShown(TrialsBench& b, int row) {
  b.window.trialsView()->reload();
  const auto* m = b.window.trialsView()->listModel();
  return m->data(m->index(row, TrialListModel::Outcome)).toString();
}

TEST(TrialOutcomeUi, AnOperatorsStopIsRecordedAsStopped) {
  TrialsBench b;
  b.runTrial(2.0);  // Stop clicked
  const auto t = b.store()->listTrials().at(0);
  EXPECT_EQ(t.end.outcome, TrialOutcome::Stopped);
  EXPECT_EQ(outcomeShown(b, 0), QStringLiteral("stopped"));
  ASSERT_TRUE(b.window.recording().lastEnd().has_value());
  EXPECT_EQ(b.window.recording().lastEnd()->outcome, TrialOutcome::Stopped);
  const auto* m = b.window.trialsView()->listModel();
  EXPECT_EQ(m->headerData(TrialListModel::Outcome, Qt::Horizontal).toString(), QStringLiteral("Outcome"));
  EXPECT_EQ(m->data(m->index(0, TrialListModel::Outcome), Qt::ToolTipRole).toString(),
            QStringLiteral("stopped by the operator"));
}

TEST(TrialOutcomeUi, TheEStopButtonIsRecordedAsAnEStop) {
  TrialsBench b;
  armAndStart(b);
  QTest::mouseClick(b.window.eStopButton(), Qt::LeftButton);
  settle(b);
  const auto t = b.store()->listTrials().at(0);
  EXPECT_EQ(t.end.outcome, TrialOutcome::EStop);
  EXPECT_EQ(t.end.trip_cause, TripCause::EStop);
  EXPECT_EQ(outcomeShown(b, 0), QStringLiteral("e-stop"));
}

TEST(TrialOutcomeUi, ATripIsRecordedWithTheWorkbenchsDescription) {
  TrialsBench b;
  armAndStart(b);
  AxisSafetyLimits l = b.session.engine().acceptedConfig().axes[jointIndex(Joint::Ankle)].limits;
  l.max_angle_rad = 0.05;  // well inside the sine's 25 deg: the supervisor trips
  ASSERT_FALSE(b.session.engine().setLimits(Joint::Ankle, l));
  settle(b);
  ASSERT_EQ(b.session.engine().status().state, EngineState::Faulted);
  const TripRecord trip = *b.session.engine().status().last_trip;
  const auto t = b.store()->listTrials().at(0);
  EXPECT_EQ(t.end.outcome, TrialOutcome::Trip);
  EXPECT_EQ(t.end.trip_cause, trip.cause);
  EXPECT_EQ(t.end.reason, describeTrip(trip).toStdString());
  EXPECT_NE(t.end.reason.find("deg"), std::string::npos) << t.end.reason;  // the operator's units
  EXPECT_EQ(outcomeShown(b, 0), QStringLiteral("trip: ") + QString::fromUtf8(tripName(trip.cause)));
  const auto* m = b.window.trialsView()->listModel();
  EXPECT_TRUE(m->data(m->index(0, TrialListModel::Outcome), Qt::ToolTipRole)
                  .toString()
                  .contains(QString::fromStdString(t.end.reason)));
}

TEST(TrialOutcomeUi, StopForQuitStopsTheEngineAndRecordsQuit) {
  TrialsBench b;
  armAndStart(b);
  const std::uint64_t before = b.session.engine().status().cycle;
  b.window.recording().stopForQuit();
  EXPECT_FALSE(b.window.recording().recording());
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);  // a controlled stop, to standstill
  EXPECT_GT(b.session.engine().status().cycle, before);             // it ran the stop's cycles itself
  const auto t = b.store()->listTrials().at(0);
  EXPECT_EQ(t.status, TrialStatus::Complete);
  EXPECT_EQ(t.end.outcome, TrialOutcome::Quit);
  EXPECT_EQ(outcomeShown(b, 0), QStringLiteral("quit"));
  // Every sample up to the engine's rest is in the record.
  const auto stored = b.store()->loadSamples(t.id);
  ASSERT_FALSE(stored.empty());
  EXPECT_EQ(stored.back().state, EngineState::Idle);
  EXPECT_EQ(stored.size(), test::trialSamplesOf(b.copy.samples).size());
}

TEST(TrialOutcomeUi, StopForQuitWithNothingRunningRecordsNothing) {
  TrialsBench b;
  b.runTrial(1.0);
  b.window.recording().stopForQuit();
  ASSERT_EQ(b.store()->listTrials().size(), 1u);
  EXPECT_EQ(b.store()->listTrials()[0].end.outcome, TrialOutcome::Stopped);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
}

TEST(TrialOutcomeUi, ATrialStoppedByTheOperatorJustBeforeTheQuitStaysStopped) {
  TrialsBench b;
  armAndStart(b);
  QTest::mouseClick(b.window.controlPanel()->stopButton(), Qt::LeftButton);
  b.run(2, 1);  // the stop is applied and its event pumped; the engine is still stopping
  ASSERT_TRUE(b.window.recording().recording());
  b.window.recording().stopForQuit();
  EXPECT_EQ(b.store()->listTrials().at(0).end.outcome, TrialOutcome::Stopped);
}

TEST(TrialOutcomeUi, ATrialLeftOpenByADeadProcessShowsIncomplete) {
  QTemporaryDir dir;
  const QString path = dir.filePath(QStringLiteral("ws.rrfw"));
  {
    TrialStore store = TrialStore::open(path.toStdString());
    (void)store.beginTrial(TrialMeta{});
  }  // closed without finishing
  TrialsBench b({}, path);
  const auto* m = b.window.trialsView()->listModel();
  ASSERT_EQ(m->rowCount(), 1);
  EXPECT_EQ(m->data(m->index(0, TrialListModel::Outcome)).toString(), QStringLiteral("incomplete"));
  EXPECT_TRUE(m->data(m->index(0, TrialListModel::Outcome), Qt::ToolTipRole)
                  .toString()
                  .startsWith(QStringLiteral("incomplete")));
}

}  // namespace
}  // namespace rrf::gui
