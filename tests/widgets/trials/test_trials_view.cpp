// The Trials view over trials recorded from the UI: the comparison table carries exactly the numbers of
// hrec's comparison API, grouping changes its rows, a golden trial brings deviations, the gait-cycle
// view draws every cycle, the plots decimate only when painting, and every export writes its file.
#include <gtest/gtest.h>

#include <QFile>
#include <QFileInfo>
#include <QImage>
#include <QStandardPaths>
#include <cmath>

#include "common/units.hpp"
#include "trial/trial_comparison.hpp"
#include "trials/comparison_table.hpp"
#include "trials/decimated_curve.hpp"
#include "trials/gait_cycle_plot.hpp"
#include "trials/plot_export.hpp"
#include "trials/rmse_bar_chart.hpp"
#include "trials/trial_list_model.hpp"
#include "trials/trial_overlay_plot.hpp"
#include "trials_test_support.hpp"

namespace rrf::gui {
namespace {

using test::TrialsBench;
using Col = ComparisonTable::JointColumn;

// Three trials: pid on shoe-A, adaptive on shoe-A, pid on shoe-B (tags: a/b, b, a).
struct ThreeTrials : ::testing::Test {
  void SetUp() override {
    b.setInfo(QStringLiteral("Ana"), QStringLiteral("shoe-A"), {QStringLiteral("a"), QStringLiteral("b")});
    b.runTrial(9.0);
    b.setLaw(PositionLaw::Adaptive);
    b.setInfo(QStringLiteral("Ana"), QStringLiteral("shoe-A"), {QStringLiteral("b")});
    b.runTrial(9.0);
    b.setLaw(PositionLaw::Pid);
    b.setInfo(QStringLiteral("Ana"), QStringLiteral("shoe-B"), {QStringLiteral("a")});
    b.runTrial(9.0);
    const auto trials = b.store()->listTrials();
    ASSERT_EQ(trials.size(), 3u);
    for (const auto& t : trials) ids.push_back(t.id);
    view = b.window.trialsView();
  }
  TrialComparison expected(const std::vector<TrialId>& which, GroupBy g) {
    ComparisonOptions o;
    o.group_by = g;
    return compareTrials(*b.store(), which, o);
  }
  // Every number of the table against the API's comparison.
  void expectTableMatches(const TrialComparison& c) {
    const ComparisonTable* t = view->comparisonTable();
    const QList<int> trial_rows = t->rowsOf(ComparisonTable::RowKind::Trial);
    const QList<int> mean_rows = t->rowsOf(ComparisonTable::RowKind::Mean);
    const QList<int> sd_rows = t->rowsOf(ComparisonTable::RowKind::Sd);
    const QList<int> pct_rows = t->rowsOf(ComparisonTable::RowKind::PctOfRange);
    ASSERT_EQ(static_cast<std::size_t>(mean_rows.size()), c.groups.size());
    int k = 0;
    for (std::size_t gi = 0; gi < c.groups.size(); ++gi) {
      const ComparisonGroup& g = c.groups[gi];
      for (std::size_t r : g.rows) {
        const ComparisonRow& row = c.rows[r];
        const int tr = trial_rows[k++];
        EXPECT_EQ(t->rowTrial(tr), row.summary.id.value);
        EXPECT_EQ(t->rowGroup(tr).toStdString(), g.key);
        for (Joint j : kAllJoints) {
          const auto& m = row.metrics.joints[jointIndex(j)];
          if (!m.present) {
            EXPECT_TRUE(std::isnan(t->value(tr, ComparisonTable::columnOf(j, Col::SteadyRmse))));
            continue;
          }
          EXPECT_DOUBLE_EQ(t->value(tr, ComparisonTable::columnOf(j, Col::SteadyRmse)),
                           radToDeg(m.metrics.steady_rmse_rad));
          EXPECT_DOUBLE_EQ(t->value(tr, ComparisonTable::columnOf(j, Col::PctRange)), m.metrics.steady_pct_of_range);
          if (std::isfinite(m.metrics.swing_rmse_rad)) {
            EXPECT_DOUBLE_EQ(t->value(tr, ComparisonTable::columnOf(j, Col::SwingRmse)),
                             radToDeg(m.metrics.swing_rmse_rad));
          }
          const auto& d = row.deviation[jointIndex(j)];
          if (d && std::isfinite(d->delta_steady_rmse_rad)) {
            EXPECT_DOUBLE_EQ(t->value(tr, ComparisonTable::columnOf(j, Col::DeltaRmse)),
                             radToDeg(d->delta_steady_rmse_rad));
          } else {
            EXPECT_TRUE(std::isnan(t->value(tr, ComparisonTable::columnOf(j, Col::DeltaRmse))));
          }
        }
      }
      for (Joint j : kAllJoints) {
        const auto& s = g.joints[jointIndex(j)];
        if (s.steady_rmse_rad.n == 0) continue;
        EXPECT_DOUBLE_EQ(t->value(mean_rows[static_cast<int>(gi)], ComparisonTable::columnOf(j, Col::SteadyRmse)),
                         radToDeg(s.steady_rmse_rad.mean));
        if (std::isfinite(s.steady_rmse_rad.sd)) {
          EXPECT_DOUBLE_EQ(t->value(sd_rows[static_cast<int>(gi)], ComparisonTable::columnOf(j, Col::SteadyRmse)),
                           radToDeg(s.steady_rmse_rad.sd));
        } else {
          EXPECT_TRUE(
              std::isnan(t->value(sd_rows[static_cast<int>(gi)], ComparisonTable::columnOf(j, Col::SteadyRmse))));
        }
        EXPECT_DOUBLE_EQ(t->value(pct_rows[static_cast<int>(gi)], ComparisonTable::columnOf(j, Col::PctRange)),
                         s.pct_of_range);
      }
    }
    EXPECT_EQ(k, trial_rows.size());
  }

