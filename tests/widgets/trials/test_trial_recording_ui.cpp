// Recording from the workbench: a trial run from the Operate controls ends up in the workspace with its
// metadata and every sample; store failures stop the trial and are shown; a corrupt workspace is
// refused and left byte-identical.
#include <gtest/gtest.h>

#include <QFile>
#include <QFileInfo>
#include <QListWidget>
#include <QSettings>
#include <algorithm>

#include "common/version.hpp"
#include "trial/trial_comparison.hpp"
#include "trials/trial_list_model.hpp"
#include "trials_test_support.hpp"
#include "window/about_box.hpp"

namespace rrf::gui {
namespace {

using test::TrialsBench;

TEST(TrialRecordingUi, ATrialRunFromTheUiIsStoredWithItsMetadataAndEverySample) {
  TrialsBench b;
  b.setInfo(QStringLiteral("Ana"), QStringLiteral("shoe-A"), {QStringLiteral("baseline"), QStringLiteral("dry")},
            QStringLiteral("first run"));
  b.runTrial(6.0);

  const auto trials = b.store()->listTrials();
  ASSERT_EQ(trials.size(), 1u);
  const TrialSummary& t = trials[0];
  EXPECT_EQ(t.status, TrialStatus::Complete);
  const TrialMeta meta = b.store()->meta(t.id);
  EXPECT_EQ(meta.operator_name, "Ana");
  EXPECT_EQ(meta.footwear_id, "shoe-A");
  EXPECT_EQ(meta.notes, "first run");
  EXPECT_EQ(meta.tags, (std::vector<std::string>{"baseline", "dry"}));
  EXPECT_EQ(meta.controller, "pid");
  EXPECT_EQ(meta.mode, "position");
  EXPECT_DOUBLE_EQ(meta.rate_hz, 1000.0);
  EXPECT_EQ(meta.profile_name, "paper sine (ankle) + 15 deg sine (MTP)");
  EXPECT_EQ(meta.profile_hash.rfind("fnv1a64:", 0), 0u) << meta.profile_hash;
  EXPECT_FALSE(meta.twin_params_json.empty());
  EXPECT_FALSE(meta.software_version.empty());
  EXPECT_NE(meta.config_json.find("\"gains_si\""), std::string::npos);

  // Every sample of the trial, bit for bit, and nothing before the start.
  const std::vector<EngineSample> expected = test::trialSamplesOf(b.copy.samples);
  const std::vector<EngineSample> stored = b.store()->loadSamples(t.id);
  ASSERT_GT(expected.size(), 6000u);
  ASSERT_EQ(stored.size(), expected.size());
  EXPECT_EQ(t.sample_count, expected.size());
  for (std::size_t i = 0; i < stored.size(); ++i)
    ASSERT_TRUE(test::sameBytes(stored[i], expected[i])) << "sample " << i;
  EXPECT_EQ(stored.front().state, EngineState::Running);
  EXPECT_EQ(stored.front().t_s, 0.0);
  EXPECT_NE(stored.back().state, EngineState::Running);
  for (std::size_t i = 1; i < stored.size(); ++i) ASSERT_EQ(stored[i].cycle, stored[i - 1].cycle + 1);

  // The events went to the recorder and to the event log alike (both through the hub).
  const auto events = b.store()->loadEvents(t.id);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().kind, EventKind::StateChanged);
  EXPECT_EQ(static_cast<EngineState>(events.front().a), EngineState::Running);
  bool logged_running = false;
  for (int i = 0; i < b.window.eventLog()->count(); ++i)
    logged_running = logged_running || b.window.eventLog()->item(i)->text().contains(QStringLiteral("engine running"));
  EXPECT_TRUE(logged_running);

