#include "trials/trial_recording.hpp"

#include <QThread>

#include "panels/status_panel.hpp"

namespace rrf::gui {
namespace {

bool inTrial(EngineState s) { return s == EngineState::Running || s == EngineState::Stopping; }

}  // namespace

// The hub's sink: finds where a trial begins and ends and hands the recorder what lies between.
class TrialRecording::Gate final : public SampleSink {
 public:
  explicit Gate(TrialRecording& owner) : owner_(owner) {}

  void onSamples(const EngineSample* s, std::size_t n) override {
    std::size_t i = 0;
    while (i < n) {
      if (owner_.phase_ == Phase::Waiting) {
        while (i < n && s[i].state != EngineState::Running) ++i;
        if (i == n) return;
        owner_.beginTrial(s[i].t_s);
        continue;  // Recording, or Refused when the store would not begin
      }
      // Recording or Refused: up to and including the sample in which the engine leaves the trial.
      std::size_t end = i;
      while (end < n && inTrial(s[end].state)) ++end;
      const bool ends = end < n;
      if (ends) ++end;
      if (owner_.phase_ == Phase::Recording) owner_.forwardSamples(s + i, end - i);
      i = end;
      if (ends) owner_.endTrial();  // back to Waiting
    }
  }

  void onEvents(const EngineEvent* e, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i) {
      // The start's StateChanged event (cycle c) arrives before the first running sample (cycle c).
      if (owner_.phase_ == Phase::Waiting && e[i].kind == EventKind::StateChanged &&
          static_cast<EngineState>(e[i].a) == EngineState::Running)
        owner_.beginTrial(e[i].t_s);
      if (owner_.phase_ == Phase::Recording) {
        owner_.tracker_.observe(e[i]);
        owner_.forwardEvents(e + i, 1);
      }
    }
  }

 private:
  TrialRecording& owner_;
};

TrialRecording::TrialRecording(Engine& engine, SampleHub& hub, Workspace& workspace, QObject* parent)
    : QObject(parent), engine_(engine), hub_(hub), workspace_(workspace), gate_(std::make_unique<Gate>(*this)) {
  hub_.addSink(gate_.get());
}

TrialRecording::~TrialRecording() {
  hub_.removeSink(gate_.get());
  // Still recording: the workbench is going away during the trial (without stopForQuit).
  if (recorder_ && phase_ == Phase::Recording) {
    if (attached_ != nullptr) attached_->finish();
    TrialEnd end = tracker_.conclude(TrialOutcome::Quit);
    if (tracker_.firstTrip()) end.reason = describeTrip(*tracker_.firstTrip()).toStdString();
    (void)recorder_->finish(end);
  } else if (recorder_) {
    (void)recorder_->finish();
  }
}

TrialEnd TrialRecording::concludeTrial() const {
  TrialEnd end = tracker_.conclude(quitting_     ? TrialOutcome::Quit
                                   : completing_ ? TrialOutcome::Completed
                                                 : TrialOutcome::Stopped);
  // The workbench's own words for a trip (degrees where the operator types degrees).
  if (tracker_.firstTrip()) end.reason = describeTrip(*tracker_.firstTrip()).toStdString();
  return end;
}

std::optional<std::string> TrialRecording::stopAsCompleted() {
  if (phase_ == Phase::Recording) completing_ = true;
  return engine_.stop();
}

void TrialRecording::stopForQuit() {
  // A trial the operator had already stopped when the window closed counts as stopped.
  const bool stopped_before = phase_ == Phase::Recording && tracker_.stopCommanded();
  const EngineState s = engine_.status().state;
  if (s == EngineState::Running || s == EngineState::Armed) (void)engine_.stop();
  if (phase_ != Phase::Recording) return;
  quitting_ = !stopped_before;
  const auto limit =
      std::chrono::steady_clock::now() +
      std::chrono::milliseconds(static_cast<long long>(1000.0 * engine_.acceptedConfig().supervisor.stop_timeout_s)) +
      std::chrono::seconds(1);
  // The gate ends the trial with the sample in which the engine leaves Running/Stopping.
  while (phase_ == Phase::Recording && std::chrono::steady_clock::now() < limit) {
    if (engine_.threadRunning()) {
      QThread::msleep(5);
    } else {
      engine_.runCycles(10);
      recorder_->waitForRoom();
    }
    hub_.pump();
  }
  if (phase_ == Phase::Recording) endTrial();  // the engine did not come to rest in time: record what there is
  quitting_ = false;
  poll();
}

