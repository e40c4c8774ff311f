// Syncing rigs' workspaces to the lab store (lab_sync.hpp) against a real PostgreSQL server: every
// trial arrives once and complete with equal hashes, a second sync pushes nothing, a damaged local
// batch is refused and named, a full lab disk stops the sync and leaves the workspace as it was. The
// tests that stop the server or kill a sync midway run `rrf-trial sync` as a separate process
// (test_lab_sync_faults.cpp).
#include "trial/store/lab_sync.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <map>
#include <set>
#include <string>

#include "lab_sync_test_support.hpp"
#include "trial/store/lab_admin.hpp"

namespace rrf {
namespace {

using test::LabSyncTest;

TEST_F(LabSyncTest, EveryFinishedTrialArrivesOnceWithEqualHashesAndASecondSyncPushesNothing) {
  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 6, 1500);
  const TrialId live = ws.beginTrial(test::rigTrialMeta("Rig A", 0));  // still recording: not pushed
  const LabSyncReport r = syncToLabStore(ws, operatorLocation(), fastRetry());
  EXPECT_TRUE(r.ok()) << r.summary();
  EXPECT_EQ(r.total, 6u);
  EXPECT_EQ(r.pushed, 6u);
  EXPECT_EQ(r.still_recording, 1u);
  EXPECT_NE(r.summary().find("6 pushed"), std::string::npos) << r.summary();

  TrialStore lab = TrialStore::open(conninfo());
  const std::string pushed_to = TrialStore::open(operatorLocation()).describe();  // the mark names the login's view
  const auto remote = lab.listTrials();
  ASSERT_EQ(remote.size(), 6u);
  std::set<std::string> uids;
  for (const TrialSummary& t : remote) {
    uids.insert(t.trial_uid);
    EXPECT_EQ(t.sample_count, 1500u);
    EXPECT_EQ(t.rig_name, "Rig A");
    EXPECT_EQ(t.recorded_by, operatorName());
    const auto local = ws.findTrial(t.trial_uid);
    ASSERT_TRUE(local.has_value());
    EXPECT_EQ(lab.contentHash(t.id), ws.contentHash(*local));
    EXPECT_EQ(lab.importedContentHash(t.id), ws.contentHash(*local));
    EXPECT_TRUE(test::sameBits(lab.loadSamples(t.id), ws.loadSamples(*local)));
  }
  EXPECT_EQ(uids.size(), 6u);
  for (const TrialSummary& t : ws.listTrials()) {
    if (t.id == live) {
      EXPECT_TRUE(t.synced_to.empty());
      continue;
    }
    ASSERT_EQ(t.synced_to.size(), 1u) << "trial " << t.id.value;
    EXPECT_EQ(t.synced_to[0], pushed_to);
    const auto marks = ws.syncMarks(t.id);
    ASSERT_EQ(marks.size(), 1u);
    EXPECT_EQ(marks[0].store_uid, lab.storeUid());
    EXPECT_EQ(marks[0].content_sha256, ws.contentHash(t.id));
  }

  const LabSyncReport again = syncToLabStore(ws, operatorLocation(), fastRetry());
  EXPECT_TRUE(again.ok()) << again.summary();
  EXPECT_EQ(again.pushed, 0u);
  EXPECT_EQ(again.already, 6u);
  // --recheck hashes both sides again and still stores nothing twice.
  LabSyncOptions recheck = fastRetry();
  recheck.recheck = true;
  const LabSyncReport rechecked = syncToLabStore(ws, operatorLocation(), recheck);
  EXPECT_TRUE(rechecked.ok()) << rechecked.summary();
  EXPECT_EQ(rechecked.already, 6u);
  EXPECT_EQ(lab.listTrials().size(), 6u);
}

TEST_F(LabSyncTest, TwoRigsShareTheStoreAndTheLabFiltersByRig) {
  TrialStore a = makeRigWorkspace("rig-a.rrfw", "Rig A", 3, 200);
  TrialStore b = makeRigWorkspace("rig-b.rrfw", "Rig B", 2, 200);
  ASSERT_TRUE(syncToLabStore(a, operatorLocation(), fastRetry()).ok());
  ASSERT_TRUE(syncToLabStore(b, operatorLocation(), fastRetry()).ok());
  TrialStore lab = TrialStore::open(conninfo());
  std::map<std::string, int> per_rig;
  for (const TrialSummary& t : lab.listTrials()) ++per_rig[t.rig_name];
  EXPECT_EQ(per_rig["Rig A"], 3);
  EXPECT_EQ(per_rig["Rig B"], 2);
}

TEST_F(LabSyncTest, ADamagedLocalBatchIsNamedAndItsTrialNotPushed) {
  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 3, 2500);
  const TrialId bad = ws.listTrials()[1].id;
  damageLocalBatch("rig-a.rrfw", bad, 1);
  const LabSyncReport r = syncToLabStore(ws, operatorLocation(), fastRetry());
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.pushed, 2u);
  EXPECT_EQ(r.failed, 1u);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_NE(r.problems[0].find("trial " + std::to_string(bad.value)), std::string::npos) << r.problems[0];
  EXPECT_NE(r.problems[0].find("sample batch 1"), std::string::npos) << r.problems[0];
  EXPECT_EQ(TrialStore::open(conninfo()).listTrials().size(), 2u);
  EXPECT_TRUE(ws.syncMarks(bad).empty());
}

