#pragma once
// The E-stop that nothing in the GUI can take away. Installed once on the application (an event filter
// on QApplication sees every event of every widget before that widget does), it makes sure that:
//
// - Esc presses the E-stop whatever has the keyboard: the main window, a modal or modeless dialog, a
//   file dialog, a message box, an open menu, a combo box's list, a spin box being edited. While torque
//   can be on (engine armed, running or stopping) Esc is always the E-stop first; with the engine idle or
//   faulted it does what Esc usually does in a dialog or popup (close it) and is still the E-stop in the
//   main window.
// - A click on the main window's E-STOP button works while a menu or a combo list is open (a popup takes
//   every click; this filter sees the click first and finds it over the button).
// - Every dialog carries its own E-STOP strip along its top edge, because a modal dialog blocks clicks on
//   every other window, the main window's E-STOP included. The strip is added to each dialog when it is
//   first shown, whoever created it; the dialog's layout is moved down by the strip's height (the
//   dialog's top contents margin), so nothing is drawn over anything.
// - File dialogs are Qt's own (not the desktop's native dialog, which runs outside Qt's event loop and
//   would carry no strip).
//
// What "press the E-stop" does is the callback (MainWindow::eStop: the engine's E-stop atomic, read at
// the start of the next control cycle, torque zero from that cycle on).
#include <QObject>
#include <functional>

class QDialog;
class QEvent;
class QPushButton;
class QWidget;

namespace rrf::gui {

class EStopGuard : public QObject {
  Q_OBJECT
 public:
  // press: presses the E-stop. torque_may_be_on: true while the engine is armed, running or stopping.
  // main_window: the window whose E-STOP button (set with setMainButton) clicks are looked for.
  EStopGuard(std::function<void()> press, std::function<bool()> torque_may_be_on, QWidget* main_window);
  ~EStopGuard() override;
  EStopGuard(const EStopGuard&) = delete;
  EStopGuard& operator=(const EStopGuard&) = delete;

  void setMainButton(QWidget* button) { main_button_ = button; }
  // The E-STOP strip's button in a dialog (nullptr when the dialog has none yet).
  static QPushButton* stripButton(const QDialog* dialog);
  // How many times the guard pressed the E-stop (tests; the log says why).
  int presses() const noexcept { return presses_; }

 protected:
  bool eventFilter(QObject* watched, QEvent* event) override;

 private:
  void press();
  void addStrip(QDialog* dialog);
  bool clickIsOnMainButton(const QPoint& global_pos) const;

  std::function<void()> press_;
  std::function<bool()> torque_may_be_on_;
  QWidget* main_window_;            // owns this guard
  QWidget* main_button_ = nullptr;  // a child of main_window_
  int presses_ = 0;
  const QEvent* last_key_event_ = nullptr;
  unsigned long last_key_timestamp_ = 0;
};

}  // namespace rrf::gui
