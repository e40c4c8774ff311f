// Durability: a recorder killed with SIGKILL, and a disk that fills up.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "store_test_support.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::syntheticSamples;
using test::TempDir;
using namespace std::chrono_literals;

constexpr std::size_t kChunk = 50;  // samples per append, as a sample hub hands them over

// The child: records a 1 kHz trial about 100x faster than real time (a batch commit every few
// milliseconds, so the kill often lands inside one) and reports, after every append, how many samples
// it has appended. It never returns.
[[noreturn]] void recordUntilKilled(const std::filesystem::path& file, int progress_fd) {
  try {
    auto store = TrialStore::open(file);
    TrialMeta m;
    m.controller = "adaptive";
    m.rate_hz = 1000.0;
    const TrialId id = store.beginTrial(m);
    EngineEvent started;
    store.appendEvents(id, &started, 1);
    std::vector<EngineSample> chunk;
    const auto give_up = std::chrono::steady_clock::now() + 60s;  // if the parent never kills us
    for (std::uint64_t appended = 0; std::chrono::steady_clock::now() < give_up;) {
      chunk = syntheticSamples(appended, kChunk);
      store.appendSamples(id, chunk.data(), chunk.size());
      appended += kChunk;
      if (write(progress_fd, &appended, sizeof appended) != static_cast<ssize_t>(sizeof appended)) _exit(3);
      std::this_thread::sleep_for(200us);
    }
  } catch (...) {
    _exit(2);
  }
  _exit(4);
}

TEST(TrialStoreDurability, KillNineLosesAtMostTheLastSecond) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  int fds[2];
  ASSERT_EQ(0, pipe(fds));
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(fds[0]);
    recordUntilKilled(file, fds[1]);
  }
  close(fds[1]);

  // Read the progress while the child records; kill it after ~0.5 s, once it has committed a few
  // batches.
  std::uint64_t reported = 0;
  std::vector<char> pending;
  const auto read_progress = [&](int timeout_ms) {
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[4096];
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) return false;
    pending.insert(pending.end(), buf, buf + n);
    const std::size_t whole = pending.size() / 8 * 8;
    if (whole > 0) std::memcpy(&reported, pending.data() + whole - 8, 8);
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(whole));
    return true;
  };
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 500ms ||
         (reported < 5000 && std::chrono::steady_clock::now() - start < 20s))
    read_progress(10);
  ASSERT_EQ(0, kill(child, SIGKILL));
  int status = 0;
  ASSERT_EQ(child, waitpid(child, &status, 0));
  while (read_progress(100)) {
  }
  close(fds[0]);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child ended by itself, status " << status;
  ASSERT_GE(reported, 5000u) << "the child recorded too little to test anything";

  // The workspace is valid, the trial incomplete, and it holds the samples up to within one second
  // (1000 samples at 1 kHz) of the last the child had appended, exactly as appended.
  {
    RawDb raw(file, SQLITE_OPEN_READONLY);
    EXPECT_EQ(raw.value("PRAGMA integrity_check"), "ok");
  }
  auto store = TrialStore::open(file);
  EXPECT_EQ(store.checkIntegrity(), "ok");
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].status, TrialStatus::Incomplete);
  const auto samples = store.loadSamples(list[0].id);
  ASSERT_FALSE(samples.empty());
  const std::uint64_t stored = samples.size();
  EXPECT_GE(stored + 1000, reported) << "lost more than a second: stored " << stored << " of " << reported;
  EXPECT_LE(stored, reported + kChunk);  // at most the append in flight beyond what was reported
  EXPECT_TRUE(test::sameBits(samples, syntheticSamples(0, samples.size())));
  EXPECT_EQ(store.loadEvents(list[0].id).size(), 1u);
  RecordProperty("reported_samples", static_cast<int>(reported));
  RecordProperty("stored_samples", static_cast<int>(stored));
}

TEST(TrialStoreDurability, AFullDiskRaisesAndKeepsTheCommittedBatches) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  TrialStoreOptions small;
  small.max_workspace_bytes = 2 * 1024 * 1024;  // as if the disk had 2 MiB: about 6 one-second batches
  const auto batch = syntheticSamples(0, 1000);
  std::size_t committed = 0;
  TrialId id;
  {
    auto store = TrialStore::open(file, small);
    id = store.beginTrial(TrialMeta{});
    bool failed = false;
    for (int i = 0; i < 100 && !failed; ++i) {
      const auto s = syntheticSamples(committed, 1000);
      try {
        store.appendSamples(id, s.data(), s.size());  // one whole batch: written at once
        committed += s.size();
      } catch (const TrialStoreError& e) {
        failed = true;
        EXPECT_EQ(e.kind(), TrialStoreError::Kind::DiskFull) << e.what();
        const std::string msg = e.what();
        EXPECT_NE(msg.find("full"), std::string::npos) << msg;
        EXPECT_NE(msg.find("SQLITE_FULL"), std::string::npos) << msg;
        EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
        EXPECT_NE(msg.find("writing samples of trial"), std::string::npos) << msg;
      }
    }
    ASSERT_TRUE(failed) << "the size limit never bit";
    ASSERT_GE(committed, 2000u);
    // The store still reads, and what was committed is there.
    EXPECT_EQ(store.loadSamples(id).size(), committed);
    EXPECT_THROW(store.finishTrial(id), TrialStoreError);  // the buffered batch still does not fit
  }
  // Reopened (on a disk with room again): valid, incomplete, every committed batch intact.
  auto store = TrialStore::open(file);
  EXPECT_EQ(store.checkIntegrity(), "ok");
  EXPECT_EQ(store.meta(id).status, TrialStatus::Incomplete);
  const auto back = store.loadSamples(id);
  EXPECT_EQ(back.size(), committed);
  EXPECT_TRUE(test::sameBits(back, syntheticSamples(0, committed)));
  // And it records again.
  const TrialId next = store.beginTrial(TrialMeta{});
  store.appendSamples(next, batch.data(), batch.size());
  store.finishTrial(next);
  EXPECT_EQ(store.loadSamples(next).size(), 1000u);
}

}  // namespace
}  // namespace rrf
