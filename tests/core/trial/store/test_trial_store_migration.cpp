// Schema migration: a workspace written by the version-0 prototype recorder opens as version 1.
#include <gtest/gtest.h>

#include "store_test_support.hpp"
#include "trial/store/sample_batch_codec.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::syntheticSamples;
using test::TempDir;

// The version-0 layout, written by hand as that build did (see workspace_schema.cpp).
void makeVersion0Workspace(const std::filesystem::path& file, const std::vector<EngineSample>& samples,
                           bool orphan_event = false) {
  RawDb raw(file);
  raw.exec(R"sql(
PRAGMA application_id = 1381123671;
CREATE TABLE trials (id INTEGER PRIMARY KEY, started_utc TEXT NOT NULL, ended_utc TEXT, status TEXT NOT NULL,
                     controller TEXT, mode TEXT, rate_hz REAL, profile_name TEXT, notes TEXT, config_json TEXT);
CREATE TABLE sample_batches (
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE, seq INTEGER NOT NULL,
  first_cycle INTEGER NOT NULL, last_cycle INTEGER NOT NULL, first_t_s REAL, last_t_s REAL,
  sample_count INTEGER NOT NULL, data BLOB NOT NULL, PRIMARY KEY (trial_id, seq)) STRICT;
CREATE TABLE events (id INTEGER PRIMARY KEY, trial_id INTEGER NOT NULL REFERENCES trials (id), cycle INTEGER,
                     t_s REAL, kind INTEGER, joint INTEGER, a INTEGER, value_si REAL, trip_cause INTEGER,
                     trip_value_si REAL, trip_limit_si REAL);
INSERT INTO trials VALUES (1, '2024-11-02T10:00:00.000Z', '2024-11-02T10:01:00.000Z', 'complete', 'pid',
                           'position', 1000.0, 'paper sine', 'old note', '{}');
INSERT INTO trials VALUES (2, '2024-11-02T11:00:00.000Z', NULL, 'recording', 'adaptive', NULL, NULL, NULL, NULL, NULL);
INSERT INTO trials VALUES (3, '2024-11-02T12:00:00.000Z', NULL, 'aborted', 'pid', 'position', 500.0, '', '', '');
INSERT INTO events (trial_id, cycle, t_s, kind, joint, a, value_si, trip_cause, trip_value_si, trip_limit_si)
  VALUES (1, 0, 0.0, 0, 0, 2, 0.0, 0, 0.0, 0.0),
         (1, 1500, 1.5, 5, 1, 0, 0.0, 2, 341.5, 340.0);
)sql");
  if (orphan_event) raw.exec("INSERT INTO events (trial_id, cycle, t_s, kind) VALUES (42, 0, 0.0, 0);");
  // Samples of trial 1 in two batches: the batch format is the same in versions 0 and 1.
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(SQLITE_OK,
            sqlite3_prepare_v2(raw.get(), "INSERT INTO sample_batches VALUES (1, ?1, ?2, ?3, ?4, ?5, ?6, ?7)", -1, &st,
                               nullptr));
  const std::size_t half = samples.size() / 2;
  for (int seq = 0; seq < 2; ++seq) {
    const std::span<const EngineSample> part =
        seq == 0 ? std::span(samples).first(half) : std::span(samples).subspan(half);
    std::vector<std::uint8_t> blob;
    encodeSampleBatch(part, blob);
    sqlite3_bind_int64(st, 1, seq);
    sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(part.front().cycle));
    sqlite3_bind_int64(st, 3, static_cast<sqlite3_int64>(part.back().cycle));
    sqlite3_bind_double(st, 4, part.front().t_s);
    sqlite3_bind_double(st, 5, part.back().t_s);
    sqlite3_bind_int64(st, 6, static_cast<sqlite3_int64>(part.size()));
    sqlite3_bind_blob(st, 7, blob.data(), static_cast<int>(blob.size()), nullptr);
    ASSERT_EQ(SQLITE_DONE, sqlite3_step(st));
    sqlite3_reset(st);
  }
  sqlite3_finalize(st);
}

// Every table's and index's columns, types, constraints: "table|cid|name|type|notnull|default|pk".
std::vector<std::string> schemaShape(const std::filesystem::path& file) {
  RawDb raw(file, SQLITE_OPEN_READONLY);
  std::vector<std::string> shape;
  for (const auto& t : raw.column("SELECT name FROM sqlite_schema WHERE type = 'table' ORDER BY name")) {
    shape.push_back("table " + t +
                    " strict=" + raw.value("SELECT strict FROM pragma_table_list WHERE name = '" + t + "'") +
                    " wr=" + raw.value("SELECT wr FROM pragma_table_list WHERE name = '" + t + "'"));
    for (const auto& c : raw.column("SELECT cid || '|' || name || '|' || type || '|' || \"notnull\" || '|' || "
                                    "COALESCE(dflt_value, '') || '|' || pk FROM pragma_table_info('" +
                                    t + "')"))
      shape.push_back(t + "|" + c);
    for (const auto& f : raw.column("SELECT \"table\" || '|' || \"from\" || '|' || \"to\" || '|' || on_delete "
                                    "FROM pragma_foreign_key_list('" +
                                    t + "')"))
      shape.push_back(t + " fk " + f);
  }
  for (const auto& i : raw.column("SELECT name || ' on ' || tbl_name FROM sqlite_schema WHERE type = 'index' "
                                  "ORDER BY name"))
    shape.push_back("index " + i);
  // CHECK constraints live only in the CREATE text: compare that the status check is there.
  shape.push_back("status check: " + raw.value("SELECT instr(sql, 'CHECK (status IN') > 0 FROM sqlite_schema "
                                               "WHERE name = 'trials'"));
  return shape;
}

