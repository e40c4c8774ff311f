#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QImage>
#include <QMenu>
#include <QMouseEvent>
#include <QScrollArea>
#include <QScrollBar>
#include <QTest>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <numbers>
#include <vector>

#include "plot/live_plot.hpp"

#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_scale_div.h>
#include <qwt_scale_widget.h>
#include <qwt_text.h>

#include "common/units.hpp"
#include "engine/engine_types.hpp"

namespace rrf::gui {
namespace {

constexpr double kRateHz = 1000.0;

double ankleAngle(double t) { return degToRad(25.0) * std::sin(2.0 * std::numbers::pi * 1.157 * t); }
double ankleTorque(double t) { return 3.0 * std::cos(2.0 * std::numbers::pi * 1.157 * t); }

class LivePlotTest : public ::testing::Test {
 protected:
  LivePlotTest() : model_(kRateHz) { feed(10'000); }  // 10 s

  void feed(std::size_t n) {
    std::vector<EngineSample> batch(n);
    for (std::size_t i = 0; i < n; ++i) {
      EngineSample& s = batch[i];
      s.cycle = next_cycle_++;
      s.t_s = static_cast<double>(s.cycle) / kRateHz;
      s.state = EngineState::Running;
      AxisSample& a = s.axes[jointIndex(Joint::Ankle)];
      a.joint_angle_rad = ankleAngle(s.t_s);
      a.ref_angle_rad = ankleAngle(s.t_s);
      a.torque_cmd_Nm = ankleTorque(s.t_s);
    }
    model_.onSamples(batch.data(), batch.size());
  }

  std::unique_ptr<LivePlot> makePlot() {
    auto plot = std::make_unique<LivePlot>(model_);
    plot->addCurve(Joint::Ankle, PlotChannel::Angle, QStringLiteral("ankle"), Qt::blue);
    plot->resize(800, 300);
    plot->show();
    QApplication::processEvents();
    return plot;
  }

  static std::size_t canvasWidth(const LivePlot& p) {
    return static_cast<std::size_t>(p.canvas()->contentsRect().width());
  }

  static QwtInterval xRange(const LivePlot& p) { return p.axisScaleDiv(QwtPlot::xBottom).interval(); }

  // One notch of the wheel at pos of the widget, delivered as QApplication delivers a wheel from the
  // window system: to the widget under the pointer, then to each parent in turn while nobody has
  // accepted it (a test cannot send a spontaneous event, and Qt propagates only those). Returns the
  // widget that accepted it, or null.
  static QWidget* wheelAt(QWidget* widget, QPoint pos) {
    const QPoint global = widget->mapToGlobal(pos);
    for (QWidget* w = widget; w != nullptr; w = w->isWindow() ? nullptr : w->parentWidget()) {
      QWheelEvent wheel(QPointF(w->mapFromGlobal(global)), QPointF(global), QPoint(), QPoint(0, 120), Qt::NoButton,
                        Qt::NoModifier, Qt::NoScrollPhase, false);
      wheel.ignore();
      QApplication::sendEvent(w, &wheel);
      if (wheel.isAccepted()) return w;
    }
    return nullptr;
  }

  // A left double-click as Qt delivers it: press, release (a click), double-click, release.
  static void doubleClickAt(QWidget* widget, QPoint pos) {
    QMouseEvent press(QEvent::MouseButtonPress, pos, Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(widget, &press);
    QMouseEvent release(QEvent::MouseButtonRelease, pos, Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(widget, &release);
    QMouseEvent dbl(QEvent::MouseButtonDblClick, pos, Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(widget, &dbl);
    QMouseEvent release2(QEvent::MouseButtonRelease, pos, Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
    QApplication::sendEvent(widget, &release2);
  }

  PlotDataModel model_;
  std::uint64_t next_cycle_ = 0;
};

TEST_F(LivePlotTest, RefreshDecimatesToTheCanvasWidth) {
  auto plot = makePlot();
  plot->refresh();
  const std::size_t width = canvasWidth(*plot);
  ASSERT_GT(width, 100u);
  ASSERT_LT(width, 800u);
  const std::size_t n = plot->curve(0)->dataSize();
  EXPECT_GT(n, 0u);
  EXPECT_LE(n, 4 * width);
  EXPECT_LT(n, 10'000u);  // the 10 s window holds 10,000 points
}

TEST_F(LivePlotTest, FollowsTheNewestDataOverTheWindow) {
  auto plot = makePlot();
  plot->setWindowSeconds(4.0);
  plot->refresh();
  EXPECT_DOUBLE_EQ(plot->viewEnd(), model_.latestT());
  EXPECT_DOUBLE_EQ(plot->viewStart(), model_.latestT() - 4.0);
  const QwtInterval x = plot->axisScaleDiv(QwtPlot::xBottom).interval();
  EXPECT_DOUBLE_EQ(x.maxValue(), model_.latestT());
  EXPECT_DOUBLE_EQ(x.minValue(), model_.latestT() - 4.0);

  feed(500);
  plot->refresh();
  EXPECT_DOUBLE_EQ(plot->viewEnd(), model_.latestT());
}

TEST_F(LivePlotTest, WindowIsClampedToTwoToSixtySeconds) {
  auto plot = makePlot();
  plot->setWindowSeconds(0.5);
  EXPECT_EQ(plot->windowSeconds(), 2.0);
  plot->setWindowSeconds(600.0);
  EXPECT_EQ(plot->windowSeconds(), 60.0);
  plot->setWindowSeconds(12.5);
  EXPECT_EQ(plot->windowSeconds(), 12.5);
}

TEST_F(LivePlotTest, PausedKeepsTheXRangeWhileDataArrives) {
  auto plot = makePlot();
  plot->refresh();
  const double t0 = plot->viewStart();
  const double t1 = plot->viewEnd();
  plot->setPaused(true);
  EXPECT_TRUE(plot->isPaused());
  feed(2000);
  plot->refresh();
  EXPECT_EQ(plot->viewStart(), t0);
  EXPECT_EQ(plot->viewEnd(), t1);
  EXPECT_EQ(plot->axisScaleDiv(QwtPlot::xBottom).interval().maxValue(), t1);
  EXPECT_GT(model_.latestT(), t1 + 1.9);

  plot->setPaused(false);  // resuming jumps to the newest data
  plot->refresh();
  EXPECT_DOUBLE_EQ(plot->viewEnd(), model_.latestT());
}

TEST_F(LivePlotTest, CursorReadoutShowsDtAndTheChangeInDegrees) {
  auto plot = makePlot();
  EXPECT_TRUE(plot->cursorReadout().isEmpty());
  plot->setCursorA(2.0);
  plot->setCursorB(2.25);
  ASSERT_TRUE(plot->cursorA().has_value());
  ASSERT_TRUE(plot->cursorB().has_value());
  const QString text = plot->cursorReadout();
  EXPECT_TRUE(text.contains(QStringLiteral("dt = 0.250 s"))) << text.toStdString();
  const double dv = radToDeg(ankleAngle(2.25) - ankleAngle(2.0));
  const QString expected = QStringLiteral("ankle: d = %1 deg").arg(QString::number(dv, 'f', 3));
  EXPECT_TRUE(text.contains(expected)) << text.toStdString() << " wanted " << expected.toStdString();

  plot->clearCursors();
  EXPECT_TRUE(plot->cursorReadout().isEmpty());
}

TEST_F(LivePlotTest, TrackerTextAtATimeGivesTheCurvesValueInDisplayUnits) {
  auto plot = makePlot();
  plot->addCurve(Joint::Ankle, PlotChannel::TorqueCmd, QStringLiteral("u_c"), Qt::red);
  const double t = 3.1234;  // between samples: the nearest, 3.123
  const QString text = plot->trackerTextAt(t);
  const QString angle = QString::number(radToDeg(ankleAngle(3.123)), 'f', 3);
  EXPECT_TRUE(text.contains(QStringLiteral("t = 3.123 s"))) << text.toStdString();
  EXPECT_TRUE(text.contains(QStringLiteral("ankle: %1 deg").arg(angle))) << text.toStdString();
  EXPECT_TRUE(text.contains(QStringLiteral("u_c: %1 N m").arg(QString::number(ankleTorque(3.123), 'g', 5))))
      << text.toStdString();

  ASSERT_TRUE(plot->displayValueAt(0, t).has_value());
  EXPECT_DOUBLE_EQ(*plot->displayValueAt(0, t), radToDeg(ankleAngle(3.123)));
  EXPECT_FALSE(plot->displayValueAt(0, 50.0).has_value());  // no data there
  EXPECT_TRUE(plot->trackerTextAt(50.0).contains(QStringLiteral("ankle: -")));
}

TEST_F(LivePlotTest, YAxisSaysDegreesAndAutoscaleCoversTheCurve) {
  auto plot = makePlot();
  EXPECT_TRUE(plot->axisTitle(QwtPlot::yLeft).text().contains(QStringLiteral("deg")));
  EXPECT_NE(plot->legend(), nullptr);
  plot->refresh();
  const QwtInterval y = plot->axisScaleDiv(QwtPlot::yLeft).interval();
  EXPECT_LE(y.minValue(), -24.9);  // the 25 deg sine, in degrees
  EXPECT_GE(y.maxValue(), 24.9);
  EXPECT_LT(y.maxValue(), 40.0);

  plot->addCurve(Joint::Ankle, PlotChannel::TorqueCmd, QString(), Qt::red);
  EXPECT_TRUE(plot->axisTitle(QwtPlot::yLeft).text().contains(QStringLiteral("N m")));
  EXPECT_EQ(plot->curve(1)->title().text(), QStringLiteral("ankle torque command"));
}

TEST_F(LivePlotTest, FixedYRangeTurnsAutoscaleOff) {
  auto plot = makePlot();
  plot->setYRange(-5.0, 5.0);
  EXPECT_FALSE(plot->autoscaleY());
  plot->refresh();
  const QwtInterval y = plot->axisScaleDiv(QwtPlot::yLeft).interval();
  EXPECT_EQ(y.minValue(), -5.0);
  EXPECT_EQ(y.maxValue(), 5.0);
}

TEST_F(LivePlotTest, AHiddenCurveIsNotDecimated) {
  auto plot = makePlot();
  plot->refresh();
  EXPECT_GT(plot->curve(0)->dataSize(), 0u);
  plot->setCurveVisible(0, false);
  plot->refresh();
  EXPECT_EQ(plot->curve(0)->dataSize(), 0u);
  EXPECT_FALSE(plot->trackerTextAt(3.0).contains(QStringLiteral("ankle")));
}

TEST_F(LivePlotTest, ClickSetsCursorAAndShiftClickCursorB) {
  auto plot = makePlot();
  plot->refresh();
  QWidget* canvas = plot->canvas();
  const auto click = [&](QPoint pos, Qt::KeyboardModifiers mods) {
    QMouseEvent press(QEvent::MouseButtonPress, pos, Qt::LeftButton, Qt::LeftButton, mods);
    QApplication::sendEvent(canvas, &press);
    QMouseEvent release(QEvent::MouseButtonRelease, pos, Qt::LeftButton, Qt::NoButton, mods);
    QApplication::sendEvent(canvas, &release);
  };
  click(QPoint(200, 100), Qt::NoModifier);
  ASSERT_TRUE(plot->cursorA().has_value());
  EXPECT_NEAR(*plot->cursorA(), plot->invTransform(QwtPlot::xBottom, 200), 1e-9);
  EXPECT_FALSE(plot->cursorB().has_value());
  click(QPoint(500, 100), Qt::ShiftModifier);
  ASSERT_TRUE(plot->cursorB().has_value());
  EXPECT_NEAR(*plot->cursorB(), plot->invTransform(QwtPlot::xBottom, 500), 1e-9);
  EXPECT_GT(*plot->cursorB(), *plot->cursorA());
  EXPECT_FALSE(plot->isPaused());  // a click is not a pan
}

TEST_F(LivePlotTest, DragPansAndPausesFollowing) {
  auto plot = makePlot();
  plot->refresh();
  const double t1 = plot->viewEnd();
  QWidget* canvas = plot->canvas();
  QMouseEvent press(QEvent::MouseButtonPress, QPoint(400, 100), Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(canvas, &press);
  QMouseEvent move(QEvent::MouseMove, QPoint(500, 100), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(canvas, &move);
  QMouseEvent release(QEvent::MouseButtonRelease, QPoint(500, 100), Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(canvas, &release);
  EXPECT_TRUE(plot->isPaused());
  EXPECT_FALSE(plot->cursorA().has_value());  // a drag is not a click
  EXPECT_LT(plot->viewEnd(), t1);             // dragged right: earlier data
  const double held = plot->viewEnd();
  feed(1000);
  plot->refresh();
  EXPECT_EQ(plot->viewEnd(), held);
}

TEST_F(LivePlotTest, WheelZoomPausesFollowing) {
  auto plot = makePlot();
  plot->refresh();
  const double span = plot->viewEnd() - plot->viewStart();
  bool notified = false;
  QObject::connect(plot.get(), &LivePlot::pausedChanged, [&](bool paused) { notified = paused; });
  QWheelEvent wheel(QPointF(300, 100), QPointF(300, 100), QPoint(), QPoint(0, 120), Qt::NoButton, Qt::NoModifier,
                    Qt::NoScrollPhase, false);
  QApplication::sendEvent(plot->canvas(), &wheel);
  EXPECT_TRUE(plot->isPaused());
  EXPECT_TRUE(notified);
  EXPECT_FALSE(plot->autoscaleY());
  plot->refresh();
  EXPECT_NE(plot->viewEnd() - plot->viewStart(), span);
  EXPECT_GT(plot->curve(0)->dataSize(), 0u);
}

TEST_F(LivePlotTest, WheelInAScrollAreaZoomsThatPlotOnlyAndLeavesThePageWhereItWas) {
  // The Live tab: plots in a scroll area that is shorter than they are, scrolled half-way.
  QScrollArea area;
  auto* page = new QWidget;
  auto* layout = new QVBoxLayout(page);
  std::array<LivePlot*, 2> plots{};
  for (auto& p : plots) {
    p = new LivePlot(model_, page);
    p->addCurve(Joint::Ankle, PlotChannel::Angle, QStringLiteral("ankle"), Qt::blue);
    p->setMinimumHeight(400);
    layout->addWidget(p);
  }
  area.setWidgetResizable(true);
  area.setWidget(page);
  area.resize(800, 500);
  area.show();
  QApplication::processEvents();
  for (auto* p : plots) p->refresh();
  QScrollBar* bar = area.verticalScrollBar();
  ASSERT_GT(bar->maximum(), 100);
  bar->setValue(bar->maximum() / 2);
  const int scrolled = bar->value();
  const QwtInterval x1 = xRange(*plots[0]);
  const QwtInterval x2 = xRange(*plots[1]);

  wheelAt(plots[0]->canvas(), plots[0]->canvas()->rect().center());

  EXPECT_EQ(bar->value(), scrolled);  // the page did not scroll
  const QwtInterval zoomed = xRange(*plots[0]);
  EXPECT_NE(zoomed.width(), x1.width());  // plot 1 zoomed
  EXPECT_TRUE(plots[0]->isPaused());
  EXPECT_EQ(xRange(*plots[1]), x2);  // plot 2 did not
  EXPECT_FALSE(plots[1]->isPaused());
  plots[1]->refresh();
  EXPECT_EQ(xRange(*plots[1]), x2);

  // Over the plot's axis the wheel zooms nothing and scrolls the page (so the page can still be
  // scrolled with the pointer over a plot; this also shows the event reaches the scroll area here).
  QWidget* axis = plots[0]->axisWidget(QwtPlot::xBottom);
  EXPECT_NE(wheelAt(axis, axis->rect().center()), nullptr);
  EXPECT_NE(bar->value(), scrolled);
  EXPECT_EQ(xRange(*plots[0]), zoomed);
}

TEST_F(LivePlotTest, DoubleClickAfterAZoomFollowsTheNewestDataAgain) {
  auto plot = makePlot();
  plot->refresh();
  wheelAt(plot->canvas(), QPoint(300, 100));
  ASSERT_TRUE(plot->isPaused());
  ASSERT_FALSE(plot->autoscaleY());
  feed(2000);
  plot->refresh();
  ASSERT_LT(plot->viewEnd(), model_.latestT() - 1.0);  // held while data arrived

  doubleClickAt(plot->canvas(), QPoint(300, 100));

  EXPECT_FALSE(plot->isPaused());
  EXPECT_TRUE(plot->autoscaleY());
  EXPECT_FALSE(plot->cursorA().has_value());  // the double-click's first click leaves no cursor behind
  plot->refresh();
  EXPECT_DOUBLE_EQ(plot->viewEnd(), model_.latestT());
  EXPECT_DOUBLE_EQ(plot->viewEnd() - plot->viewStart(), plot->windowSeconds());
}

TEST_F(LivePlotTest, DoubleClickKeepsTheCursorsThatWereSetBefore) {
  auto plot = makePlot();
  plot->refresh();
  plot->setCursorA(3.0);
  plot->setCursorB(4.0);
  doubleClickAt(plot->canvas(), QPoint(300, 100));
  ASSERT_TRUE(plot->cursorA().has_value());
  EXPECT_EQ(*plot->cursorA(), 3.0);
  ASSERT_TRUE(plot->cursorB().has_value());
  EXPECT_EQ(*plot->cursorB(), 4.0);
}

TEST_F(LivePlotTest, HomeKeyAfterAPanFollowsTheNewestDataAgain) {
  auto plot = makePlot();
  plot->refresh();
  QWidget* canvas = plot->canvas();
  QMouseEvent press(QEvent::MouseButtonPress, QPoint(400, 100), Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(canvas, &press);
  QMouseEvent move(QEvent::MouseMove, QPoint(500, 100), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(canvas, &move);
  QMouseEvent release(QEvent::MouseButtonRelease, QPoint(500, 100), Qt::LeftButton, Qt::NoButton, Qt::NoModifier);
  QApplication::sendEvent(canvas, &release);
  ASSERT_TRUE(plot->isPaused());

  QTest::keyClick(canvas, Qt::Key_Home);

  EXPECT_FALSE(plot->isPaused());
  EXPECT_TRUE(plot->autoscaleY());
  plot->refresh();
  EXPECT_DOUBLE_EQ(plot->viewEnd(), model_.latestT());
  EXPECT_TRUE(plot->toolTip().contains(QStringLiteral("Double-click or Home"))) << plot->toolTip().toStdString();
}

TEST_F(LivePlotTest, DeleteKeyClearsTheCursors) {
  auto plot = makePlot();
  plot->setCursorA(2.0);
  plot->setCursorB(2.5);
  int changes = 0;
  QObject::connect(plot.get(), &LivePlot::cursorsChanged, [&] { ++changes; });
  QTest::keyClick(plot->canvas(), Qt::Key_Delete);
  EXPECT_FALSE(plot->cursorA().has_value());
  EXPECT_FALSE(plot->cursorB().has_value());
  EXPECT_TRUE(plot->cursorReadout().isEmpty());
  EXPECT_EQ(changes, 1);
}

TEST_F(LivePlotTest, ContextMenuClearsTheCursorsAndFollowsAgain) {
  auto plot = makePlot();
  plot->refresh();
  plot->setCursorA(2.0);
  plot->setCursorB(2.5);
  wheelAt(plot->canvas(), QPoint(300, 100));
  ASSERT_TRUE(plot->isPaused());
  QMenu* menu = plot->contextMenu();
  ASSERT_NE(menu, nullptr);
  auto* clear = menu->findChild<QAction*>(QStringLiteral("action-clear-cursors"));
  auto* follow = menu->findChild<QAction*>(QStringLiteral("action-follow-latest"));
  ASSERT_NE(clear, nullptr);
  ASSERT_NE(follow, nullptr);
  EXPECT_TRUE(clear->text().contains(QStringLiteral("Clear A/B cursors")));

  clear->trigger();
  EXPECT_FALSE(plot->cursorA().has_value());
  EXPECT_FALSE(plot->cursorB().has_value());
  EXPECT_TRUE(plot->isPaused());  // clearing the cursors leaves the view alone

  follow->trigger();
  EXPECT_FALSE(plot->isPaused());
  EXPECT_TRUE(plot->autoscaleY());
}

TEST_F(LivePlotTest, PaintsTheCurveAndTheCursors) {
  auto plot = makePlot();
  plot->setCursorA(plot->viewStart() + 1.0);
  plot->refresh();
  plot->setCursorA(plot->viewStart() + 2.0);
  plot->refresh();
  QImage image(plot->size(), QImage::Format_ARGB32);
  image.fill(Qt::white);
  plot->render(&image);
  const auto count = [&](QRgb rgb) {
    int n = 0;
    for (int y = 0; y < image.height(); ++y) {
      for (int x = 0; x < image.width(); ++x) n += (image.pixel(x, y) & 0xffffffu) == (rgb & 0xffffffu) ? 1 : 0;
    }
    return n;
  };
  EXPECT_GT(count(QColor(Qt::blue).rgb()), 500);  // the curve: ~8 sine periods
  EXPECT_GT(count(QColor(200, 0, 0).rgb()), 50);  // cursor A's line
}

}  // namespace
}  // namespace rrf::gui