TEST_F(LabSyncTest, AFullLabDiskStopsTheSyncAndLeavesTheWorkspaceAsItWas) {
  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 5, 1500);
  std::vector<std::string> hashes;
  for (const TrialSummary& t : ws.listTrials()) hashes.push_back(ws.contentHash(t.id));
  // The server's own disk-full error (SQLSTATE 53100, "could not extend file ... No space left on
  // device") raised as the third trial's first batch is written: a real full disk cannot be made on
  // the test machine without root mounts, and the client sees the same error either way.
  exec(R"sql(
CREATE FUNCTION rrf_test_disk_full() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
  IF (SELECT count(*) FROM trials) >= 3 THEN
    RAISE EXCEPTION 'could not extend file "base/16384/16999": No space left on device' USING ERRCODE = '53100';
  END IF;
  RETURN NEW;
END $$;
CREATE TRIGGER rrf_test_disk_full BEFORE INSERT ON sample_batches FOR EACH ROW EXECUTE FUNCTION rrf_test_disk_full();
)sql");
  const LabSyncReport r = syncToLabStore(ws, operatorLocation(), fastRetry());
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.pushed, 2u);
  EXPECT_EQ(r.failed, 1u);
  std::string all;
  for (const std::string& p : r.problems) all += p + "\n";
  EXPECT_NE(all.find("out of disk space"), std::string::npos) << all;
  EXPECT_NE(all.find("No space left on device"), std::string::npos) << all;
  // The lab store holds the two trials whole, not a part of the third (its transaction rolled back).
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), "2");
  EXPECT_EQ(queryValue("SELECT count(*) FROM sample_batches"), "4");
  // The workspace: every trial as it was, marked synced only where the copy was verified.
  const auto trials = ws.listTrials();
  ASSERT_EQ(trials.size(), 5u);
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(ws.contentHash(trials[i].id), hashes[i]);
    EXPECT_EQ(ws.syncMarks(trials[i].id).size(), i < 2 ? 1u : 0u) << "trial " << trials[i].id.value;
  }
  EXPECT_TRUE(ws.verify().intact());
  // Space again: the next sync pushes the rest.
  exec("DROP TRIGGER rrf_test_disk_full ON sample_batches");
  const LabSyncReport rest = syncToLabStore(ws, operatorLocation(), fastRetry());
  EXPECT_TRUE(rest.ok()) << rest.summary();
  EXPECT_EQ(rest.pushed, 3u);
  EXPECT_EQ(queryValue("SELECT count(DISTINCT trial_uid) FROM trials"), "5");
}

