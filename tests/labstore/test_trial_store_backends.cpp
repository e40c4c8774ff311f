// TrialStore's contract on both backends: each test runs on a workspace file and on a PostgreSQL lab
// store (a fresh database on the test cluster, lab_test_server.hpp). What only one backend has - the
// SQLite file's header, WAL, migration and crash tests (tests/core/trial/store), the lab store's roles
// (test_lab_roles.cpp) - is tested where it lives.
#include <gtest/gtest.h>

#include <optional>
#include <string>

#include "../core/trial/store/store_test_support.hpp"
#include "lab_test_server.hpp"
#include "trial/store/lab_admin.hpp"
#include "trial/store/trial_store.hpp"
#include "trial/trial_comparison.hpp"

namespace rrf {
namespace {

using Kind = TrialStoreError::Kind;
using test::someEvents;
using test::syntheticSamples;

enum class Backend { Sqlite, Postgres };

std::string backendName(const ::testing::TestParamInfo<Backend>& p) {
  return p.param == Backend::Sqlite ? "Sqlite" : "Postgres";
}

// test_trial_store.cpp's trial, recorded on a rig.
TrialMeta rigMeta(const std::string& footwear = "shoe-A") {
  TrialMeta m = test::sampleMeta(footwear);
  m.rig_id = "rig-0123456789abcdef0123456789abcdef";
  m.rig_name = "Rig A (Lab 2)";
  return m;
}

class TrialStoreOnBothBackends : public test::LabTestServer, public ::testing::WithParamInterface<Backend> {
 protected:
  void SetUp() override {
    if (GetParam() == Backend::Sqlite) return;  // no server needed
    test::LabTestServer::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    initLabStore(conninfo());
  }
  void TearDown() override {
    store_.reset();
    other_.reset();
    if (GetParam() == Backend::Postgres) test::LabTestServer::TearDown();
  }

  // The store under test (opened once per test).
  TrialStore& store() {
    if (!store_) store_.emplace(TrialStore::open(location()));
    return *store_;
  }
  std::string location() { return GetParam() == Backend::Sqlite ? (dir_ / "ws.rrfw").string() : conninfo(); }
  // A second, independent workspace file (the source of copies).
  TrialStore& otherWorkspace() {
    if (!other_) other_.emplace(TrialStore::open(dir_ / "other.rrfw"));
    return *other_;
  }

  TrialId recordTrial(TrialStore& s, const std::vector<EngineSample>& samples, const TrialMeta& m = rigMeta()) {
    const TrialId id = s.beginTrial(m);
    s.appendSamples(id, samples.data(), samples.size());
    const auto ev = someEvents();
    s.appendEvents(id, ev.data(), ev.size());
    s.finishTrial(id, TrialEnd{TrialOutcome::Stopped, TripCause::None, {}});
    return id;
  }

  // Flips one byte in the middle of a batch's BLOB, below the store (the checksum must catch it).
  void damageBatch(TrialId id, int seq) {
    if (GetParam() == Backend::Sqlite) {
      test::damageWorkspaceBatch(dir_ / "ws.rrfw", id, seq);
      return;
    }
    exec("UPDATE sample_batches SET data = set_byte(data, 200, (get_byte(data, 200) + 1) % 256) WHERE trial_id = " +
         std::to_string(id.value) + " AND seq = " + std::to_string(seq));
  }

