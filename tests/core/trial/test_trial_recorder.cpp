// TrialRecorder: every sample and event of an engine trial reaches the workspace, bit for bit, with
// nothing dropped; a full disk stops the recording, reports it, asks for the trial to be stopped and
// keeps what was committed; a recorder killed mid-trial leaves an 'incomplete' trial.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "store/store_test_support.hpp"
#include "trial/trial_metadata.hpp"
#include "trial_test_support.hpp"

namespace rrf {
namespace {

using namespace std::chrono_literals;
using test::CaptureSink;
using test::TempDir;

TrialMeta engineMeta(const EngineConfig& c) {
  TrialContext ctx;
  ctx.operator_name = "tester";
  ctx.steady_start_s = 1.0;
  return buildTrialMeta(c, ctx);
}

TEST(TrialRecorder, RecordsEverySampleAndEventOfAnEngineTrial) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  EngineConfig c = test::sineAnkleConfig();
  auto t = test::makeTwinEngine(c);
  Engine& e = *t.engine;
  SampleHub hub(e, 256);
  CaptureSink seen;
  TrialRecorder rec(store);
  hub.addSink(&seen);
  hub.addSink(&rec);

  const TrialId id = rec.begin(engineMeta(c));
  EXPECT_TRUE(rec.recording());
  test::armAndStart(e);
  test::runRecorded(e, hub, rec, 2500);
  PidGains g = pidFromPaper();
  g.kp_Nm_per_rad *= 0.9;
  ASSERT_FALSE(e.setPidGains(Joint::Ankle, g));
  test::runRecorded(e, hub, rec, 2500);
  ASSERT_FALSE(e.stop());
  test::runRecorded(e, hub, rec, 1500);  // stopping -> idle
  ASSERT_EQ(e.status().state, EngineState::Idle);
  hub.pump();
  const RecorderStatus st = rec.finish();

  EXPECT_EQ(st.state, RecorderState::Finished);
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_EQ(st.events_dropped, 0u);
  EXPECT_EQ(st.pending, 0u);
  EXPECT_TRUE(st.error.empty());
  EXPECT_FALSE(st.stop_requested);
  EXPECT_EQ(e.status().samples_dropped, 0u);
  ASSERT_EQ(seen.samples.size(), e.status().cycle);  // the hub saw every cycle
  EXPECT_EQ(st.recorded, seen.samples.size());
  EXPECT_EQ(st.committed, seen.samples.size());
  EXPECT_EQ(st.events_recorded, seen.events.size());

  EXPECT_TRUE(test::sameBits(store.loadSamples(id), seen.samples));
  const auto events = store.loadEvents(id);
  ASSERT_EQ(events.size(), seen.events.size());
  ASSERT_GE(events.size(), 8u);  // arm, start, gains, stop (each a state change and an applied command), idle
  for (std::size_t i = 0; i < events.size(); ++i) EXPECT_TRUE(test::sameBits(events[i], seen.events[i]));
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].status, TrialStatus::Complete);
  EXPECT_EQ(list[0].operator_name, "tester");
}

// Real pacing on a loaded machine may trip the supervisor (an overrun burst): whatever the engine does,
// the recorder must hold exactly what the hub delivered, so nothing here depends on the trial's course.
TEST(TrialRecorder, RecordsARealTimeTrialWithTheHubOnItsOwnThread) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  EngineConfig c = test::sineAnkleConfig();
  auto t = test::makeTwinEngine(c, 1, std::make_unique<RealTimeClock>());
  Engine& e = *t.engine;
  SampleHub hub(e);
  CaptureSink seen;
  TrialRecorder rec(store);
  hub.addSink(&seen);
  hub.addSink(&rec);
  const TrialId id = rec.begin(engineMeta(c));
  hub.startThread(2ms);
  e.startThread();
  const auto wait_for = [&](auto done) {
    const auto until = std::chrono::steady_clock::now() + 10s;
    while (!done() && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(1ms);
  };
  ASSERT_FALSE(e.arm());
  wait_for([&] { return e.status().state != EngineState::Idle; });
  const bool started = !e.start();  // refused if a trip got there first
  for (int i = 0; i < 20; ++i) {    // gains changed while it runs: events interleaved with the samples
    PidGains g = pidFromPaper();
    g.kp_Nm_per_rad *= i % 2 ? 1.05 : 0.95;
    ASSERT_FALSE(e.setPidGains(Joint::Ankle, g));
    std::this_thread::sleep_for(20ms);
  }
  const bool stopped = !e.stop();  // refused after a trip
  wait_for([&] {
    const EngineState s = e.status().state;
    return s == EngineState::Idle || s == EngineState::Faulted;
  });
  e.stopThread();
  hub.stopThread();  // pumps what is left
  const RecorderStatus st = rec.finish();
  EXPECT_EQ(e.status().samples_dropped, 0u);
  EXPECT_EQ(e.status().events_dropped, 0u);
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_EQ(st.events_dropped, 0u);
  ASSERT_EQ(seen.samples.size(), e.status().cycle);
  EXPECT_TRUE(test::sameBits(store.loadSamples(id), seen.samples));
  const auto events = store.loadEvents(id);
  ASSERT_EQ(events.size(), seen.events.size());
  for (std::size_t i = 0; i < events.size(); ++i) EXPECT_TRUE(test::sameBits(events[i], seen.events[i]));
  std::size_t applied = 0;
  for (const auto& ev : events) applied += ev.kind == EventKind::ParamsApplied;
  // Arm, start, 20 gain changes, stop: each accepted change is reported, whatever the state.
  EXPECT_EQ(applied, 21u + (started ? 1u : 0u) + (stopped ? 1u : 0u));
}

