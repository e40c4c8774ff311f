#include "engine/sample_hub.hpp"

#include <algorithm>

namespace rrf {

SampleHub::SampleHub(Engine::SampleQueue& queue, std::size_t batch)
    : queue_(queue), batch_(std::max<std::size_t>(1, batch)) {}

SampleHub::~SampleHub() { stopThread(); }

void SampleHub::addSink(SampleSink* sink) {
  std::lock_guard lock(sinks_mutex_);
  sinks_.push_back(sink);
}

void SampleHub::removeSink(SampleSink* sink) {
  std::lock_guard lock(sinks_mutex_);
  sinks_.erase(std::remove(sinks_.begin(), sinks_.end(), sink), sinks_.end());
}

std::size_t SampleHub::pump() {
  std::size_t moved = 0;
  for (;;) {
    std::size_t n = 0;
    while (n < batch_.size() && queue_.tryPop(batch_[n])) ++n;
    if (n == 0) break;
    {
      std::lock_guard lock(sinks_mutex_);
      for (SampleSink* s : sinks_) s->onSamples(batch_.data(), n);
    }
    moved += n;
    if (n < batch_.size()) break;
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
