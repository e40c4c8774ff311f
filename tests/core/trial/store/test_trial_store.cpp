#include "trial/store/trial_store.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <thread>

#include "store_test_support.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::sampleMeta;
using test::someEvents;
using test::syntheticSamples;
using test::TempDir;

TEST(TrialStore, NewWorkspaceHasTheRrfHeaderWalAndSchemaVersion) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  {
    auto store = TrialStore::open(file);
    EXPECT_EQ(store.file(), file);
  }
  ASSERT_TRUE(std::filesystem::exists(file));
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA application_id"), std::to_string(TrialStore::kApplicationId));
  EXPECT_EQ(raw.value("PRAGMA user_version"), std::to_string(TrialStore::kSchemaVersion));
  EXPECT_EQ(raw.value("PRAGMA journal_mode"), "wal");
  EXPECT_EQ(raw.column("SELECT name FROM sqlite_schema WHERE type = 'table' ORDER BY name"),
            (std::vector<std::string>{"durability_cycle_joints", "durability_cycles", "durability_notices",
                                      "durability_runs", "durability_segments", "events", "sample_batches",
                                      "trial_sync", "trial_tags", "trials", "workspace_info"}));
}

TEST(TrialStore, OpeningMarksTrialsLeftRecordingIncomplete) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  TrialId id;
  {
    auto store = TrialStore::open(file);
    id = store.beginTrial(sampleMeta());
    store.finishTrial(id);
  }
  {
    RawDb raw(file);  // as a recorder that died would have left it
    raw.exec("UPDATE trials SET status = 'recording', ended_utc = NULL");
  }
  auto store = TrialStore::open(file);
  EXPECT_EQ(store.meta(id).status, TrialStatus::Incomplete);
  EXPECT_TRUE(store.meta(id).ended_utc.empty());
}

}  // namespace
}  // namespace rrf
