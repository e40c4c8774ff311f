#pragma once
// Records every trial the engine runs into the open workspace (hrec's TrialRecorder, off the control
// thread, lossless), with its metadata (trial/trial_metadata.hpp buildTrialMeta from the engine's
// accepted configuration plus the TrialContext the window provides: operator, footwear, notes, tags,
// profile name and hash, twin parameters).
//
// A trial is the engine's run from Armed -> Running to the end of its stop: a gate in front of the
// recorder, attached to the session's SampleHub, begins a store trial at the Running transition (the
// StateChanged event, or the first running sample), forwards every sample and event from there, and
// finishes the trial with the sample in which the engine leaves Running/Stopping (Idle or Faulted),
// the last one with a trial time. So the stored samples are exactly the trial's cycles, none before.
//
// How the trial ended is recorded with it (trial/store/trial_outcome.hpp), from the engine's events: a
// trip of cause E-stop is an E-stop, any other trip a trip (with describeTrip's text as the reason);
// a trial without a trip was stopped by the operator, unless it reached its planned length
// (stopAsCompleted: 'completed') or the workbench stopped it because it is closing (stopForQuit: 'quit';
// so is a trial still recording when this object is destroyed).
//
// A store failure (disk full, the workspace's size limit, I/O): the recorder stops writing and keeps
// what was committed, the engine is stopped at once (from the recorder's writer thread, as Engine::stop
// allows), and recordingFailed(message) reports the store's message. The same when the store refuses
// to begin a trial.
//
// Threads: the gate runs on the thread that pumps the hub - the GUI thread in the workbench (the
// window's frame timer) - and reads the engine's front-end configuration there. poll() on the GUI thread.
#include <QObject>
#include <QString>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>

#include "engine/engine.hpp"
#include "engine/sample_hub.hpp"
#include "trial/recorder.hpp"
#include "trial/trial_metadata.hpp"
#include "trials/workspace.hpp"

namespace rrf::gui {

class TrialRecording : public QObject {
  Q_OBJECT
 public:
  // Stands between the gate and the recorder for the trials begun while it is set (a durability
  // segment: durability/durability_segment.hpp). Called on the pumping thread.
  class Filter {
   public:
    virtual ~Filter() = default;
    // Before the trial's record is built: what the filter adds to it (tags, notes).
    virtual void amendContext(TrialContext&) {}
    // The trial is begun: the sink that gets its samples and events instead of the recorder.
    virtual SampleSink& attach(TrialRecorder& recorder, TrialId trial) = 0;
    // The engine left the trial and its last sample went through the sink; before the recorder finishes.
    virtual void finish() = 0;
  };

  // Attaches its gate to the hub (detached in the destructor, which finishes a trial still recording).
  TrialRecording(Engine& engine, SampleHub& hub, Workspace& workspace, QObject* parent = nullptr);
  ~TrialRecording() override;

  // What the record of a trial says beyond the engine configuration; asked when a trial starts.
  void setContextProvider(std::function<TrialContext()> provider) { context_ = std::move(provider); }
  // Off: trials run unrecorded.
  void setEnabled(bool on) noexcept { enabled_ = on; }
  bool isEnabled() const noexcept { return enabled_; }
  // The filter of the next trials (null: none). Not while a trial records.
  void setFilter(Filter* filter) noexcept { filter_ = filter; }

  // GUI thread, after each pump: emits what happened (started, finished, failed) since the last poll.
  void poll();

  bool recording() const noexcept { return phase_ == Phase::Recording; }
  std::optional<TrialId> currentTrial() const noexcept { return recording() ? current_ : std::nullopt; }
  // The last trial begun (recording or finished).
  std::optional<TrialId> lastTrial() const noexcept { return current_; }
  // The recorder's counters (state Idle before the first trial).
  RecorderStatus status() const;
  // The last failure's message (empty when none).
  QString lastError() const { return last_error_; }
  // For producers faster than real time (tests on a simulated clock): waits until the recorder's ring
  // has room, as TrialRecorder::waitForRoom.
  void waitForRoom();

  // The window calls this when it is closed, before the engine goes: when the engine runs, stops it
  // (a controlled stop, Engine::stop), pumps the hub until the engine has left Running/Stopping (running
  // its cycles itself when the engine has no thread, as on a simulated clock) - at most the supervisor's
  // stop timeout plus 1 s - and records the trial with the outcome 'quit' (or the trip that ended it
  // meanwhile). Returns at once when nothing runs. GUI thread (the thread that pumps the hub).
  void stopForQuit();
  // The trial reached its planned length: a controlled stop (Engine::stop, its refusal returned), and the
  // trial is recorded as completed unless a trip ends it first. GUI thread.
  std::optional<std::string> stopAsCompleted();
  // How the last finished trial ended, as recorded (nothing before the first one ends).
  std::optional<TrialEnd> lastEnd() const { return last_end_; }

 Q_SIGNALS:
  void trialStarted(rrf::TrialId id);
  void trialFinished(rrf::TrialId id, bool complete);
  void recordingFailed(const QString& message);

 private:
  class Gate;
  enum class Phase { Waiting, Recording, Refused };

  // Gate callbacks (the pumping thread).
  void beginTrial(double t_s_hint);
  void endTrial();
  void forwardSamples(const EngineSample* s, std::size_t n);
  void forwardEvents(const EngineEvent* e, std::size_t n);
  void fail(const QString& message);
  // The outcome of the trial ending now, from its events (tracker_) and whether the window is closing.
  TrialEnd concludeTrial() const;

  Engine& engine_;
  SampleHub& hub_;
  Workspace& workspace_;
  std::unique_ptr<Gate> gate_;
  std::function<TrialContext()> context_;
  bool enabled_ = true;
  Filter* filter_ = nullptr;
  Filter* attached_ = nullptr;  // the filter of the trial recording
  SampleSink* sink_ = nullptr;  // where the trial's samples go: the recorder or the filter's sink
  Phase phase_ = Phase::Waiting;
  std::shared_ptr<TrialStore> store_;  // the store the recorder writes (kept alive with it)
  std::unique_ptr<TrialRecorder> recorder_;
  std::optional<TrialId> current_;
  TrialEndTracker tracker_;  // the current trial's events (the pumping thread)
  bool quitting_ = false;    // stopForQuit is ending the trial
  bool completing_ = false;  // stopAsCompleted is ending the trial
  std::optional<TrialEnd> last_end_;
  QString last_error_;
  // What poll() reports.
  std::optional<TrialId> started_, finished_;
  bool finished_complete_ = false;
  bool failure_pending_ = false;
  bool failure_shown_ = false;
};

}  // namespace rrf::gui
