#pragma once
// Serves the engine's samples - and, when built from the engine, its events - to several consumers
// (plots, the event log, the recorder, metrics) from the engine's two SPSC queues: the loop pushes each
// sample and event once; the hub, on its own (non-real-time) thread or when pumped, pops them in
// batches and hands every sink the same batches, so no consumer costs the loop anything.
//
// Order: every sink sees samples and events in the order the loop produced them. An event stamped
// cycle c (a change applied, a mode switch or a trip in cycle c) reaches onEvents before the sample of
// cycle c reaches onSamples, and after the sample of cycle c - 1.
//
// Events and the GUI (for the GUI's event log; hgui): build the hub with SampleHub(Engine&) - it is
// then the event queue's ONLY consumer, so nothing else may call engine.events().tryPop() - and
// receive the events in a sink:
//     class EventLogSink : public rrf::SampleSink {
//       void onSamples(const EngineSample*, std::size_t) override {}
//       void onEvents(const EngineEvent* e, std::size_t n) override { /* append e[0..n) to the log */ }
//     };
// onEvents runs on the thread that calls pump() (the GUI thread when the GUI pumps). A hub built from
// the sample queue alone, SampleHub(engine.samples()), leaves the event queue alone (the old
// behaviour: then exactly one other reader drains engine.events()).
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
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
  // Called on the hub's thread with consecutive events, interleaved with onSamples in the loop's order
  // (see above); the pointer is valid during the call only. Only a hub that drains the event queue
  // calls it. Default: events are ignored.
  virtual void onEvents(const EngineEvent* /*events*/, std::size_t /*count*/) {}
};

class SampleHub {
 public:
  // Samples only: the event queue is left to another consumer.
  explicit SampleHub(Engine::SampleQueue& samples, std::size_t batch = 1024);
  // Samples and events: the hub is the only consumer of both queues.
  SampleHub(Engine::SampleQueue& samples, Engine::EventQueue& events, std::size_t batch = 1024);
  explicit SampleHub(Engine& engine, std::size_t batch = 1024);
  ~SampleHub();
  SampleHub(const SampleHub&) = delete;
  SampleHub& operator=(const SampleHub&) = delete;

  // Sinks may be added and removed from any thread, also while the hub's thread pumps (a sink removed
  // is not called after removeSink returns). A sink must not call back into the hub from its callbacks.
  void addSink(SampleSink* sink);
  void removeSink(SampleSink* sink);
  // Drains what is queued now (up to the batch size of samples per round) and returns how many samples
  // it moved. One thread at a time (the hub's own thread, or the caller's when it has none).
  std::size_t pump();
  // Pumps every period on its own thread until stopThread().
  void startThread(std::chrono::milliseconds period = std::chrono::milliseconds(5));
  void stopThread();
  bool drainsEvents() const noexcept { return events_ != nullptr; }
  std::uint64_t delivered() const noexcept { return delivered_.load(std::memory_order_relaxed); }
  std::uint64_t eventsDelivered() const noexcept { return events_delivered_.load(std::memory_order_relaxed); }

 private:
  // Hands samples [0, n) and the held events they follow to every sink, in the loop's order. When
  // `drained` (the sample queue was found empty), the held events beyond the last sample go too.
  void deliver(std::size_t n, bool drained);

  Engine::SampleQueue& queue_;
  Engine::EventQueue* events_ = nullptr;
  std::vector<EngineSample> batch_;
  std::vector<EngineEvent> held_events_;  // popped, not yet delivered (capacity: the event queue's)
  std::mutex sinks_mutex_;                // between add/remove and pump, both non-real-time
  std::vector<SampleSink*> sinks_;
  std::atomic<bool> quit_{false};
  std::atomic<std::uint64_t> delivered_{0};
  std::atomic<std::uint64_t> events_delivered_{0};
  std::thread thread_;
};

}  // namespace rrf
