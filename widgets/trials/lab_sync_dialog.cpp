#include "trials/lab_sync_dialog.hpp"

#include <QCoreApplication>
#include <QDeadlineTimer>
#include <QDialogButtonBox>
#include <QFontDatabase>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QMetaObject>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QThread>
#include <QVBoxLayout>
#include <algorithm>
#include <exception>

#include "trials/lab_store_dialog.hpp"
#include "trials/workspace.hpp"

namespace rrf::gui {

// --- LabSyncJob

LabSyncJob::LabSyncJob(QObject* parent) : QObject(parent) {
  qRegisterMetaType<rrf::LabSyncProgress>();
  qRegisterMetaType<rrf::LabSyncReport>();
}

LabSyncJob::~LabSyncJob() {
  if (thread_) {
    cancel_.store(true);
    thread_->wait();
  }
}

QString LabSyncJob::failureMessage(TrialStoreError::Kind kind, const QString& what, const LabSyncOptions& options) {
  using Kind = TrialStoreError::Kind;
  switch (kind) {
    case Kind::Unavailable:
      return tr("The lab store cannot be reached (tried for %1 s): %2")
          .arg(std::chrono::duration<double>(options.retry_for).count(), 0, 'g', 3)
          .arg(what);
    case Kind::PermissionDenied:
      return tr("The lab store refused this login: %1").arg(what);
    case Kind::DiskFull:
      return tr("The lab store is out of disk space: %1").arg(what);
    default:
      return tr("The sync failed: %1").arg(what);
  }
}

bool LabSyncJob::start(std::shared_ptr<TrialStore> local, const QString& location, const LabSyncOptions& options) {
  if (running_) return false;
  if (thread_) {  // the previous sync's thread has ended (done() ran); join it
    thread_->wait();
    thread_.reset();
  }
  cancel_.store(false);
  running_ = true;
  thread_.reset(QThread::create([this, local = std::move(local), loc = location.toStdString(), options] {
    std::optional<LabSyncReport> report;
    QString error;
    // Called on this thread before every trial and while retrying a lost connection: handed to the
    // job's thread as a queued call (the destructor waits for this thread, so `this` outlives it).
    const auto on_progress = [this](const LabSyncProgress& p) {
      QMetaObject::invokeMethod(
          this, [this, p] { Q_EMIT progress(p); }, Qt::QueuedConnection);
      return !cancel_.load();
    };
    try {
      if (!local) throw std::runtime_error("no workspace is open");
      // The workspace's own store, shared with the recorder: TrialStore serialises every call through
      // its mutex, so a trial being hashed or copied here can make the recorder's next batch write wait
      // for it. The recorder's ring buffers the samples meanwhile (the engine's control thread never
      // waits on the store); a second TrialStore::open of the file would not do: it marks a trial being
      // recorded 'incomplete'.
      report = syncToLabStore(*local, loc, options, on_progress);
    } catch (const TrialStoreError& e) {
      error = failureMessage(e.kind(), QString::fromStdString(e.what()), options);
    } catch (const std::exception& e) {
      error = tr("The sync failed: %1").arg(QString::fromStdString(e.what()));
    } catch (...) {
      error = tr("The sync failed: an unknown error");
    }
    QMetaObject::invokeMethod(
        this, [this, report = std::move(report), error] { done(report, error); }, Qt::QueuedConnection);
  }));
  thread_->setObjectName(QStringLiteral("rrf-lab-sync"));
  thread_->start(QThread::LowPriority);
  return true;
}

void LabSyncJob::done(std::optional<LabSyncReport> report, const QString& error) {
  if (thread_) {
    thread_->wait();  // it only has to return from its function
    thread_.reset();
  }
  running_ = false;
  if (report)
    Q_EMIT finished(*report);
  else
    Q_EMIT failed(error);
}

void LabSyncJob::cancel() {
  if (running_) cancel_.store(true);
}

bool LabSyncJob::wait(int timeout_ms) {
  if (!thread_) return true;
  return thread_->wait(static_cast<unsigned long>(std::max(0, timeout_ms)));
}

// --- LabSyncDialog

LabSyncDialog::LabSyncDialog(Workspace& workspace, QWidget* parent) : QDialog(parent), workspace_(workspace) {
  setObjectName(QStringLiteral("lab-sync-dialog"));
  setWindowTitle(tr("Sync to lab store"));
  setModal(false);
  job_ = new LabSyncJob(this);
  connect(job_, &LabSyncJob::progress, this, &LabSyncDialog::onProgress);
  connect(job_, &LabSyncJob::finished, this, &LabSyncDialog::onFinished);
  connect(job_, &LabSyncJob::failed, this, &LabSyncDialog::onFailed);

  auto* layout = new QVBoxLayout(this);
  layout->setSizeConstraint(QLayout::SetMinimumSize);  // the E-STOP strip and long messages take room
  auto* intro = new QLabel(tr("Pushes the finished trials of this workspace to the lab store. A trial is "
                              "marked synced once both copies hash the same; trials already synced are "
                              "skipped, and a sync cut off is simply run again."),
                           this);
  intro->setWordWrap(true);
  layout->addWidget(intro);
  auto* where = new QHBoxLayout;
  where->addWidget(new QLabel(tr("Lab store"), this));
  location_ = new QLineEdit(this);
  location_->setObjectName(QStringLiteral("lab-sync-location"));
  location_->setPlaceholderText(tr("service=rrf-lab  or  postgresql://db.lab/rrf"));
  location_->setToolTip(tr("The password is never typed here: it goes in ~/.pgpass or in a service file."));
  location_->setText(lastLabStoreLocation());
  location_->setMinimumWidth(location_->fontMetrics().horizontalAdvance(QLatin1Char('x')) * 48);
  where->addWidget(location_, 1);
  layout->addLayout(where);
  auto* note = new QLabel(tr("Passwords go in ~/.pgpass or a service file (~/.pg_service.conf), never here."), this);
  note->setWordWrap(true);
  layout->addWidget(note);

  bar_ = new QProgressBar(this);
  bar_->setObjectName(QStringLiteral("lab-sync-progress"));
  bar_->setRange(0, 1);
  bar_->setValue(0);
  bar_->setFormat(QString());  // "%v of %m trials" once the sync has counted them
  layout->addWidget(bar_);
  current_ = new QLabel(this);
  current_->setObjectName(QStringLiteral("lab-sync-current"));
  current_->setWordWrap(true);
  current_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(current_);
  report_text_ = new QPlainTextEdit(this);
  report_text_->setObjectName(QStringLiteral("lab-sync-report"));
  report_text_->setReadOnly(true);
  report_text_->setTextInteractionFlags(Qt::TextSelectableByMouse | Qt::TextSelectableByKeyboard);
  report_text_->setPlaceholderText(tr("The report of the sync comes here."));
  report_text_->setMinimumHeight(report_text_->fontMetrics().lineSpacing() * 6);
  layout->addWidget(report_text_, 1);

  auto* buttons = new QDialogButtonBox(this);
  start_ = buttons->addButton(tr("Start"), QDialogButtonBox::ActionRole);
  start_->setObjectName(QStringLiteral("lab-sync-start"));
  start_->setDefault(true);
  cancel_ = buttons->addButton(tr("Cancel"), QDialogButtonBox::ActionRole);
  cancel_->setObjectName(QStringLiteral("lab-sync-cancel"));
  cancel_->setToolTip(tr("Stop after the trial in hand; what was pushed stays synced"));
  QPushButton* close = buttons->addButton(QDialogButtonBox::Close);
  connect(start_, &QPushButton::clicked, this, [this] { (void)startSync(); });
  connect(cancel_, &QPushButton::clicked, this, &LabSyncDialog::cancelSync);
  connect(close, &QPushButton::clicked, this, &QDialog::close);
  layout->addWidget(buttons);
  setRunning(false);
}

LabSyncDialog::~LabSyncDialog() = default;  // the job cancels and waits

QString LabSyncDialog::location() const { return location_->text().trimmed(); }

void LabSyncDialog::setLocation(const QString& location) { location_->setText(location); }

void LabSyncDialog::setRunning(bool running) {
  start_->setEnabled(!running);
  location_->setEnabled(!running);
  cancel_->setEnabled(running);
}

std::optional<QString> LabSyncDialog::startSync() {
  const auto refuse = [this](const QString& why) -> std::optional<QString> {
    error_ = why;
    current_->setText(why);
    current_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
    return why;
  };
  if (job_->isRunning()) return refuse(tr("A sync is running already."));
  const auto store = workspace_.store();
  if (!store) return refuse(tr("No workspace is open: there is nothing to sync."));
  if (store->isLabStore()) return refuse(tr("This is a lab store: a sync pushes a rig's workspace file."));
  const QString loc = location();
  if (auto problem = labStoreLocationProblem(loc)) return refuse(*problem);
  report_.reset();
  error_.clear();
  close_when_done_ = false;
  report_text_->clear();
  current_->setStyleSheet(QString());
  current_->setText(tr("Connecting to the lab store..."));
  bar_->setRange(0, 0);  // busy until the first trial is counted
  running_location_ = loc;
  if (!job_->start(store, loc, options_)) return refuse(tr("A sync is running already."));
  setRunning(true);
  return std::nullopt;
}

void LabSyncDialog::cancelSync() {
  if (!job_->isRunning()) return;
  job_->cancel();
  cancel_->setEnabled(false);
  current_->setText(tr("Cancelling: the sync stops after the trial in hand..."));
}

bool LabSyncDialog::waitForEnd(int timeout_ms) {
  QDeadlineTimer deadline(timeout_ms);
  while (job_->isRunning() && !deadline.hasExpired()) {
    QCoreApplication::processEvents(QEventLoop::AllEvents, 20);
    QThread::msleep(5);
  }
  QCoreApplication::processEvents();
  return !job_->isRunning();
}

void LabSyncDialog::onProgress(const LabSyncProgress& p) {
  if (!job_->isRunning()) return;  // a report that came after the end
  if (p.total > 0) {
    bar_->setFormat(tr("%v of %m trials"));
    bar_->setRange(0, static_cast<int>(p.total));
    bar_->setValue(static_cast<int>(p.done));
  }
  if (!job_->cancelRequested()) current_->setText(QString::fromStdString(p.text));
}

void LabSyncDialog::onFinished(const LabSyncReport& report) {
  report_ = report;
  setRunning(false);
  const bool reached = !report.store_name.empty();  // not when cancelled while still connecting
  if (reached) rememberLabStoreLocation(running_location_);
  bar_->setFormat(reached ? tr("%v of %m trials") : QString());
  bar_->setRange(0, std::max(1, static_cast<int>(report.total)));
  bar_->setValue(static_cast<int>(report.pushed + report.already));
  QStringList lines;
  lines << (reached ? QString::fromStdString(report.summary())
                    : tr("Cancelled before the lab store was reached: nothing was pushed."));
  if (!report.problems.empty()) {
    lines << QString() << tr("Problems:");
    for (const auto& p : report.problems) lines << QStringLiteral("- ") + QString::fromStdString(p);
  }
  report_text_->setPlainText(lines.join(QLatin1Char('\n')));
  current_->setStyleSheet(report.ok() ? QStringLiteral("color: #2e7d32;") : QStringLiteral("color: #b71c1c;"));
  current_->setText(
      report.ok()                            ? tr("Done: every finished trial is in the lab store.")
      : report.stopped && report.failed == 0 ? tr("Stopped before the end: run the sync again to push the rest.")
      : report.failed == 0 ? tr("Done: every finished trial is in the lab store, but some notes or tags were not "
                                "updated (below).")
                           : tr("Done, with problems (below): the trials not synced stay in the workspace."));
  workspace_.notifyTrialsChanged();  // the Synced column
  Q_EMIT syncEnded();
  if (close_when_done_) reject();
}

void LabSyncDialog::onFailed(const QString& message) {
  error_ = message;
  setRunning(false);
  bar_->setFormat(QString());
  bar_->setRange(0, 1);
  bar_->setValue(0);
  current_->setStyleSheet(QStringLiteral("color: #b71c1c;"));
  current_->setText(message);
  report_text_->setPlainText(message);
  workspace_.notifyTrialsChanged();
  Q_EMIT syncEnded();
  if (close_when_done_) reject();
}

void LabSyncDialog::reject() {
  // Close, Esc and the title bar's button all come here.
  if (job_->isRunning()) {
    // Cancel, and close once the sync has stopped (after the trial in hand): the GUI thread is not held.
    cancelSync();
    close_when_done_ = true;
    return;
  }
  close_when_done_ = false;
  QDialog::reject();
}

}  // namespace rrf::gui
