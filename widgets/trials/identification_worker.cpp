#include "trials/identification_worker.hpp"

#include <QMetaObject>
#include <QStringList>
#include <algorithm>
#include <exception>

namespace rrf::gui {

IdentificationJob::IdentificationJob(QObject* parent) : QObject(parent) {
  qRegisterMetaType<rrf::FitProgress>();
  qRegisterMetaType<std::shared_ptr<const rrf::IdentificationResult>>();
}

IdentificationJob::~IdentificationJob() {
  if (thread_) {
    cancel_.store(true);
    thread_->wait();
  }
}

QString IdentificationJob::failureMessage(const std::vector<TrialId>& trials, std::optional<TrialId> held_out,
                                          const QString& what) {
  QStringList ids;
  for (TrialId t : trials) ids << QStringLiteral("#%1").arg(t.value);
  QString which = ids.isEmpty() ? tr("no trial") : tr("trial(s) %1").arg(ids.join(QStringLiteral(", ")));
  if (held_out) which += tr(" (held out: #%1)").arg(held_out->value);
  return tr("The identification of %1 failed: %2").arg(which, what);
}

bool IdentificationJob::start(std::shared_ptr<const TrialStore> store, IdentificationRequest request) {
  if (running_) return false;
  if (thread_) {  // the previous fit's thread has ended (done() ran); join it
    thread_->wait();
    thread_.reset();
  }
  cancel_.store(false);
  result_.reset();
  error_.clear();
  last_progress_ = FitProgress{};
  progress_reports_ = 0;
  request.options.cancel = &cancel_;
  // Called on the fitting thread: handed to this object's thread as a queued call, which Qt drops when
  // the job is gone (the destructor waits for the thread first, so `this` outlives every call here).
  request.options.on_progress = [this](const FitProgress& p) {
    QMetaObject::invokeMethod(
        this,
        [this, p] {
          last_progress_ = p;
          ++progress_reports_;
          Q_EMIT progress(p);
        },
        Qt::QueuedConnection);
  };
  running_ = true;
  thread_.reset(QThread::create([this, store = std::move(store), request = std::move(request)] {
    std::shared_ptr<const IdentificationResult> result;
    QString error;
    const auto fail = [&](const QString& what) { error = failureMessage(request.fit_trials, request.held_out, what); };
    try {
      if (!store) throw std::runtime_error("no workspace is open");
      result = std::make_shared<const IdentificationResult>(identifyTrials(*store, request));
    } catch (const IdentificationError& e) {
      fail(QString::fromStdString(e.what()));
    } catch (const TrialStoreError& e) {
      fail(tr("the workspace could not give the trials: %1").arg(QString::fromStdString(e.what())));
    } catch (const std::exception& e) {
      fail(QString::fromStdString(e.what()));
    } catch (...) {
      fail(tr("an unknown error"));
    }
    QMetaObject::invokeMethod(
        this, [this, result = std::move(result), error] { done(result, error); }, Qt::QueuedConnection);
  }));
  thread_->setObjectName(QStringLiteral("rrf-identify"));
  thread_->start(QThread::LowPriority);
  Q_EMIT started();
  return true;
}

void IdentificationJob::done(std::shared_ptr<const IdentificationResult> result, const QString& error) {
  if (thread_) {
    thread_->wait();  // it only has to return from its function
    thread_.reset();
  }
  running_ = false;
  result_ = std::move(result);
  error_ = error;
  if (result_)
    Q_EMIT finished(result_);
  else
    Q_EMIT failed(error_);
}

void IdentificationJob::cancel() {
  if (running_) cancel_.store(true);
}

bool IdentificationJob::wait(int timeout_ms) {
  if (!thread_) return true;
  return thread_->wait(static_cast<unsigned long>(std::max(0, timeout_ms)));
}

}  // namespace rrf::gui
