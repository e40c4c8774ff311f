// The Trials view's filter row over a workspace file holding trials of two rigs, two footwear, two
// operators and four days: the combos, the dates, Clear, the count, the selection, a trial added later.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QItemSelectionModel>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QTableView>
#include <QTemporaryDir>
#include <QTest>
#include <QToolButton>
#include <string>
#include <vector>

#include "trial/store/store_test_support.hpp"
#include "trial/store/trial_store.hpp"
#include "trials/trial_filter_bar.hpp"
#include "trials/trial_list_model.hpp"
#include "trials/trials_view.hpp"
#include "trials/workspace.hpp"

namespace rrf::gui {
namespace {

const std::string kRigA = "rig-000000000000000000000000000000a1";
const std::string kRigB = "rig-000000000000000000000000000000b2";

TrialMeta meta(const std::string& rig_id, const std::string& rig_name, const std::string& footwear,
               const std::string& op, const std::string& started) {
  TrialMeta m;
  m.controller = "pid";
  m.mode = "position";
  m.rate_hz = 1000.0;
  m.profile_name = "synthetic";
  m.operator_name = op;
  m.footwear_id = footwear;
  m.config_json = "{}";
  m.rig_id = rig_id;  // fixed, so the PC's own identity is not used
  m.rig_name = rig_name;
  m.started_utc = started;
  return m;
}

TrialId addTrial(const QString& path, const TrialMeta& m) {
  TrialStore store = TrialStore::open(path.toStdString());
  const auto samples = rrf::test::rampSamples(200);
  const TrialId id = store.beginTrial(m);
  store.appendSamples(id, samples.data(), samples.size());
  store.finishTrial(id);
  return id;
}

struct FilterBench {
  FilterBench() : path(dir.filePath(QStringLiteral("lab.rrfw"))) {
    ids.push_back(addTrial(path, meta(kRigA, "bench-1", "shoe-A", "Ana", "2026-01-10T09:00:00.000Z")));
    ids.push_back(addTrial(path, meta(kRigA, "bench-1", "shoe-B", "Ana", "2026-01-20T09:00:00.000Z")));
    ids.push_back(addTrial(path, meta(kRigB, "bench-2", "shoe-A", "Ben", "2026-02-05T23:59:00.000Z")));
    ids.push_back(addTrial(path, meta(kRigB, "bench-2", "shoe-B", "Ben", "2026-02-15T08:30:00.000Z")));
    EXPECT_FALSE(workspace.open(path).has_value());
    view = std::make_unique<TrialsView>(workspace);
    view->resize(1366, 700);
    view->show();
    bar = view->filterBar();
  }
  std::vector<TrialId> shown() const {
    std::vector<TrialId> out;
    for (const TrialSummary& t : view->listModel()->trials()) out.push_back(t.id);
    return out;
  }
  std::vector<TrialId> pick(std::initializer_list<int> which) const {
    std::vector<TrialId> out;
    for (int i : which) out.push_back(ids[static_cast<std::size_t>(i)]);
    return out;
  }
  QString count() const { return bar->countLabel()->text(); }
  void type(QLineEdit* e, const QString& text) {
    e->clear();
    QTest::keyClicks(e, text);
  }
  QTemporaryDir dir;
  QString path;
  std::vector<TrialId> ids;
  Workspace workspace;
  std::unique_ptr<TrialsView> view;
  TrialFilterBar* bar = nullptr;
};

QStringList entries(const QComboBox* c) {
  QStringList out;
  for (int i = 0; i < c->count(); ++i) out << c->itemText(i);
  return out;
}

TEST(TrialFilterBar, CombosListTheStoresValues) {
  FilterBench b;
  // The toggle shows the row.
  EXPECT_FALSE(b.bar->isVisible());
  b.view->filterToggle()->click();
  EXPECT_TRUE(b.bar->isVisible());
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Rig)),
            (QStringList{QStringLiteral("any"), QStringLiteral("bench-1"), QStringLiteral("bench-2")}));
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Footwear)),
            (QStringList{QStringLiteral("any"), QStringLiteral("shoe-A"), QStringLiteral("shoe-B")}));
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Operator)),
            (QStringList{QStringLiteral("any"), QStringLiteral("Ana"), QStringLiteral("Ben")}));
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Controller)),
            (QStringList{QStringLiteral("any"), QStringLiteral("pid")}));
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Tag)), (QStringList{QStringLiteral("any")}));
  EXPECT_EQ(b.count(), QStringLiteral("4 of 4 trials"));
  EXPECT_EQ(b.shown(), b.ids);
}

