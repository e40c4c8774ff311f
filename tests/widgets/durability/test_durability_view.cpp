// The Durability tab: a protocol opened (and refused, naming the file and the key), the disk it needs,
// a short run on the twin driven through the tab's buttons (a planned pause with its prompt, resume,
// completion), the cycles stored exactly once each, one plot point per cycle, the E-STOP in reach
// meanwhile, a trip failing the run, and the exports.
#include <gtest/gtest.h>

#include <QApplication>
#include <QFile>
#include <QLabel>
#include <QListWidget>
#include <QPushButton>
#include <QTableWidget>
#include <QTest>
#include <fstream>

#include "durability/cycle_trend_plot.hpp"
#include "durability/durability_view.hpp"
#include "footwear/durability_protocol.hpp"
#include "panels/profile_panel.hpp"
#include "trials/trials_test_support.hpp"

namespace rrf::gui {
namespace {

using test::TrialsBench;

std::string shortProtocol(const QString& resources, const char* extra = "") {
  const std::string dir = QString(resources + QStringLiteral("/profiles/")).toStdString();
  return std::string(R"({"format": "rrf-durability-protocol", "version": 1, "name": "Three cycles",
    "profile": {"file": ")") +
         dir + R"(fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      "map": "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms",
      "mtp_file": ")" +
         dir + R"(synthetic_mtp_running_3p5ms.csv",
      "mtp_map": "pct=pct_gait_cycle,mtp=mtp_deg,contact=contact", "stride_s": 0.864},
    "controller": "pid", "cycles": 3, "ramp_in_cycles": 1,
    "pauses": [{"at_cycle": 2, "prompt": "Check the upper for cracks"}],
    "raw_samples": {"first_cycles": 1, "every_cycles": 0, "last_cycles": 1, "flagged": true})" +
         extra + "}";
}

QString writeFile(const QTemporaryDir& dir, const QString& name, const std::string& text) {
  const QString path = dir.filePath(name);
  std::ofstream(path.toStdString()) << text;
  return path;
}

struct DurabilityBench : TrialsBench {
  DurabilityView& view() { return *window.durabilityView(); }
  // Frames of 33 engine cycles until done() or the limit; true when done() came.
  template <class F>
  bool runUntil(F done, int max_frames = 800) {
    for (int i = 0; i < max_frames; ++i) {
      if (done()) return true;
      run(33, 33);
    }
    return done();
  }
  RunStatus status() { return view().log()->run(view().currentRun()).status; }
};

TEST(DurabilityView, OpensAProtocolAndShowsThePlanAndTheDiskItNeeds) {
  DurabilityBench b;
  const QString file = writeFile(b.dir, QStringLiteral("short.json"), shortProtocol(QStringLiteral(RRF_RESOURCES_DIR)));
  ASSERT_TRUE(b.view().openProtocol(file)) << b.view().errorLabel()->text().toStdString();
  EXPECT_TRUE(b.view().errorLabel()->isHidden());
  const QString summary = b.view().protocolLabel()->text();
  EXPECT_TRUE(summary.contains(QStringLiteral("Three cycles"))) << summary.toStdString();
  EXPECT_TRUE(summary.contains(QStringLiteral("Planned: 3 cycles"))) << summary.toStdString();
  EXPECT_TRUE(summary.contains(QStringLiteral("at cycle 2"))) << summary.toStdString();
  // The protocol's profile is the one in use now (loaded into the Profile panel and used).
  EXPECT_TRUE(b.window.profilePanel()->inUseDescription().contains(QStringLiteral("synthetic_mtp")))
      << b.window.profilePanel()->inUseDescription().toStdString();
  EXPECT_DOUBLE_EQ(b.window.profilePanel()->inUsePeriodS(), 0.864);
  // The disk estimate, as rrf-trial computes it, and the free space.
  const DurabilityDiskEstimate est = durabilityDiskEstimate(*b.view().protocol(), 0, 3, 0.864, 1000.0);
  const QString disk = b.view().diskLabel()->text();
  EXPECT_TRUE(disk.contains(QStringLiteral("about %1 MB").arg(est.bytes / 1e6, 0, 'f', 2))) << disk.toStdString();
  EXPECT_TRUE(disk.contains(QStringLiteral("raw samples of about %1 cycles").arg(est.raw_cycles)))
      << disk.toStdString();
  EXPECT_TRUE(disk.contains(QStringLiteral("free"))) << disk.toStdString();
  EXPECT_TRUE(b.view().startButton()->isEnabled());
}

TEST(DurabilityView, ABadProtocolIsRefusedInRedNamingTheFileAndTheKey) {
  DurabilityBench b;
  const QString file = writeFile(b.dir, QStringLiteral("bad.json"),
                                 shortProtocol(QStringLiteral(RRF_RESOURCES_DIR), R"(, "pauses_every": 5)"));
  EXPECT_FALSE(b.view().openProtocol(file));
  QLabel* error = b.view().errorLabel();
  EXPECT_FALSE(error->isHidden());
  const QString text = error->toolTip();
  EXPECT_TRUE(text.contains(QStringLiteral("bad.json"))) << text.toStdString();
  EXPECT_TRUE(text.contains(QStringLiteral("pauses_every"))) << text.toStdString();
  EXPECT_TRUE(error->styleSheet().contains(QStringLiteral("#c62828")));
  EXPECT_FALSE(b.view().startButton()->isEnabled());
}

TEST(DurabilityView, AShortRunPausesAtItsPlannedCycleResumesAndCompletesWithEveryCycleOnce) {
  DurabilityBench b;
  b.setInfo(QStringLiteral("Ana"), QStringLiteral("shoe-D"), {});
  b.window.centralTabs()->setCurrentWidget(&b.view());
  const QString file = writeFile(b.dir, QStringLiteral("short.json"), shortProtocol(QStringLiteral(RRF_RESOURCES_DIR)));
  ASSERT_TRUE(b.view().openProtocol(file));
  QTest::mouseClick(b.view().startButton(), Qt::LeftButton);
  ASSERT_TRUE(b.view().segmentActive()) << b.view().errorLabel()->toolTip().toStdString();
  EXPECT_EQ(b.session.engine().acceptedConfig().mode, ControlMode::Hybrid);

  // Running: the E-STOP is in reach and nothing modal is open.
  ASSERT_TRUE(b.runUntil([&] { return b.session.engine().status().state == EngineState::Running; }));
  EXPECT_TRUE(b.window.eStopButton()->isVisible());
  EXPECT_TRUE(b.window.eStopButton()->isEnabled());
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);

