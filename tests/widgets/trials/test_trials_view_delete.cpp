// Deleting trials from the Trials view: the Delete key or button asks in an inline bar (never a modal
// dialog: the E-stop stays reachable while it asks), Delete there removes the trial and its samples,
// Cancel keeps it; the golden trial and the trial being recorded are refused with the reason.
#include <gtest/gtest.h>

#include <QApplication>
#include <QDialog>
#include <QFrame>
#include <QLabel>
#include <QTableView>

#include "trials/trial_list_model.hpp"
#include "trials_test_support.hpp"

namespace rrf::gui {
namespace {

using test::TrialsBench;

// The view sits in the window's Trials tab, which the tests do not bring forward: visibility is asked
// relative to the view (isVisibleTo).
struct TwoTrials : ::testing::Test {
  void SetUp() override {
    b.runTrial(1.5);
    b.runTrial(1.5);
    view = b.window.trialsView();
    view->reload();
    const auto trials = b.store()->listTrials();
    ASSERT_EQ(trials.size(), 2u);
    for (const auto& t : trials) ids.push_back(t.id);
  }
  TrialsBench b;
  TrialsView* view = nullptr;
  std::vector<TrialId> ids;
};

TEST_F(TwoTrials, TheDeleteKeyAsksInlineAndCancelKeepsTheTrial) {
  view->selectTrials({ids[0]});
  QTest::keyClick(view->trialTable(), Qt::Key_Delete);
  ASSERT_TRUE(view->deleteConfirmBar()->isVisibleTo(view));
  EXPECT_TRUE(view->deleteConfirmText()->text().contains(QStringLiteral("#%1").arg(ids[0].value)))
      << view->deleteConfirmText()->text().toStdString();
  // Not a dialog, nothing modal: the window (and its E-stop) keeps its events.
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);
  EXPECT_EQ(qobject_cast<QDialog*>(view->deleteConfirmBar()), nullptr);
  EXPECT_EQ(b.store()->listTrials().size(), 2u);  // asked, not deleted
  QTest::mouseClick(view->cancelDeleteButton(), Qt::LeftButton);
  EXPECT_FALSE(view->deleteConfirmBar()->isVisibleTo(view));
  EXPECT_EQ(b.store()->listTrials().size(), 2u);
}

TEST_F(TwoTrials, ConfirmingDeletesTheTrialAndItsSamples) {
  const std::uint64_t samples_of_other = b.store()->listTrials()[1].sample_count;
  view->selectTrials({ids[0]});
  QTest::mouseClick(view->deleteButton(), Qt::LeftButton);
  ASSERT_TRUE(view->deleteConfirmBar()->isVisibleTo(view));
  QTest::mouseClick(view->confirmDeleteButton(), Qt::LeftButton);
  EXPECT_FALSE(view->deleteConfirmBar()->isVisibleTo(view));
  const auto left = b.store()->listTrials();
  ASSERT_EQ(left.size(), 1u);
  EXPECT_EQ(left[0].id, ids[1]);
  EXPECT_EQ(left[0].sample_count, samples_of_other);
  EXPECT_THROW((void)b.store()->loadSamples(ids[0]), TrialStoreError);
  EXPECT_EQ(view->listModel()->rowCount(), 1);
  EXPECT_TRUE(view->messageLabel()->text().contains(QStringLiteral("Deleted")))
      << view->messageLabel()->text().toStdString();
  EXPECT_EQ(b.store()->checkIntegrity(), "ok");
}

TEST_F(TwoTrials, TheGoldenTrialIsRefusedWithTheReason) {
  ASSERT_FALSE(view->setGolden(ids[1]).has_value());
  view->selectTrials({ids[0], ids[1]});
  QTest::keyClick(view->trialTable(), Qt::Key_Delete);
  EXPECT_FALSE(view->deleteConfirmBar()->isVisibleTo(view));
  EXPECT_TRUE(view->messageLabel()->text().contains(QStringLiteral("golden baseline")))
      << view->messageLabel()->text().toStdString();
  const auto err = view->deleteTrials({ids[1]});
  ASSERT_TRUE(err.has_value());
  EXPECT_TRUE(err->contains(QStringLiteral("golden"))) << err->toStdString();
  EXPECT_EQ(b.store()->listTrials().size(), 2u);  // neither was deleted
}

TEST_F(TwoTrials, TheTrialBeingRecordedIsRefusedAndTheEStopStaysReachableWhileAsking) {
  QTest::mouseClick(b.window.controlPanel()->armButton(), Qt::LeftButton);
  b.run(50, 50);
  QTest::mouseClick(b.window.controlPanel()->startButton(), Qt::LeftButton);
  b.run(1000);
  ASSERT_TRUE(b.window.recording().recording());
  const TrialId recording = *b.window.recording().currentTrial();
  view->reload();
  view->selectTrials({recording});
  view->requestDeleteSelected();
  EXPECT_FALSE(view->deleteConfirmBar()->isVisibleTo(view));
  EXPECT_TRUE(view->messageLabel()->text().contains(QStringLiteral("being recorded")))
      << view->messageLabel()->text().toStdString();
  // An old trial may be deleted while another records; while the bar asks, the E-stop works.
  view->selectTrials({ids[0]});
  view->requestDeleteSelected();
  ASSERT_TRUE(view->deleteConfirmBar()->isVisibleTo(view));
  QTest::mouseClick(b.window.eStopButton(), Qt::LeftButton);
  b.run(50, 50);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Faulted);
  QTest::mouseClick(view->confirmDeleteButton(), Qt::LeftButton);
  for (int i = 0; i < 20 && b.window.recording().recording(); ++i) b.run(250, 250);
  const auto left = b.store()->listTrials();
  ASSERT_EQ(left.size(), 2u);
  EXPECT_EQ(left[0].id, ids[1]);
  EXPECT_EQ(left[1].id, recording);
  EXPECT_EQ(left[1].end.outcome, TrialOutcome::EStop);
}

}  // namespace
}  // namespace rrf::gui