TEST(TrialFilterBar, ARigShowsOnlyItsTrials) {
  FilterBench b;
  const QComboBox* rig = b.bar->combo(TrialFilterBar::Rig);
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Rig, QString::fromStdString(kRigB)));
  EXPECT_EQ(rig->currentText(), QStringLiteral("bench-2"));
  EXPECT_EQ(b.shown(), b.pick({2, 3}));
  EXPECT_EQ(b.view->listModel()->rowCount(), 2);
  EXPECT_EQ(b.count(), QStringLiteral("2 of 4 trials"));
  EXPECT_EQ(b.view->filterToggle()->text(), QStringLiteral("Filter: 2 of 4"));
  EXPECT_EQ(b.view->listModel()->filter().rig, kRigB);
}

TEST(TrialFilterBar, RigAndFootwearCombine) {
  FilterBench b;
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Rig, QString::fromStdString(kRigB)));
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Footwear, QStringLiteral("shoe-A")));
  EXPECT_EQ(b.shown(), b.pick({2}));
  EXPECT_EQ(b.count(), QStringLiteral("1 of 4 trials"));
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Operator, QStringLiteral("Ana")));
  EXPECT_TRUE(b.shown().empty());
  EXPECT_EQ(b.count(), QStringLiteral("0 of 4 trials"));
}

TEST(TrialFilterBar, ADateRange) {
  FilterBench b;
  b.type(b.bar->fromEdit(), QStringLiteral("2026-01-15"));
  EXPECT_EQ(b.shown(), b.pick({1, 2, 3}));
  b.type(b.bar->toEdit(), QStringLiteral("2026-02-05"));  // the whole day
  EXPECT_EQ(b.shown(), b.pick({1, 2}));
  EXPECT_EQ(b.count(), QStringLiteral("2 of 4 trials"));
  EXPECT_FALSE(b.bar->problemLabel()->isVisibleTo(b.bar));
  // A full UTC time as a bound.
  b.type(b.bar->toEdit(), QStringLiteral("2026-02-05T12:00:00Z"));
  EXPECT_EQ(b.shown(), b.pick({1}));
}

TEST(TrialFilterBar, ClearShowsAll) {
  FilterBench b;
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Footwear, QStringLiteral("shoe-B")));
  b.type(b.bar->fromEdit(), QStringLiteral("2026-02-01"));
  EXPECT_EQ(b.shown(), b.pick({3}));
  QTest::mouseClick(b.bar->clearButton(), Qt::LeftButton);
  EXPECT_EQ(b.shown(), b.ids);
  EXPECT_EQ(b.count(), QStringLiteral("4 of 4 trials"));
  EXPECT_EQ(b.bar->combo(TrialFilterBar::Footwear)->currentText(), QStringLiteral("any"));
  EXPECT_TRUE(b.bar->fromEdit()->text().isEmpty());
  EXPECT_TRUE(b.view->listModel()->filter().empty());
  EXPECT_EQ(b.view->filterToggle()->text(), QStringLiteral("Filter"));
}

