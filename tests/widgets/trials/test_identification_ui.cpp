// Identification in the Trials view, on excitation trials recorded on the twin into a temporary
// workspace (rrf-trial run --reference chirp, the operator's own path): the fit runs off the GUI
// thread, reporting progress while the event loop goes on, and finishes with a result that lands in the
// side-by-side table and saves as a twin file that loads back; Cancel stops it within a bounded wait;
// a trial that cannot be fitted gives a message naming it; the side-by-side table marks a change larger
// than the combined uncertainty; the hysteresis tab draws the measured and the model's transmission
// error with the series' points.
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QElapsedTimer>
#include <QFile>
#include <QLabel>
#include <QListWidget>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include "plot/qwt_cxx20.hpp"  // before any Qwt series header

#include <qwt_plot_curve.h>

#include "common/units.hpp"
#include "identify/trial_identification.hpp"
#include "trial_cli.hpp"
#include "trials/hysteresis_plot.hpp"
#include "trials/hysteresis_view.hpp"
#include "trials/identification_results.hpp"
#include "trials/identification_worker.hpp"
#include "trials/identified_params_table.hpp"
#include "trials/identify_dialog.hpp"
#include "trials/trials_view.hpp"
#include "trials/workspace.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::gui {
namespace {

// Two 5 s chirps of the ankle (seeds 1 and 2), recorded once for the whole suite.
class IdentificationUi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new QTemporaryDir;
    path_ = new QString(dir_->filePath(QStringLiteral("ident.rrfw")));
    std::ostringstream out, err;
    const int rc = cli::runTrialCli(
        {"run", "--reference", "chirp", "--band", "0.2,3", "--amplitude", "15", "--excitation-period", "5",
         "--duration", "5", "--trials", "2", "--workspace", path_->toStdString(), "--format", "json"},
        out, err);
    ASSERT_EQ(rc, 0) << err.str();
  }
  static void TearDownTestSuite() {
    delete path_;
    delete dir_;
    path_ = nullptr;
    dir_ = nullptr;
  }

  void SetUp() override {
    ASSERT_FALSE(workspace.open(*path_));
    for (const TrialSummary& t : workspace.store()->listTrials()) ids.push_back(t.id);
    ASSERT_EQ(ids.size(), 2u);
    view = std::make_unique<TrialsView>(workspace);
    view->resize(1366, 720);
    view->show();
    view->selectTrials(ids);
  }
  void TearDown() override { view.reset(); }

  // The dialog on the selection, for a quick fit of the ankle.
  IdentifyDialog* dialog(int max_iterations) {
    IdentifyDialog* d = view->openIdentifyDialog();
    EXPECT_NE(d, nullptr);
    d->iterationsBox()->setValue(max_iterations);
    d->setJoints({Joint::Ankle});
    return d;
  }

  static QTemporaryDir* dir_;
  static QString* path_;
  Workspace workspace;
  std::vector<TrialId> ids;
  std::unique_ptr<TrialsView> view;
};

QTemporaryDir* IdentificationUi::dir_ = nullptr;
QString* IdentificationUi::path_ = nullptr;