  test::TempDir dir_;
  std::optional<TrialStore> store_;
  std::optional<TrialStore> other_;
};

TEST_P(TrialStoreOnBothBackends, ATrialReadsBackBitForBit) {
  const auto samples = syntheticSamples(0, 2500);  // three batches: 1000, 1000, 500
  const TrialId id = recordTrial(store(), samples);
  const auto list = store().listTrials();
  ASSERT_EQ(list.size(), 1u);
  const TrialSummary& t = list[0];
  EXPECT_EQ(t.id, id);
  EXPECT_EQ(t.status, TrialStatus::Complete);
  EXPECT_EQ(t.end.outcome, TrialOutcome::Stopped);
  EXPECT_EQ(t.sample_count, 2500u);
  EXPECT_EQ(t.event_count, 4u);
  EXPECT_DOUBLE_EQ(t.last_t_s, samples.back().t_s);
  EXPECT_EQ(t.tags, (std::vector<std::string>{"paper", "warmup"}));
  EXPECT_EQ(t.rig_name, "Rig A (Lab 2)");
  EXPECT_EQ(t.trial_uid.size(), 35u);
  EXPECT_EQ(t.trial_uid.substr(0, 3), "tr-");

  const TrialMeta m = store().meta(id);
  const TrialMeta want = rigMeta();
  EXPECT_EQ(m.controller, want.controller);
  EXPECT_EQ(m.profile_name, want.profile_name);
  EXPECT_EQ(m.profile_hash, want.profile_hash);
  EXPECT_EQ(m.twin_params_json, want.twin_params_json);
  EXPECT_EQ(m.operator_name, want.operator_name);
  EXPECT_EQ(m.footwear_id, want.footwear_id);
  EXPECT_EQ(m.notes, want.notes);
  EXPECT_EQ(m.config_json, want.config_json);
  EXPECT_EQ(m.rig_id, want.rig_id);
  EXPECT_EQ(m.trial_uid, t.trial_uid);
  EXPECT_FALSE(m.started_utc.empty());
  EXPECT_FALSE(m.ended_utc.empty());
  EXPECT_FALSE(m.software_version.empty());

  EXPECT_TRUE(test::sameBits(store().loadSamples(id), samples));
  const auto ev = store().loadEvents(id);
  const auto want_ev = someEvents();
  ASSERT_EQ(ev.size(), want_ev.size());
  for (std::size_t i = 0; i < ev.size(); ++i) EXPECT_TRUE(test::sameBits(ev[i], want_ev[i])) << "event " << i;
  EXPECT_TRUE(store().verify().intact()) << store().verify().summary();
}

TEST_P(TrialStoreOnBothBackends, NotesAndTagsAreEditedAndUnknownTrialsAreNamed) {
  const TrialId id = recordTrial(store(), syntheticSamples(0, 10));
  store().setNotes(id, "re-run; O'Brien's shoe");
  store().setTags(id, {"z", "a", "z", "'; DROP TABLE trials; --"});
  const TrialMeta m = store().meta(id);
  EXPECT_EQ(m.notes, "re-run; O'Brien's shoe");
  EXPECT_EQ(m.tags, (std::vector<std::string>{"'; DROP TABLE trials; --", "a", "z"}));
  store().setTags(id, {"a"});
  EXPECT_EQ(store().meta(id).tags, std::vector<std::string>{"a"});
  const TrialId unknown{id.value + 100};
  for (const auto& call : std::vector<std::function<void()>>{
           [&] { store().meta(unknown); }, [&] { store().loadSamples(unknown); }, [&] { store().loadEvents(unknown); },
           [&] { store().setNotes(unknown, "x"); }, [&] { store().setTags(unknown, {"x"}); },
           [&] { store().deleteTrial(unknown); }}) {
    try {
      call();
      ADD_FAILURE() << "an unknown trial was accepted";
    } catch (const TrialStoreError& e) {
      EXPECT_EQ(e.kind(), Kind::NotFound) << e.what();
      EXPECT_NE(std::string(e.what()).find("trial " + std::to_string(unknown.value)), std::string::npos) << e.what();
    }
  }
}

TEST_P(TrialStoreOnBothBackends, DeletingATrialLeavesTheOthersAndRefusesOneRecording) {
  const auto samples = syntheticSamples(0, 1500);
  const TrialId a = recordTrial(store(), samples);
  const TrialId b = recordTrial(store(), samples, rigMeta("shoe-B"));
  const TrialId recording = store().beginTrial(rigMeta());
  store().deleteTrial(a);
  const auto list = store().listTrials();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].id, b);
  EXPECT_TRUE(test::sameBits(store().loadSamples(b), samples));
  try {
    store().deleteTrial(recording);
    ADD_FAILURE() << "a recording trial was deleted";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), Kind::InvalidArgument) << e.what();
  }
  store().abandonTrial(recording, "the test stopped it");
  const TrialMeta m = store().meta(recording);
  EXPECT_EQ(m.status, TrialStatus::Incomplete);
  EXPECT_EQ(m.end.reason, "the test stopped it");
}

TEST_P(TrialStoreOnBothBackends, ADamagedBatchIsNamedAndTheRestStaysReadable) {
  const auto samples = syntheticSamples(0, 3000);
  const TrialId id = recordTrial(store(), samples);
  const TrialId other = recordTrial(store(), samples, rigMeta("shoe-B"));
  damageBatch(id, 1);
  try {
    store().loadSamples(id);
    ADD_FAILURE() << "a damaged batch was read as data";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), Kind::Corrupt);
    EXPECT_NE(std::string(e.what()).find("trial " + std::to_string(id.value) + ", sample batch 1 (t = 1.000-1.999 s)"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
  }
  const CheckedSamples c = store().loadSamplesChecked(id);
  ASSERT_EQ(c.damaged.size(), 1u);
  EXPECT_EQ(c.damaged[0].seq, 1);
  EXPECT_EQ(c.samples.size(), 2000u);
  EXPECT_TRUE(test::sameBits(store().loadSamples(other), samples));
  const WorkspaceCheck v = store().verify();
  EXPECT_FALSE(v.intact());
  ASSERT_EQ(v.damaged.size(), 1u);
  EXPECT_EQ(v.damaged[0].trial, id);
  EXPECT_THROW(store().contentHash(id), TrialStoreError);
}

