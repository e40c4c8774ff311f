#pragma once
// The pacing of the control loop. The engine sleeps to absolute deadlines (start + k x period), so a
// late wake-up delays one cycle but never shifts the ones after it; the clock behind it is either the
// machine's monotonic clock or a virtual one, so the same engine code runs a real-time trial or a
// simulated trial as fast as the CPU allows.
#include <atomic>
#include <cstdint>
#include <string>

namespace rrf {

class CycleClock {
 public:
  virtual ~CycleClock() = default;

  // Monotonic time in ns on an arbitrary but fixed origin. Real-time safe.
  virtual std::int64_t nowNs() noexcept = 0;

  // Blocks until nowNs() >= deadline_ns and returns the time of waking (wake latency = return value -
  // deadline_ns). A deadline already past returns at once: that cycle overran. Real-time safe (the
  // sleep is the one syscall the cycle makes besides reading the clock).
  virtual std::int64_t sleepUntilNs(std::int64_t deadline_ns) noexcept = 0;

  // True for virtual time: there is nothing to gain from real-time scheduling, and wall-clock rates
  // (samples per second to a plot) do not apply.
  virtual bool isSimulated() const noexcept = 0;
};

// CLOCK_MONOTONIC: not stepped by NTP or the operator setting the date, so deadlines stay evenly spaced.
class RealTimeClock final : public CycleClock {
 public:
  // Real-time safe.
  std::int64_t nowNs() noexcept override;
  // clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): an absolute deadline, so being interrupted by a
  // signal (EINTR) is simply retried with the same deadline, with no drift. Returns the clock read after
  // waking, >= deadline_ns unless the kernel rejected the call (cannot happen for a valid clock). Real-time safe.
  std::int64_t sleepUntilNs(std::int64_t deadline_ns) noexcept override;
  bool isSimulated() const noexcept override { return false; }
};

// Virtual time: sleeping jumps straight to the deadline, so a loop paced by it runs as fast as possible
// with zero wake latency, and its results do not depend on how loaded the machine is. Time never moves
// backwards. The time is an atomic so another thread may read nowNs() while the loop advances it.
class SimulatedClock final : public CycleClock {
 public:
  explicit SimulatedClock(std::int64_t start_ns = 0) noexcept : now_ns_(start_ns) {}

  // Real-time safe.
  std::int64_t nowNs() noexcept override { return now_ns_.load(std::memory_order_relaxed); }
  // Moves time to deadline_ns (not back, if it is already past) and returns it. Real-time safe.
  std::int64_t sleepUntilNs(std::int64_t deadline_ns) noexcept override;
  bool isSimulated() const noexcept override { return true; }

  // Lets a test model time spent computing (e.g. to provoke overruns): time moves forward by delta_ns
  // (negative values are ignored). Real-time safe.
  void advanceNs(std::int64_t delta_ns) noexcept;

 private:
  // Written by the loop thread only; relaxed is enough because it orders nothing else.
  std::atomic<std::int64_t> now_ns_;
};

struct RealtimeSetupReport {
  bool fifo_ok = false;        // the calling thread now runs SCHED_FIFO at the requested priority
  bool memory_locked = false;  // mlockall(MCL_CURRENT | MCL_FUTURE) is in effect for the whole process
  std::string warning;         // empty when everything requested succeeded; otherwise what failed, why, and the fix
};

// Makes the calling thread a real-time thread: SCHED_FIFO at fifo_priority (1..99 on Linux), and, if
// lock_memory, locks all current and future pages of the process in RAM so no page fault stalls the
// cycle. Never aborts: whatever fails is reported, and the loop then runs with unbounded latency.
//
// Memory is locked only when the memlock limit is unlimited or the process has CAP_IPC_LOCK: with a
// finite limit, MCL_FUTURE would make every later allocation of the whole process (the GUI's
// included) fail once the limit is reached, which is worse than not locking.
//
// Call once at the start of the control thread, before the loop; not real-time safe (it allocates the
// warning and reads /proc). lock_memory = false is for tests, which must not lock a sanitizer's shadow
// memory, and for programs that lock memory themselves.
RealtimeSetupReport tryEnableRealtime(int fifo_priority, bool lock_memory = true);
// Only the memory half (mlockall is per process): memory_locked and warning as above. The engine calls
// it before a rig's bring-up, from the caller's thread, so that the first mlockall of a large process
// (a Qt GUI maps hundreds of MB) does not fall between the bring-up and the loop's first cycle, where
// the drives' deadlines are already counting.
RealtimeSetupReport lockProcessMemory();

}  // namespace rrf