  // The planned pause after cycle 2: the engine stopped, the run paused, the prompt in the banner.
  ASSERT_TRUE(b.runUntil([&] { return !b.view().segmentActive(); })) << b.view().progressLabel()->text().toStdString();
  EXPECT_EQ(b.status(), RunStatus::Paused) << b.view().log()->run(b.view().currentRun()).status_reason;
  EXPECT_EQ(b.view().log()->cyclesDone(b.view().currentRun()), 2u);
  EXPECT_FALSE(b.view().bannerLabel()->isHidden());
  EXPECT_TRUE(b.view().bannerLabel()->text().contains(QStringLiteral("Check the upper for cracks")))
      << b.view().bannerLabel()->text().toStdString();
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  for (CycleTrendPlot* p : b.view().plots()) {
    EXPECT_EQ(p->points(0), 2u);
    EXPECT_EQ(p->points(1), 2u);
  }
  EXPECT_TRUE(b.view().resumeButton()->isEnabled());
  EXPECT_FALSE(b.view().startButton()->isEnabled() && b.view().pauseButton()->isEnabled());

  // Resume: a new segment, cycle numbers continued, to the end.
  QTest::mouseClick(b.view().resumeButton(), Qt::LeftButton);
  ASSERT_TRUE(b.view().segmentActive()) << b.view().errorLabel()->toolTip().toStdString();
  ASSERT_TRUE(b.runUntil([&] { return !b.view().segmentActive(); }));
  b.run(100, 50);
  EXPECT_EQ(b.status(), RunStatus::Completed) << b.view().log()->run(b.view().currentRun()).status_reason;
  const auto cycles = b.view().log()->cycles(b.view().currentRun());
  ASSERT_EQ(cycles.size(), 3u);
  for (std::size_t i = 0; i < cycles.size(); ++i) EXPECT_EQ(cycles[i].metrics.index, i);
  EXPECT_EQ(b.view().log()->segments(b.view().currentRun()).size(), 2u);
  EXPECT_TRUE(b.view().bannerLabel()->text().contains(QStringLiteral("COMPLETED")));
  for (CycleTrendPlot* p : b.view().plots()) EXPECT_EQ(p->points(0), 3u);
  // The run's record: the workbench's setup, the footwear and operator from Trial info.
  const DurabilityRun r = b.view().log()->run(b.view().currentRun());
  EXPECT_EQ(r.footwear_id, "shoe-D");
  EXPECT_EQ(r.operator_name, "Ana");
  EXPECT_NE(r.setup_json.find("\"source\":\"rrf-workbench\""), std::string::npos) << r.setup_json;
  // Each segment is a trial tagged durability.
  for (const rrf::DurabilitySegment& s : b.view().log()->segments(b.view().currentRun())) {
    ASSERT_TRUE(s.trial.has_value());
    const TrialMeta m = b.store()->meta(*s.trial);
    EXPECT_NE(std::find(m.tags.begin(), m.tags.end(), "durability"), m.tags.end());
  }
  // The notices: start, pause (the prompt), resume, end.
  QStringList texts;
  for (int i = 0; i < b.view().noticeList()->count(); ++i) texts << b.view().noticeList()->item(i)->text();
  EXPECT_TRUE(texts.join(QStringLiteral("|")).contains(QStringLiteral("Check the upper for cracks")))
      << texts.join(QStringLiteral("|")).toStdString();