TEST_F(IdentificationUi, FitRunsOffTheGuiThreadWithProgressAndFinishesWithAResult) {
  EXPECT_TRUE(view->identifyButton()->isEnabled());
  IdentifyDialog* d = dialog(3);
  ASSERT_NE(d, nullptr);
  EXPECT_TRUE(d->isVisible());
  EXPECT_FALSE(d->isModal());
  EXPECT_EQ(d->fitList()->count(), 2);
  // The prior is the twin the first trial recorded.
  EXPECT_EQ(static_cast<IdentifyDialog::PriorSource>(d->priorBox()->currentData().toInt()),
            IdentifyDialog::PriorSource::RecordedTwin);
  d->setHeldOut(ids[1]);
  QSignalSpy progress(d->job(), &IdentificationJob::progress);
  QSignalSpy finished(d->job(), &IdentificationJob::finished);
  QSignalSpy failed(d->job(), &IdentificationJob::failed);
  // A 5 ms timer on the GUI thread: it keeps firing while the fit runs (the longest gap between two of
  // its ticks is far below the fit's duration).
  int ticks = 0;
  qint64 last_tick_ms = 0, longest_gap_ms = 0;
  QElapsedTimer clock;
  clock.start();
  QTimer tick;
  QObject::connect(&tick, &QTimer::timeout, [&] {
    ++ticks;
    longest_gap_ms = std::max(longest_gap_ms, clock.elapsed() - last_tick_ms);
    last_tick_ms = clock.elapsed();
  });
  tick.start(5);
  QTest::mouseClick(d->identifyButton(), Qt::LeftButton);
  EXPECT_TRUE(d->fitRunning());
  EXPECT_FALSE(d->identifyButton()->isEnabled());
  EXPECT_TRUE(d->cancelButton()->isEnabled());
  // The click returned at once: the fit runs on its own thread while this thread's event loop goes on.
  ASSERT_TRUE(finished.wait(180000)) << d->messageLabel()->text().toStdString();
  tick.stop();
  const qint64 fit_ms = clock.elapsed();
  EXPECT_EQ(failed.count(), 0);
  EXPECT_GT(ticks, 0);
  std::cout << "fit of a 5 s trial (3 iterations, held-out prediction): " << fit_ms << " ms, " << ticks
            << " timer ticks on the GUI thread meanwhile, longest gap " << longest_gap_ms << " ms\n";
  EXPECT_LT(longest_gap_ms, std::max<qint64>(2000, fit_ms / 2));
  EXPECT_GE(progress.count(), 1);
  EXPECT_EQ(d->job()->progressReports(), progress.count());
  EXPECT_EQ(d->job()->lastProgress().joint, Joint::Ankle);
  EXPECT_EQ(d->job()->lastProgress().max_iterations, 3);
  EXPECT_LE(d->job()->lastProgress().iteration, 3);
  EXPECT_EQ(d->progressBar()->maximum(), 3);

  const auto result = d->lastResult();
  ASSERT_TRUE(result);
  EXPECT_FALSE(result->cancelled);
  ASSERT_EQ(result->joints.size(), 1u);
  EXPECT_EQ(result->joints[0].fit.joint, Joint::Ankle);
  ASSERT_EQ(result->fitted.size(), 1u);
  EXPECT_EQ(result->fitted[0].trial_id, ids[0].value);
  ASSERT_TRUE(result->held_out);
  EXPECT_EQ(result->held_out->trial_id, ids[1].value);
  EXPECT_EQ(d->reportView()->toPlainText().toStdString(), identificationReportText(*result));
  EXPECT_TRUE(d->saveButton()->isEnabled());

  // In the side-by-side table: one column, each parameter's value and standard error.
  ASSERT_EQ(view->identificationResults().size(), 1u);
  const IdentifiedParamsTable* table = d->paramsTable();
  ASSERT_EQ(table->resultCount(), 1u);
  for (const IdentifiedParameter& p : result->joints[0].fit.params) {
    const int row = table->rowOf(Joint::Ankle, QString::fromStdString(p.key));
    ASSERT_GE(row, 0) << p.key;
    const QTableWidgetItem* cell = table->item(row, IdentifiedParamsTable::resultColumn(0));
    ASSERT_NE(cell, nullptr);
    EXPECT_DOUBLE_EQ(cell->data(Qt::UserRole).toDouble(), p.value);
    EXPECT_DOUBLE_EQ(cell->data(IdentifiedParamsTable::StdErrorRole).toDouble(), p.std_error);
    EXPECT_FALSE(table->changeMarked(row, IdentifiedParamsTable::resultColumn(0)));
  }

  // Saved, it is a twin file with the identified parameters, and it loads back as a second column equal
  // to the first (nothing marked).
  const QString file = dir_->filePath(QStringLiteral("identified.json"));
  ASSERT_FALSE(d->saveIdentifiedTwin(file));
  QFile f(file);
  ASSERT_TRUE(f.open(QIODevice::ReadOnly));
  const RigTwinParams back = parseTwinParams(f.readAll().toStdString(), "identified.json");
  EXPECT_EQ(twinParamsToJson(back), twinParamsToJson(result->identified));
  ASSERT_FALSE(d->loadIdentifiedTwin(file));
  ASSERT_EQ(table->resultCount(), 2u);
  for (const IdentifiedParameter& p : result->joints[0].fit.params) {
    const int row = table->rowOf(Joint::Ankle, QString::fromStdString(p.key));
    const QTableWidgetItem* cell = table->item(row, IdentifiedParamsTable::resultColumn(1));
    ASSERT_NE(cell, nullptr) << p.key;
    EXPECT_NEAR(cell->data(Qt::UserRole).toDouble(), p.value, 1e-9 * std::abs(p.value)) << p.key;
    EXPECT_FALSE(table->changeMarked(row, IdentifiedParamsTable::resultColumn(1))) << p.key;
  }
}

