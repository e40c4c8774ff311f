#pragma once
// Running an identification (rrf::identifyTrials) off the GUI thread. IdentificationJob starts the fit
// on a thread of its own and reports back on the thread that owns the job (the GUI's): progress after
// every solver iteration (FitOptions::on_progress is called on the fitting thread and marshalled over
// with a queued call), then finished() with the result, or failed() with the error as a message that
// names the trials. cancel() sets the std::atomic<bool> FitOptions::cancel points to; the fit stops
// after its current iteration and finishes with result.cancelled set.
//
// The store: the job reads the trials through the workspace's own TrialStore (shared_ptr, kept alive
// while the fit runs). TrialStore is safe to call from any thread, and a second TrialStore::open on the
// same file is not a read-only connection: it marks every trial still 'recording' as 'incomplete', so it
// would end a trial the workbench is recording at that moment.
//
// Destroying a running job cancels it and waits for the thread.
#include <QObject>
#include <QString>
#include <QThread>
#include <atomic>
#include <memory>

#include "identify/trial_identification.hpp"

Q_DECLARE_METATYPE(rrf::FitProgress)
Q_DECLARE_METATYPE(std::shared_ptr<const rrf::IdentificationResult>)

namespace rrf::gui {

class IdentificationJob : public QObject {
  Q_OBJECT
 public:
  explicit IdentificationJob(QObject* parent = nullptr);
  ~IdentificationJob() override;

  // Starts the fit; false when one is still running. The request's on_progress and cancel are replaced
  // by the job's.
  bool start(std::shared_ptr<const TrialStore> store, IdentificationRequest request);
  // Asks a running fit to stop after its current iteration (any time; nothing when none runs).
  void cancel();
  bool isRunning() const noexcept { return running_; }
  bool cancelRequested() const noexcept { return cancel_.load(); }
  // Waits up to timeout_ms for the fitting thread to end, without processing events (shutdown).
  bool wait(int timeout_ms);

  // The last fit's result (null before the first, or after a failure) and the last failure's message.
  const std::shared_ptr<const IdentificationResult>& result() const noexcept { return result_; }
  const QString& error() const noexcept { return error_; }
  // The last progress reported, and how many reports came.
  const FitProgress& lastProgress() const noexcept { return last_progress_; }
  int progressReports() const noexcept { return progress_reports_; }

  // The message of an identification failure: the trials, then the error.
  static QString failureMessage(const std::vector<TrialId>& trials, std::optional<TrialId> held_out,
                                const QString& what);

 Q_SIGNALS:
  void started();
  void progress(const rrf::FitProgress& p);
  void finished(std::shared_ptr<const rrf::IdentificationResult> result);
  void failed(const QString& message);

 private:
  void done(std::shared_ptr<const IdentificationResult> result, const QString& error);

  std::unique_ptr<QThread> thread_;
  std::atomic<bool> cancel_{false};
  bool running_ = false;
  std::shared_ptr<const IdentificationResult> result_;
  QString error_;
  FitProgress last_progress_;
  int progress_reports_ = 0;
};

}  // namespace rrf::gui
