#include "thread_knobs.hpp"

#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

namespace rrf::bench {
namespace {

// struct sched_attr of sched_setattr(2); glibc 2.36 has neither the type nor a wrapper.
struct SchedAttr {
  std::uint32_t size;
  std::uint32_t sched_policy;
  std::uint64_t sched_flags;
  std::int32_t sched_nice;
  std::uint32_t sched_priority;
  std::uint64_t sched_runtime;
  std::uint64_t sched_deadline;
  std::uint64_t sched_period;
};

std::string errorText() { return std::strerror(errno); }

long voluntarySwitches(pid_t tid) {
  std::ifstream status("/proc/self/task/" + std::to_string(tid) + "/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("voluntary_ctxt_switches:", 0) == 0) return std::stol(line.substr(24));
  return -1;
}

std::string pin(pid_t tid, int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  if (sched_setaffinity(tid, sizeof set, &set) != 0) return "CPU " + std::to_string(cpu) + " refused: " + errorText();
  return "on CPU " + std::to_string(cpu);
}

std::string renice(pid_t tid, int nice) {
  // On Linux, PRIO_PROCESS with a thread id sets that thread's nice only.
  if (setpriority(PRIO_PROCESS, static_cast<id_t>(tid), nice) != 0)
    return "nice " + std::to_string(nice) + " refused: " + errorText();
  return "nice " + std::to_string(nice);
}

std::string slice(pid_t tid, int slice_us) {
  SchedAttr a{};
  a.size = sizeof a;
  a.sched_policy = SCHED_OTHER;
  errno = 0;
  a.sched_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(tid));  // keep the nice it has
  a.sched_runtime = static_cast<std::uint64_t>(slice_us) * 1000u;
  if (syscall(SYS_sched_setattr, tid, &a, 0u) != 0)
    return "slice " + std::to_string(slice_us) + " us refused: " + errorText();
  return "slice " + std::to_string(slice_us) + " us";
}

}  // namespace

pid_t findEngineThread() {
  const pid_t self = static_cast<pid_t>(syscall(SYS_gettid));
  pid_t best = -1;
  long most = -1;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) {
    const pid_t tid = static_cast<pid_t>(std::stol(entry.path().filename().string()));
    if (tid == self) continue;
    const long n = voluntarySwitches(tid);
    if (n > most) {
      most = n;
      best = tid;
    }
  }
  return best;
}

std::string applyKnobs(const ThreadKnobs& k, pid_t engine_tid) {
  std::string done;
  const auto add = [&](const std::string& who, const std::string& what) {
    if (!done.empty()) done += ", ";
    done += who + " " + what;
  };
  const pid_t gui = static_cast<pid_t>(syscall(SYS_gettid));
  if ((k.engine_cpu || k.engine_nice || k.engine_slice_us) && engine_tid < 0) add("engine thread", "not found");
  if (engine_tid >= 0) {
    if (k.engine_cpu) add("engine", pin(engine_tid, *k.engine_cpu));
    if (k.engine_nice) add("engine", renice(engine_tid, *k.engine_nice));
    if (k.engine_slice_us) add("engine", slice(engine_tid, *k.engine_slice_us));
  }
  if (k.gui_cpu) add("GUI", pin(gui, *k.gui_cpu));
  if (k.gui_nice) add("GUI", renice(gui, *k.gui_nice));
  return done;
}

}  // namespace rrf::bench
