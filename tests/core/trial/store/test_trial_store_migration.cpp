// Schema migration: a workspace written by the version-0 prototype recorder, or by a build of schema 1
// (no trial outcomes), opens as the current version with its data and the outcomes as best known.
#include <gtest/gtest.h>

#include "store_test_support.hpp"
#include "trial/store/crc32c.hpp"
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

// The version-1 schema exactly as that build created it (workspace_schema.cpp before version 2).
constexpr const char* kSchemaV1 = R"sql(
CREATE TABLE trials (
  id INTEGER PRIMARY KEY,
  started_utc TEXT NOT NULL,
  ended_utc TEXT,
  status TEXT NOT NULL CHECK (status IN ('recording', 'complete', 'incomplete')),
  controller TEXT NOT NULL,
  mode TEXT NOT NULL,
  rate_hz REAL NOT NULL,
  profile_name TEXT NOT NULL,
  profile_hash TEXT NOT NULL,
  twin_params_json TEXT NOT NULL,
  drive_identity TEXT NOT NULL,
  software_version TEXT NOT NULL,
  operator TEXT NOT NULL,
  footwear_id TEXT NOT NULL,
  notes TEXT NOT NULL,
  config_json TEXT NOT NULL
) STRICT;
CREATE TABLE trial_tags (
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  tag TEXT NOT NULL,
  PRIMARY KEY (trial_id, tag)
) STRICT, WITHOUT ROWID;
CREATE TABLE sample_batches (
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  first_cycle INTEGER NOT NULL,
  last_cycle INTEGER NOT NULL,
  first_t_s REAL,
  last_t_s REAL,
  sample_count INTEGER NOT NULL,
  data BLOB NOT NULL,
  PRIMARY KEY (trial_id, seq)
) STRICT;
CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  cycle INTEGER NOT NULL,
  t_s ANY,
  kind INTEGER NOT NULL,
  joint INTEGER NOT NULL,
  a INTEGER NOT NULL,
  value_si ANY,
  trip_cause INTEGER NOT NULL,
  trip_cycle INTEGER NOT NULL,
  trip_t_s ANY,
  trip_joint INTEGER NOT NULL,
  trip_value_si ANY,
  trip_limit_si ANY
) STRICT;
CREATE INDEX events_by_trial ON events (trial_id, id);
PRAGMA application_id = 1381123671;
PRAGMA user_version = 1;
)sql";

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

TEST(TrialStoreMigration, AVersion0WorkspaceOpensAsTheCurrentVersionWithItsData) {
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

    // Outcomes as best known: the finished trial tripped; the others never finished.
    EXPECT_EQ(list[0].end.outcome, TrialOutcome::Trip);
    EXPECT_EQ(list[0].end.trip_cause, TripCause::MotorSpeedLimit);
    EXPECT_EQ(list[0].end.reason, "motor speed limit on the mtp at t = 1.500 s (cycle 1500)");
    EXPECT_EQ(list[1].end.outcome, TrialOutcome::Incomplete);
    EXPECT_EQ(list[2].end.outcome, TrialOutcome::Incomplete);

    // What version 1 added works on the migrated trials, and new trials go beside them.
    store.setTags(TrialId{1}, {"legacy"});
    EXPECT_EQ(store.meta(TrialId{1}).tags, std::vector<std::string>{"legacy"});
    const TrialId id = store.beginTrial(TrialMeta{});
    EXPECT_EQ(id.value, 4);
    store.finishTrial(id);
    EXPECT_EQ(store.checkIntegrity(), "ok");
  }
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), std::to_string(TrialStore::kSchemaVersion));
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

