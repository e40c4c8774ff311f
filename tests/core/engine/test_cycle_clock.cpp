#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <sstream>
#include <thread>
#include <vector>

#include "engine/cycle_clock.hpp"
#include "engine/cycle_stats.hpp"

namespace rrf {
namespace {

constexpr std::int64_t kMsNs = 1'000'000;

TEST(CycleClockSimulated, SleepJumpsToTheDeadlineAtOnce) {
  SimulatedClock clock(5 * kMsNs);
  EXPECT_TRUE(clock.isSimulated());
  EXPECT_EQ(clock.nowNs(), 5 * kMsNs);
  EXPECT_EQ(clock.sleepUntilNs(6 * kMsNs), 6 * kMsNs);  // zero wake latency
  EXPECT_EQ(clock.nowNs(), 6 * kMsNs);
}

TEST(CycleClockSimulated, PastDeadlineDoesNotMoveTimeBack) {
  SimulatedClock clock(10 * kMsNs);
  EXPECT_EQ(clock.sleepUntilNs(3 * kMsNs), 10 * kMsNs);  // an overrun: wakes now, as the real clock does
  EXPECT_EQ(clock.nowNs(), 10 * kMsNs);
}

TEST(CycleClockSimulated, AdvanceModelsComputeTime) {
  SimulatedClock clock;
  EXPECT_EQ(clock.nowNs(), 0);
  clock.advanceNs(300'000);
  EXPECT_EQ(clock.nowNs(), 300'000);
  clock.advanceNs(-1'000);  // ignored: time is monotonic
  EXPECT_EQ(clock.nowNs(), 300'000);
  clock.advanceNs(1'200'000);  // compute longer than the period: the 1 ms deadline is missed
  EXPECT_EQ(clock.sleepUntilNs(kMsNs), 1'500'000);
}

TEST(CycleClockSimulated, MillionCycleLoopRunsWithZeroLatency) {
  SimulatedClock clock;
  CycleClock& c = clock;  // through the interface, as the engine uses it
  const std::int64_t start_ns = c.nowNs();
  std::int64_t worst_latency_ns = 0;
  for (std::int64_t k = 1; k <= 1'000'000; ++k) {
    const std::int64_t deadline_ns = start_ns + k * kMsNs;
    worst_latency_ns = std::max(worst_latency_ns, c.sleepUntilNs(deadline_ns) - deadline_ns);
  }
  EXPECT_EQ(worst_latency_ns, 0);
  EXPECT_EQ(c.nowNs(), start_ns + 1'000'000 * kMsNs);
}

TEST(CycleClockRealTime, IsMonotonicAndNotSimulated) {
  RealTimeClock clock;
  EXPECT_FALSE(clock.isSimulated());
  std::int64_t prev = clock.nowNs();
  EXPECT_GT(prev, 0);
  for (int i = 0; i < 10000; ++i) {
    const std::int64_t now = clock.nowNs();
    ASSERT_GE(now, prev);
    prev = now;
  }
}

TEST(CycleClockRealTime, SleepUntilReturnsNoEarlierThanTheDeadline) {
  RealTimeClock clock;
  const std::int64_t deadline_ns = clock.nowNs() + 2 * kMsNs;
  const std::int64_t wake_ns = clock.sleepUntilNs(deadline_ns);
  SCOPED_TRACE("wake latency " + std::to_string(wake_ns - deadline_ns) + " ns");
  EXPECT_GE(wake_ns, deadline_ns);
  EXPECT_GE(clock.nowNs(), wake_ns);
}

TEST(CycleClockRealTime, PastDeadlineReturnsWithoutSleeping) {
  RealTimeClock clock;
  const std::int64_t before_ns = clock.nowNs();
  const std::int64_t wake_ns = clock.sleepUntilNs(before_ns - 50 * kMsNs);
  EXPECT_GE(wake_ns, before_ns);  // no upper bound: a loaded VM may deschedule the test anywhere
}

std::atomic<int> g_signals_handled{0};
extern "C" void countSignal(int) { g_signals_handled.fetch_add(1, std::memory_order_relaxed); }

TEST(CycleClockRealTime, SignalDuringSleepIsRetriedToTheSameDeadline) {
  // A signal handler interrupts clock_nanosleep with EINTR; the clock must go back to sleep until the
  // same absolute deadline instead of returning early.
  struct sigaction action {
  }, previous{};
  action.sa_handler = countSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: make the interruption visible to the sleeper
  ASSERT_EQ(sigaction(SIGUSR1, &action, &previous), 0);
  g_signals_handled.store(0);

  RealTimeClock clock;
  std::atomic<bool> about_to_sleep{false}, sender_done{false};
  std::int64_t deadline_ns = 0, wake_ns = 0;
  std::thread sleeper([&] {
    deadline_ns = clock.nowNs() + 150 * kMsNs;
    about_to_sleep.store(true);
    wake_ns = clock.sleepUntilNs(deadline_ns);
    // Stay alive until every signal was sent, so each one is delivered to this thread.
    while (!sender_done.load()) std::this_thread::yield();
  });
  while (!about_to_sleep.load()) std::this_thread::yield();
  for (int i = 0; i < 3; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    pthread_kill(sleeper.native_handle(), SIGUSR1);
  }
  sender_done.store(true);
  sleeper.join();
  ASSERT_EQ(sigaction(SIGUSR1, &previous, nullptr), 0);

  SCOPED_TRACE(std::to_string(g_signals_handled.load()) + " signals handled; wake latency " +
               std::to_string(wake_ns - deadline_ns) + " ns");
  EXPECT_GE(wake_ns, deadline_ns);
  EXPECT_GE(g_signals_handled.load(), 1);
}

TEST(CycleClockRealTime, AbsoluteDeadlineLoopAt1kHzDoesNotDrift) {
  // 200 cycles at 1 kHz. Hard assertions only on what the clock guarantees: every wake is at or after its
  // deadline, and wakes are monotonic. The period is checked robustly: the median, over k, of the span
  // from wake k to wake k + 100 divided by 100. With absolute deadlines it is 1 ms plus the difference of
  // two latencies / 100, so a few long stalls on a loaded 2-core VM cannot move it, while a loop that
  // slept relative to its wake-up (accumulating every latency) would show its mean latency here.
  constexpr int kCycles = 200;
  constexpr int kSpan = 100;
  RealTimeClock clock;
  std::vector<std::int64_t> wakes_ns, latencies_ns;
  wakes_ns.reserve(kCycles);
  latencies_ns.reserve(kCycles);
  const std::int64_t start_ns = clock.nowNs();
  for (int k = 1; k <= kCycles; ++k) {
    const std::int64_t deadline_ns = start_ns + k * kMsNs;
    const std::int64_t wake_ns = clock.sleepUntilNs(deadline_ns);
    ASSERT_GE(wake_ns, deadline_ns) << "cycle " << k;
    if (!wakes_ns.empty()) {
      ASSERT_GE(wake_ns, wakes_ns.back());
    }
    wakes_ns.push_back(wake_ns);
    latencies_ns.push_back(wake_ns - deadline_ns);
  }
  std::vector<double> spans_ms;
  for (int k = 0; k + kSpan < kCycles; ++k)
    spans_ms.push_back(
        static_cast<double>(wakes_ns[static_cast<std::size_t>(k + kSpan)] - wakes_ns[static_cast<std::size_t>(k)]) /
        (kSpan * 1e6));
  std::nth_element(spans_ms.begin(), spans_ms.begin() + static_cast<std::ptrdiff_t>(spans_ms.size() / 2),
                   spans_ms.end());
  const double median_period_ms = spans_ms[spans_ms.size() / 2];
  const double mean_period_ms = static_cast<double>(wakes_ns.back() - start_ns) / (kCycles * 1e6);

  const LatencyPercentiles lat = percentilesOf(latencies_ns);
  std::ostringstream report;
  report << "mean period " << mean_period_ms << " ms, median 100-cycle period " << median_period_ms
         << " ms; wake latency p50 " << lat.p50_ns << " ns, p99 " << lat.p99_ns << " ns, max " << lat.max_ns << " ns";
  SCOPED_TRACE(report.str());
  EXPECT_NEAR(median_period_ms, 1.0, 0.05);
  EXPECT_GE(mean_period_ms, 1.0);  // every wake is at or after its deadline, so never shorter
}

TEST(CycleClockRealtimeSetup, ReportsInsteadOfAborting) {
  // On a separate thread, so whatever scheduling it gets ends with the thread. No memory locking: it
  // would lock the whole test process (and a sanitizer's shadow memory) for the rest of the run.
  RealtimeSetupReport report;
  int policy = -1;
  std::thread t([&] {
    report = tryEnableRealtime(10, false);
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy, &param);
  });
  t.join();
  SCOPED_TRACE("warning: '" + report.warning + "'");
  EXPECT_FALSE(report.memory_locked);  // not requested
  if (report.fifo_ok) {
    EXPECT_EQ(policy, SCHED_FIFO);
    EXPECT_TRUE(report.warning.empty());
  } else {
    EXPECT_NE(policy, SCHED_FIFO);
    EXPECT_NE(report.warning.find("SCHED_FIFO"), std::string::npos);
  }
}

TEST(CycleClockRealtimeSetup, InvalidPriorityIsRejectedWithTheValidRange) {
  RealtimeSetupReport report;
  std::thread t([&] { report = tryEnableRealtime(1000, false); });
  t.join();
  EXPECT_FALSE(report.fifo_ok);
  EXPECT_FALSE(report.memory_locked);
  EXPECT_NE(report.warning.find("1000"), std::string::npos) << report.warning;
  EXPECT_NE(report.warning.find("1..99"), std::string::npos) << report.warning;
}

}  // namespace
}  // namespace rrf