  // The exports.
  const QString html = b.dir.filePath(QStringLiteral("r.html")), csv = b.dir.filePath(QStringLiteral("r.csv")),
                pdf = b.dir.filePath(QStringLiteral("r.pdf"));
  EXPECT_FALSE(b.view().exportHtml(html));
  EXPECT_FALSE(b.view().exportCsv(csv));
  EXPECT_FALSE(b.view().exportPdf(pdf));
  for (const QString& f : {html, csv, pdf}) EXPECT_GT(QFileInfo(f).size(), 200) << f.toStdString();
  QFile p(pdf);
  ASSERT_TRUE(p.open(QIODevice::ReadOnly));
  EXPECT_TRUE(p.read(5).startsWith("%PDF"));
  // The run is in the list, completed.
  bool listed = false;
  for (int i = 0; i < b.view().runTable()->rowCount(); ++i)
    listed = listed || b.view().runTable()->item(i, 1)->text() == QStringLiteral("completed");
  EXPECT_TRUE(listed);
}

TEST(DurabilityView, TheOperatorsPauseStopsAtTheCycleBoundaryAndAnEStopFailsTheRun) {
  DurabilityBench b;
  const QString file = writeFile(
      b.dir, QStringLiteral("short.json"),
      shortProtocol(QStringLiteral(RRF_RESOURCES_DIR))
          .replace(shortProtocol(QStringLiteral(RRF_RESOURCES_DIR)).find("\"cycles\": 3"), 11, "\"cycles\": 8"));
  ASSERT_TRUE(b.view().openProtocol(file));
  ASSERT_TRUE(b.view().startRun());
  // Pause asked during the first counted cycle (the ramp-in is 0.864 s): the run pauses after it.
  ASSERT_TRUE(b.runUntil([&] { return b.session.engine().status().state == EngineState::Running; }));
  b.run(33 * 35, 33);  // about 1.15 s into the segment
  ASSERT_TRUE(b.view().pauseRun());
  ASSERT_TRUE(b.runUntil([&] { return !b.view().segmentActive(); }));
  EXPECT_EQ(b.status(), RunStatus::Paused);
  EXPECT_EQ(b.view().log()->cyclesDone(b.view().currentRun()), 1u);
  EXPECT_EQ(b.view().log()->run(b.view().currentRun()).status_reason, "paused by the operator");

  // Resume, then the E-STOP: the run fails with the trip's reason.
  ASSERT_TRUE(b.view().resumeRun());
  ASSERT_TRUE(b.runUntil([&] { return b.session.engine().status().state == EngineState::Running; }));
  b.run(33 * 10, 33);
  QTest::mouseClick(b.window.eStopButton(), Qt::LeftButton);
  ASSERT_TRUE(b.runUntil([&] { return !b.view().segmentActive(); }));
  EXPECT_EQ(b.status(), RunStatus::Failed);
  EXPECT_NE(b.view().log()->run(b.view().currentRun()).status_reason.find("supervisor"), std::string::npos)
      << b.view().log()->run(b.view().currentRun()).status_reason;
  EXPECT_TRUE(b.view().bannerLabel()->text().contains(QStringLiteral("FAILED")));
}

}  // namespace
}  // namespace rrf::gui
