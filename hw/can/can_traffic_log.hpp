#pragma once
// Recording bus traffic from the real-time cycle to a candump -L file without ever blocking the cycle.
//
//   CanTrafficLogger logger(...);          // owns the file, a lock-free SPSC queue and a writer thread
//   LoggingCanBus bus(inner_bus, logger);  // a CanBus decorator: every frame sent (Ok) or received is queued
//   ... the cycle uses `bus` instead of `inner_bus` ...
//   logger.stop();                          // drains the queue, writes the rest, closes the file
//
// The cycle side pushes a copy of each frame (real-time safe: no allocation, no lock, no I/O); when the
// queue is full the frame is not logged and `dropped()` counts it. The writer thread (not real-time)
// formats and writes the lines; a write error (disk full) is kept in writeError() and counted, never
// thrown into the cycle. Only one thread may feed one logger (the queue has a single producer): use one
// logger per bus user thread.
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include "can/can_bus.hpp"
#include "engine/cycle_clock.hpp"
#include "engine/spsc_queue.hpp"

namespace rrf::hw {

class CanTrafficLogger {
 public:
  static constexpr std::size_t kQueueCapacity = 8192;  // frames; 8 frames per 1 ms cycle -> about 1 s of slack

  struct Options {
    Options() = default;
    Options(std::string file_path, std::string iface_name) : path(std::move(file_path)), iface(std::move(iface_name)) {}

    std::string path;
    std::string iface = "can0";            // the interface name written on every line
    std::int64_t timestamp_offset_ns = 0;  // added to each frame's t_ns (e.g. wall clock - monotonic)
    bool start_writer = true;              // false: queue only until startWriter() (lets a test fill the queue)
  };
  struct OpenResult {
    std::unique_ptr<CanTrafficLogger> logger;
    std::string error;
  };
  // Opens (truncates) the file and starts the writer thread. Not real-time.
  static OpenResult open(const Options& options);

  ~CanTrafficLogger();  // stop()
  CanTrafficLogger(const CanTrafficLogger&) = delete;
  CanTrafficLogger& operator=(const CanTrafficLogger&) = delete;

  // Queues one frame for the file; false (and dropped() + 1) when the queue is full. The single producer
  // thread only. Real-time safe.
  bool record(const CanFrame& frame) noexcept;

  void startWriter();
  // Drains the queue into the file, flushes and closes it. Idempotent. Not real-time.
  void stop();

  std::uint64_t recorded() const noexcept { return recorded_.load(std::memory_order_relaxed); }
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  std::uint64_t written() const noexcept { return written_.load(std::memory_order_relaxed); }
  std::uint64_t writeFailures() const noexcept { return write_failures_.load(std::memory_order_relaxed); }
  std::string writeError() const;
  const std::string& path() const noexcept { return options_.path; }

 private:
  CanTrafficLogger(std::FILE* file, Options options);
  void writerLoop();
  void drainOnce();

  Options options_;
  std::FILE* file_ = nullptr;
  std::unique_ptr<SpscQueue<CanFrame, kQueueCapacity>> queue_;
  std::thread writer_;
  std::atomic<bool> stop_requested_{false};
  std::atomic<std::uint64_t> recorded_{0}, dropped_{0}, written_{0}, write_failures_{0};
  mutable std::mutex error_mutex_;  // guards write_error_ (writer thread and readers; never the cycle)
  std::string write_error_;
  bool stopped_ = false;
};

// A CanBus that forwards to `inner` and records every frame it sends (only when the send returned Ok) and
// every frame it receives, in call order. Frames without a time stamp (t_ns == 0) are stamped with
// `clock` (CLOCK_MONOTONIC when null) before they are recorded and, for sends, before they are forwarded.
class LoggingCanBus final : public CanBus {
 public:
  LoggingCanBus(CanBus& inner, CanTrafficLogger& logger, CycleClock* clock = nullptr) noexcept
      : inner_(inner), logger_(logger), clock_(clock) {}

  // Real-time safe.
  TxResult send(const CanFrame& frame) noexcept override;
  // Real-time safe.
  std::size_t receive(std::span<CanFrame> out) noexcept override;
  BusState state() const noexcept override { return inner_.state(); }
  BusCounters counters() const noexcept override { return inner_.counters(); }
  const char* describe() const noexcept override { return inner_.describe(); }

 private:
  std::int64_t now() noexcept;
  CanBus& inner_;
  CanTrafficLogger& logger_;
  CycleClock* clock_;
};

}  // namespace rrf::hw
