#include "window/estop_guard.hpp"

#include <QApplication>
#include <QDialog>
#include <QKeyEvent>
#include <QMouseEvent>
#include <QPushButton>
#include <QWidget>

namespace rrf::gui {
namespace {

constexpr const char* kStripName = "estop-strip";
constexpr int kStripHeight = 34;

QString stripStyle() {
  return QStringLiteral(
      "QPushButton { background: #c62828; color: white; font-weight: bold; border: none; }"
      "QPushButton:pressed { background: #8e0000; }");
}

}  // namespace

EStopGuard::EStopGuard(std::function<void()> press, std::function<bool()> torque_may_be_on, QWidget* main_window)
    : QObject(main_window),
      press_(std::move(press)),
      torque_may_be_on_(std::move(torque_may_be_on)),
      main_window_(main_window) {
  // The desktop's native file dialog runs its own loop outside Qt and could carry no E-STOP strip.
  QCoreApplication::setAttribute(Qt::AA_DontUseNativeDialogs, true);
  qApp->installEventFilter(this);
}

EStopGuard::~EStopGuard() { qApp->removeEventFilter(this); }

QPushButton* EStopGuard::stripButton(const QDialog* dialog) {
  return dialog->findChild<QPushButton*>(QString::fromUtf8(kStripName), Qt::FindDirectChildrenOnly);
}

void EStopGuard::press() {
  ++presses_;
  press_();
}

void EStopGuard::addStrip(QDialog* dialog) {
  if (stripButton(dialog) != nullptr) return;
  auto* b = new QPushButton(tr("E-STOP (Esc)"), dialog);
  b->setObjectName(QString::fromUtf8(kStripName));
  b->setToolTip(tr("Software emergency stop: torque off at once, whatever this dialog is doing"));
  b->setStyleSheet(stripStyle());
  // Never the dialog's default button and never in the Tab chain: Enter must not press it by accident.
  b->setAutoDefault(false);
  b->setDefault(false);
  b->setFocusPolicy(Qt::NoFocus);
  connect(b, &QPushButton::clicked, this, &EStopGuard::press);
  // The dialog's layout is laid out inside its contents rect: moving that rect's top down by the strip
  // leaves the strip a band of its own, whatever the layout is.
  const QMargins m = dialog->contentsMargins();
  dialog->setContentsMargins(m.left(), m.top() + kStripHeight, m.right(), m.bottom());
  b->setGeometry(0, 0, dialog->width(), kStripHeight);
  b->raise();
  b->show();
}

bool EStopGuard::clickIsOnMainButton(const QPoint& global_pos) const {
  if (main_button_ == nullptr || !main_button_->isVisible()) return false;
  // A click inside the open popup is the popup's (a menu item over the button, say).
  if (QWidget* popup = QApplication::activePopupWidget(); popup != nullptr && popup->geometry().contains(global_pos))
    return false;
  const QRect r(main_button_->mapToGlobal(QPoint(0, 0)), main_button_->size());
  return r.contains(global_pos);
}

bool EStopGuard::eventFilter(QObject* watched, QEvent* event) {
  switch (event->type()) {
    case QEvent::Polish:
      // Before the dialog is first sized and shown, so its size includes the strip.
      if (auto* d = qobject_cast<QDialog*>(watched); d != nullptr && d->isWindow()) addStrip(d);
      break;
    case QEvent::Resize:
      if (auto* d = qobject_cast<QDialog*>(watched))
        if (QPushButton* b = stripButton(d)) b->setGeometry(0, 0, d->width(), kStripHeight);
      break;
    case QEvent::KeyPress: {
      const auto* k = static_cast<QKeyEvent*>(event);
      if (k->key() != Qt::Key_Escape || (k->modifiers() & ~Qt::KeypadModifier) != Qt::NoModifier) break;
      // One key press is offered to the focus widget and then to its parents, each time through this
      // filter: it presses the E-stop once.
      if (event == last_key_event_ && k->timestamp() == last_key_timestamp_) break;
      last_key_event_ = event;
      last_key_timestamp_ = k->timestamp();
      auto* w = qobject_cast<QWidget*>(watched);
      const bool in_main_window = w != nullptr && w->window() == main_window_ &&
                                  QApplication::activePopupWidget() == nullptr &&
                                  QApplication::activeModalWidget() == nullptr;
      if (in_main_window || torque_may_be_on_()) press();
      // Not consumed: the dialog, menu or list also closes, as Esc asks.
      break;
    }
    case QEvent::MouseButtonPress:
    case QEvent::MouseButtonDblClick: {
      if (QApplication::activePopupWidget() == nullptr) break;
      const auto* m = static_cast<QMouseEvent*>(event);
      if (!clickIsOnMainButton(m->globalPos())) break;
      press();
      // The popup would take the click to close itself; close it and keep the click.
      for (int i = 0; i < 8 && QApplication::activePopupWidget() != nullptr; ++i)
        QApplication::activePopupWidget()->close();
      return true;
    }
    default:
      break;
  }
  return QObject::eventFilter(watched, event);
}

}  // namespace rrf::gui
