#pragma once
// TrialRecorder: records one trial at a time, losslessly and off the control thread, into a TrialStore.
//
//   engine --SPSC--> SampleHub --onSamples/onEvents--> TrialRecorder --ring--> writer thread --> TrialStore
//
// The hub's thread (the GUI thread when the GUI pumps the hub) only copies each sample and event into a
// preallocated, bounded lock-free ring: no allocation, no lock, no I/O, so a slow disk never stalls the
// plots. The recorder's own writer thread drains the ring and appends to the store in batches; the
// store commits at most one second of samples per transaction, so a kill -9 loses at most the last
// second (plus what was still in the ring) and the next open shows the trial 'incomplete'.
//
// Use (GUI and CLI alike):
//   TrialStore store = TrialStore::open(file);
//   TrialRecorder rec(store);
//   rec.setOnFailure([&engine](const RecorderStatus&) { engine.stop(); });   // optional, see below
//   hub.addSink(&rec);                      // the hub must be SampleHub(engine) to see events
//   TrialId id = rec.begin(buildTrialMeta(engine.acceptedConfig(), context));
//   ... arm, start, run; poll rec.status() for the counters ...
//   RecorderStatus st = rec.finish();      // writes the rest, marks the trial 'complete' with its outcome
//   hub.removeSink(&rec);
//
// Outcome (trial_outcome.hpp): the recorder watches the trial's events (TrialEndTracker); finish()
// records the first trip as the end (an E-stop, or a trip with its reason) and otherwise the outcome
// it is given (default 'completed': the trial ran to its planned end). finish(TrialEnd) records the
// caller's own verdict instead (the workbench: its own trip text, 'stopped', 'quit'). A failure
// records 'incomplete' with the store's message.
//
// Failure (disk full, I/O error, the workspace's size limit): the writer stops writing, the store keeps
// every batch committed so far (the trial stays 'incomplete' in the file, since it could not be
// finished), status().state becomes Failed with the error's kind and message, and stopRequested()
// becomes true. The engine must then be stopped by the caller: either poll stopRequested() /
// status() (the GUI does so every frame; the CLI between chunks of cycles) and call engine.stop(), or
// install setOnFailure(callback), which the writer thread calls once, right after the failure (Engine::
// stop() may be called from any thread, so `[&]{ engine.stop(); }` is a valid callback). Samples that
// arrive after the failure are not recorded and are counted in discarded_after_failure, never in dropped.
//
// Counters: recorded (appended to the store: committed, or in the store's current one-second batch),
// pending (in the ring, not yet handed to the store), dropped (the ring was full: a sample lost; stays 0
// in normal use, the ring holds kDefaultRingSamples = 32 s at 1 kHz). When a producer runs faster than
// real time (a simulated clock), call waitForRoom() between chunks so that it never outruns the writer.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "engine/sample_hub.hpp"
#include "engine/spsc_queue.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {

enum class RecorderState : std::uint8_t {
  Idle,       // no trial begun yet
  Recording,  // between begin() and finish()
  Finished,   // finish() wrote everything and marked the trial complete
  Failed,     // a store write failed: recording stopped, what was committed stays
};
const char* recorderStateName(RecorderState s) noexcept;  // "idle" | "recording" | "finished" | "failed"

struct RecorderStatus {
  RecorderState state = RecorderState::Idle;
  std::optional<TrialId> trial;
  std::uint64_t recorded = 0;  // samples handed to the store
  std::uint64_t pending = 0;   // samples in the ring, not yet handed to the store
  std::uint64_t dropped = 0;   // samples lost because the ring was full (0 in normal use)
  std::uint64_t events_recorded = 0;
  std::uint64_t events_dropped = 0;
  std::uint64_t discarded_after_failure = 0;  // samples and events offered after a failure
  std::uint64_t committed = 0;  // samples of the trial in the workspace: known after finish() or a failure
  bool stop_requested = false;  // the trial must be stopped (after a failure)
  std::optional<TrialStoreError::Kind> error_kind;
  std::string error;  // the store's message (names the file and SQLite's reason); empty unless Failed
  TrialEnd end;       // how the trial ended, as recorded: after finish() or a failure (Unknown before)
};

class TrialRecorder final : public SampleSink {
 public:
  static constexpr std::size_t kDefaultRingSamples = 32768;  // 32.8 s at 1 kHz
  static constexpr std::size_t kRingEvents = 4096;
  using SampleRing = SpscQueue<EngineSample, kDefaultRingSamples>;
  using EventRing = SpscQueue<EngineEvent, kRingEvents>;

