// Offscreen GUI tests of the workbench window over the digital twin. The engine runs on a simulated
// clock stepped by the test (engine.runCycles) so each test is deterministic; window.frame() is what
// the 30 Hz timer does.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QListWidget>
#include <QPushButton>
#include <QSettings>
#include <QTemporaryDir>
#include <QTest>
#include <cmath>
#include <fstream>
#include <numbers>

#include "panels/control_panel.hpp"
#include "panels/gains_panel.hpp"
#include "panels/profile_panel.hpp"
#include "panels/status_panel.hpp"
#include "plot/qwt_cxx20.hpp"
// (before any Qwt series header)
#include <qwt_plot_curve.h>

#include "plot/live_plot.hpp"
#include "window/main_window.hpp"
#include "window/window_test_support.hpp"

namespace rrf::gui {
namespace {

TEST(WorkbenchWindow, StartingATrialFromTheUiFillsTheCurves) {
  Bench b;
  b.startTrial();
  b.run(2000);
  const auto& angle = b.session.data().buffer(Joint::Ankle, PlotChannel::Angle);
  EXPECT_GE(angle.size(), 2000u);
  for (auto* p : b.window.plots()) {
    std::size_t points = 0;
    for (std::size_t i = 0; i < p->curveCount(); ++i) points += p->curve(i)->dataSize();
    EXPECT_GT(points, 0u) << p->title().text().toStdString();
  }
  EXPECT_NE(b.window.statusPanel()->stateText().indexOf(QStringLiteral("running")), -1);
}

TEST(WorkbenchWindow, EscapeIsTheEStopAndStopsTheTrial) {
  Bench b;
  b.startTrial();
  b.run(500);
  // The shortcut is application-wide: it fires whichever widget of the active window has the focus.
  QApplication::setActiveWindow(&b.window);
  ASSERT_TRUE(QTest::qWaitForWindowActive(&b.window));
  QWidget* focus = QApplication::focusWidget() ? QApplication::focusWidget() : &b.window;
  QTest::keyClick(focus, Qt::Key_Escape);
  b.run(66);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Faulted);
  ASSERT_TRUE(b.session.engine().status().last_trip.has_value());
  EXPECT_EQ(b.session.engine().status().last_trip->cause, TripCause::EStop);
  const auto& u = b.session.data().buffer(Joint::Ankle, PlotChannel::TorqueCmd);
  EXPECT_EQ(u.v(u.size() - 1), 0.0);
  EXPECT_NE(b.window.statusPanel()->tripText().indexOf(QStringLiteral("E-stop")), -1);
  EXPECT_TRUE(b.window.controlPanel()->resetButton()->isEnabled());
  EXPECT_FALSE(b.window.controlPanel()->armButton()->isEnabled());
}

TEST(WorkbenchWindow, ModeSwitchDuringARunIsBumpless) {
  Bench b;
  b.startTrial();
  b.run(5000);
  const auto& u = b.session.data().buffer(Joint::Ankle, PlotChannel::TorqueCmd);
  auto maxStep = [&](std::size_t from, std::size_t to) {
    double m = 0.0;
    for (std::size_t i = from + 1; i < to; ++i) m = std::max(m, std::abs(u.v(i) - u.v(i - 1)));
    return m;
  };
  const std::size_t before = u.size();
  const double pid_alone = maxStep(before - 1000, before);
  QComboBox* law = b.window.controlPanel()->lawBox();
  law->setCurrentIndex(1);
  Q_EMIT law->activated(1);  // as a user choosing "Robust adaptive"
  b.run(1000);
  EXPECT_TRUE(b.window.controlPanel()->lastError().isEmpty()) << b.window.controlPanel()->lastError().toStdString();
  const double at_switch = maxStep(before, before + 25);
  SCOPED_TRACE("step at the switch " + std::to_string(at_switch) + " N m, PID alone " + std::to_string(pid_alone) +
               ", adaptive alone " + std::to_string(maxStep(before + 100, u.size())));
  // The handover moves the command no more per cycle than the two laws do on their own.
  EXPECT_LE(at_switch, std::max(pid_alone, maxStep(before + 100, u.size())) + 0.05);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
}

TEST(WorkbenchWindow, GainChangedLiveIsAppliedByTheEngine) {
  Bench b;
  b.startTrial();
  b.run(500);
  GainsPanel* g = b.window.gainsPanel();
  g->setCurrentJoint(Joint::Ankle);
  ASSERT_TRUE(g->setFieldForTest(QStringLiteral("K"), 20.0));  // Table 2's 18 -> 20 command units/deg
  ASSERT_TRUE(g->apply()) << g->lastError().toStdString();
  b.run(33);
  // The engine took it (0.1 N m per unit x 57.3 deg/rad x 20) and logged it at a cycle boundary.
  EXPECT_NEAR(b.session.engine().acceptedConfig().axes[0].pid.kp_Nm_per_rad, 0.1 * 180.0 / std::numbers::pi * 20.0,
              1e-9);
  bool logged = false;
  for (int i = 0; i < b.window.eventLog()->count(); ++i)
    logged = logged || b.window.eventLog()->item(i)->text().contains(QStringLiteral("applied: PID gains (ankle)"));
  EXPECT_TRUE(logged);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Running);  // the run went on
  // A rejected value says why and leaves the applied gains alone.
  ASSERT_TRUE(g->setFieldForTest(QStringLiteral("K"), -1.0));
  EXPECT_FALSE(g->apply());
  EXPECT_FALSE(g->lastError().isEmpty());
  EXPECT_NEAR(b.session.engine().acceptedConfig().axes[0].pid.kp_Nm_per_rad, 0.1 * 180.0 / std::numbers::pi * 20.0,
              1e-9);
}