TEST_F(IdentificationUi, CancelStopsTheFitWithinABoundedWait) {
  IdentifyDialog* d = dialog(500);
  ASSERT_NE(d, nullptr);
  QSignalSpy finished(d->job(), &IdentificationJob::finished);
  QTest::mouseClick(d->identifyButton(), Qt::LeftButton);
  ASSERT_TRUE(d->fitRunning());
  QTest::mouseClick(d->cancelButton(), Qt::LeftButton);
  EXPECT_TRUE(d->job()->cancelRequested());
  EXPECT_FALSE(d->cancelButton()->isEnabled());
  ASSERT_TRUE(finished.wait(60000)) << d->messageLabel()->text().toStdString();
  const auto result = d->lastResult();
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->cancelled);
  ASSERT_FALSE(result->joints.empty());
  EXPECT_LT(result->joints[0].fit.iterations, 500);
  EXPECT_FALSE(d->fitRunning());
  EXPECT_TRUE(d->identifyButton()->isEnabled());
  EXPECT_NE(d->messageLabel()->text().indexOf(QStringLiteral("cancelled")), -1);
  // A cancelled fit is not compared.
  EXPECT_EQ(view->identificationResults().size(), 0u);
}

TEST_F(IdentificationUi, ATrialThatCannotBeFittedGivesAMessageNamingIt) {
  // The chirps drove the ankle only: the MTP is not enabled in them.
  IdentifyDialog* d = dialog(3);
  ASSERT_NE(d, nullptr);
  d->setFitTrials({ids[0]});
  d->setJoints({Joint::Mtp});
  QSignalSpy failed(d->job(), &IdentificationJob::failed);
  QTest::mouseClick(d->identifyButton(), Qt::LeftButton);
  ASSERT_TRUE(failed.wait(60000));
  const QString message = failed.at(0).at(0).toString();
  EXPECT_NE(message.indexOf(QStringLiteral("#%1").arg(ids[0].value)), -1) << message.toStdString();
  EXPECT_EQ(d->messageLabel()->text(), message);
  EXPECT_FALSE(d->lastResult());
  EXPECT_FALSE(d->fitRunning());
  EXPECT_TRUE(d->identifyButton()->isEnabled());

  // A trial the workspace does not have: the store's error, named.
  IdentificationJob job;
  QSignalSpy job_failed(&job, &IdentificationJob::failed);
  IdentificationRequest r;
  r.fit_trials = {TrialId{9999}};
  r.joints = {Joint::Ankle};
  r.options.max_iterations = 2;
  ASSERT_TRUE(job.start(workspace.store(), r));
  ASSERT_TRUE(job_failed.wait(60000));
  EXPECT_NE(job.error().indexOf(QStringLiteral("#9999")), -1) << job.error().toStdString();

  // Nothing to fit: refused before it starts.
  d->setFitTrials({});
  IdentificationRequest none;
  const auto why = d->buildRequest(none);
  ASSERT_TRUE(why);
  EXPECT_FALSE(d->startFit() == std::nullopt);
}

IdentifiedParameter param(const char* key, double value, double se, ParameterStatus s) {
  IdentifiedParameter p;
  p.key = key;
  p.unit = "N m";
  p.prior = 1.0;
  p.value = value;
  p.std_error = se;
  p.status = s;
  return p;
}