  TrialsBench b;
  std::vector<TrialId> ids;
  TrialsView* view = nullptr;
};

TEST_F(ThreeTrials, SelectingTwoTrialsFillsTheTableWithTheComparisonApisNumbers) {
  view->selectTrials({ids[0], ids[1]});
  ASSERT_EQ(view->selectedTrials(), (std::vector<TrialId>{ids[0], ids[1]}));
  const TrialComparison c = expected({ids[0], ids[1]}, GroupBy::Controller);
  ASSERT_EQ(c.groups.size(), 2u);  // pid, adaptive
  EXPECT_EQ(view->comparisonTable()->rowsOf(ComparisonTable::RowKind::Trial).size(), 2);
  expectTableMatches(c);
  // The trials really differ (so the comparison is not trivially equal).
  EXPECT_NE(c.rows[0].metrics.joints[0].metrics.steady_rmse_rad, c.rows[1].metrics.joints[0].metrics.steady_rmse_rad);
  // The bar chart shows the same figures.
  const auto& bars = view->barChart()->bars();
  ASSERT_EQ(bars.size(), 2u);
  EXPECT_DOUBLE_EQ(bars[0][0], radToDeg(c.rows[0].metrics.joints[0].metrics.steady_rmse_rad));
  EXPECT_DOUBLE_EQ(bars[1][1], radToDeg(c.rows[1].metrics.joints[1].metrics.steady_rmse_rad));
}

TEST_F(ThreeTrials, GroupingChangesTheRows) {
  view->selectTrials(ids);
  const auto headers = [&] { return view->comparisonTable()->rowsOf(ComparisonTable::RowKind::GroupHeader).size(); };
  EXPECT_EQ(headers(), 2);  // controller: pid, adaptive
  expectTableMatches(expected(ids, GroupBy::Controller));
  view->setGroupBy(GroupBy::Footwear);
  EXPECT_EQ(headers(), 2);  // shoe-A, shoe-B
  const TrialComparison by_shoe = expected(ids, GroupBy::Footwear);
  expectTableMatches(by_shoe);
  EXPECT_EQ(by_shoe.groups[0].key, "shoe-A");
  EXPECT_EQ(view->comparisonTable()->rowGroup(1), QStringLiteral("shoe-A"));
  view->setGroupBy(GroupBy::Tag);
  // Tags a (trials 1, 3) and b (trials 1, 2): trial 1 is in both groups.
  EXPECT_EQ(headers(), 2);
  EXPECT_EQ(view->comparisonTable()->rowsOf(ComparisonTable::RowKind::Trial).size(), 4);
  expectTableMatches(expected(ids, GroupBy::Tag));
  view->setGroupBy(GroupBy::None);
  EXPECT_EQ(headers(), 1);
  EXPECT_EQ(view->comparisonTable()->rowsOf(ComparisonTable::RowKind::Trial).size(), 3);
  expectTableMatches(expected(ids, GroupBy::None));
}

TEST_F(ThreeTrials, AGoldenTrialBringsTheDeviationsOfTheOthers) {
  view->selectTrials(ids);
  const ComparisonTable* t = view->comparisonTable();
  for (int r : t->rowsOf(ComparisonTable::RowKind::Trial))
    EXPECT_TRUE(std::isnan(t->value(r, ComparisonTable::columnOf(Joint::Ankle, Col::DeltaRmse))));
  ASSERT_FALSE(view->setGolden(ids[0]).has_value());
  EXPECT_EQ(goldenTrial(*b.store()), std::optional<TrialId>(ids[0]));
  EXPECT_EQ(view->selectedTrials(), ids);  // the selection survives the reload
  const TrialComparison c = expected(ids, GroupBy::Controller);
  ASSERT_EQ(c.baseline, std::optional<TrialId>(ids[0]));
  expectTableMatches(c);
  int with_deviation = 0;
  for (int r : t->rowsOf(ComparisonTable::RowKind::Trial)) {
    const double d = t->value(r, ComparisonTable::columnOf(Joint::Ankle, Col::DeltaRmse));
    if (t->rowTrial(r) == ids[0].value) {
      EXPECT_TRUE(t->item(r, 0)->text().contains(QStringLiteral("golden")));
    } else {
      EXPECT_TRUE(std::isfinite(d));
      ++with_deviation;
    }
  }
  EXPECT_EQ(with_deviation, 2);
  const auto* model = view->listModel();
  EXPECT_EQ(model->data(model->index(model->rowOf(ids[0]), TrialListModel::Golden)).toString(),
            QStringLiteral("golden"));
  // Editing the golden trial's tags keeps the mark.
  ASSERT_FALSE(view->editTrial(ids[0], QStringLiteral("new notes"), {QStringLiteral("x")}).has_value());
  EXPECT_EQ(goldenTrial(*b.store()), std::optional<TrialId>(ids[0]));
  EXPECT_EQ(b.store()->meta(ids[0]).notes, "new notes");
  EXPECT_EQ(b.store()->meta(ids[0]).tags, (std::vector<std::string>{"golden", "x"}));
  // Clearing it removes the deviations.
  ASSERT_FALSE(view->setGolden(std::nullopt).has_value());
  for (int r : t->rowsOf(ComparisonTable::RowKind::Trial))
    EXPECT_TRUE(std::isnan(t->value(r, ComparisonTable::columnOf(Joint::Ankle, Col::DeltaRmse))));
}

TEST_F(ThreeTrials, TheGaitCycleViewDrawsEveryCycleWithItsBandAndTheReference) {
  view->selectTrials({ids[1]});
  const GaitCycleSet cycles = trialGaitCycles(loadTrial(*b.store(), ids[1]));
  ASSERT_TRUE(cycles.joints[0].has_value());
  const std::size_t n = cycles.joints[0]->cycles.size();
  EXPECT_GE(n, 3u);  // 9 s trial, steady from 5 s, cycles of 0.864 s
  EXPECT_EQ(view->gaitCyclePlot()->cycleCurveCount(), n);
  EXPECT_TRUE(view->gaitCyclePlot()->hasBand());
  EXPECT_TRUE(view->gaitCyclePlot()->hasReference());
  view->gaitCyclePlot()->setJoint(Joint::Mtp);
  ASSERT_TRUE(cycles.joints[1].has_value());
  EXPECT_EQ(view->gaitCyclePlot()->cycleCurveCount(), cycles.joints[1]->cycles.size());
}

TEST_F(ThreeTrials, TheOverlayShowsTheAdaptiveEstimatesAsRecorded) {
  b.window.showTrialsView(true);
  view->selectTrials(ids);
  TrialOverlayPlot* p = view->overlayPlot();
  // Every quantity the plot can show is offered, the estimates among them.
  auto* box = view->findChild<QComboBox*>(QStringLiteral("trials-overlay-quantity"));
  ASSERT_NE(box, nullptr);
  ASSERT_EQ(static_cast<std::size_t>(box->count()), TrialOverlayPlot::allQuantities().size());
  const int psi_item = box->findData(static_cast<int>(TrialOverlayPlot::Quantity::Psi));
  ASSERT_GE(psi_item, 0);
  EXPECT_EQ(box->itemText(psi_item), QStringLiteral("psi^ estimate"));
  p->setQuantity(TrialOverlayPlot::Quantity::Psi);
  ASSERT_EQ(p->curves().size(), 3u);
  EXPECT_TRUE(p->title().text().contains(QStringLiteral("psi^")));
  // The adaptive trial's (the second) psi^ moves during the trial; the PID trials' stays at psi_0.
  const auto samples = b.store()->loadSamples(ids[1]);
  double lo = 1e9, hi = -1e9;
  for (const auto& s : samples)
    if (s.state == EngineState::Running) {
      lo = std::min(lo, s.axes[0].estimates.psi);
      hi = std::max(hi, s.axes[0].estimates.psi);
    }
  EXPECT_GT(hi, lo);
  const SignalBuffer& sig = p->curves()[1]->signal();
  double slo = 1e9, shi = -1e9;
  for (std::size_t i = 0; i < sig.size(); ++i) {
    slo = std::min(slo, sig.v(i));
    shi = std::max(shi, sig.v(i));
  }
  EXPECT_DOUBLE_EQ(slo, lo);
  EXPECT_DOUBLE_EQ(shi, hi);
}

TEST_F(ThreeTrials, TheOverlayDrawsEachTrialDecimatedWhenPaintedWithoutThinningTheData) {
  b.window.showTrialsView(true);
  view->selectTrials(ids);
  TrialOverlayPlot* p = view->overlayPlot();
  EXPECT_EQ(p->quantity(), TrialOverlayPlot::Quantity::Error);
  EXPECT_EQ(p->curves().size(), 3u);  // the three trials' errors
  p->setQuantity(TrialOverlayPlot::Quantity::Angle);
  ASSERT_EQ(p->curves().size(), 4u);  // the reference and three trials
  p->replot();
  (void)p->grab();  // paints the plot (offscreen, repaint() may not)
  const double columns = p->canvas()->width();
  for (const DecimatedCurve* c : p->curves()) {
    EXPECT_GT(c->signal().size(), 9000u);
    EXPECT_GT(c->paints(), 0u);
    EXPECT_LE(static_cast<double>(c->lastPaintedPoints()), 4.0 * columns + 2.0);
    EXPECT_GT(c->lastPaintedPoints(), 0u);
  }
  // Zoomed in on 0.2 s, every sample there is drawn.
  p->setAxisScale(QwtPlot::xBottom, 6.0, 6.2);
  p->replot();
  (void)p->grab();
  for (const DecimatedCurve* c : p->curves()) EXPECT_GE(c->lastPaintedPoints(), 200u);
}

bool startsWith(const QString& file, const QByteArray& magic) {
  QFile f(file);
  return f.open(QIODevice::ReadOnly) && f.read(magic.size()) == magic;
}

QByteArray readAll(const QString& file) {
  QFile f(file);
  return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

TEST_F(ThreeTrials, ExportsWriteEveryFile) {
  view->selectTrials({ids[0], ids[2]});
  const QString dir = b.dir.path();
  QStringList files;
  for (PlotFileFormat f : {PlotFileFormat::Png, PlotFileFormat::Svg, PlotFileFormat::Pdf})
    ASSERT_FALSE(view->exportPlots(dir, f, &files).has_value());
  ASSERT_EQ(files.size(), 9);
  for (const QString& f : files) {
    EXPECT_GT(QFileInfo(f).size(), 1000) << f.toStdString();
    if (f.endsWith(QStringLiteral(".png"))) {
      EXPECT_TRUE(startsWith(f, QByteArray("\x89PNG\r\n\x1a\n", 8))) << f.toStdString();
      EXPECT_EQ(QImage(f).size(), QSize(900, 520));
    }
    if (f.endsWith(QStringLiteral(".svg"))) {
      EXPECT_TRUE(readAll(f).contains("<svg")) << f.toStdString();
    }
    if (f.endsWith(QStringLiteral(".pdf"))) {
      EXPECT_TRUE(startsWith(f, "%PDF-")) << f.toStdString();
    }
  }

  const QString comparison = dir + QStringLiteral("/comparison.csv");
  ASSERT_FALSE(view->exportComparisonCsv(comparison).has_value());
  const QList<QByteArray> lines = readAll(comparison).trimmed().split('\n');
  const TrialComparison c = *view->comparison();
  // Header, one line per trial and joint present, one per group and joint present.
  std::size_t expected_lines = 1;
  for (const auto& r : c.rows)
    for (const auto& j : r.metrics.joints) expected_lines += j.present ? 1 : 0;
  for (const auto& g : c.groups)
    for (const auto& j : g.joints) expected_lines += j.steady_rmse_rad.n > 0 ? 1 : 0;
  EXPECT_EQ(static_cast<std::size_t>(lines.size()), expected_lines);
  EXPECT_TRUE(lines[0].startsWith("row_kind,"));

  QStringList csvs;
  ASSERT_FALSE(view->exportSelectedSamplesCsv(dir, &csvs).has_value());
  ASSERT_EQ(csvs.size(), 2);
  for (int i = 0; i < 2; ++i) {
    const QList<QByteArray> rows = readAll(csvs[i]).trimmed().split('\n');
    EXPECT_EQ(static_cast<std::uint64_t>(rows.size()), 1 + b.store()->listTrials()[i == 0 ? 0 : 2].sample_count);
    EXPECT_TRUE(rows[0].startsWith("cycle,t_s,"));
  }

  const QString html = dir + QStringLiteral("/report.html");
  ASSERT_FALSE(view->exportHtmlReport(html).has_value());
  const QByteArray h = readAll(html);
  EXPECT_TRUE(h.contains("<html")) << h.left(200).toStdString();
  EXPECT_TRUE(h.contains("report_files/overlay.png"));
  EXPECT_TRUE(startsWith(dir + QStringLiteral("/report_files/gait-cycles.png"), QByteArray("\x89PNG", 4)));
  const QString pdf = dir + QStringLiteral("/report.pdf");
  ASSERT_FALSE(view->exportPdfReport(pdf).has_value());
  EXPECT_TRUE(startsWith(pdf, "%PDF-"));
  EXPECT_GT(QFileInfo(pdf).size(), 20000);  // the plots are in it
}

TEST_F(ThreeTrials, AnExportThatCannotWriteSaysWhichFileAndWhy) {
  view->selectTrials({ids[0]});
  const QString missing = b.dir.filePath(QStringLiteral("no/such/folder/comparison.csv"));
  const auto err = view->exportComparisonCsv(missing);
  ASSERT_TRUE(err.has_value());
  EXPECT_TRUE(err->contains(missing)) << err->toStdString();
  const auto err2 = view->exportPlots(b.dir.filePath(QStringLiteral("nope")), PlotFileFormat::Png);
  ASSERT_TRUE(err2.has_value());
  EXPECT_TRUE(err2->contains(QStringLiteral("overlay.png"))) << err2->toStdString();
  view->selectTrials({});
  const auto err3 = view->exportComparisonCsv(b.dir.filePath(QStringLiteral("c.csv")));
  ASSERT_TRUE(err3.has_value());
  EXPECT_TRUE(err3->contains(QStringLiteral("no trials are selected")));
}

}  // namespace
}  // namespace rrf::gui