void TrialRecording::beginTrial(double) {
  phase_ = Phase::Refused;  // until the store has begun the trial
  if (!enabled_) return;
  const auto store = workspace_.store();
  if (!store) {
    fail(tr("This trial is not recorded: no workspace is open (File > Open workspace...)."));
    return;
  }
  try {
    if (!recorder_ || store_ != store) {
      recorder_.reset();
      store_ = store;
      recorder_ = std::make_unique<TrialRecorder>(*store_);
      // Called once from the writer thread right after a failed write: stop the trial at once.
      Engine* engine = &engine_;
      recorder_->setOnFailure([engine](const RecorderStatus&) { (void)engine->stop(); });
    }
    TrialContext context = context_ ? context_() : TrialContext{};
    if (filter_ != nullptr) filter_->amendContext(context);
    current_ = recorder_->begin(buildTrialMeta(engine_.acceptedConfig(), context));
    sink_ = recorder_.get();
    attached_ = nullptr;
    if (filter_ != nullptr) {
      sink_ = &filter_->attach(*recorder_, *current_);
      attached_ = filter_;
    }
    tracker_.reset();
    completing_ = false;
    phase_ = Phase::Recording;
    started_ = current_;
    failure_shown_ = false;
  } catch (const std::exception& e) {
    (void)engine_.stop();
    fail(tr("The trial was stopped: it could not be recorded: %1").arg(QString::fromStdString(e.what())));
  }
}

void TrialRecording::forwardSamples(const EngineSample* s, std::size_t n) { sink_->onSamples(s, n); }

void TrialRecording::forwardEvents(const EngineEvent* e, std::size_t n) { sink_->onEvents(e, n); }

void TrialRecording::endTrial() {
  if (phase_ == Phase::Recording) {
    if (attached_ != nullptr) attached_->finish();
    attached_ = nullptr;
    sink_ = recorder_.get();
    const RecorderStatus st = recorder_->finish(concludeTrial());
    last_end_ = st.end;
    finished_ = current_;
    finished_complete_ = st.state == RecorderState::Finished;
    if (st.state == RecorderState::Failed && !failure_shown_)
      fail(tr("The trial was stopped: recording failed: %1. What was recorded before is kept (the trial is "
              "marked incomplete).")
               .arg(QString::fromStdString(st.error)));
  }
  phase_ = Phase::Waiting;
}

void TrialRecording::fail(const QString& message) {
  last_error_ = message;
  failure_pending_ = true;
}

void TrialRecording::poll() {
  // A failed write stops the engine from the writer thread; say so as soon as it is seen.
  if (phase_ == Phase::Recording && recorder_ && recorder_->failed() && !failure_shown_) {
    const RecorderStatus st = recorder_->status();
    fail(tr("The trial was stopped: recording failed: %1. What was recorded before is kept (the trial is "
            "marked incomplete).")
             .arg(QString::fromStdString(st.error)));
    failure_shown_ = true;
  }
  if (started_) {
    const TrialId id = *started_;
    started_.reset();
    workspace_.notifyTrialsChanged();  // the list shows it 'recording'
    Q_EMIT trialStarted(id);
  }
  if (finished_) {
    const TrialId id = *finished_;
    finished_.reset();
    workspace_.notifyTrialsChanged();
    Q_EMIT trialFinished(id, finished_complete_);
  }
  if (failure_pending_) {
    failure_pending_ = false;
    Q_EMIT recordingFailed(last_error_);
  }
}

RecorderStatus TrialRecording::status() const { return recorder_ ? recorder_->status() : RecorderStatus{}; }

void TrialRecording::waitForRoom() {
  if (recorder_) recorder_->waitForRoom();
}

}  // namespace rrf::gui
