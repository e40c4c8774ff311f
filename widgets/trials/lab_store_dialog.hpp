#pragma once
// File > Connect to lab store...: where the lab store is (a postgresql:// URI or a libpq connection
// string such as "service=rrf-lab"), then a separate window that browses it (lab_store_window.hpp).
//
// Passwords never go in the location: they belong in ~/.pgpass or a pg_service.conf service file, and
// the store refuses a location that holds one (its message is shown; the location is not remembered).
// The last location that connected is remembered in QSettings (kLabStoreLocationKey), shared with the
// sync dialog.
//
// Connecting runs off the GUI thread (an unreachable server takes its connect_timeout to say so), so the
// window's frame timer and its E-stop stay responsive; the dialog is not modal. Closing the dialog while
// it connects abandons that attempt (its thread ends on its own and closes what it opened).
//
// GUI thread only.
#include <QDialog>
#include <QString>
#include <memory>
#include <optional>

#include "trial/store/trial_store.hpp"

class QLabel;
class QLineEdit;
class QPushButton;

namespace rrf::gui {

class LabStoreWindow;

// The QSettings key of the last lab store location, and reading and writing it.
inline constexpr const char* kLabStoreLocationKey = "labStore/location";
QString lastLabStoreLocation();
void rememberLabStoreLocation(const QString& location);
// What is wrong with a location before the store sees it (empty, not a lab store location); nothing
// when the store should be asked.
std::optional<QString> labStoreLocationProblem(const QString& location);

class LabStoreDialog : public QDialog {
  Q_OBJECT
 public:
  explicit LabStoreDialog(QWidget* parent = nullptr);
  ~LabStoreDialog() override;

  QString location() const;
  void setLocation(const QString& location);

  // Starts connecting to the location in the edit; returns why it cannot start (also shown). The end
  // comes as connected() (the window is shown, the dialog closes) or failed() (the message is shown).
  std::optional<QString> startConnect();
  bool connecting() const noexcept { return pending_ != 0; }
  // Waits (processing events) until the attempt in hand has ended; false on timeout.
  bool waitForConnect(int timeout_ms);

  QLineEdit* locationEdit() const { return location_; }
  QPushButton* connectButton() const { return connect_; }
  QLabel* messageLabel() const { return message_; }

 Q_SIGNALS:
  // A new top-level window on the lab store (parented to this dialog's parent, deleted on close).
  void connected(rrf::gui::LabStoreWindow* window);
  void failed(const QString& message);

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void done(std::shared_ptr<TrialStore> store, const QString& location, const QString& error);
  void showMessage(const QString& text, bool error);

  QLineEdit* location_ = nullptr;
  QPushButton* connect_ = nullptr;
  QLabel* message_ = nullptr;
  int attempt_ = 0;  // the last attempt started
  int pending_ = 0;  // the attempt whose result is awaited; 0: none
};

}  // namespace rrf::gui