TEST(TrialStoreMigration, AVersion1WorkspaceGetsTheOutcomeOfEachTrialAsBestKnown) {
  TempDir dir;
  const auto file = dir / "v1.rrf";
  {
    RawDb raw(file);
    raw.exec(kSchemaV1);
    // 1: finished, no trip; 2: finished after an E-stop; 3: finished after a torque trip (then an E-stop
    // during the stop: the first trip is how it ended); 4: never finished; 5: recording when that build died.
    raw.exec(R"sql(
INSERT INTO trials VALUES (1, '2025-01-01T10:00:00.000Z', '2025-01-01T10:01:00.000Z', 'complete', 'pid', 'position',
                           1000.0, 'sine', '', '', '', '1.0', '', '', '', '{}');
INSERT INTO trials VALUES (2, '2025-01-01T11:00:00.000Z', '2025-01-01T11:01:00.000Z', 'complete', 'pid', 'position',
                           1000.0, 'sine', '', '', '', '1.0', '', '', '', '{}');
INSERT INTO trials VALUES (3, '2025-01-01T12:00:00.000Z', '2025-01-01T12:01:00.000Z', 'complete', 'adaptive',
                           'position', 1000.0, 'sine', '', '', '', '1.0', '', '', '', '{}');
INSERT INTO trials VALUES (4, '2025-01-01T13:00:00.000Z', NULL, 'incomplete', 'pid', 'position', 1000.0, 'sine', '',
                           '', '', '1.0', '', '', '', '{}');
INSERT INTO trials VALUES (5, '2025-01-01T14:00:00.000Z', NULL, 'recording', 'pid', 'position', 1000.0, 'sine', '',
                           '', '', '1.0', '', '', '', '{}');
INSERT INTO events (trial_id, cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint,
                    trip_value_si, trip_limit_si) VALUES
  (1, 10, 0.0, 0, 0, 2, 0.0, 0, 0, 0.0, 0, 0.0, 0.0),
  (1, 5000, 5.0, 0, 0, 3, 0.0, 0, 0, 0.0, 0, 0.0, 0.0),
  (2, 2500, 2.5, 5, 0, 0, 0.0, 5, 2500, 2.5, 0, 0.0, 0.0),
  (3, 1234, 1.234, 5, 1, 0, 0.0, 3, 1234, 1.234, 1, 12.5, 10.0),
  (3, 1300, 1.3, 5, 0, 0, 0.0, 5, 1300, 1.3, 0, 0.0, 0.0);
PRAGMA application_id = 1381123671;
PRAGMA user_version = 1;
)sql");
  }
  {
    auto store = TrialStore::open(file);
    const auto list = store.listTrials();
    ASSERT_EQ(list.size(), 5u);
    EXPECT_EQ(list[0].end.outcome, TrialOutcome::Completed);
    EXPECT_EQ(list[0].end.reason, "");
    EXPECT_EQ(list[1].end.outcome, TrialOutcome::EStop);
    EXPECT_EQ(list[1].end.trip_cause, TripCause::EStop);
    EXPECT_EQ(list[2].end.outcome, TrialOutcome::Trip);
    EXPECT_EQ(list[2].end.trip_cause, TripCause::TorqueLimit);
    EXPECT_EQ(list[2].end.reason, "torque limit on the mtp at t = 1.234 s (cycle 1234)");
    EXPECT_EQ(list[3].end.outcome, TrialOutcome::Incomplete);
    EXPECT_NE(list[3].end.reason.find("schema 1"), std::string::npos) << list[3].end.reason;
    EXPECT_EQ(list[4].status, TrialStatus::Incomplete);
    EXPECT_EQ(list[4].end.outcome, TrialOutcome::Incomplete);
    EXPECT_NE(list[4].end.reason.find("process ended"), std::string::npos) << list[4].end.reason;
    EXPECT_EQ(store.meta(TrialId{3}).end, list[2].end);
    EXPECT_EQ(store.loadEvents(TrialId{3}).size(), 2u);
    EXPECT_EQ(store.checkIntegrity(), "ok");
  }
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), std::to_string(TrialStore::kSchemaVersion));
  const auto fresh = dir / "fresh.rrf";
  { TrialStore::open(fresh); }
  EXPECT_EQ(schemaShape(file), schemaShape(fresh));
}