TEST(WorkbenchWindow, EventsAreLogged) {
  Bench b;
  b.startTrial();
  b.run(100);
  bool running = false;
  for (int i = 0; i < b.window.eventLog()->count(); ++i)
    running = running || b.window.eventLog()->item(i)->text().contains(QStringLiteral("engine running"));
  EXPECT_TRUE(running);
}

TEST(WorkbenchWindow, SettingsAndLayoutPersist) {
  QTemporaryDir dir;
  QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, dir.path());  // not the user's own settings
  {
    Bench b;
    auto* spin = b.window.findChild<QDoubleSpinBox*>(QStringLiteral("plot-window-seconds"));
    ASSERT_NE(spin, nullptr);
    spin->setValue(25.0);
    b.window.close();  // saves geometry, dock layout and the plot window
  }
  Bench again;
  EXPECT_DOUBLE_EQ(again.window.plots()[0]->windowSeconds(), 25.0);
}

TEST(WorkbenchWindow, PauseActionFollowsAPlotPausedByZoomAndResumesAll) {
  Bench b;
  b.startTrial();
  b.run(500);
  b.window.plots()[2]->setPaused(true);  // as a wheel zoom does
  // (found by name: the window has other checkable actions, e.g. the Rig menu's)
  QAction* pause = b.window.findChild<QAction*>(QStringLiteral("action-pause-plots"));
  ASSERT_NE(pause, nullptr);
  EXPECT_TRUE(pause->isChecked());
  pause->setChecked(false);  // "Resume plots"
  for (auto* p : b.window.plots()) EXPECT_FALSE(p->isPaused());
}

TEST(WorkbenchWindow, ScreenshotWritesAPng) {
  Bench b;
  b.startTrial();
  b.run(1000);
  QTemporaryDir dir;
  const QString file = dir.filePath(QStringLiteral("shot.png"));
  ASSERT_TRUE(b.window.saveScreenshot(file));
  QImage img(file);
  EXPECT_GT(img.width(), 100);
  EXPECT_GT(img.height(), 100);
}

}  // namespace
}  // namespace rrf::gui
