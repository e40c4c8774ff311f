// rrf-trial's commands on a lab store: as an analyst runs them, list filtered by rig and footwear,
// compare grouped by rig, and verify, which finds a damaged batch and a copy changed after its push (its
// content hash no longer the one its rig computed); as a rig runs it, sync of notes edited afterwards.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "lab_sync_test_support.hpp"

namespace rrf {
namespace {

struct CliOutput {
  int code = -1;
  std::string out;  // stdout and stderr
};

// rrf-trial with args (each quoted for the shell), as a separate process.
CliOutput rrfTrial(const std::vector<std::string>& args) {
  std::string cmd = std::string("'") + RRF_TRIAL_BIN + "'";
  for (const std::string& a : args) cmd += " '" + a + "'";  // no argument here holds a quote
  cmd += " 2>&1";
  CliOutput r;
  if (std::FILE* p = ::popen(cmd.c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
    const int status = ::pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  return r;
}

class LabCliTest : public test::LabSyncTest {
 protected:
  void SetUp() override {
    test::LabSyncTest::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    TrialStore a = makeRigWorkspace("rig-a.rrfw", "Rig A", 3, 3000);
    TrialStore b = makeRigWorkspace("rig-b.rrfw", "Rig B", 2, 3000);
    ASSERT_TRUE(syncToLabStore(a, operatorLocation(), fastRetry()).ok());
    ASSERT_TRUE(syncToLabStore(b, operatorLocation(), fastRetry()).ok());
  }
};

TEST_F(LabCliTest, ListFiltersTheLabStoreByRigAndFootwear) {
  const CliOutput all = rrfTrial({"list", "--workspace", analystLocation(), "--format", "csv"});
  ASSERT_EQ(all.code, 0) << all.out;
  EXPECT_EQ(std::count(all.out.begin(), all.out.end(), '\n'), 6) << all.out;  // header + 5 trials
  const CliOutput b = rrfTrial({"list", "--workspace", analystLocation(), "--rig", "Rig B", "--format", "csv"});
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(std::count(b.out.begin(), b.out.end(), '\n'), 3) << b.out;
  EXPECT_EQ(b.out.find("Rig A"), std::string::npos) << b.out;
  // rigTrialMeta gives trial i the footwear shoe-(i % 4): shoe-0 on both rigs.
  const CliOutput shoe = rrfTrial(
      {"list", "--workspace", analystLocation(), "--rig", "Rig A", "--footwear", "shoe-0", "--format", "json"});
  ASSERT_EQ(shoe.code, 0) << shoe.out;
  EXPECT_NE(shoe.out.find("\"rig_name\": \"Rig A\""), std::string::npos) << shoe.out;
  EXPECT_NE(shoe.out.find("\"recorded_by\": \"" + operatorName() + "\""), std::string::npos) << shoe.out;
  const CliOutput none = rrfTrial({"list", "--workspace", analystLocation(), "--since", "2999-01-01"});
  ASSERT_EQ(none.code, 0) << none.out;
  EXPECT_NE(none.out.find("Lab store " + analystName() + "@"), std::string::npos) << none.out;
  EXPECT_NE(none.out.find(": 0 trial(s)"), std::string::npos) << none.out;
  const CliOutput bad = rrfTrial({"list", "--workspace", analystLocation(), "--since", "31/01/2026"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("YYYY-MM-DD"), std::string::npos) << bad.out;
}

TEST_F(LabCliTest, CompareGroupsTheLabStoresTrialsByRig) {
  const CliOutput c = rrfTrial(
      {"compare", "--workspace", analystLocation(), "--group-by", "rig", "1", "2", "4", "5", "--format", "json"});
  ASSERT_EQ(c.code, 0) << c.out;
  EXPECT_NE(c.out.find("\"Rig A\""), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("\"Rig B\""), std::string::npos) << c.out;
}

TEST_F(LabCliTest, SyncPushesNotesEditedAtTheRigAndExitsOneOnAConflict) {
  const std::string ws = workspacePath("rig-a.rrfw").string();
  TrialId first;
  {
    TrialStore a = TrialStore::open(ws);
    first = a.listTrials()[0].id;
    a.setNotes(first, "edited at the rig");
  }
  const CliOutput pushed = rrfTrial({"sync", "--workspace", ws, "--to", operatorLocation(), "--format", "json"});
  ASSERT_EQ(pushed.code, 0) << pushed.out;
  EXPECT_NE(pushed.out.find("\"annotations_pushed\": 1"), std::string::npos) << pushed.out;
  EXPECT_NE(pushed.out.find("\"annotations_not_pushed\": 0"), std::string::npos) << pushed.out;
  // Edited on both sides: the text form names the trial and exits 1.
  const TrialId remote = TrialStore::open(conninfo()).findTrial(TrialStore::open(ws).meta(first).trial_uid).value();
  TrialStore::open(operatorLocation()).setNotes(remote, "edited in the lab store");
  TrialStore::open(ws).setNotes(first, "edited at the rig again");
  const CliOutput clash = rrfTrial({"sync", "--workspace", ws, "--to", operatorLocation()});
  EXPECT_EQ(clash.code, 1) << clash.out;
  EXPECT_NE(clash.out.find("trial " + std::to_string(first.value) + " ("), std::string::npos) << clash.out;
  EXPECT_NE(clash.out.find("its notes were edited both in the workspace and in the lab store"), std::string::npos)
      << clash.out;
  EXPECT_NE(clash.out.find("(in the workspace: notes \"edited at the rig again\"; in the lab store: notes \"edited in "
                           "the lab store\")"),
            std::string::npos)
      << clash.out;
  EXPECT_NE(clash.out.find("1 with notes or tags not updated"), std::string::npos) << clash.out;
}

TEST_F(LabCliTest, VerifyFindsADamagedBatchAndACopyChangedAfterItsPush) {
  const CliOutput ok = rrfTrial({"verify", "--workspace", analystLocation()});
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("5 trials, 15 batches: all intact"), std::string::npos) << ok.out;

  // A flipped byte in trial 2's second batch: its checksum no longer matches.
  exec(
      "UPDATE sample_batches SET data = set_byte(data, 300, (get_byte(data, 300) + 1) % 256) "
      "WHERE trial_id = 2 AND seq = 1");
  // Trial 4 changed consistently (bytes and checksum rewritten, as a tool that knew the format could):
  // every batch reads fine, only the content hash its rig computed tells.
  exec(
      "UPDATE sample_batches SET data = set_byte(data, 300, (get_byte(data, 300) + 1) % 256) "
      "WHERE trial_id = 4 AND seq = 0");
  TrialStore lab = TrialStore::open(conninfo());
  const auto damaged = lab.loadSamplesChecked(TrialId{4});
  ASSERT_EQ(damaged.damaged.size(), 1u);
  // Recompute the CRC the way the store does: take it from the problem text ("computed 0x...").
  const std::string& problem = damaged.damaged[0].problem;
  const auto at = problem.find("computed 0x");
  ASSERT_NE(at, std::string::npos) << problem;
  const long long crc = std::stoll(problem.substr(at + 11, 8), nullptr, 16);
  exec("UPDATE sample_batches SET data_crc32c = " + std::to_string(crc) + " WHERE trial_id = 4 AND seq = 0");
  ASSERT_TRUE(lab.loadSamplesChecked(TrialId{4}).intact());

  const CliOutput v = rrfTrial({"verify", "--workspace", analystLocation()});
  EXPECT_EQ(v.code, 1) << v.out;
  EXPECT_NE(v.out.find("trial 2, sample batch 1 (t = 1.000-1.999 s): checksum mismatch"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("trial 4: its content hash is"), std::string::npos) << v.out;
  EXPECT_NE(v.out.find("the copy was changed after the push"), std::string::npos) << v.out;
}

}  // namespace
}  // namespace rrf