// Version 2 is version 1 with the outcome columns (the 1 -> 2 step, frozen) and no batch checksums.
TEST(TrialStoreMigration, AVersion2WorkspaceGetsTheChecksumOfEveryBatch) {
  TempDir dir;
  const auto file = dir / "v2.rrf";
  const auto samples = syntheticSamples(0, 2500);
  {
    RawDb raw(file);
    raw.exec(kSchemaV1);
    raw.exec(R"sql(
ALTER TABLE trials ADD COLUMN outcome TEXT
  CHECK (outcome IN ('completed', 'stopped', 'e-stop', 'trip', 'quit', 'incomplete'));
ALTER TABLE trials ADD COLUMN outcome_trip_cause INTEGER NOT NULL DEFAULT 0;
ALTER TABLE trials ADD COLUMN outcome_reason TEXT NOT NULL DEFAULT '';
INSERT INTO trials VALUES (1, '2025-02-01T10:00:00.000Z', '2025-02-01T10:01:00.000Z', 'complete', 'pid', 'position',
                           1000.0, 'sine', '', '', '', '2.0', '', '', '', '{}', 'completed', 0, '');
INSERT INTO trials VALUES (2, '2025-02-01T11:00:00.000Z', '2025-02-01T11:01:00.000Z', 'complete', 'pid', 'position',
                           1000.0, 'sine', '', '', '', '2.0', '', '', '', '{}', 'completed', 0, '');
PRAGMA user_version = 2;
)sql");
    sqlite3_stmt* st = nullptr;
    ASSERT_EQ(SQLITE_OK,
              sqlite3_prepare_v2(raw.get(), "INSERT INTO sample_batches VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)", -1,
                                 &st, nullptr));
    for (int trial = 1; trial <= 2; ++trial)
      for (int seq = 0; seq < 3; ++seq) {
        const std::size_t first = static_cast<std::size_t>(seq) * 1000;
        const auto part = std::span(samples).subspan(first, std::min<std::size_t>(1000, samples.size() - first));
        std::vector<std::uint8_t> blob;
        encodeSampleBatch(part, blob);
        sqlite3_bind_int64(st, 1, trial);
        sqlite3_bind_int64(st, 2, seq);
        sqlite3_bind_int64(st, 3, static_cast<sqlite3_int64>(part.front().cycle));
        sqlite3_bind_int64(st, 4, static_cast<sqlite3_int64>(part.back().cycle));
        sqlite3_bind_double(st, 5, part.front().t_s);
        sqlite3_bind_double(st, 6, part.back().t_s);
        sqlite3_bind_int64(st, 7, static_cast<sqlite3_int64>(part.size()));
        sqlite3_bind_blob(st, 8, blob.data(), static_cast<int>(blob.size()), SQLITE_TRANSIENT);
        ASSERT_EQ(SQLITE_DONE, sqlite3_step(st));
        sqlite3_reset(st);
      }
    sqlite3_finalize(st);
  }
  {
    auto store = TrialStore::open(file);
    EXPECT_TRUE(test::sameBits(store.loadSamples(TrialId{1}), samples));
    EXPECT_TRUE(test::sameBits(store.loadSamples(TrialId{2}), samples));
    const WorkspaceCheck v = store.verify();
    EXPECT_TRUE(v.intact()) << v.summary();
    EXPECT_EQ(v.summary(), "2 trials, 6 batches: all intact");
  }
  RawDb raw(file, SQLITE_OPEN_READONLY);
  EXPECT_EQ(raw.value("PRAGMA user_version"), std::to_string(TrialStore::kSchemaVersion));
  // 3 -> 4: every trial got its own uid, the rig is unknown (recorded before rigs were named), and the
  // workspace its identity.
  EXPECT_EQ(raw.value("SELECT count(DISTINCT trial_uid) FROM trials WHERE trial_uid LIKE 'tr-%' AND "
                      "length(trial_uid) = 35"),
            "2");
  EXPECT_EQ(raw.value("SELECT count(*) FROM trials WHERE rig_id = '' AND rig_name = ''"), "2");
  EXPECT_EQ(raw.value("SELECT length(value) FROM workspace_info WHERE key = 'store_uid'"), "35");
  // Every batch's checksum is that of its bytes (none left at the migration's placeholder 0).
  sqlite3_stmt* st = nullptr;
  ASSERT_EQ(SQLITE_OK, sqlite3_prepare_v2(raw.get(), "SELECT data, data_crc32c FROM sample_batches", -1, &st, nullptr));
  int rows = 0;
  while (sqlite3_step(st) == SQLITE_ROW) {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 0));
    const std::span<const std::uint8_t> blob(p, static_cast<std::size_t>(sqlite3_column_bytes(st, 0)));
    EXPECT_EQ(sqlite3_column_int64(st, 1), static_cast<sqlite3_int64>(crc32c(blob)));
    EXPECT_NE(sqlite3_column_int64(st, 1), 0);
    ++rows;
  }
  sqlite3_finalize(st);
  EXPECT_EQ(rows, 6);
  const auto fresh = dir / "fresh.rrf";
  { TrialStore::open(fresh); }
  EXPECT_EQ(schemaShape(file), schemaShape(fresh));
}

}  // namespace
}  // namespace rrf
