#pragma once
// A CanBus decorator between the master and its bus that can start and stop recording the traffic to
// a candump -L file at any time, from any (non-real-time) thread, while the engine cycle keeps using
// the bus: the workbench's "Record CAN traffic" and rrf-trial's --can-log both go through it.
//
// The cycle side (send/receive) is real-time safe: two atomic counter operations and, while recording,
// one push into the logger's lock-free queue. Stopping detaches the logger first and then waits until
// the cycle is no longer inside a push before the logger is flushed and destroyed (a grace period, like
// RCU), so the loop never touches a logger that is gone.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "can/can_bus.hpp"
#include "can/can_traffic_log.hpp"
#include "engine/cycle_clock.hpp"

namespace rrf::hw {

class TrafficTap final : public CanBus {
 public:
  // clock: time stamps for frames without one (the virtual hub's time, so a log of a simulated run is
  // in trial time); null: CLOCK_MONOTONIC.
  TrafficTap(CanBus& inner, std::shared_ptr<CycleClock> clock, std::int64_t timestamp_offset_ns, std::string iface);
  ~TrafficTap() override;

  // Real-time safe.
  TxResult send(const CanFrame& frame) noexcept override;
  // Real-time safe.
  std::size_t receive(std::span<CanFrame> out) noexcept override;
  BusState state() const noexcept override { return inner_.state(); }
  BusCounters counters() const noexcept override { return inner_.counters(); }
  const char* describe() const noexcept override { return inner_.describe(); }

  struct LogSummary {
    std::string path;
    std::uint64_t written = 0;
    std::uint64_t dropped = 0;
    std::string write_error;  // empty when every line was written
  };
  // Not real-time. Starts recording into `path` (truncated); a recording already running is stopped
  // first. Returns the reason when the file cannot be opened (nothing changes then).
  std::optional<std::string> startLog(const std::string& path);
  // Not real-time. Stops recording, flushes and closes the file; nothing when no recording ran.
  std::optional<LogSummary> stopLog();
  bool logging() const noexcept { return logger_.load(std::memory_order_acquire) != nullptr; }
  std::string logPath() const;

 private:
  void record(CanFrame& f) noexcept;
  std::int64_t now() noexcept;

  CanBus& inner_;
  std::shared_ptr<CycleClock> clock_;
  std::int64_t offset_ns_;
  std::string iface_;
  std::atomic<CanTrafficLogger*> logger_{nullptr};
  std::atomic<int> in_use_{0};  // cycle-side pushes in progress
  mutable std::mutex control_;  // start/stop callers only; the cycle never takes it
  std::unique_ptr<CanTrafficLogger> owned_;
};

}  // namespace rrf::hw