  // The Trials view lists it.
  b.window.trialsView()->reload();
  ASSERT_EQ(b.window.trialsView()->listModel()->rowCount(), 1);
}

TEST(TrialRecordingUi, TwoTrialsInARowAreTwoRecords) {
  TrialsBench b;
  b.runTrial(2.0);
  const std::size_t second_from = b.copy.samples.size();
  b.setLaw(PositionLaw::Adaptive);
  b.runTrial(2.5);
  const auto trials = b.store()->listTrials();
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(b.store()->meta(trials[0].id).controller, "pid");
  EXPECT_EQ(b.store()->meta(trials[1].id).controller, "adaptive");
  EXPECT_EQ(trials[1].sample_count, test::trialSamplesOf(b.copy.samples, second_from).size());
}

TEST(TrialRecordingUi, WhileATrialRecordsItIsListedAndTheWorkspaceStays) {
  TrialsBench b;
  QTest::mouseClick(b.window.controlPanel()->armButton(), Qt::LeftButton);
  b.run(50, 50);
  QTest::mouseClick(b.window.controlPanel()->startButton(), Qt::LeftButton);
  b.run(1500);
  ASSERT_TRUE(b.window.recording().recording());
  const auto* model = b.window.trialsView()->listModel();
  ASSERT_EQ(model->rowCount(), 1);
  EXPECT_EQ(model->data(model->index(0, TrialListModel::Status)).toString(), QStringLiteral("recording"));
  const QString other = b.dir.filePath(QStringLiteral("other.rrfw"));
  const auto refused = b.window.openWorkspace(other);
  ASSERT_TRUE(refused.has_value());
  EXPECT_TRUE(refused->contains(QStringLiteral("stop the trial first"))) << refused->toStdString();
  EXPECT_FALSE(QFile::exists(other));
  QTest::mouseClick(b.window.controlPanel()->stopButton(), Qt::LeftButton);
  for (int i = 0; i < 40 && b.window.recording().recording(); ++i) b.run(250, 250);
  EXPECT_EQ(model->data(model->index(0, TrialListModel::Status)).toString(), QStringLiteral("complete"));
  // Now it may change; the new workspace is empty.
  EXPECT_FALSE(b.window.openWorkspace(other).has_value());
  EXPECT_EQ(b.window.workspace().path(), QFileInfo(other).absoluteFilePath());
  EXPECT_EQ(model->rowCount(), 0);
}

TEST(TrialRecordingUi, TheTrialsTableListsAnIncompleteTrial) {
  QTemporaryDir dir;
  const QString path = dir.filePath(QStringLiteral("ws.rrfw"));
  {
    // A trial whose recording never finished (as after a crash), made with the store API.
    TrialStore store = TrialStore::open(path.toStdString());
    TrialMeta m;
    m.controller = "pid";
    m.operator_name = "Ben";
    const TrialId id = store.beginTrial(m);
    std::vector<EngineSample> s(1500);
    for (std::size_t i = 0; i < s.size(); ++i) {
      s[i].cycle = i;
      s[i].t_s = static_cast<double>(i) * 1e-3;
      s[i].state = EngineState::Running;
    }
    store.appendSamples(id, s.data(), s.size());
    store.flush(id);
  }  // closed without finishTrial: 'incomplete'
  TrialsBench b({}, path);
  b.runTrial(1.5);
  TrialsView* v = b.window.trialsView();
  ASSERT_EQ(v->listModel()->rowCount(), 2);
  const auto* model = v->listModel();
  EXPECT_EQ(model->data(model->index(0, TrialListModel::Status)).toString(), QStringLiteral("incomplete"));
  EXPECT_EQ(model->data(model->index(0, TrialListModel::Operator)).toString(), QStringLiteral("Ben"));
  EXPECT_EQ(model->data(model->index(0, TrialListModel::Duration)).toString(), QStringLiteral("1.500 s"));
  EXPECT_EQ(model->data(model->index(1, TrialListModel::Status)).toString(), QStringLiteral("complete"));
  EXPECT_EQ(model->data(model->index(1, TrialListModel::Controller)).toString(), QStringLiteral("pid"));
}

TEST(TrialRecordingUi, ACorruptWorkspaceIsRefusedWithTheStoresMessageAndLeftUnchanged) {
  TrialsBench b;
  const QString bad = b.dir.filePath(QStringLiteral("corrupt.rrfw"));
  QByteArray bytes("SQLite format 3");
  bytes.append('\0');
  for (int i = 0; i < 8000; ++i) bytes.append(static_cast<char>((i * 7919) % 251));
  {
    QFile f(bad);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(bytes);
  }
  const QString before = b.window.workspace().path();
  const auto err = b.window.openWorkspace(bad);
  ASSERT_TRUE(err.has_value());
  EXPECT_TRUE(err->contains(QStringLiteral("corrupt.rrfw"))) << err->toStdString();
  EXPECT_EQ(b.window.lastWorkspaceMessage(), *err);
  QFile f(bad);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  EXPECT_EQ(f.readAll(), bytes);
  EXPECT_FALSE(QFile::exists(bad + QStringLiteral("-wal")));
  // The workspace open before stays open and keeps recording.
  EXPECT_EQ(b.window.workspace().path(), before);
  b.runTrial(1.0);
  EXPECT_EQ(b.store()->listTrials().size(), 1u);
}

TEST(TrialRecordingUi, ALabStoreIsRefusedAsTheWorkspaceTrialsAreRecordedInto) {
  TrialsBench b;
  const QString before = b.window.workspace().path();
  for (const QString& lab : {QStringLiteral("service=rrf-lab"), QStringLiteral("postgresql://db.lab/rrf")}) {
    const auto err = b.window.openWorkspace(lab);
    ASSERT_TRUE(err.has_value()) << lab.toStdString();
    EXPECT_TRUE(err->contains(QStringLiteral("Connect to lab store"))) << err->toStdString();
    EXPECT_EQ(b.window.workspace().path(), before);
  }
  b.runTrial(1.0);
  EXPECT_EQ(b.store()->listTrials().size(), 1u);  // still recorded into the file
}

TEST(TrialRecordingUi, ACorruptWorkspaceAtStartIsLeftUnchangedAndTrialsRunUnrecorded) {
  QTemporaryDir dir;
  const QString bad = dir.filePath(QStringLiteral("bad.rrfw"));
  QByteArray bytes(4096, '\x5a');  // not SQLite at all
  {
    QFile f(bad);
    ASSERT_TRUE(f.open(QIODevice::WriteOnly));
    f.write(bytes);
  }
  TrialsBench b({}, bad);
  EXPECT_FALSE(b.window.workspace().isOpen());
  EXPECT_TRUE(b.window.lastWorkspaceMessage().contains(QStringLiteral("bad.rrfw")))
      << b.window.lastWorkspaceMessage().toStdString();
  QString shown;
  QObject::connect(&b.window.recording(), &TrialRecording::recordingFailed, [&](const QString& m) { shown = m; });
  b.runTrial(1.0);
  EXPECT_TRUE(shown.contains(QStringLiteral("not recorded"))) << shown.toStdString();
  QFile f(bad);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  EXPECT_EQ(f.readAll(), bytes);
  EXPECT_EQ(b.window.trialsView()->listModel()->rowCount(), 0);
}

TEST(TrialRecordingUi, AStoreFailureStopsTheTrialShowsWhyAndKeepsWhatWasRecorded) {
  TrialStoreOptions o;
  o.max_workspace_bytes = 3u << 20;  // about 8 one-second batches of both joints' samples
  TrialsBench b(o);
  QString shown;
  QObject::connect(&b.window.recording(), &TrialRecording::recordingFailed, [&](const QString& m) { shown = m; });
  b.runTrial(30.0);
  EXPECT_NE(b.session.engine().status().state, EngineState::Running);
  EXPECT_FALSE(shown.isEmpty());
  EXPECT_TRUE(shown.contains(QStringLiteral("stopped"))) << shown.toStdString();
  EXPECT_EQ(b.window.lastWorkspaceMessage(), shown);
  EXPECT_EQ(b.window.recording().status().error_kind, TrialStoreError::Kind::DiskFull);
  // The engine stopped long before the 30 s were over; what was committed is there.
  const auto all = test::trialSamplesOf(b.copy.samples);
  EXPECT_LT(all.size(), 25000u);
  const auto trials = b.store()->listTrials();
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].status, TrialStatus::Incomplete);
  EXPECT_GT(trials[0].sample_count, 1000u);
  const auto stored = b.store()->loadSamples(trials[0].id);
  ASSERT_EQ(stored.size(), trials[0].sample_count);
  for (std::size_t i = 0; i < stored.size(); ++i) ASSERT_TRUE(test::sameBytes(stored[i], all[i])) << "sample " << i;
}