TEST(IdentifiedParamsTableTest, ShowsValuesSideBySideAndMarksAChangeLargerThanTheCombinedUncertainty) {
  ParameterColumn before{
      QStringLiteral("before"),
      {{Joint::Ankle,
        {param("ccm.a", 1.0, 0.01, ParameterStatus::Identified), param("ccm.b", 2.0, 0.1, ParameterStatus::Identified),
         param("ccm.c", 3.0, 0.0, ParameterStatus::Fixed)}}}};
  ParameterColumn after{QStringLiteral("after re-routing"),
                        {{Joint::Ankle,
                          {param("ccm.a", 1.2, 0.01, ParameterStatus::Identified),
                           param("ccm.b", 2.1, 0.1, ParameterStatus::PoorlyDetermined),
                           param("ccm.c", 3.0, 0.0, ParameterStatus::Fixed)}}}};
  IdentifiedParamsTable table;
  table.setColumns({before, after});
  ASSERT_EQ(table.resultCount(), 2u);
  ASSERT_EQ(table.rowCount(), 3);
  const int a = table.rowOf(Joint::Ankle, QStringLiteral("ccm.a"));
  const int b = table.rowOf(Joint::Ankle, QStringLiteral("ccm.b"));
  const int c = table.rowOf(Joint::Ankle, QStringLiteral("ccm.c"));
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_GE(c, 0);
  EXPECT_EQ(table.rowOf(Joint::Mtp, QStringLiteral("ccm.a")), -1);
  const int c0 = IdentifiedParamsTable::resultColumn(0);
  const int c1 = IdentifiedParamsTable::resultColumn(1);
  EXPECT_EQ(table.item(a, IdentifiedParamsTable::UnitColumn)->text(), QStringLiteral("N m"));
  EXPECT_TRUE(table.cellText(a, c0).startsWith(QStringLiteral("1 \u00b1 0.01 (identified)")))
      << table.cellText(a, c0).toStdString();
  EXPECT_TRUE(table.cellText(a, c1).contains(QStringLiteral("1.2 \u00b1 0.01")));
  EXPECT_TRUE(table.cellText(a, c1).contains(QStringLiteral("+20.0 %")));
  EXPECT_TRUE(table.cellText(b, c1).contains(QStringLiteral("poorly")));
  EXPECT_TRUE(table.cellText(c, c0).contains(QStringLiteral("fixed")));
  EXPECT_DOUBLE_EQ(table.item(a, c1)->data(Qt::UserRole).toDouble(), 1.2);
  // 0.2 against sqrt(0.01^2 + 0.01^2): marked; 0.1 against sqrt(0.1^2 + 0.1^2): not; the baseline never.
  EXPECT_TRUE(table.changeMarked(a, c1));
  EXPECT_TRUE(table.item(a, c1)->font().bold());
  EXPECT_FALSE(table.changeMarked(b, c1));
  EXPECT_FALSE(table.changeMarked(c, c1));
  EXPECT_FALSE(table.changeMarked(a, c0));
  // Fixed parameters are greyed.
  EXPECT_EQ(table.item(c, c1)->foreground().color(), QColor(140, 140, 140));
  EXPECT_TRUE(IdentifiedParamsTable::significantChange(before.joints[0].second[0], after.joints[0].second[0]));
  EXPECT_FALSE(IdentifiedParamsTable::significantChange(before.joints[0].second[1], after.joints[0].second[1]));
}

