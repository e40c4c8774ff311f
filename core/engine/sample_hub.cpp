#include "engine/sample_hub.hpp"

#include <algorithm>

namespace rrf {

SampleHub::SampleHub(Engine::SampleQueue& samples, std::size_t batch)
    : queue_(samples), batch_(std::max<std::size_t>(1, batch)) {}

SampleHub::SampleHub(Engine::SampleQueue& samples, Engine::EventQueue& events, std::size_t batch)
    : queue_(samples), events_(&events), batch_(std::max<std::size_t>(1, batch)) {
  held_events_.reserve(Engine::kEventQueueCapacity);
}

SampleHub::SampleHub(Engine& engine, std::size_t batch) : SampleHub(engine.samples(), engine.events(), batch) {}

SampleHub::~SampleHub() { stopThread(); }

void SampleHub::addSink(SampleSink* sink) {
  std::lock_guard lock(sinks_mutex_);
  sinks_.push_back(sink);
}

void SampleHub::removeSink(SampleSink* sink) {
  std::lock_guard lock(sinks_mutex_);
  sinks_.erase(std::remove(sinks_.begin(), sinks_.end(), sink), sinks_.end());
}

void SampleHub::deliver(std::size_t n, bool drained) {
  std::size_t delivered_events = 0;
  {
    std::lock_guard lock(sinks_mutex_);
    std::size_t e = 0;  // next held event
    std::size_t s = 0;  // next sample
    while (s < n || (drained && e < held_events_.size())) {
      // The events stamped at or before the next sample's cycle come first.
      std::size_t e_end = e;
      while (e_end < held_events_.size() && (s >= n || held_events_[e_end].cycle <= batch_[s].cycle)) ++e_end;
      if (e_end > e) {
        for (SampleSink* k : sinks_) k->onEvents(held_events_.data() + e, e_end - e);
        delivered_events += e_end - e;
        e = e_end;
      }
      if (s >= n) break;
      // Then the samples up to the next held event's cycle.
      std::size_t s_end = s + 1;
      if (e < held_events_.size()) {
        while (s_end < n && batch_[s_end].cycle < held_events_[e].cycle) ++s_end;
      } else {
        s_end = n;
      }
      for (SampleSink* k : sinks_) k->onSamples(batch_.data() + s, s_end - s);
      s = s_end;
    }
    held_events_.erase(held_events_.begin(), held_events_.begin() + static_cast<std::ptrdiff_t>(e));
  }
  events_delivered_.fetch_add(delivered_events, std::memory_order_relaxed);
}

std::size_t SampleHub::pump() {
  std::size_t moved = 0;
  for (;;) {
    // Events first: every sample the loop pushed before an event popped here is already in the sample
    // queue, so popping the samples afterwards (to empty) finds everything that precedes these events.
    if (events_ != nullptr) {
      EngineEvent ev;
      while (held_events_.size() < held_events_.capacity() && events_->tryPop(ev)) held_events_.push_back(ev);
    }
    std::size_t n = 0;
    while (n < batch_.size() && queue_.tryPop(batch_[n])) ++n;
    const bool drained = n < batch_.size();
    if (n == 0 && held_events_.empty()) break;
    deliver(n, drained);
    moved += n;
    if (drained) break;
  }
  delivered_.fetch_add(moved, std::memory_order_relaxed);
  return moved;
}

void SampleHub::startThread(std::chrono::milliseconds period) {
  if (thread_.joinable()) return;
  quit_.store(false);
  thread_ = std::thread([this, period] {
    while (!quit_.load(std::memory_order_acquire)) {
      pump();
      std::this_thread::sleep_for(period);
    }
    pump();  // what arrived before the stop
  });
}

void SampleHub::stopThread() {
  if (!thread_.joinable()) return;
  quit_.store(true, std::memory_order_release);
  thread_.join();
}

}  // namespace rrf
