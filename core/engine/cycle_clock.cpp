#include "engine/cycle_clock.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <sstream>
#include <system_error>

namespace rrf {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

timespec toTimespec(std::int64_t t_ns) noexcept {
  // Floor division, so a negative time still has 0 <= tv_nsec < 1e9 as the kernel requires.
  std::int64_t s = t_ns / kNsPerS;
  std::int64_t ns = t_ns % kNsPerS;
  if (ns < 0) {
    ns += kNsPerS;
    --s;
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(s);
  ts.tv_nsec = static_cast<long>(ns);
  return ts;
}

std::string errorText(int err) { return std::system_category().message(err); }

// "unlimited" or the value with its unit; RLIMIT_MEMLOCK is in bytes, RLIMIT_RTPRIO a priority.
std::string limitText(int resource, bool bytes) {
  rlimit lim{};
  if (getrlimit(resource, &lim) != 0) return "unknown";
  if (lim.rlim_cur == RLIM_INFINITY) return "unlimited";
  if (bytes) return std::to_string(lim.rlim_cur / 1024) + " KiB";
  return std::to_string(lim.rlim_cur);
}

bool memlockUnlimited() {
  rlimit lim{};
  return getrlimit(RLIMIT_MEMLOCK, &lim) == 0 && lim.rlim_cur == RLIM_INFINITY;
}

// CAP_IPC_LOCK lifts the memlock limit. Read from /proc rather than through libcap, which the project
// does not otherwise need; if it cannot be read, the process is treated as not having it.
bool hasCapIpcLock() {
  constexpr int kCapIpcLock = 14;  // linux/capability.h
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("CapEff:", 0) != 0) continue;
    std::istringstream hex(line.substr(7));
    unsigned long long caps = 0;
    if (!(hex >> std::hex >> caps)) return false;
    return ((caps >> kCapIpcLock) & 1ULL) != 0;
  }
  return false;
}

void appendSentence(std::string& warning, const std::string& sentence) {
  if (!warning.empty()) warning += ' ';
  warning += sentence;
}

}  // namespace

std::int64_t RealTimeClock::nowNs() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);  // cannot fail for CLOCK_MONOTONIC with a valid pointer
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + static_cast<std::int64_t>(ts.tv_nsec);
}

std::int64_t RealTimeClock::sleepUntilNs(std::int64_t deadline_ns) noexcept {
  const timespec deadline = toTimespec(deadline_ns);
  // clock_nanosleep returns the error number (it does not set errno). With TIMER_ABSTIME a retry after a
  // signal sleeps to the same instant, so the remaining time needs no bookkeeping.
  int rc = 0;
  do {
    rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr);
  } while (rc == EINTR);
  return nowNs();
}

std::int64_t SimulatedClock::sleepUntilNs(std::int64_t deadline_ns) noexcept {
  const std::int64_t now = std::max(now_ns_.load(std::memory_order_relaxed), deadline_ns);
  now_ns_.store(now, std::memory_order_relaxed);
  return now;
}

void SimulatedClock::advanceNs(std::int64_t delta_ns) noexcept {
  if (delta_ns > 0) now_ns_.store(now_ns_.load(std::memory_order_relaxed) + delta_ns, std::memory_order_relaxed);
}

RealtimeSetupReport lockProcessMemory() {
  RealtimeSetupReport report;
  if (!memlockUnlimited() && !hasCapIpcLock()) {
    appendSentence(report.warning,
                   "Memory not locked: the memlock limit is " + limitText(RLIMIT_MEMLOCK, true) +
                       " and the process lacks CAP_IPC_LOCK; mlockall(MCL_FUTURE) under a finite limit would "
                       "make later allocations fail, so page faults may stall the loop instead. Fix: set "
                       "'@realtime - memlock unlimited' in /etc/security/limits.conf (LimitMEMLOCK=infinity "
                       "under systemd), or give the binary CAP_IPC_LOCK (setcap cap_ipc_lock+ep).");
  } else if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    report.memory_locked = true;
  } else {
    const int err = errno;
    appendSentence(report.warning, "mlockall(MCL_CURRENT | MCL_FUTURE) failed: " + errorText(err) + " (memlock limit " +
                                       limitText(RLIMIT_MEMLOCK, true) +
                                       "), so page faults may stall the loop. Fix: raise the memlock limit "
                                       "('@realtime - memlock unlimited' in /etc/security/limits.conf, "
                                       "LimitMEMLOCK=infinity under systemd) or free memory.");
  }
  return report;
}

RealtimeSetupReport tryEnableRealtime(int fifo_priority, bool lock_memory) {
  RealtimeSetupReport report;

  const int min_priority = sched_get_priority_min(SCHED_FIFO);
  const int max_priority = sched_get_priority_max(SCHED_FIFO);
  if (fifo_priority < min_priority || fifo_priority > max_priority) {
    appendSentence(report.warning, "SCHED_FIFO not set: priority " + std::to_string(fifo_priority) +
                                       " is outside the valid range " + std::to_string(min_priority) + ".." +
                                       std::to_string(max_priority) + ".");
  } else {
    sched_param param{};
    param.sched_priority = fifo_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);  // returns the error number
    if (rc == 0) {
      report.fifo_ok = true;
    } else {
      std::string why = "SCHED_FIFO priority " + std::to_string(fifo_priority) +
                        " for the control thread failed: " + errorText(rc) + " (RLIMIT_RTPRIO is " +
                        limitText(RLIMIT_RTPRIO, false) + ").";
      if (rc == EPERM) {
        why +=
            " The loop runs at normal priority, so its wake-up latency is unbounded. Fix: allow real-time "
            "priority for the user in /etc/security/limits.conf (e.g. '@realtime - rtprio 95', then log in "
            "again; LimitRTPRIO=95 under systemd), or give the binary CAP_SYS_NICE (setcap cap_sys_nice+ep); "
            "in a container add --cap-add=SYS_NICE.";
      }
      appendSentence(report.warning, why);
    }
  }

  if (lock_memory) {
    const RealtimeSetupReport memory = lockProcessMemory();
    report.memory_locked = memory.memory_locked;
    if (!memory.warning.empty()) appendSentence(report.warning, memory.warning);
  }
  return report;
}

}  // namespace rrf