TEST(TrialStoreMigration, AVersion0WorkspaceOpensAsVersion1WithItsData) {
  TempDir dir;
  const auto file = dir / "v0.rrf";
  const auto samples = syntheticSamples(0, 1500);
  makeVersion0Workspace(file, samples);
  {
    RawDb raw(file, SQLITE_OPEN_READONLY);
    ASSERT_EQ(raw.value("PRAGMA user_version"), "0");
  }
  {
    auto store = TrialStore::open(file);
    const auto list = store.listTrials();
    ASSERT_EQ(list.size(), 3u);
    EXPECT_EQ(list[0].status, TrialStatus::Complete);
    EXPECT_EQ(list[1].status, TrialStatus::Incomplete);  // was recording when the old build stopped
    EXPECT_EQ(list[2].status, TrialStatus::Incomplete);  // an unknown old status
    EXPECT_EQ(list[0].sample_count, 1500u);

    const TrialMeta m = store.meta(TrialId{1});
    EXPECT_EQ(m.controller, "pid");
    EXPECT_EQ(m.mode, "position");
    EXPECT_EQ(m.rate_hz, 1000.0);
    EXPECT_EQ(m.profile_name, "paper sine");
    EXPECT_EQ(m.notes, "old note");
    EXPECT_EQ(m.ended_utc, "2024-11-02T10:01:00.000Z");
    EXPECT_EQ(m.profile_hash, "");  // columns version 0 did not have
    EXPECT_EQ(m.software_version, "");
    const TrialMeta m2 = store.meta(TrialId{2});
    EXPECT_EQ(m2.mode, "");
    EXPECT_EQ(m2.rate_hz, 1000.0);

    EXPECT_TRUE(test::sameBits(store.loadSamples(TrialId{1}), samples));
    const auto ev = store.loadEvents(TrialId{1});
    ASSERT_EQ(ev.size(), 2u);
    EXPECT_EQ(ev[0].kind, EventKind::StateChanged);
    EXPECT_EQ(ev[0].a, 2u);
    EXPECT_EQ(ev[0].trip.cause, TripCause::None);
    EXPECT_EQ(ev[1].kind, EventKind::Trip);
    EXPECT_EQ(ev[1].trip.cause, TripCause::MotorSpeedLimit);
    EXPECT_EQ(ev[1].trip.cycle, 1500u);  // version 1 keeps the trip's own cycle, time and joint
    EXPECT_EQ(ev[1].trip.t_s, 1.5);
    EXPECT_EQ(ev[1].trip.joint, Joint::Mtp);
    EXPECT_EQ(ev[1].trip.value, 341.5);
    EXPECT_EQ(ev[1].trip.limit, 340.0);

    // What version 1 added works on the migrated trials, and new trials go beside them.
    store.setTags(TrialId{1}, {"legacy"});
    EXPECT_EQ(store.meta(TrialId{1}).tags, std::vector<std::string>{"legacy"});
    const TrialId id = store.beginTrial(TrialMeta{});
    EXPECT_EQ(id.value, 4);
    store.finishTrial(id);
    EXPECT_EQ(store.checkIntegrity(), "ok");
  }
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), "1");
  EXPECT_EQ(raw.value("PRAGMA application_id"), std::to_string(TrialStore::kApplicationId));
  EXPECT_EQ(raw.value("PRAGMA journal_mode"), "wal");

  // The migrated schema is exactly a new workspace's.
  const auto fresh = dir / "fresh.rrf";
  { TrialStore::open(fresh); }
  EXPECT_EQ(schemaShape(file), schemaShape(fresh));
}

TEST(TrialStoreMigration, AFailedMigrationLeavesTheWorkspaceAtVersion0) {
  TempDir dir;
  const auto file = dir / "v0-orphan.rrf";
  makeVersion0Workspace(file, syntheticSamples(0, 10), /*orphan_event=*/true);
  try {
    TrialStore::open(file);
    ADD_FAILURE() << "opened";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), TrialStoreError::Kind::Corrupt) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing trials"), std::string::npos) << e.what();
  }
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), "0");
  EXPECT_EQ(raw.value("SELECT count(*) FROM pragma_table_info('trials')"), "10");  // the old layout
  EXPECT_EQ(raw.value("SELECT status FROM trials WHERE id = 2"), "recording");     // nothing was written
}

}  // namespace
}  // namespace rrf