TEST(TrialRecordingUi, TrialInfoIsKeptForTheNextSession) {
  {
    TrialInfoPanel p;
    p.setInfo(TrialInfo{QStringLiteral("Cleo"),
                        QStringLiteral("shoe-7"),
                        {QStringLiteral("wet"), QStringLiteral("long")},
                        QStringLiteral("n")});
  }
  TrialInfoPanel again;
  const TrialInfo i = again.info();
  EXPECT_EQ(i.operator_name, QStringLiteral("Cleo"));
  EXPECT_EQ(i.footwear_id, QStringLiteral("shoe-7"));
  EXPECT_EQ(i.tags, (QStringList{QStringLiteral("wet"), QStringLiteral("long")}));
  EXPECT_EQ(i.notes, QStringLiteral("n"));
  EXPECT_EQ(parseTags(QStringLiteral(" a, b ;; a ,c ")),
            (QStringList{QStringLiteral("a"), QStringLiteral("b"), QStringLiteral("c")}));
}

TEST(AboutBox, NamesVersionsAndTheShippedDataLicences) {
  const QString t = aboutText();
  EXPECT_TRUE(t.contains(QString::fromUtf8(kVersion)));
  EXPECT_TRUE(t.contains(QStringLiteral(QT_VERSION_STR)));
  EXPECT_TRUE(t.contains(QStringLiteral("Qwt 6.1")));
  EXPECT_TRUE(t.contains(QStringLiteral("Fukuchi")));
  EXPECT_TRUE(t.contains(QStringLiteral("CC BY 4.0")));
  EXPECT_TRUE(t.contains(QStringLiteral("10.7717/peerj.3298")));
  EXPECT_TRUE(t.contains(QStringLiteral("SYNTHETIC")));
}

}  // namespace
}  // namespace rrf::gui