  // The store must outlive the recorder. writer_period: how often the writer wakes to drain the ring.
  explicit TrialRecorder(TrialStore& store, std::chrono::milliseconds writer_period = std::chrono::milliseconds(20));
  // Finishes a trial still recording (as finish()). Remove the recorder from the hub first: the hub must
  // not call a destroyed sink.
  ~TrialRecorder() override;
  TrialRecorder(const TrialRecorder&) = delete;
  TrialRecorder& operator=(const TrialRecorder&) = delete;

  // Starts a trial in the store (TrialStore::beginTrial; throws TrialStoreError) and records every
  // sample and event the hub delivers from now until finish(). Throws std::logic_error while a trial
  // is recording. A recorder may record several trials one after the other; counters restart at 0.
  TrialId begin(const TrialMeta& meta);
  // Stops recording, waits for the writer to hand everything in the ring to the store and marks the
  // trial complete with its outcome: the first trip among the trial's events (E-stop or trip), else
  // `otherwise`. Returns the final status (state Finished, or Failed when a write failed: then the trial
  // stays incomplete with what was committed). Does nothing (returns status()) when not recording.
  RecorderStatus finish(TrialOutcome otherwise = TrialOutcome::Completed);
  // The same with the outcome the caller decided (not Unknown or Incomplete).
  RecorderStatus finish(const TrialEnd& end);

  // SampleSink (the hub's thread): copy into the ring, count drops. Real-time safe (no allocation,
  // lock or I/O), though it is called on the non-real-time side.
  void onSamples(const EngineSample* samples, std::size_t count) override;
  void onEvents(const EngineEvent* events, std::size_t count) override;

  // Any thread.
  RecorderStatus status() const;
  bool recording() const noexcept { return state_.load(std::memory_order_acquire) == RecorderState::Recording; }
  bool failed() const noexcept { return state_.load(std::memory_order_acquire) == RecorderState::Failed; }
  bool stopRequested() const noexcept { return stop_requested_.load(std::memory_order_acquire); }
  std::uint64_t recorded() const noexcept { return recorded_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t pending() const noexcept { return ring_->sizeApprox(); }

  // Called once from the writer thread when a write fails (after status() shows Failed). Set it before
  // begin(); it must not call back into the recorder's finish() (it may call status()).
  void setOnFailure(std::function<void(const RecorderStatus&)> on_failure);

  // For producers faster than real time: blocks until at most max_pending samples are in the ring (or
  // the recorder failed / is not recording). Not for the GUI thread in a real-time trial.
  void waitForRoom(std::size_t max_pending = kDefaultRingSamples / 4);

 private:
  void writerLoop();
  // Moves what the ring holds to the store; returns false after a failure.
  bool drainOnce();
  void fail(const TrialStoreError& e);
  RecorderStatus finishWith(const std::optional<TrialEnd>& end, TrialOutcome otherwise);

  TrialStore& store_;
  std::chrono::milliseconds writer_period_;
  std::unique_ptr<SampleRing> ring_;
  std::unique_ptr<EventRing> event_ring_;
  std::vector<EngineSample> write_buffer_;  // the writer's, preallocated
  std::vector<EngineEvent> event_buffer_;

  std::atomic<RecorderState> state_{RecorderState::Idle};
  std::atomic<bool> stop_requested_{false};
  std::atomic<std::int64_t> trial_id_{0};
  std::atomic<std::uint64_t> recorded_{0}, dropped_{0}, events_recorded_{0}, events_dropped_{0}, discarded_{0};

  // Taken by onSamples/onEvents once per batch and by begin/finish while they change the state, so no
  // sample of an old trial can slip into the ring after finish() has drained it. Never held long.
  std::mutex gate_;
  mutable std::mutex mutex_;  // error text, callback, writer wake-ups (never taken by onSamples)
  std::condition_variable wake_;
  std::condition_variable room_;
  std::optional<TrialStoreError::Kind> error_kind_;
  std::string error_;
  std::function<void(const RecorderStatus&)> on_failure_;
  TrialEndTracker tracker_;  // under gate_
  TrialEnd end_;             // under mutex_: what finishTrial records, then what was recorded
  bool finishing_ = false;
  std::uint64_t committed_ = 0;
  std::thread writer_;
};

}  // namespace rrf