TEST(TrialRecorder, RecordsTrialsOneAfterTheOtherAndIgnoresSamplesBetweenThem) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  TrialRecorder rec(store);
  const auto a = test::syntheticSamples(0, 1500);
  const auto between = test::syntheticSamples(1500, 10);
  const auto b = test::syntheticSamples(2000, 700);
  const TrialId first = rec.begin(TrialMeta{});
  rec.onSamples(a.data(), a.size());
  EXPECT_EQ(rec.finish().recorded, a.size());
  rec.onSamples(between.data(), between.size());  // not recording: not kept, not a drop
  const TrialId second = rec.begin(TrialMeta{});
  rec.onSamples(b.data(), b.size());
  const RecorderStatus st = rec.finish();
  EXPECT_EQ(st.recorded, b.size());
  EXPECT_EQ(st.dropped, 0u);
  EXPECT_TRUE(test::sameBits(store.loadSamples(first), a));
  EXPECT_TRUE(test::sameBits(store.loadSamples(second), b));
  EXPECT_THROW(
      {
        rec.begin(TrialMeta{});
        rec.begin(TrialMeta{});
      },
      std::logic_error);
}

TEST(TrialRecorder, CountsDropsWhenTheRingOverflows) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  // A writer that sleeps for an hour between drains: only the ring holds the samples.
  TrialRecorder rec(store, std::chrono::hours(1));
  rec.begin(TrialMeta{});
  const std::size_t over = 100;
  const auto s = test::syntheticSamples(0, TrialRecorder::kDefaultRingSamples + over);
  // More than the ring holds, in one call (the writer is woken only at its end).
  rec.onSamples(s.data(), s.size());
  // The writer may have been draining during the call; whatever it did not take was dropped, and
  // nothing is lost without being counted.
  const RecorderStatus done = rec.finish();
  EXPECT_EQ(done.recorded + done.dropped, s.size());
  EXPECT_EQ(done.committed, done.recorded);
}

TEST(TrialRecorder, FullDiskStopsRecordingReportsItAndKeepsWhatWasCommitted) {
  TempDir dir;
  TrialStoreOptions small;
  small.max_workspace_bytes = 2 * 1024 * 1024;  // as if the disk had 2 MiB: a few seconds of samples
  auto store = TrialStore::open(dir / "ws.rrf", small);
  EngineConfig c = test::sineAnkleConfig();
  auto t = test::makeTwinEngine(c);
  Engine& e = *t.engine;
  SampleHub hub(e, 256);
  CaptureSink seen;
  TrialRecorder rec(store);
  std::atomic<int> callbacks{0};
  RecorderStatus at_callback;
  rec.setOnFailure([&](const RecorderStatus& s) {
    at_callback = s;
    callbacks.fetch_add(1);
    (void)e.stop();  // Engine::stop may be called from any thread
  });
  hub.addSink(&seen);
  hub.addSink(&rec);
  const TrialId id = rec.begin(engineMeta(c));
  test::armAndStart(e);
  for (int chunk = 0; chunk < 200 && !rec.stopRequested(); ++chunk) test::runRecorded(e, hub, rec, 500);
  ASSERT_TRUE(rec.stopRequested()) << "the workspace never filled up";
  // The engine was told to stop by the callback: it comes to rest within its stop timeout.
  e.runCycles(1500);
  hub.pump();
  EXPECT_EQ(e.status().state, EngineState::Idle);

  const RecorderStatus st = rec.finish();
  EXPECT_EQ(callbacks.load(), 1);
  EXPECT_EQ(at_callback.state, RecorderState::Failed);
  EXPECT_EQ(st.state, RecorderState::Failed);
  ASSERT_TRUE(st.error_kind.has_value());
  EXPECT_EQ(*st.error_kind, TrialStoreError::Kind::DiskFull);
  EXPECT_NE(st.error.find("ws.rrf"), std::string::npos) << st.error;  // says where
  EXPECT_GT(st.discarded_after_failure, 0u);                          // what came after is counted, not kept
  EXPECT_EQ(st.dropped, 0u);

  // What was committed stays, bit for bit, a prefix of what the engine produced; the trial is incomplete.
  const auto kept = store.loadSamples(id);
  ASSERT_GT(kept.size(), 1000u);
  EXPECT_EQ(kept.size(), st.committed);
  ASSERT_LT(kept.size(), seen.samples.size());
  EXPECT_TRUE(
      test::sameBits(kept, std::vector<EngineSample>(seen.samples.begin(),
                                                     seen.samples.begin() + static_cast<std::ptrdiff_t>(kept.size()))));
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].status, TrialStatus::Incomplete);
  EXPECT_EQ(store.checkIntegrity(), "ok");
}