TEST(TrialFilterBar, AnInvalidDateIsReportedAndDoesNotFilter) {
  FilterBench b;
  b.type(b.bar->fromEdit(), QStringLiteral("31.01.2026"));
  EXPECT_TRUE(b.bar->problemLabel()->isVisibleTo(b.bar));
  EXPECT_TRUE(b.bar->problemLabel()->text().startsWith(QStringLiteral("From: not a date")))
      << b.bar->problemLabel()->text().toStdString();
  EXPECT_EQ(b.shown(), b.ids);
  EXPECT_EQ(b.view->listModel()->filter().since_utc, "");
  // A day that does not exist, in the To field.
  b.type(b.bar->fromEdit(), QString());
  b.type(b.bar->toEdit(), QStringLiteral("2026-02-30"));
  EXPECT_TRUE(b.bar->problemLabel()->text().startsWith(QStringLiteral("To: no such day")))
      << b.bar->problemLabel()->text().toStdString();
  EXPECT_EQ(b.shown(), b.ids);
  // Put right, it filters and the message goes.
  b.type(b.bar->toEdit(), QStringLiteral("2026-01-31"));
  EXPECT_FALSE(b.bar->problemLabel()->isVisibleTo(b.bar));
  EXPECT_EQ(b.shown(), b.pick({0, 1}));
}

TEST(TrialFilterBar, TheSelectionKeepsTheShownTrialsTheUserSelected) {
  FilterBench b;
  b.view->selectTrials(b.pick({0, 2}));
  ASSERT_EQ(b.view->selectedTrials(), b.pick({0, 2}));
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Rig, QString::fromStdString(kRigB)));
  // The hidden trial leaves the selection (and the comparison); nothing else joins it.
  EXPECT_EQ(b.view->selectedTrials(), b.pick({2}));
  ASSERT_TRUE(b.view->comparison().has_value());
  ASSERT_EQ(b.view->comparison()->rows.size(), 1u);
  EXPECT_EQ(b.view->comparison()->rows[0].summary.id, b.ids[2]);
  // Select all (Ctrl+A) takes the shown trials only.
  b.view->trialTable()->setFocus();
  b.view->trialTable()->selectAll();
  EXPECT_EQ(b.view->selectedTrials(), b.pick({2, 3}));
  QTest::mouseClick(b.bar->clearButton(), Qt::LeftButton);
  EXPECT_EQ(b.view->selectedTrials(), b.pick({2, 3}));
}

TEST(TrialFilterBar, TheCombosFollowATrialAddedLater) {
  FilterBench b;
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Footwear, QStringLiteral("shoe-A")));
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Operator, QStringLiteral("Ben")));
  EXPECT_EQ(b.shown(), b.pick({2}));
  const TrialId added = addTrial(
      b.path, meta("rig-000000000000000000000000000000c3", "bench-3", "shoe-A", "Cleo", "2026-03-01T10:00:00.000Z"));
  b.workspace.notifyTrialsChanged();
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Rig)),
            (QStringList{QStringLiteral("any"), QStringLiteral("bench-1"), QStringLiteral("bench-2"),
                         QStringLiteral("bench-3")}));
  EXPECT_EQ(entries(b.bar->combo(TrialFilterBar::Operator)),
            (QStringList{QStringLiteral("any"), QStringLiteral("Ana"), QStringLiteral("Ben"), QStringLiteral("Cleo")}));
  // The choices are kept.
  EXPECT_EQ(b.bar->combo(TrialFilterBar::Footwear)->currentText(), QStringLiteral("shoe-A"));
  EXPECT_EQ(b.bar->combo(TrialFilterBar::Operator)->currentText(), QStringLiteral("Ben"));
  EXPECT_EQ(b.count(), QStringLiteral("1 of 5 trials"));
  ASSERT_TRUE(b.bar->choose(TrialFilterBar::Operator, QStringLiteral("Cleo")));
  EXPECT_EQ(b.shown(), (std::vector<TrialId>{added}));
  // A choice no trial has any more goes back to "any".
  {
    TrialStore store = TrialStore::open(b.path.toStdString());
    store.deleteTrial(added);
  }
  b.workspace.notifyTrialsChanged();
  EXPECT_EQ(b.bar->combo(TrialFilterBar::Operator)->currentText(), QStringLiteral("any"));
  EXPECT_EQ(b.shown(), b.pick({0, 2}));
  EXPECT_EQ(b.count(), QStringLiteral("2 of 4 trials"));
}

}  // namespace
}  // namespace rrf::gui
