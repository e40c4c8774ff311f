// Notes and tags edited after a trial was synced (annotation_merge.hpp), against a real server: an
// edit in the workspace is pushed by the next sync, one in the lab store stays there, an edit on both
// sides is a conflict that overwrites neither, 'golden' never crosses, and an update the lab store's
// roles refuse is reported without stopping the sync.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lab_sync_test_support.hpp"
#include "trial/store/annotation_merge.hpp"
#include "trial/store/lab_admin.hpp"
#include "trial/store/lab_sync.hpp"

namespace rrf {
namespace {

using test::LabSyncTest;

class LabSyncAnnotationsTest : public LabSyncTest {
 protected:
  // The lab store's copy of a workspace trial, as the superuser sees it.
  TrialMeta labCopy(TrialStore& ws, TrialId local) {
    const TrialStore lab = TrialStore::open(conninfo());
    const auto remote = lab.findTrial(ws.meta(local).trial_uid);
    EXPECT_TRUE(remote.has_value());
    return remote ? lab.meta(*remote) : TrialMeta{};
  }
  TrialId remoteId(TrialStore& ws, TrialId local) {
    return TrialStore::open(conninfo()).findTrial(ws.meta(local).trial_uid).value();
  }
  LabSyncReport sync(TrialStore& ws, const std::string& as) { return syncToLabStore(ws, as, fastRetry()); }
  // A sync as `as` pushes the workspace's notes of `local` (the one trial whose notes changed).
  void expectNotesPushed(TrialStore& ws, TrialId local, const std::string& as) {
    const LabSyncReport r = sync(ws, as);
    EXPECT_TRUE(r.ok()) << problems(r);
    EXPECT_EQ(r.annotations_pushed, 1u);
    EXPECT_EQ(labCopy(ws, local).notes, ws.meta(local).notes);
  }
  std::string problems(const LabSyncReport& r) {
    std::string s = r.summary();
    for (const std::string& p : r.problems) s += "\n" + p;
    return s;
  }
};

TEST_F(LabSyncAnnotationsTest, EditsMadeInTheWorkspaceAfterASyncArePushedByTheNextAndGoldenNeverCrosses) {
  TrialStore ws = makeRigWorkspace("rig.rrfw", "Rig A", 3, 200);
  const std::vector<TrialSummary> trials = ws.listTrials();
  ASSERT_EQ(trials.size(), 3u);
  const TrialId a = trials[0].id;
  const TrialId b = trials[1].id;
  ASSERT_TRUE(sync(ws, operatorLocation()).ok());
  // The mark remembers what both sides agreed on at the push.
  for (const TrialSummary& t : trials) {
    const auto marks = ws.syncMarks(t.id);
    ASSERT_EQ(marks.size(), 1u);
    EXPECT_EQ(marks[0].notes_sha256, notesDigest(ws.meta(t.id).notes));
    EXPECT_EQ(marks[0].tags_sha256, tagsDigest(ws.meta(t.id).tags));
  }

  // At the rig: a's notes and tags change; b only becomes the workspace's golden trial. In the lab
  // store an analyst makes a the baseline.
  ws.setNotes(a, "re-run after the heel strap was tightened; 'quoted' text; -- not SQL");
  ws.setTags(a, {"sync-test", "re-run"});
  ws.setTags(b, {"sync-test", "golden"});
  TrialStore::open(analystLocation()).setTags(remoteId(ws, a), {"sync-test", "golden"});

  const LabSyncReport r = sync(ws, operatorLocation());
  EXPECT_TRUE(r.ok()) << problems(r);
  EXPECT_EQ(r.already, 3u);
  EXPECT_EQ(r.pushed, 0u);
  EXPECT_EQ(r.annotations_pushed, 1u) << problems(r);
  EXPECT_NE(r.summary().find("1 with notes or tags updated"), std::string::npos) << r.summary();

  const TrialMeta la = labCopy(ws, a);
  EXPECT_EQ(la.notes, ws.meta(a).notes);
  // The workspace's tags, and the analyst's golden kept.
  EXPECT_EQ(la.tags, (std::vector<std::string>{"golden", "re-run", "sync-test"}));
  // The workspace's golden stays in the workspace.
  EXPECT_EQ(labCopy(ws, b).tags, (std::vector<std::string>{"sync-test"}));
  EXPECT_EQ(ws.meta(b).tags, (std::vector<std::string>{"golden", "sync-test"}));

  // In step now: the next sync changes nothing, and the recordings themselves were not pushed again.
  const LabSyncReport again = sync(ws, operatorLocation());
  EXPECT_TRUE(again.ok()) << problems(again);
  EXPECT_EQ(again.annotations_pushed, 0u);
  EXPECT_EQ(TrialStore::open(conninfo()).listTrials().size(), 3u);
  EXPECT_EQ(ws.syncMarks(a)[0].notes_sha256, notesDigest(ws.meta(a).notes));
}

TEST_F(LabSyncAnnotationsTest, AnEditInTheLabStoreStaysThereAndAnEditOnBothSidesOverwritesNeither) {
  TrialStore ws = makeRigWorkspace("rig.rrfw", "Rig A", 2, 200);
  const TrialId a = ws.listTrials()[0].id;
  const TrialId b = ws.listTrials()[1].id;
  ASSERT_TRUE(sync(ws, operatorLocation()).ok());
  const std::string workspace_notes = ws.meta(a).notes;

  // The operator corrects the notes in the lab store's window: the sync leaves them, and does not
  // take them back into the workspace.
  TrialStore::open(operatorLocation()).setNotes(remoteId(ws, a), "shoe B, not shoe A");
  const LabSyncReport kept = sync(ws, operatorLocation());
  EXPECT_TRUE(kept.ok()) << problems(kept);
  EXPECT_EQ(kept.annotations_pushed, 0u);
  EXPECT_EQ(labCopy(ws, a).notes, "shoe B, not shoe A");
  EXPECT_EQ(ws.meta(a).notes, workspace_notes);

  // Then the rig's operator edits them too, differently, and the tags on both sides: a conflict for
  // both fields; nothing is overwritten, the sync says which trial and what, and b is unaffected.
  ws.setNotes(a, "shoe A, second pair");
  ws.setTags(a, {"sync-test", "wet"});
  TrialStore::open(operatorLocation()).setTags(remoteId(ws, a), {"sync-test", "dry"});
  const LabSyncReport clash = sync(ws, operatorLocation());
  EXPECT_FALSE(clash.ok());
  EXPECT_FALSE(clash.stopped);
  EXPECT_EQ(clash.failed, 0u);
  EXPECT_EQ(clash.already, 2u);
  EXPECT_EQ(clash.annotations_not_pushed, 1u);
  ASSERT_EQ(clash.problems.size(), 1u) << problems(clash);
  const std::string& p = clash.problems[0];
  EXPECT_NE(p.find("trial " + std::to_string(a.value)), std::string::npos) << p;
  EXPECT_NE(p.find("its notes and tags were edited both"), std::string::npos) << p;
  EXPECT_NE(p.find("neither side was overwritten (in the workspace: notes \"shoe A, second pair\", tags [sync-test, "
                   "wet]; in the lab store: notes \"shoe B, not shoe A\", tags [dry, sync-test])"),
            std::string::npos)
      << p;
  EXPECT_EQ(labCopy(ws, a).notes, "shoe B, not shoe A");
  EXPECT_EQ(labCopy(ws, a).tags, (std::vector<std::string>{"dry", "sync-test"}));
  EXPECT_EQ(ws.meta(a).notes, "shoe A, second pair");
  EXPECT_EQ(labCopy(ws, b).notes, ws.meta(b).notes);

  // Made the same on both sides by hand, they are in step again: the sync remembers the agreement, so
  // that a later edit at the rig is pushed rather than seen as another conflict.
  ws.setNotes(a, "shoe B, not shoe A");
  ws.setTags(a, {"sync-test", "dry"});
  const LabSyncReport agreed = sync(ws, operatorLocation());
  EXPECT_TRUE(agreed.ok()) << problems(agreed);
  EXPECT_EQ(ws.syncMarks(a)[0].notes_sha256, notesDigest("shoe B, not shoe A"));
  ws.setNotes(a, "shoe B; heel worn");
  expectNotesPushed(ws, a, operatorLocation());
}

TEST_F(LabSyncAnnotationsTest, AnUpdateTheLabStoreRefusesIsReportedAndTheSyncGoesOn) {
  TrialStore ws = makeRigWorkspace("rig.rrfw", "Rig A", 3, 200);
  ASSERT_TRUE(sync(ws, operatorLocation()).ok());
  // The rig PC's login changes to another operator, who may not edit the first one's trials.
  const std::string other = "rrf_test_operator_b";
  addLabUser(conninfo(), other, LabRole::Operator);
  const TrialId a = ws.listTrials()[0].id;
  const TrialId c = ws.listTrials()[2].id;
  ws.setNotes(a, "edited at the rig");
  const LabSyncReport r = sync(ws, operatorLocation(other));
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.already, 3u);
  EXPECT_EQ(r.annotations_not_pushed, 1u);
  ASSERT_EQ(r.problems.size(), 1u) << problems(r);
  EXPECT_NE(r.problems[0].find("trial " + std::to_string(a.value)), std::string::npos) << r.problems[0];
  EXPECT_NE(r.problems[0].find("refused the update"), std::string::npos) << r.problems[0];
  EXPECT_NE(r.problems[0].find("pushed by " + operatorName()), std::string::npos) << r.problems[0];
  EXPECT_NE(labCopy(ws, a).notes, "edited at the rig");
  EXPECT_EQ(labCopy(ws, c).notes, ws.meta(c).notes);
  // The login that pushed it updates it.
  expectNotesPushed(ws, a, operatorLocation());
}

TEST_F(LabSyncAnnotationsTest, ACopyAnAdminDeletedIsNamedAndPushedAgainOnlyWhenAsked) {
  TrialStore ws = makeRigWorkspace("rig.rrfw", "Rig A", 2, 200);
  ASSERT_TRUE(sync(ws, operatorLocation()).ok());
  const TrialId a = ws.listTrials()[0].id;
  const TrialId gone = remoteId(ws, a);
  TrialStore::open(conninfo()).deleteTrial(gone);
  const LabSyncReport r = sync(ws, operatorLocation());
  EXPECT_FALSE(r.ok());  // not every finished trial is in the lab store
  EXPECT_EQ(r.failed, 1u);
  EXPECT_EQ(r.already, 1u);
  ASSERT_EQ(r.problems.size(), 1u) << problems(r);
  EXPECT_NE(r.problems[0].find("no longer holds its copy (trial " + std::to_string(gone.value)), std::string::npos)
      << r.problems[0];
  EXPECT_NE(r.problems[0].find("--recheck"), std::string::npos) << r.problems[0];
  EXPECT_EQ(TrialStore::open(conninfo()).listTrials().size(), 1u);  // an admin's deletion is not undone unasked
  LabSyncOptions recheck = fastRetry();
  recheck.recheck = true;
  const LabSyncReport again = syncToLabStore(ws, operatorLocation(), recheck);
  EXPECT_TRUE(again.ok()) << problems(again);
  EXPECT_TRUE(again.problems.empty()) << problems(again);
  EXPECT_EQ(again.pushed, 1u);
  EXPECT_EQ(TrialStore::open(conninfo()).listTrials().size(), 2u);
  EXPECT_NE(ws.syncMarks(a)[0].remote_id, gone.value);
}

}  // namespace
}  // namespace rrf
