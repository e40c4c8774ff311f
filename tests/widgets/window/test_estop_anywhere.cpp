// The E-stop works whatever the GUI has open. Each test starts a trial on the twin, opens something that
// takes the keyboard or the mouse (a file dialog, a message box, a menu, a combo list, a spin box being
// edited, a modeless dialog), presses Esc or clicks an E-STOP, lets one GUI frame's worth of engine cycles
// run, and requires the engine faulted by the E-stop with zero torque on both joints.
//
// Clicks go through the window system's path (QTest on the QWindow), where Qt blocks windows behind a
// modal dialog and hands clicks to an open popup; a click sent straight to a widget would skip both.
#include <gtest/gtest.h>

#include <QAbstractSpinBox>
#include <QApplication>
#include <QComboBox>
#include <QDialog>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QLineEdit>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <QToolBar>
#include <functional>

#include "panels/gains_panel.hpp"
#include "window/estop_guard.hpp"
#include "window/window_test_support.hpp"

namespace rrf::gui {
namespace {

// One GUI frame after the key or the click: the engine's cycles of one frame, then the frame itself.
void oneFrame(Bench& b) {
  b.session.engine().runCycles(static_cast<std::uint64_t>(b.cyclesPerFrame()));
  b.window.frame();
}

void expectEStopped(Bench& b) {
  const EngineStatus s = b.session.engine().status();
  EXPECT_EQ(s.state, EngineState::Faulted);
  ASSERT_TRUE(s.last_trip.has_value());
  EXPECT_EQ(s.last_trip->cause, TripCause::EStop);
  for (Joint j : kAllJoints) {
    const auto& u = b.session.data().buffer(j, PlotChannel::TorqueCmd);
    ASSERT_GT(u.size(), 0u);
    EXPECT_EQ(u.v(u.size() - 1), 0.0) << jointName(j);
  }
}

void clickThroughWindowSystem(QWidget* target) {
  QWidget* top = target->window();
  ASSERT_NE(top->windowHandle(), nullptr);
  const QPoint at = target->mapTo(top, target->rect().center());
  QTest::mouseClick(top->windowHandle(), Qt::LeftButton, Qt::NoModifier, at);
}

// Runs `inside` once the modal dialog opened by `open` is up, inside its own event loop (as a user
// sees it); fails the test if none opens.
void whileModalIsOpen(const std::function<void()>& open, const std::function<void(QWidget*)>& inside) {
  bool ran = false;
  auto* poll = new QTimer;
  QObject::connect(poll, &QTimer::timeout, poll, [&] {
    QWidget* modal = QApplication::activeModalWidget();
    if (modal == nullptr || !modal->isVisible()) return;
    poll->stop();
    ran = true;
    inside(modal);
    // Whatever is left open closes, so the dialog's loop returns.
    if (QApplication::activeModalWidget() == modal) static_cast<QDialog*>(modal)->reject();
  });
  poll->start(5);
  open();
  delete poll;
  EXPECT_TRUE(ran) << "no modal dialog opened";
}

QAction* action(MainWindow& w, const char* name) { return w.findChild<QAction*>(QString::fromUtf8(name)); }

TEST(EStopAnywhere, EscapeInAFileDialogStopsTheTrial) {
  Bench b;
  b.startTrial();
  b.run(300);
  QAction* open = action(b.window, "action-open-workspace");
  ASSERT_NE(open, nullptr);
  whileModalIsOpen([&] { open->trigger(); },
                   [&](QWidget* modal) {
                     EXPECT_NE(qobject_cast<QFileDialog*>(modal), nullptr);
                     QTest::keyClick(modal->focusWidget() ? modal->focusWidget() : modal, Qt::Key_Escape);
                     oneFrame(b);
                     expectEStopped(b);
                   });
}

TEST(EStopAnywhere, TheFileDialogCarriesAnEStopThatWorks) {
  Bench b;
  b.startTrial();
  b.run(300);
  whileModalIsOpen([&] { action(b.window, "action-open-workspace")->trigger(); },
                   [&](QWidget* modal) {
                     auto* dialog = qobject_cast<QDialog*>(modal);
                     ASSERT_NE(dialog, nullptr);
                     QPushButton* strip = EStopGuard::stripButton(dialog);
                     ASSERT_NE(strip, nullptr);
                     EXPECT_TRUE(strip->isVisible());
                     // It has a band of its own: the dialog's own widgets start below it.
                     for (QWidget* child : dialog->findChildren<QWidget*>(QString(), Qt::FindDirectChildrenOnly)) {
                       if (child == strip || !child->isVisible()) continue;
                       EXPECT_GE(child->geometry().top(), strip->geometry().bottom())
                           << child->metaObject()->className();
                     }
                     // The main window's E-STOP is behind the modal dialog: a click there is blocked by Qt.
                     clickThroughWindowSystem(b.window.eStopButton());
                     oneFrame(b);
                     EXPECT_EQ(b.session.engine().status().state, EngineState::Running);
                     clickThroughWindowSystem(strip);
                     oneFrame(b);
                     expectEStopped(b);
                   });
}

TEST(EStopAnywhere, AMessageBoxCarriesTheEStopAndEscapeStops) {
  for (const bool by_key : {true, false}) {
    SCOPED_TRACE(by_key ? "Esc" : "click on the box's E-STOP");
    Bench b;
    b.startTrial();
    b.run(300);
    whileModalIsOpen([&] { QMessageBox::warning(&b.window, QStringLiteral("Something"), QStringLiteral("A message")); },
                     [&](QWidget* modal) {
                       auto* box = qobject_cast<QMessageBox*>(modal);
                       ASSERT_NE(box, nullptr);
                       if (by_key)
                         QTest::keyClick(box, Qt::Key_Escape);
                       else
                         clickThroughWindowSystem(EStopGuard::stripButton(box));
                       oneFrame(b);
                       expectEStopped(b);
                     });
  }
}

TEST(EStopAnywhere, WithAMenuOpenTheEStopButtonAndEscapeWork) {
  for (const bool by_key : {true, false}) {
    SCOPED_TRACE(by_key ? "Esc" : "click on E-STOP");
    Bench b;
    b.startTrial();
    b.run(300);
    QMenu* file = b.window.menuBar()->findChildren<QMenu*>().front();
    file->popup(b.window.mapToGlobal(QPoint(10, 30)));
    ASSERT_TRUE(QTest::qWaitForWindowExposed(file));
    ASSERT_EQ(QApplication::activePopupWidget(), file);
    if (by_key)
      QTest::keyClick(file, Qt::Key_Escape);
    else
      clickThroughWindowSystem(b.window.eStopButton());
    oneFrame(b);
    expectEStopped(b);
    EXPECT_EQ(QApplication::activePopupWidget(), nullptr);
  }
}

TEST(EStopAnywhere, WithAComboListOpenTheEStopButtonAndEscapeWork) {
  for (const bool by_key : {true, false}) {
    SCOPED_TRACE(by_key ? "Esc" : "click on E-STOP");
    Bench b;
    b.startTrial();
    b.run(300);
    QComboBox* law = b.window.controlPanel()->lawBox();
    law->showPopup();
    QWidget* popup = QApplication::activePopupWidget();
    ASSERT_NE(popup, nullptr);
    if (by_key)
      QTest::keyClick(popup->focusWidget() ? popup->focusWidget() : popup, Qt::Key_Escape);
    else
      clickThroughWindowSystem(b.window.eStopButton());
    oneFrame(b);
    expectEStopped(b);
  }
}

TEST(EStopAnywhere, EscapeWhileASpinBoxIsEditedStops) {
  Bench b;
  b.startTrial();
  b.run(300);
  auto* spin = b.window.findChild<QDoubleSpinBox*>(QStringLiteral("plot-window-seconds"));
  ASSERT_NE(spin, nullptr);
  spin->setFocus();
  QTest::keyClicks(spin, QStringLiteral("12"));
  QTest::keyClick(spin, Qt::Key_Escape);
  oneFrame(b);
  expectEStopped(b);
}

TEST(EStopAnywhere, EscapeInAModelessDialogStops) {
  Bench b;
  b.startTrial();
  b.run(300);
  auto* dialog = new QDialog(&b.window);
  dialog->setAttribute(Qt::WA_DeleteOnClose);
  auto* edit = new QLineEdit(dialog);
  dialog->show();
  ASSERT_TRUE(QTest::qWaitForWindowExposed(dialog));
  EXPECT_NE(EStopGuard::stripButton(dialog), nullptr);
  QTest::keyClick(edit, Qt::Key_Escape);
  oneFrame(b);
  expectEStopped(b);
}

TEST(EStopAnywhere, EscapeInADialogWhileIdleOnlyClosesIt) {
  // No torque can be on: Esc does what it does in any dialog, and the engine stays ready to arm.
  Bench b;
  whileModalIsOpen([&] { QMessageBox::information(&b.window, QStringLiteral("Note"), QStringLiteral("Idle")); },
                   [&](QWidget* modal) { QTest::keyClick(modal, Qt::Key_Escape); });
  oneFrame(b);
  EXPECT_EQ(b.session.engine().status().state, EngineState::Idle);
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);
}

TEST(EStopAnywhere, TheContextMenuCannotHideTheEStopNorCanARestart) {
  QTemporaryDir dir;
  QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, dir.path());  // not the user's own settings
  {
    Bench b;
    // Everything the main window's context menu (right-click on a toolbar or a dock title) can hide.
    std::unique_ptr<QMenu> menu(b.window.createPopupMenu());
    ASSERT_NE(menu, nullptr);
    int hidden = 0;
    for (QAction* a : menu->actions())
      if (a->isCheckable() && a->isChecked()) {
        a->trigger();
        ++hidden;
      }
    EXPECT_GT(hidden, 0);
    for (QToolBar* t : b.window.findChildren<QToolBar*>()) t->hide();
    EXPECT_TRUE(b.window.eStopButton()->isVisible());
    const QRect on_window(b.window.eStopButton()->mapTo(&b.window, QPoint(0, 0)), b.window.eStopButton()->size());
    EXPECT_TRUE(b.window.rect().contains(on_window));
    b.window.close();  // idle: saves the layout with everything hidden
  }
  Bench again;  // the restart
  EXPECT_TRUE(again.window.eStopButton()->isVisible());
  again.startTrial();
  again.run(300);
  clickThroughWindowSystem(again.window.eStopButton());
  oneFrame(again);
  expectEStopped(again);
}

}  // namespace
}  // namespace rrf::gui