// The child: an engine trial on the twin recorded in (about) real time, reporting after each pump how
// many samples the hub has handed to the recorder. It never returns.
[[noreturn]] void recordEngineTrialUntilKilled(const std::filesystem::path& file, int progress_fd) {
  try {
    auto store = TrialStore::open(file);
    EngineConfig c = test::sineAnkleConfig();
    c.axes[0].limits.tracking_error_rad = 1.0;  // never trip in this test
    auto t = test::makeTwinEngine(c);
    Engine& e = *t.engine;
    SampleHub hub(e, 256);
    TrialRecorder rec(store);
    hub.addSink(&rec);
    rec.begin(engineMeta(c));
    if (e.arm()) _exit(4);
    e.runCycles(1);
    if (e.start()) _exit(4);
    const auto give_up = std::chrono::steady_clock::now() + 60s;
    auto next = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < give_up) {
      e.runCycles(10);  // 10 ms of trial every 10 ms: real time
      hub.pump();
      const std::uint64_t fed = hub.delivered();
      if (write(progress_fd, &fed, sizeof fed) != static_cast<ssize_t>(sizeof fed)) _exit(3);
      next += 10ms;
      std::this_thread::sleep_until(next);
    }
  } catch (...) {
    _exit(2);
  }
  _exit(1);
}

TEST(TrialRecorder, KilledMidTrialLeavesAnIncompleteTrialMissingAtMostTheLastSecond) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  int fds[2];
  ASSERT_EQ(0, pipe(fds));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    recordEngineTrialUntilKilled(file, fds[1]);
  }
  close(fds[1]);
  std::uint64_t fed = 0;
  std::vector<char> buf;
  const auto read_progress = [&](int timeout_ms) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return false;
    char b[4096];
    const ssize_t n = read(fds[0], b, sizeof b);
    if (n <= 0) return false;
    buf.insert(buf.end(), b, b + n);
    while (buf.size() >= sizeof fed) {
      std::memcpy(&fed, buf.data(), sizeof fed);
      buf.erase(buf.begin(), buf.begin() + sizeof fed);
    }
    return true;
  };
  const auto start = std::chrono::steady_clock::now();
  while (fed < 2500 && std::chrono::steady_clock::now() - start < 30s) read_progress(20);
  ASSERT_EQ(0, kill(child, SIGKILL));
  int status = 0;
  ASSERT_EQ(child, waitpid(child, &status, 0));
  while (read_progress(50)) {
  }
  close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child ended by itself, status " << status;
  ASSERT_GE(fed, 2500u);

  auto store = TrialStore::open(file);
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].status, TrialStatus::Incomplete);
  EXPECT_EQ(store.checkIntegrity(), "ok");
  const auto kept = store.loadSamples(list[0].id);
  // Lost: at most the store's open batch (one second, 1000 samples) plus what the ring held for the
  // writer (one writer period, 20 ms at real time) and the last pump's batch (10 cycles) - 1.1 s is the
  // bound stated in docs/trials.md.
  ASSERT_LE(kept.size(), fed);
  RecordProperty("lost_samples", static_cast<int>(fed - kept.size()));
  EXPECT_LE(fed - kept.size(), 1100u) << "fed " << fed << ", kept " << kept.size();
  for (std::size_t i = 0; i < kept.size(); ++i) ASSERT_EQ(kept[i].cycle, i) << "a gap in the kept samples";
}

}  // namespace
}  // namespace rrf
