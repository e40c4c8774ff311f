// The main window fits an operator's screen: at 1366x768 and 1920x1080 (less a window manager's title
// bar and panel) its minimum size fits, every panel's controls can be reached without scrolling sideways,
// no label or tab title is cut, and at 1920x1080 all five live plots are on screen at once.
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QDockWidget>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QTabBar>
#include <QTest>

#include "plot/live_plot.hpp"
#include "window/window_test_support.hpp"

namespace rrf::gui {
namespace {

struct ScreenCase {
  int width;
  int height;
};

// The screen less what a window manager takes: a 30 px title bar and a 32 px panel.
QSize usable(const ScreenCase& c) { return {c.width, c.height - 62}; }

class WindowFitsScreen : public ::testing::TestWithParam<ScreenCase> {};

// The docks' labels that are one line must show their whole text; wrapped ones their whole height.
void expectNoLabelCut(QWidget* root, const std::string& where) {
  for (QLabel* l : root->findChildren<QLabel*>()) {
    if (!l->isVisibleTo(root) || l->text().isEmpty() || !l->pixmap(Qt::ReturnByValue).isNull()) continue;
    if (l->wordWrap()) {
      EXPECT_GE(l->height(), l->heightForWidth(l->width()))
          << where << ": wrapped label cut at the bottom: " << l->text().toStdString();
    } else {
      EXPECT_GE(l->width(), l->minimumSizeHint().width()) << where << ": label cut: " << l->text().toStdString();
    }
  }
}

TEST_P(WindowFitsScreen, EveryPanelFitsAndNothingIsCut) {
  const QSize room = usable(GetParam());
  Bench b;
  b.window.resize(room);
  QApplication::processEvents();
  const QSize min = b.window.minimumSizeHint().expandedTo(b.window.minimumSize());
  EXPECT_LE(min.width(), room.width());
  EXPECT_LE(min.height(), room.height());
  EXPECT_EQ(b.window.size(), room) << "the window grew past the screen";
  // The E-STOP is in the window.
  const QRect estop(b.window.eStopButton()->mapTo(&b.window, QPoint(0, 0)), b.window.eStopButton()->size());
  EXPECT_TRUE(b.window.rect().contains(estop));

  for (QDockWidget* d : b.window.findChildren<QDockWidget*>()) {
    d->show();
    d->raise();  // its tab in front
    QApplication::processEvents();
    const std::string where = d->windowTitle().toStdString() + " at " + std::to_string(GetParam().width);
    EXPECT_TRUE(b.window.rect().contains(QRect(d->mapTo(&b.window, QPoint(0, 0)), d->size()))) << where;
    // Panels scroll up and down when the screen is short, never sideways.
    if (auto* area = qobject_cast<QScrollArea*>(d->widget())) {
      EXPECT_EQ(area->horizontalScrollBar()->maximum(), 0)
          << where << ": needs " << area->widget()->minimumSizeHint().width() << " px, has "
          << area->viewport()->width();
    }
    // Every control lies inside the dock, left to right.
    for (QWidget* w : d->widget()->findChildren<QWidget*>()) {
      if (!w->isVisibleTo(d) ||
          !(qobject_cast<QAbstractButton*>(w) || qobject_cast<QLineEdit*>(w) || qobject_cast<QComboBox*>(w)))
        continue;
      const QRect r(w->mapTo(d, QPoint(0, 0)), w->size());
      EXPECT_GE(r.left(), 0) << where << ": " << w->objectName().toStdString();
      EXPECT_LE(r.right(), d->width()) << where << ": " << w->objectName().toStdString() << " "
                                       << w->metaObject()->className();
    }
    expectNoLabelCut(d->widget(), where);
  }
  // The dock tabs show their whole titles.
  for (QTabBar* bar : b.window.findChildren<QTabBar*>(QString(), Qt::FindDirectChildrenOnly)) {
    EXPECT_EQ(bar->elideMode(), Qt::ElideNone);
    for (int i = 0; i < bar->count(); ++i)
      EXPECT_GE(bar->tabRect(i).width(), bar->fontMetrics().horizontalAdvance(bar->tabText(i)))
          << bar->tabText(i).toStdString();
  }
}

TEST_P(WindowFitsScreen, TheRigPanelOfACanRigFits) {
  // The default rig's panel has more to say (the drive table, the bus, the deadlines) than the twin's.
  SessionOptions o;
  o.realtime_thread = false;
  o.rig = hw::RigKind::VirtualCan;
  WorkbenchSession session(o);
  MainWindow window(session, QStringLiteral(RRF_RESOURCES_DIR));
  window.resize(usable(GetParam()));
  window.show();
  for (int i = 0; i < 20; ++i) {  // the drives come up, the panel fills
    session.engine().runCycles(33);
    window.frame();
  }
  auto* rig = window.findChild<QDockWidget*>(QStringLiteral("dock-rig"));
  ASSERT_NE(rig, nullptr);
  rig->raise();
  QApplication::processEvents();
  auto* area = qobject_cast<QScrollArea*>(rig->widget());
  ASSERT_NE(area, nullptr);
  EXPECT_EQ(area->horizontalScrollBar()->maximum(), 0)
      << "needs " << area->widget()->minimumSizeHint().width() << " px, has " << area->viewport()->width();
  expectNoLabelCut(area->widget(), "Rig (virtual CAN)");
}

TEST_P(WindowFitsScreen, TheFivePlotsAreOnScreenAtFullHd) {
  if (GetParam().width < 1920)
    GTEST_SKIP() << "all five at once are asked of 1920x1080; at 1366x768 View > Plots chooses which";
  Bench b;
  b.window.resize(usable(GetParam()));
  QApplication::processEvents();
  auto* live = b.window.findChild<QScrollArea*>(QStringLiteral("live-plots"));
  ASSERT_NE(live, nullptr);
  EXPECT_EQ(live->verticalScrollBar()->maximum(), 0);
  EXPECT_EQ(live->horizontalScrollBar()->maximum(), 0);
  int area = 0;
  for (LivePlot* p : b.window.plots()) {
    ASSERT_TRUE(p->isVisible());
    const QRect r(p->mapTo(live->viewport(), QPoint(0, 0)), p->size());
    EXPECT_TRUE(live->viewport()->rect().contains(r)) << p->title().text().toStdString();
    EXPECT_GE(p->canvas()->height(), 150) << p->title().text().toStdString();
    area += p->width() * p->height();
  }
  // The plots get most of the screen.
  EXPECT_GT(area, usable(GetParam()).width() * usable(GetParam()).height() / 2);
}

TEST_P(WindowFitsScreen, ResetLayoutBringsEverythingBack) {
  Bench b;
  b.window.resize(usable(GetParam()));
  for (QDockWidget* d : b.window.findChildren<QDockWidget*>()) d->hide();
  b.window.plotActions()[3]->setChecked(false);
  EXPECT_FALSE(b.window.plots()[3]->isVisibleTo(&b.window));
  b.window.resetLayout();
  QApplication::processEvents();
  for (QDockWidget* d : b.window.findChildren<QDockWidget*>())
    EXPECT_FALSE(d->isHidden()) << d->windowTitle().toStdString();
  for (LivePlot* p : b.window.plots()) EXPECT_TRUE(p->isVisibleTo(&b.window));
}

INSTANTIATE_TEST_SUITE_P(Screens, WindowFitsScreen, ::testing::Values(ScreenCase{1366, 768}, ScreenCase{1920, 1080}),
                         [](const ::testing::TestParamInfo<ScreenCase>& i) {
                           return std::to_string(i.param.width) + "x" + std::to_string(i.param.height);
                         });

}  // namespace
}  // namespace rrf::gui
