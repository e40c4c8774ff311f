// `rrf-trial sync` as the separate process a rig runs, against a real PostgreSQL server: the server
// crashing mid-sync (pg_ctl stop -m immediate) and coming back, the sync process killed midway, and
// four rigs pushing at once while two analysts compare. Each ends with every trial in the lab store
// once, complete, with the hash its rig computed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <set>
#include <thread>

#include "lab_sync_test_support.hpp"
#include "trial/trial_comparison.hpp"

extern char** environ;

namespace rrf {
namespace {

using Clock = std::chrono::steady_clock;
using test::LabSyncTest;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// rrf-trial with args, its stdout and stderr into files; returns the pid.
pid_t spawnTrialCli(const std::vector<std::string>& args, const std::filesystem::path& log) {
  std::vector<std::string> argv_s{RRF_TRIAL_BIN};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  return rc == 0 ? pid : -1;
}

// Waits for the process; its exit code, or -1 on a signal or after the timeout (then it is killed).
int waitFor(pid_t pid, std::chrono::seconds timeout) {
  const Clock::time_point t0 = Clock::now();
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (Clock::now() - t0 > timeout) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

std::string readFile(const std::filesystem::path& p) {
  std::string s;
  if (std::FILE* f = std::fopen(p.c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
    std::fclose(f);
  }
  return s;
}

class LabSyncProcessTest : public LabSyncTest {
 protected:
  // Polls the lab store (as the superuser) until it holds at least n trials.
  bool waitForTrials(int n, std::chrono::seconds timeout) {
    const Clock::time_point t0 = Clock::now();
    while (Clock::now() - t0 < timeout) {
      if (std::stoi(queryValue("SELECT count(*) FROM trials").value_or("0")) >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // Every trial of ws is in the lab store once, whole, hashing as in ws, and marked synced in ws.
  void expectAllSyncedOnce(TrialStore& ws, const std::string& rig_name) {
    TrialStore lab = TrialStore::open(conninfo());
    std::map<std::string, TrialId> by_uid;
    for (const TrialSummary& t : lab.listTrials()) {
      if (t.rig_name != rig_name) continue;
      EXPECT_TRUE(by_uid.emplace(t.trial_uid, t.id).second) << "trial " << t.trial_uid << " stored twice";
    }
    const auto local = ws.listTrials();
    EXPECT_EQ(by_uid.size(), local.size()) << rig_name;
    for (const TrialSummary& t : local) {
      const auto it = by_uid.find(t.trial_uid);
      if (it == by_uid.end()) {
        ADD_FAILURE() << rig_name << ": trial " << t.id.value << " is missing from the lab store";
        continue;
      }
      EXPECT_EQ(lab.contentHash(it->second), ws.contentHash(t.id)) << rig_name << " trial " << t.id.value;
      EXPECT_EQ(ws.syncMarks(t.id).size(), 1u) << rig_name << " trial " << t.id.value;
    }
  }
};

TEST_F(LabSyncProcessTest, AServerStopMidSyncIsWaitedOutAndNothingIsLostOrDuplicated) {
  ASSERT_TRUE(canControlServer()) << "RRF_TEST_PG_CLUSTER and RRF_TEST_PG_DIR must name the test cluster";
  const int n = 40;
  { makeRigWorkspace("rig-a.rrfw", "Rig A", n, 2000); }
  const auto log = workspacePath("sync.log");
  const pid_t pid = spawnTrialCli(
      {"sync", "--workspace", workspacePath("rig-a.rrfw").string(), "--to", operatorLocation(), "--retry-for", "90"},
      log);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitForTrials(8, std::chrono::seconds(60))) << readFile(log);
  stopImmediate();  // a server crash while the sync is writing
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  restart();
  const int code = waitFor(pid, std::chrono::seconds(180));
  const std::string out = readFile(log);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("cannot be reached: retrying"), std::string::npos) << out;
  EXPECT_NE(out.find("reconnection"), std::string::npos) << out;
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), std::to_string(n)) << out;
  EXPECT_EQ(queryValue("SELECT count(DISTINCT trial_uid) FROM trials"), std::to_string(n));
  EXPECT_EQ(queryValue("SELECT count(*) FROM sample_batches"), std::to_string(2 * n));
  TrialStore ws = TrialStore::open(workspacePath("rig-a.rrfw"));
  expectAllSyncedOnce(ws, "Rig A");
}

TEST_F(LabSyncProcessTest, ASyncKilledMidwayIsFinishedByTheNextWithoutDuplicates) {
  const int n = 30;
  { makeRigWorkspace("rig-a.rrfw", "Rig A", n, 2000); }
  const auto log = workspacePath("sync.log");
  const pid_t pid =
      spawnTrialCli({"sync", "--workspace", workspacePath("rig-a.rrfw").string(), "--to", operatorLocation()}, log);
  ASSERT_GT(pid, 0);
  ASSERT_TRUE(waitForTrials(5, std::chrono::seconds(60))) << readFile(log);
  kill(pid, SIGKILL);
  EXPECT_EQ(waitFor(pid, std::chrono::seconds(10)), -1);
  const int before = std::stoi(queryValue("SELECT count(*) FROM trials").value_or("0"));
  EXPECT_LT(before, n) << "the sync finished before it was killed: make the trials longer";
  TrialStore ws = TrialStore::open(workspacePath("rig-a.rrfw"));
  const LabSyncReport r = syncToLabStore(ws, operatorLocation(), fastRetry());
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_EQ(r.pushed + r.already, static_cast<std::size_t>(n));
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), std::to_string(n));
  EXPECT_EQ(queryValue("SELECT count(*) FROM sample_batches"), std::to_string(2 * n));
  expectAllSyncedOnce(ws, "Rig A");
}

TEST_F(LabSyncProcessTest, FourRigsPushFiftyTrialsEachWhileTwoAnalystsCompare) {
  const int rigs = 4, per_rig = 50;
  std::vector<std::string> users;
  for (int r = 0; r < rigs; ++r) {
    users.push_back("rrf_test_rig" + std::to_string(r + 1));
    addLabUser(conninfo(), users.back(), LabRole::Operator);
    makeRigWorkspace("rig-" + std::to_string(r + 1) + ".rrfw", "Rig " + std::to_string(r + 1), per_rig, 1000);
  }
  std::atomic<bool> pushing{true};
  std::atomic<int> comparisons{0};
  std::vector<std::string> analyst_errors(2);
  std::vector<std::thread> analysts;
  for (int a = 0; a < 2; ++a)
    analysts.emplace_back([&, a] {
      try {
        TrialStore lab = TrialStore::open(analystLocation());
        while (pushing.load()) {
          std::vector<TrialId> ids;
          for (const TrialSummary& t : lab.listTrials())
            if (ids.size() < 8) ids.push_back(t.id);
          if (ids.size() >= 2) {
            ComparisonOptions o;
            o.group_by = GroupBy::Rig;
            const TrialComparison c = compareTrials(lab, ids, o);
            if (c.rows.size() != ids.size()) throw std::runtime_error("a comparison lost a trial");
            ++comparisons;
          }
        }
      } catch (const std::exception& e) {
        analyst_errors[static_cast<std::size_t>(a)] = e.what();
      }
    });
  const Clock::time_point t0 = Clock::now();
  std::vector<pid_t> pids;
  for (int r = 0; r < rigs; ++r)
    pids.push_back(
        spawnTrialCli({"sync", "--workspace", workspacePath("rig-" + std::to_string(r + 1) + ".rrfw").string(), "--to",
                       operatorLocation(users[static_cast<std::size_t>(r)])},
                      workspacePath("sync-" + std::to_string(r + 1) + ".log")));
  std::vector<int> codes;
  for (const pid_t pid : pids) codes.push_back(waitFor(pid, std::chrono::seconds(600)));
  const double wall_s = secondsSince(t0);
  pushing = false;
  for (std::thread& t : analysts) t.join();
  for (int r = 0; r < rigs; ++r)
    EXPECT_EQ(codes[static_cast<std::size_t>(r)], 0)
        << readFile(workspacePath("sync-" + std::to_string(r + 1) + ".log"));
  for (const std::string& e : analyst_errors) EXPECT_EQ(e, "");
  EXPECT_GT(comparisons.load(), 0);
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), std::to_string(rigs * per_rig));
  EXPECT_EQ(queryValue("SELECT count(DISTINCT trial_uid) FROM trials"), std::to_string(rigs * per_rig));
  for (int r = 0; r < rigs; ++r) {
    TrialStore ws = TrialStore::open(workspacePath("rig-" + std::to_string(r + 1) + ".rrfw"));
    expectAllSyncedOnce(ws, "Rig " + std::to_string(r + 1));
    EXPECT_EQ(
        queryValue("SELECT count(*) FROM trials WHERE recorded_by = '" + users[static_cast<std::size_t>(r)] + "'"),
        std::to_string(per_rig));
  }
  // Figures for the record (not asserted: a loaded machine is slower).
  std::printf("[ figures  ] %d rigs x %d one-second trials pushed in %.2f s: %.1f trials/s, %d comparisons beside\n",
              rigs, per_rig, wall_s, rigs * per_rig / wall_s, comparisons.load());
}

TEST_F(LabSyncProcessTest, ASixtySecondTrialsPushTime) {
  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 1, 60000);
  const Clock::time_point t0 = Clock::now();
  const LabSyncReport r = syncToLabStore(ws, operatorLocation(), fastRetry());
  const double s = secondsSince(t0);
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_EQ(r.pushed, 1u);
  EXPECT_EQ(queryValue("SELECT count(*) FROM sample_batches"), "60");
  std::printf("[ figures  ] a 60 s trial (60000 samples, 60 batches) pushed and verified in %.2f s\n", s);
}

}  // namespace
}  // namespace rrf