TEST_F(IdentificationUi, HysteresisTabDrawsMeasuredAndModelWithTheSeriesPoints) {
  HysteresisView* h = view->hysteresisView();
  ASSERT_NE(h, nullptr);
  QSignalSpy updated(h, &HysteresisView::seriesUpdated);
  view->showHysteresis();
  ASSERT_TRUE(h->isVisible());
  ASSERT_TRUE(updated.count() > 0 || updated.wait(60000));
  const HysteresisPlot* plot = h->plot();
  ASSERT_TRUE(plot->series()) << h->statusLabel()->text().toStdString();
  std::cout << "hysteresis of a 5 s trial: " << h->lastComputeMs() << " ms off the GUI thread\n";

  // The series the plot holds is the one hysteresisOf gives for the trial with its recorded twin.
  const TrialMeta meta = workspace.store()->meta(ids[0]);
  const RigTwinParams twin = parseTwinParams(meta.twin_params_json, "trial");
  const AxisRecord record =
      axisRecordOf(workspace.store()->loadSamples(ids[0]), Joint::Ankle, meta.rate_hz, twin.ankle, "trial");
  const HysteresisSeries expected = hysteresisOf(record, twin.ankle, FitOptions{});
  const HysteresisSeries& s = *plot->series();
  ASSERT_EQ(s.t_s.size(), expected.t_s.size());
  ASSERT_EQ(plot->curves().size(), 2u);
  ASSERT_NE(plot->measuredCurve(), nullptr);
  ASSERT_NE(plot->modelCurve(), nullptr);
  const auto finite = [&](std::size_t i) {
    return std::isfinite(s.joint_angle_rad[i]) && std::isfinite(s.transmission_error_measured_rad[i]) &&
           std::isfinite(s.transmission_error_model_rad[i]);
  };
  std::size_t n = 0;
  for (std::size_t i = 0; i < s.t_s.size(); ++i) n += finite(i) ? 1u : 0u;
  ASSERT_GT(n, 1000u);
  EXPECT_EQ(static_cast<std::size_t>(plot->measuredCurve()->dataSize()), n);
  EXPECT_EQ(static_cast<std::size_t>(plot->modelCurve()->dataSize()), n);
  std::size_t k = 0;
  for (std::size_t i = 0; i < s.t_s.size(); i += 1) {
    if (!finite(i)) continue;
    if (k % 250 == 0) {
      const QPointF m = plot->measuredCurve()->sample(static_cast<int>(k));
      const QPointF md = plot->modelCurve()->sample(static_cast<int>(k));
      EXPECT_DOUBLE_EQ(m.x(), radToDeg(expected.joint_angle_rad[i]));
      EXPECT_DOUBLE_EQ(m.y(), radToDeg(expected.transmission_error_measured_rad[i]));
      EXPECT_DOUBLE_EQ(md.y(), radToDeg(expected.transmission_error_model_rad[i]));
    }
    ++k;
  }

  // Against the velocity: two curves again; the friction torque: the model alone.
  QComboBox* axes = h->axesBox();
  axes->setCurrentIndex(axes->findData(static_cast<int>(HysteresisPlot::Axes::ErrorVsVelocity)));
  Q_EMIT axes->activated(axes->currentIndex());
  EXPECT_EQ(plot->curves().size(), 2u);
  axes->setCurrentIndex(axes->findData(static_cast<int>(HysteresisPlot::Axes::FrictionVsDisplacement)));
  Q_EMIT axes->activated(axes->currentIndex());
  ASSERT_EQ(plot->curves().size(), 1u);
  EXPECT_EQ(plot->modelCurve()->sample(0).y(), plot->modelCurve()->sample(0).y());  // finite
  // One excitation period (the chirp's 5 s sweep): only its points.
  QComboBox* window = h->windowBox();
  ASSERT_GE(window->count(), 2) << "the trial recorded its period";
  window->setCurrentIndex(1);
  Q_EMIT window->activated(1);
  std::size_t in_first = 0;
  for (std::size_t i = 0; i < s.t_s.size(); ++i)
    if (s.t_s[i] >= 0.0 && s.t_s[i] < 5.0 && std::isfinite(s.joint_angle_rad[i]) &&
        std::isfinite(s.friction_torque_model_Nm[i]))
      ++in_first;
  EXPECT_EQ(static_cast<std::size_t>(plot->modelCurve()->dataSize()), in_first);
  // Selecting the same trials again keeps the series and the window.
  view->selectTrials(ids);
  EXPECT_EQ(window->currentIndex(), 1);
  ASSERT_NE(plot->modelCurve(), nullptr);
  EXPECT_EQ(static_cast<std::size_t>(plot->modelCurve()->dataSize()), in_first);

  // Exported like the other plots.
  const QString png = dir_->filePath(QStringLiteral("hysteresis.png"));
  EXPECT_FALSE(exportPlot(*plot, png, PlotFileFormat::Png, QSize(900, 520)));
  EXPECT_TRUE(QFile::exists(png));
}

}  // namespace
}  // namespace rrf::gui

namespace rrf::gui {
namespace {

// The Identify button and the Hysteresis tab leave the Trials view as narrow as the smallest screen the
// workbench supports (1366 px wide, test_window_fits_screen.cpp).
TEST(IdentificationUiLayout, TheTrialsViewStillFitsA1366PxScreen) {
  QTemporaryDir dir;
  Workspace workspace;
  ASSERT_FALSE(workspace.open(dir.filePath(QStringLiteral("w.rrfw"))));
  TrialsView view(workspace);
  view.resize(1366, 700);
  view.show();
  QApplication::processEvents();
  std::cout << "Trials view minimum " << view.minimumSizeHint().width() << " x " << view.minimumSizeHint().height()
            << ", hysteresis page " << view.hysteresisView()->minimumSizeHint().width() << "\n";
  EXPECT_LE(view.minimumSizeHint().width(), 1366);
  EXPECT_LE(view.hysteresisView()->minimumSizeHint().width(), 360);
}

}  // namespace
}  // namespace rrf::gui
