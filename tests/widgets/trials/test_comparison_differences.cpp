// The comparison table says what differed between the compared trials: profile, gains, rig and
// controller per trial, the differing cells marked, and a warning row under every group whose trials
// differ; the PDF report lays its plots out under their headings, two to a page.
#include <gtest/gtest.h>

#include <QFile>
#include <QLabel>
#include <QRegularExpression>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "reference/sine_reference.hpp"
#include "trial/trial_metadata.hpp"
#include "trials/comparison_table.hpp"
#include "trials/gait_cycle_plot.hpp"
#include "trials/report_pdf.hpp"
#include "trials/rmse_bar_chart.hpp"
#include "trials/trial_overlay_plot.hpp"
#include "trials_test_support.hpp"

namespace rrf::gui {
namespace {

EngineConfig sineConfig() {
  EngineConfig c;
  c.axes[0].enabled = true;
  c.axes[0].reference = std::make_shared<SineReference>(paperSine());
  return c;
}

LoadedTrial trialWith(std::int64_t id, const EngineConfig& c, const std::string& profile_hash,
                      const std::string& footwear) {
  TrialContext ctx;
  ctx.profile_name = "sine";
  ctx.profile_hash = profile_hash;
  ctx.twin = RigTwinParams{};
  ctx.footwear_id = footwear;
  ctx.steady_start_s = 1.0;  // the 3 s trials below have a steady window
  LoadedTrial t;
  t.meta = buildTrialMeta(c, ctx);
  t.summary.id = TrialId{id};
  t.summary.controller = t.meta.controller;
  t.summary.footwear_id = footwear;
  t.summary.end.outcome = TrialOutcome::Stopped;
  std::vector<EngineSample> s(3000);
  for (std::size_t i = 0; i < s.size(); ++i) {
    s[i].cycle = i;
    s[i].t_s = 1e-3 * static_cast<double>(i);
    s[i].state = EngineState::Running;
    s[i].axes[0].enabled = 1;
    s[i].axes[0].ref_angle_rad = 0.4 * std::sin(7.0 * s[i].t_s);
    s[i].axes[0].joint_angle_rad = s[i].axes[0].ref_angle_rad + 0.001 * static_cast<double>(id);
  }
  t.samples = std::move(s);
  return t;
}

// Page objects in the file ("/Type /Page", not the "/Type /Pages" tree). The whole file: it holds NULs.
int pdfPages(const QByteArray& pdf) {
  const QString text = QString::fromLatin1(pdf.constData(), pdf.size());
  return static_cast<int>(text.count(QRegularExpression(QStringLiteral("/Type\\s*/Page[^s]"))));
}

TEST(ComparisonDifferences, AGroupWhoseTrialsDifferInProfileAndGainsGetsAWarningRow) {
  EngineConfig softer = sineConfig();
  softer.axes[0].pid.kp_Nm_per_rad *= 0.8;
  const std::string p1 = profileHashOfDefinition("sine 1"), p2 = profileHashOfDefinition("sine 2");
  // shoe-A: alike; shoe-B: another profile and softer gains.
  const std::vector<LoadedTrial> trials = {
      trialWith(1, sineConfig(), p1, "shoe-A"), trialWith(2, sineConfig(), p1, "shoe-A"),
      trialWith(3, sineConfig(), p1, "shoe-B"), trialWith(4, softer, p2, "shoe-B")};
  ComparisonOptions o;
  o.group_by = GroupBy::Footwear;
  const TrialComparison c = compareLoadedTrials(trials, o, nullptr);
  ComparisonTable table;
  table.setComparison(c);

  const QList<int> warnings = table.rowsOf(ComparisonTable::RowKind::Warning);
  ASSERT_EQ(warnings.size(), 1);
  EXPECT_EQ(table.rowGroup(warnings[0]), QStringLiteral("shoe-B"));
  EXPECT_TRUE(
      table.groupWarning(QStringLiteral("shoe-B")).contains(QStringLiteral("these trials differ in: profile, gains")))
      << table.groupWarning(QStringLiteral("shoe-B")).toStdString();
  EXPECT_TRUE(table.groupWarning(QStringLiteral("shoe-A")).isEmpty());
  // The warning sits right under its group's header.
  EXPECT_EQ(table.rowKind(warnings[0] - 1), ComparisonTable::RowKind::GroupHeader);

  const QList<int> rows = table.rowsOf(ComparisonTable::RowKind::Trial);
  ASSERT_EQ(rows.size(), 4);
  for (int r : rows) {
    EXPECT_TRUE(table.cellMarkedDiffering(r, ComparisonTable::ProfileColumn));
    EXPECT_TRUE(table.cellMarkedDiffering(r, ComparisonTable::GainsColumn));
    EXPECT_FALSE(table.cellMarkedDiffering(r, ComparisonTable::RigColumn));
    EXPECT_FALSE(table.cellMarkedDiffering(r, ComparisonTable::ControllerColumn));
    EXPECT_EQ(table.item(r, ComparisonTable::OutcomeColumn)->text(), QStringLiteral("stopped"));
    EXPECT_TRUE(table.item(r, ComparisonTable::RigColumn)->text().startsWith(QStringLiteral("digital twin")));
  }
  const int last = rows[3];
  EXPECT_EQ(table.rowTrial(last), 4);
  EXPECT_EQ(table.item(last, ComparisonTable::GainsColumn)->text(),
            QString::fromStdString(c.rows[3].setup[SetupAspect::Gains].text));
  EXPECT_NE(table.item(last, ComparisonTable::GainsColumn)->text(),
            table.item(rows[0], ComparisonTable::GainsColumn)->text());
  // The figures are where they were: the trial rows still carry the API's numbers.
  EXPECT_DOUBLE_EQ(table.value(last, ComparisonTable::columnOf(Joint::Ankle, ComparisonTable::SteadyRmse)),
                   radToDeg(c.rows[3].metrics.joints[0].metrics.steady_rmse_rad));
}

TEST(ComparisonDifferences, AlikeTrialsGetNoWarning) {
  const std::string p = profileHashOfDefinition("sine");
  const std::vector<LoadedTrial> trials = {trialWith(1, sineConfig(), p, "A"), trialWith(2, sineConfig(), p, "A")};
  ComparisonTable table;
  table.setComparison(compareLoadedTrials(trials, ComparisonOptions{}, nullptr));
  EXPECT_TRUE(table.rowsOf(ComparisonTable::RowKind::Warning).isEmpty());
  for (int r : table.rowsOf(ComparisonTable::RowKind::Trial))
    for (int col : {ComparisonTable::ProfileColumn, ComparisonTable::GainsColumn, ComparisonTable::RigColumn})
      EXPECT_FALSE(table.cellMarkedDiffering(r, col));
}

TEST(ComparisonDifferences, TheTrialsViewFlagsADifferenceAboveTheTable) {
  test::TrialsBench b;
  b.setInfo(QStringLiteral("Ana"), QStringLiteral("shoe-A"), {});
  b.runTrial(2.0);
  b.setLaw(PositionLaw::Adaptive);
  b.runTrial(2.0);
  TrialsView* view = b.window.trialsView();
  const auto trials = b.store()->listTrials();
  ASSERT_EQ(trials.size(), 2u);
  view->setGroupBy(GroupBy::Footwear);
  view->selectTrials({trials[0].id, trials[1].id});
  EXPECT_TRUE(view->differenceLabel()->isVisibleTo(view));  // the view is in a tab not shown
  EXPECT_TRUE(view->differenceLabel()->text().contains(QStringLiteral("differ in: gains, controller")))
      << view->differenceLabel()->text().toStdString();
  EXPECT_TRUE(
      view->comparisonTable()->groupWarning(QStringLiteral("shoe-A")).contains(QStringLiteral("gains, controller")));
  view->selectTrials({trials[0].id});
  EXPECT_FALSE(view->differenceLabel()->isVisibleTo(view));
}

TEST(PdfReportLayout, PlotsGoUnderTheirHeadingsTwoToAPageAtFullWidth) {
  PdfPlotLayout l;
  l.content_px = QSizeF(1027, 698);  // A4 landscape inside 12.7 mm margins at 96 dpi
  for (std::size_t m = 1; m <= 7; ++m) {
    const auto slots = layoutPdfPlots(m, l);
    ASSERT_EQ(slots.size(), m);
    EXPECT_EQ(slots.back().page + 1, static_cast<int>((m + 1) / 2)) << m << " plots";
    for (std::size_t i = 0; i < m; ++i) {
      const PdfPlotSlot& s = slots[i];
      EXPECT_EQ(s.page, static_cast<int>(i / 2));
      EXPECT_LE(s.heading.bottom(), s.plot.top() + 1e-9);  // the heading above its plot
      EXPECT_GE(s.plot.top(), 0.0);
      EXPECT_LE(s.plot.bottom(), l.content_px.height() + 1e-9);
      EXPECT_DOUBLE_EQ(s.plot.width(), l.content_px.width());
      // Big enough to read at the page's resolution: over 3 in tall, 10 in wide at 96 dpi.
      EXPECT_GT(s.plot.height(), 3.0 * kPdfReportDpi);
      EXPECT_GT(s.plot.width(), 10.0 * kPdfReportDpi);
      if (i % 2 == 1) {
        EXPECT_GE(s.heading.top(), slots[i - 1].plot.bottom());  // no overlap on a page
      }
    }
  }
  l.plots_per_page = 3;
  EXPECT_EQ(layoutPdfPlots(7, l).back().page, 2);
}

TEST(PdfReportLayout, TheReportHasATablePageThenOnePageForEveryTwoPlots) {
  TrialOverlayPlot overlay;
  GaitCyclePlot cycles;
  RmseBarChart bars;
  const std::vector<PdfReportPlot> three = {
      {QStringLiteral("Overlay"), &overlay}, {QStringLiteral("Gait cycles"), &cycles}, {QStringLiteral("RMSE"), &bars}};
  const PdfReport r3 = renderPdfReport(QStringLiteral("t"), QStringLiteral("<h1>Comparison</h1><p>x</p>"), three);
  EXPECT_EQ(r3.table_pages, 1);
  EXPECT_EQ(r3.plot_pages, 2);
  EXPECT_EQ(pdfPages(r3.bytes), 3);
  std::vector<PdfReportPlot> five = three;
  five.push_back(three[0]);
  five.push_back(three[1]);
  const PdfReport r5 = renderPdfReport(QStringLiteral("t"), QStringLiteral("<p>x</p>"), five);
  EXPECT_EQ(pdfPages(r5.bytes), 1 + 3);
}

TEST(PdfReportLayout, TheViewsPdfReportHoldsTheComparisonAndThePlotPages) {
  test::TrialsBench b;
  b.runTrial(2.0);
  b.runTrial(2.0);
  TrialsView* view = b.window.trialsView();
  const auto trials = b.store()->listTrials();
  view->selectTrials({trials[0].id, trials[1].id});
  const QString file = b.dir.filePath(QStringLiteral("report.pdf"));
  ASSERT_FALSE(view->exportPdfReport(file).has_value());
  QFile f(file);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const QByteArray bytes = f.readAll();
  EXPECT_TRUE(bytes.startsWith("%PDF"));
  const int pages = pdfPages(bytes);
  EXPECT_GE(pages, 3);  // the comparison (one page or more), then 3 plots on 2 pages
  EXPECT_LE(pages, 4);
}

}  // namespace
}  // namespace rrf::gui