// The same on a disk that really fills: the lab store's sample batches on a 4 MB tmpfs tablespace. Mounting
// needs root (CI runs as root); elsewhere this one skips and the trigger test above stands for it.
TEST_F(LabSyncTest, ARealFullTablespaceStopsTheSyncAndLosesNothing) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting the small tmpfs needs root";
  std::string dir = (std::filesystem::temp_directory_path() / "rrf-full-disk-XXXXXX").string();
  ASSERT_NE(::mkdtemp(dir.data()), nullptr);
  if (std::system(("mount -t tmpfs -o size=4m rrf-full-disk " + dir + " 2>/dev/null").c_str()) != 0) {
    std::filesystem::remove(dir);
    GTEST_SKIP() << "cannot mount a tmpfs here (no CAP_SYS_ADMIN)";
  }
  struct Unmount {
    std::string dir;
    ~Unmount() {
      (void)std::system(("umount " + dir).c_str());
      std::error_code ec;
      std::filesystem::remove(dir, ec);
    }
  } unmount{dir};
  // The server's user owns its data directory; it must own the tablespace's too.
  struct stat data {};
  ASSERT_EQ(::stat((cluster().dir + "/data").c_str(), &data), 0) << cluster().dir;
  ASSERT_EQ(::chown(dir.c_str(), data.st_uid, data.st_gid), 0);
  const std::string space = "rrf_full_" + std::to_string(::getpid());
  exec("CREATE TABLESPACE " + space + " LOCATION " + test::quoteLiteral(dir));
  exec("ALTER TABLE sample_batches SET TABLESPACE " + space);

  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 30, 3000);
  std::vector<std::string> hashes;
  for (const TrialSummary& t : ws.listTrials()) hashes.push_back(ws.contentHash(t.id));
  const LabSyncReport r = syncToLabStore(ws, operatorLocation(), fastRetry());
  std::string all;
  for (const std::string& p : r.problems) all += p + "\n";
  std::printf("[ figures  ] a 4 MB tablespace took %zu of 30 trials; then: %s", r.pushed, all.c_str());
  EXPECT_FALSE(r.ok()) << r.summary();
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.failed, 1u) << all;
  EXPECT_GT(r.pushed, 0u);
  EXPECT_LT(r.pushed, 30u) << "the tablespace did not fill: make it smaller";
  EXPECT_NE(all.find("out of disk space"), std::string::npos) << all;
  EXPECT_NE(all.find("No space left on device"), std::string::npos) << all;
  // Whole trials only in the lab store; the workspace as it was, marked where the copy was verified.
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), std::to_string(r.pushed));
  EXPECT_EQ(queryValue("SELECT count(*) FROM sample_batches"), std::to_string(3 * r.pushed));
  const auto trials = ws.listTrials();
  for (std::size_t i = 0; i < trials.size(); ++i) {
    EXPECT_EQ(ws.contentHash(trials[i].id), hashes[i]);
    EXPECT_EQ(ws.syncMarks(trials[i].id).size(), i < r.pushed ? 1u : 0u) << "trial " << trials[i].id.value;
  }
  EXPECT_TRUE(ws.verify().intact());
  exec("ALTER TABLE sample_batches SET TABLESPACE pg_default");
  database().drop();  // the tablespace must be empty to go
  execOnCluster("DROP TABLESPACE " + space);
}

TEST_F(LabSyncTest, AnAnalystCannotPushAndTheSyncSaysSo) {
  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 2, 100);
  const LabSyncReport r = syncToLabStore(ws, analystLocation(), fastRetry());
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.stopped);
  EXPECT_EQ(r.pushed, 0u);
  std::string all;
  for (const std::string& p : r.problems) all += p + "\n";
  EXPECT_NE(all.find("refused"), std::string::npos) << all;
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), "0");
}

TEST_F(LabSyncTest, AnUnreachableLabStoreIsReportedAfterTheRetryTime) {
  TrialStore ws = makeRigWorkspace("rig-a.rrfw", "Rig A", 1, 100);
  LabSyncOptions o;
  o.retry_for = std::chrono::milliseconds(600);
  o.retry_every = std::chrono::milliseconds(100);
  int retries = 0;
  try {
    syncToLabStore(ws, "host=127.0.0.1 port=1 dbname=nothing connect_timeout=1", o, [&](const LabSyncProgress& p) {
      if (p.text.find("retrying") != std::string::npos) ++retries;
      return true;
    });
    ADD_FAILURE() << "a sync to no server succeeded";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), TrialStoreError::Kind::Unavailable) << e.what();
  }
  EXPECT_GT(retries, 0);
  EXPECT_TRUE(ws.syncMarks(ws.listTrials()[0].id).empty());
}

}  // namespace
}  // namespace rrf