TEST_P(TrialStoreOnBothBackends, ACopyFromAWorkspaceIsStoredOnceAndHashesAlike) {
  const auto samples = syntheticSamples(0, 2200);
  TrialStore& src = otherWorkspace();
  const TrialId sid = recordTrial(src, samples);
  src.setNotes(sid, "copied");
  const std::string hash = src.contentHash(sid);
  EXPECT_EQ(hash.size(), 64u);

  const TrialId copied = store().copyTrialFrom(src, sid);
  const TrialId again = store().copyTrialFrom(src, sid);  // pushing twice stores it once
  EXPECT_EQ(copied, again);
  ASSERT_EQ(store().listTrials().size(), 1u);
  EXPECT_EQ(store().contentHash(copied), hash);
  EXPECT_EQ(store().findTrial(src.meta(sid).trial_uid), copied);
  const TrialMeta m = store().meta(copied);
  EXPECT_EQ(m.status, TrialStatus::Complete);
  EXPECT_EQ(m.end.outcome, TrialOutcome::Stopped);
  EXPECT_EQ(m.started_utc, src.meta(sid).started_utc);
  EXPECT_EQ(m.ended_utc, src.meta(sid).ended_utc);
  EXPECT_EQ(m.notes, "copied");
  EXPECT_EQ(m.rig_name, "Rig A (Lab 2)");
  EXPECT_TRUE(test::sameBits(store().loadSamples(copied), samples));
  if (GetParam() == Backend::Postgres) {
    EXPECT_EQ(store().importedContentHash(copied), hash);
  }

  // Notes and tags are annotations, not the recording: editing them keeps the hash.
  store().setNotes(copied, "edited in the lab");
  store().setTags(copied, {"lab"});
  EXPECT_EQ(store().contentHash(copied), hash);
  // A recording trial is not copied.
  const TrialId live = src.beginTrial(rigMeta());
  EXPECT_THROW(store().copyTrialFrom(src, live), TrialStoreError);
  EXPECT_EQ(store().listTrials().size(), 1u);
}

TEST_P(TrialStoreOnBothBackends, TheContentHashChangesWithAnySampleAndNotWithTheStore) {
  auto samples = syntheticSamples(0, 1200);
  TrialMeta m = rigMeta();
  m.trial_uid = "tr-00000000000000000000000000000001";
  m.started_utc = "2026-01-01T00:00:00.000Z";
  const TrialId a = recordTrial(store(), samples, m);
  m.trial_uid = "tr-00000000000000000000000000000002";
  samples[700].axes[0].torque_ref_Nm += 1e-12;
  const TrialId b = recordTrial(store(), samples, m);
  EXPECT_NE(store().contentHash(a), store().contentHash(b));
}

TEST_P(TrialStoreOnBothBackends, TheGoldenBaselineIsOnePerStore) {
  const auto samples = syntheticSamples(0, 100);
  const TrialId a = recordTrial(store(), samples);
  const TrialId b = recordTrial(store(), samples);
  setGoldenTrial(store(), a);
  EXPECT_EQ(goldenTrial(store()), a);
  setGoldenTrial(store(), b);
  EXPECT_EQ(goldenTrial(store()), b);
  EXPECT_EQ(store().meta(a).tags, (std::vector<std::string>{"paper", "warmup"}));
  clearGoldenTrial(store());
  EXPECT_FALSE(goldenTrial(store()).has_value());
}

TEST_P(TrialStoreOnBothBackends, AnotherStoreOfTheSameKindHasItsOwnIdentity) {
  const std::string uid = store().storeUid();
  EXPECT_FALSE(uid.empty());
  EXPECT_EQ(TrialStore::open(location()).storeUid(), uid);  // however often it is opened
  EXPECT_NE(otherWorkspace().storeUid(), uid);
}

INSTANTIATE_TEST_SUITE_P(, TrialStoreOnBothBackends, ::testing::Values(Backend::Sqlite, Backend::Postgres),
                         backendName);

}  // namespace
}  // namespace rrf
