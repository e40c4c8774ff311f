#include "trial/recorder.hpp"

#include <stdexcept>

namespace rrf {

namespace {
constexpr std::size_t kWriteChunk = 4096;  // samples per appendSamples call
}

const char* recorderStateName(RecorderState s) noexcept {
  switch (s) {
    case RecorderState::Idle:
      return "idle";
    case RecorderState::Recording:
      return "recording";
    case RecorderState::Finished:
      return "finished";
    case RecorderState::Failed:
      return "failed";
  }
  return "?";
}

TrialRecorder::TrialRecorder(TrialStore& store, std::chrono::milliseconds writer_period)
    : store_(store),
      writer_period_(writer_period.count() > 0 ? writer_period : std::chrono::milliseconds(1)),
      ring_(std::make_unique<SampleRing>()),
      event_ring_(std::make_unique<EventRing>()),
      write_buffer_(kWriteChunk),
      event_buffer_(kRingEvents) {}

TrialRecorder::~TrialRecorder() {
  try {
    finish();
  } catch (...) {  // a destructor must not throw; what was committed stays
  }
  if (writer_.joinable()) writer_.join();
}

void TrialRecorder::setOnFailure(std::function<void(const RecorderStatus&)> on_failure) {
  std::lock_guard lock(mutex_);
  on_failure_ = std::move(on_failure);
}

TrialId TrialRecorder::begin(const TrialMeta& meta) {
  std::lock_guard gate(gate_);
  if (state_.load() == RecorderState::Recording) throw std::logic_error("TrialRecorder::begin: a trial is recording");
  if (writer_.joinable()) writer_.join();  // the previous trial's writer, after a failure
  const TrialId id = store_.beginTrial(meta);
  // Leftovers of a failed trial (the gate keeps new ones out; the writer is gone, so this thread may pop).
  EngineSample s;
  while (ring_->tryPop(s)) {
  }
  EngineEvent e;
  while (event_ring_->tryPop(e)) {
  }
  {
    std::lock_guard lock(mutex_);
    error_kind_.reset();
    error_.clear();
    end_ = TrialEnd{};
    finishing_ = false;
    committed_ = 0;
  }
  for (auto* c : {&recorded_, &dropped_, &events_recorded_, &events_dropped_, &discarded_}) c->store(0);
  tracker_.reset();
  stop_requested_.store(false);
  trial_id_.store(id.value);
  state_.store(RecorderState::Recording, std::memory_order_release);
  writer_ = std::thread([this] { writerLoop(); });
  return id;
}

void TrialRecorder::onSamples(const EngineSample* samples, std::size_t count) {
  if (count == 0) return;
  std::lock_guard gate(gate_);
  const RecorderState st = state_.load(std::memory_order_acquire);
  if (st != RecorderState::Recording) {
    if (st == RecorderState::Failed) discarded_.fetch_add(count, std::memory_order_relaxed);
    return;
  }
  std::uint64_t lost = 0;
  for (std::size_t i = 0; i < count; ++i)
    if (!ring_->tryPush(samples[i])) ++lost;
  if (lost) dropped_.fetch_add(lost, std::memory_order_relaxed);
  // Faster than real time: do not let the ring wait a whole writer period.
  if (ring_->sizeApprox() > kDefaultRingSamples / 8) wake_.notify_one();
}

void TrialRecorder::onEvents(const EngineEvent* events, std::size_t count) {
  if (count == 0) return;
  std::lock_guard gate(gate_);
  const RecorderState st = state_.load(std::memory_order_acquire);
  if (st != RecorderState::Recording) {
    if (st == RecorderState::Failed) discarded_.fetch_add(count, std::memory_order_relaxed);
    return;
  }
  std::uint64_t lost = 0;
  for (std::size_t i = 0; i < count; ++i) {
    tracker_.observe(events[i]);  // also an event the ring has no room for: the outcome must not miss a trip
    if (!event_ring_->tryPush(events[i])) ++lost;
  }
  if (lost) events_dropped_.fetch_add(lost, std::memory_order_relaxed);
}

bool TrialRecorder::drainOnce() {
  const TrialId id{trial_id_.load()};
  try {
    std::size_t n = 0;
    while (n < event_buffer_.size() && event_ring_->tryPop(event_buffer_[n])) ++n;
    if (n > 0) {
      store_.appendEvents(id, event_buffer_.data(), n);
      events_recorded_.fetch_add(n, std::memory_order_relaxed);
    }
    for (;;) {
      n = 0;
      while (n < write_buffer_.size() && ring_->tryPop(write_buffer_[n])) ++n;
      if (n == 0) break;
      store_.appendSamples(id, write_buffer_.data(), n);
      recorded_.fetch_add(n, std::memory_order_relaxed);
      room_.notify_all();
      if (n < write_buffer_.size()) break;
    }
  } catch (const TrialStoreError& e) {
    fail(e);
    return false;
  }
  return true;
}

void TrialRecorder::fail(const TrialStoreError& e) {
  const TrialId id{trial_id_.load()};
  std::function<void(const RecorderStatus&)> callback;
  {
    std::lock_guard lock(mutex_);
    error_kind_ = e.kind();
    error_ = e.what();
    end_ = TrialEnd{TrialOutcome::Incomplete, TripCause::None, std::string("the recording failed: ") + e.what()};
    try {
      store_.abandonTrial(id, end_.reason);
    } catch (const TrialStoreError&) {  // the store has ended the recording anyway; next open marks it
    }
    try {
      for (const TrialSummary& t : store_.listTrials())
        if (t.id == id) committed_ = t.sample_count;
    } catch (const TrialStoreError&) {
    }
    callback = on_failure_;
  }
  {
    std::lock_guard gate(gate_);  // no onSamples is between its state check and its push from here on
    state_.store(RecorderState::Failed, std::memory_order_release);
  }
  stop_requested_.store(true, std::memory_order_release);
  room_.notify_all();
  if (callback) callback(status());
}

void TrialRecorder::writerLoop() {
  for (;;) {
    if (!drainOnce()) return;
    std::unique_lock lock(mutex_);
    if (finishing_) {
      lock.unlock();
      // No producer pushes any more (finish() closed the gate): one last drain empties the rings.
      if (!drainOnce()) return;
      try {
        TrialEnd end;
        {
          std::lock_guard end_lock(mutex_);
          end = end_;
        }
        store_.finishTrial(TrialId{trial_id_.load()}, end);
      } catch (const TrialStoreError& e) {
        fail(e);
        return;
      }
      lock.lock();
      for (const TrialSummary& t : store_.listTrials())
        if (t.id.value == trial_id_.load()) committed_ = t.sample_count;
      state_.store(RecorderState::Finished, std::memory_order_release);
      room_.notify_all();
      return;
    }
    wake_.wait_for(lock, writer_period_);
  }
}

RecorderStatus TrialRecorder::finish(TrialOutcome otherwise) { return finishWith(std::nullopt, otherwise); }

RecorderStatus TrialRecorder::finish(const TrialEnd& end) { return finishWith(end, TrialOutcome::Completed); }

RecorderStatus TrialRecorder::finishWith(const std::optional<TrialEnd>& end, TrialOutcome otherwise) {
  {
    std::lock_guard gate(gate_);
    if (state_.load() != RecorderState::Recording) {
      if (writer_.joinable()) writer_.join();
      return status();
    }
    std::lock_guard lock(mutex_);
    end_ = end ? *end : tracker_.conclude(otherwise);  // every event is in: the gate is held
    finishing_ = true;  // onSamples checks state_ under the gate: set it "not recording" for them
    state_.store(RecorderState::Idle, std::memory_order_release);
  }
  wake_.notify_all();
  if (writer_.joinable()) writer_.join();
  return status();
}

void TrialRecorder::waitForRoom(std::size_t max_pending) {
  wake_.notify_one();
  std::unique_lock lock(mutex_);
  while (ring_->sizeApprox() > max_pending && state_.load(std::memory_order_acquire) == RecorderState::Recording) {
    wake_.notify_one();
    room_.wait_for(lock, std::chrono::milliseconds(2));
  }
}

RecorderStatus TrialRecorder::status() const {
  RecorderStatus s;
  s.state = state_.load(std::memory_order_acquire);
  const std::int64_t id = trial_id_.load();
  if (id != 0) s.trial = TrialId{id};
  s.recorded = recorded_.load(std::memory_order_relaxed);
  s.pending = ring_->sizeApprox();
  s.dropped = dropped_.load(std::memory_order_relaxed);
  s.events_recorded = events_recorded_.load(std::memory_order_relaxed);
  s.events_dropped = events_dropped_.load(std::memory_order_relaxed);
  s.discarded_after_failure = discarded_.load(std::memory_order_relaxed);
  s.stop_requested = stop_requested_.load(std::memory_order_acquire);
  std::lock_guard lock(mutex_);
  s.error_kind = error_kind_;
  s.error = error_;
  s.committed = committed_;
  if (s.state == RecorderState::Finished || s.state == RecorderState::Failed) s.end = end_;
  return s;
}

}  // namespace rrf
