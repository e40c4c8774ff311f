#pragma once
// File > Sync to lab store... (and Sync... in the Trials view): pushes the workspace's finished trials
// to the lab store (rrf::syncToLabStore, core/trial/store/lab_sync.hpp) and shows how it goes.
//
// The dialog is not modal: the window, its E-stop and Esc stay usable, and trials may be recorded while
// it runs (a trial still recording is not pushed). It holds the location (the same QSettings key as
// Connect to lab store, remembered once a sync reached the store), Start, Cancel, a progress bar with
// the sync's current line, and at the end the report's summary and problems as selectable text. An
// error that ends the sync before any trial (the server unreachable after the retry time, the login
// refused, a location holding a password) is the store's message, in red. Start is enabled again at
// the end; the workspace's trialsChanged is emitted so that the Synced column shows the new marks.
//
// The sync runs on a thread of its own (LabSyncJob) on the workspace's shared TrialStore. Cancel makes
// the progress callback return false: the sync stops after the trial in hand. Closing the dialog while
// it runs cancels the sync and closes the dialog when it has ended, without blocking the GUI thread;
// destroying a running job cancels it and waits for its thread.
//
// GUI thread only (LabSyncJob's signals come on the thread that owns it).
#include <QDialog>
#include <QObject>
#include <QString>
#include <atomic>
#include <memory>
#include <optional>

#include "trial/store/lab_sync.hpp"

class QLabel;
class QLineEdit;
class QPlainTextEdit;
class QProgressBar;
class QPushButton;
class QThread;

Q_DECLARE_METATYPE(rrf::LabSyncProgress)
Q_DECLARE_METATYPE(rrf::LabSyncReport)

namespace rrf::gui {

class Workspace;

class LabSyncJob : public QObject {
  Q_OBJECT
 public:
  explicit LabSyncJob(QObject* parent = nullptr);
  ~LabSyncJob() override;

  // Starts the sync of `local` to the lab store at `location`; false when one is still running.
  bool start(std::shared_ptr<TrialStore> local, const QString& location, const LabSyncOptions& options);
  // The sync stops after the trial in hand (or the retry in hand); nothing when none runs.
  void cancel();
  bool isRunning() const noexcept { return running_; }
  bool cancelRequested() const noexcept { return cancel_.load(); }
  // Waits up to timeout_ms for the thread to end, without processing events.
  bool wait(int timeout_ms);

  // The message for a TrialStoreError that ended a sync before its report.
  static QString failureMessage(TrialStoreError::Kind kind, const QString& what, const LabSyncOptions& options);

 Q_SIGNALS:
  void progress(const rrf::LabSyncProgress& p);
  void finished(const rrf::LabSyncReport& report);
  void failed(const QString& message);

 private:
  void done(std::optional<LabSyncReport> report, const QString& error);

  std::unique_ptr<QThread> thread_;
  std::atomic<bool> cancel_{false};
  bool running_ = false;
};

class LabSyncDialog : public QDialog {
  Q_OBJECT
 public:
  explicit LabSyncDialog(Workspace& workspace, QWidget* parent = nullptr);
  ~LabSyncDialog() override;

  QString location() const;
  void setLocation(const QString& location);
  // The sync's options (retry time, ...); tests shorten the retry.
  LabSyncOptions& options() { return options_; }

  // Starts the sync; returns why it cannot (no workspace, a bad location, one running), also shown.
  std::optional<QString> startSync();
  void cancelSync();
  bool running() const { return job_->isRunning(); }
  // Waits (processing events) until the sync has ended; false on timeout.
  bool waitForEnd(int timeout_ms);

  // The last sync's report (none before the first, or when it ended in an error) and error message.
  const std::optional<LabSyncReport>& lastReport() const noexcept { return report_; }
  const QString& lastError() const noexcept { return error_; }

  LabSyncJob* job() const { return job_; }
  QLineEdit* locationEdit() const { return location_; }
  QPushButton* startButton() const { return start_; }
  QPushButton* cancelButton() const { return cancel_; }
  QProgressBar* progressBar() const { return bar_; }
  QLabel* currentLabel() const { return current_; }
  QPlainTextEdit* reportText() const { return report_text_; }

 Q_SIGNALS:
  void syncEnded();

 public Q_SLOTS:
  // Close, Esc, the title bar: while a sync runs, cancels it and closes when it has ended.
  void reject() override;

 private:
  void setRunning(bool running);
  void onProgress(const LabSyncProgress& p);
  void onFinished(const LabSyncReport& report);
  void onFailed(const QString& message);

  Workspace& workspace_;
  LabSyncOptions options_;
  LabSyncJob* job_ = nullptr;
  QString running_location_;
  std::optional<LabSyncReport> report_;
  QString error_;
  bool close_when_done_ = false;
  QLineEdit* location_ = nullptr;
  QPushButton* start_ = nullptr;
  QPushButton* cancel_ = nullptr;
  QProgressBar* bar_ = nullptr;
  QLabel* current_ = nullptr;
  QPlainTextEdit* report_text_ = nullptr;
};

}  // namespace rrf::gui
