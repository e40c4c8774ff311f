#pragma once
// Serves the engine's samples to several consumers (plots, recorder, metrics) from its one SPSC queue:
// the loop pushes each sample once; the hub, on its own (non-real-time) thread or when pumped, pops
// them in batches and hands every sink the same batch, so no consumer costs the loop anything.
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/engine.hpp"

namespace rrf {

class SampleSink {
 public:
  virtual ~SampleSink() = default;
  // Called on the hub's thread with consecutive samples; the pointer is valid during the call only.
  virtual void onSamples(const EngineSample* samples, std::size_t count) = 0;
};

class SampleHub {
 public:
  explicit SampleHub(Engine::SampleQueue& queue, std::size_t batch = 1024);
  ~SampleHub();

  void addSink(SampleSink* sink);
  void removeSink(SampleSink* sink);
  // Drains what is queued now (up to the batch size per round) and returns how many samples it moved.
  std::size_t pump();
  // Pumps every period on its own thread until stopThread().
  void startThread(std::chrono::milliseconds period = std::chrono::milliseconds(5));
  void stopThread();
  std::uint64_t delivered() const noexcept { return delivered_.load(std::memory_order_relaxed); }

 private:
  Engine::SampleQueue& queue_;
  std::vector<EngineSample> batch_;
  std::mutex sinks_mutex_;  // between add/remove and pump, both non-real-time
  std::vector<SampleSink*> sinks_;
  std::atomic<bool> quit_{false};
  std::atomic<std::uint64_t> delivered_{0};
  std::thread thread_;
};

}  // namespace rrf
