#include "trial/store/workspace_schema.hpp"

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "trial/store/crc32c.hpp"
#include "trial/store/trial_outcome.hpp"
#include "trial/store/unique_id.hpp"

namespace rrf::store_detail {
namespace {

using Kind = TrialStoreError::Kind;

// PRAGMA arguments cannot be bound: the header values are literals below, checked here against the
// constants the rest of the store uses.
static_assert(TrialStore::kApplicationId == 1381123671, "update the PRAGMA application_id literals");
static_assert(TrialStore::kSchemaVersion == 4, "add a migration step and update the schema literals");

// The current schema (version 4), as a new workspace gets it: version 2's tables, then the durability
// runs' (kDurabilityTables, which the 2 -> 3 step adds).
//
// STRICT tables: SQLite enforces the column types. The event doubles are ANY, not REAL, so SQLite
// keeps them as IEEE doubles bit for bit (a REAL column stores an integral value such as -0.0 as the
// integer 0); a NaN, which SQLite cannot hold as a number, is stored as its 8 bytes (big-endian) in a
// BLOB. Samples live in sample_batches.data (format: sample_batch_codec.hpp); data_crc32c is the
// CRC-32C of those bytes (crc32c.hpp), written with them and checked on every read, so that a damaged
// batch is named instead of decoded into wrong numbers.
//
// The outcome columns (trial_outcome.hpp) come last, as version 1 -> 2 adds them, so that a migrated
// workspace has exactly a new one's columns. outcome is NULL while a trial records.
constexpr const char* kSchemaV3Trials = R"sql(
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
  config_json TEXT NOT NULL,
  outcome TEXT CHECK (outcome IN ('completed', 'stopped', 'e-stop', 'trip', 'quit', 'incomplete')),
  outcome_trip_cause INTEGER NOT NULL DEFAULT 0,
  outcome_reason TEXT NOT NULL DEFAULT ''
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
  data_crc32c INTEGER NOT NULL,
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
)sql";

// Durability runs (core/trial/store/durability_log.hpp): a run is a series of trials (its segments:
// one per start, pause or resume) with one row of figures per gait cycle and per joint, and its
// notices (pauses, detections, maintenance warnings). The per-joint columns are the fields of
// footwear/cycle_fields.hpp, in that order (a test checks them). A segment's trial may be deleted
// without losing the run's figures (ON DELETE SET NULL).
constexpr const char* kDurabilityTables = R"sql(
CREATE TABLE durability_runs (
  id INTEGER PRIMARY KEY,
  run_uid TEXT NOT NULL UNIQUE,
  name TEXT NOT NULL,
  footwear_id TEXT NOT NULL,
  operator TEXT NOT NULL,
  created_utc TEXT NOT NULL,
  updated_utc TEXT NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('running', 'paused', 'completed', 'stopped', 'failed', 'interrupted')),
  status_reason TEXT NOT NULL,
  planned_cycles INTEGER NOT NULL,
  stride_s REAL NOT NULL,
  protocol_json TEXT NOT NULL,
  setup_json TEXT NOT NULL
) STRICT;
CREATE TABLE durability_segments (
  run_id INTEGER NOT NULL REFERENCES durability_runs (id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  trial_id INTEGER REFERENCES trials (id) ON DELETE SET NULL,
  first_cycle INTEGER NOT NULL,
  started_utc TEXT NOT NULL,
  PRIMARY KEY (run_id, seq)
) STRICT;
CREATE TABLE durability_cycles (
  run_id INTEGER NOT NULL REFERENCES durability_runs (id) ON DELETE CASCADE,
  cycle INTEGER NOT NULL,
  segment INTEGER NOT NULL,
  start_s REAL NOT NULL,
  end_s REAL NOT NULL,
  samples INTEGER NOT NULL,
  complete INTEGER NOT NULL,
  flags INTEGER NOT NULL,
  raw_kept INTEGER NOT NULL,
  PRIMARY KEY (run_id, cycle)
) STRICT, WITHOUT ROWID;
CREATE TABLE durability_cycle_joints (
  run_id INTEGER NOT NULL,
  cycle INTEGER NOT NULL,
  joint INTEGER NOT NULL,
  present INTEGER NOT NULL,
  angle_max_rad REAL,
  angle_min_rad REAL,
  torque_max_Nm REAL,
  torque_min_Nm REAL,
  contact_duration_s REAL,
  swing_angle_rmse_rad REAL,
  contact_angle_rmse_rad REAL,
  contact_torque_rmse_Nm REAL,
  swing_command_rms_Nm REAL,
  contact_command_rms_Nm REAL,
  energy_loop_J REAL,
  bending_stiffness_Nm_per_rad REAL,
  stiffness_fit_r2 REAL,
  dynamic_stiffness_Nm_per_rad REAL,
  speed_limited_samples INTEGER NOT NULL,
  PRIMARY KEY (run_id, cycle, joint),
  FOREIGN KEY (run_id, cycle) REFERENCES durability_cycles (run_id, cycle) ON DELETE CASCADE
) STRICT, WITHOUT ROWID;
CREATE TABLE durability_notices (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES durability_runs (id) ON DELETE CASCADE,
  cycle INTEGER NOT NULL,
  utc TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('start', 'pause', 'resume', 'stop', 'end', 'detection', 'maintenance',
                                     'operator', 'reidentification', 'interrupted', 'failure')),
  text TEXT NOT NULL,
  data_json TEXT NOT NULL
) STRICT;
CREATE INDEX durability_notices_by_run ON durability_notices (run_id, id);
)sql";

// Version 4's additions, shared by a new workspace and the 3 -> 4 step (so that both have the same
// columns, in the same order): every trial's globally unique id and the rig PC that recorded it, the
// workspace's own identity (workspace_info.store_uid), and where each trial was synced to (trial_sync).
// The unique index on trial_uid comes after the uids are filled (kSchemaV4UidIndex).
constexpr const char* kSchemaV4Additions = R"sql(
ALTER TABLE trials ADD COLUMN trial_uid TEXT NOT NULL DEFAULT '';
ALTER TABLE trials ADD COLUMN rig_id TEXT NOT NULL DEFAULT '';
ALTER TABLE trials ADD COLUMN rig_name TEXT NOT NULL DEFAULT '';
CREATE TABLE workspace_info (
  key TEXT PRIMARY KEY,
  value TEXT NOT NULL
) STRICT, WITHOUT ROWID;
CREATE TABLE trial_sync (
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  store_uid TEXT NOT NULL,
  store_name TEXT NOT NULL,
  remote_id INTEGER NOT NULL,
  content_sha256 TEXT NOT NULL,
  synced_utc TEXT NOT NULL,
  notes_sha256 TEXT NOT NULL,
  tags_sha256 TEXT NOT NULL,
  PRIMARY KEY (trial_id, store_uid)
) STRICT, WITHOUT ROWID;
)sql";
constexpr const char* kSchemaV4UidIndex = "CREATE UNIQUE INDEX trials_by_uid ON trials (trial_uid);";

// The workspace's identity, made once (a sync names the stores it pushed to by theirs).
void writeStoreUid(const Db& db, const char* what) {
  Stmt st(db, "INSERT INTO workspace_info (key, value) VALUES ('store_uid', ?1)");
  st.bind(1, randomUid("ws-")).run(what);
}

constexpr const char* kSchemaHeader = R"sql(
PRAGMA application_id = 1381123671;
PRAGMA user_version = 4;
)sql";

// Version 0 -> 1. Version 0 was the prototype recorder's layout: trials without the provenance
// columns (profile hash, twin parameters, drive, software version, operator, footwear), untyped and
// nullable; events with REAL doubles (which lost the sign of -0.0) and only the cause, value and limit
// of a trip; no tags. Its sample_batches table is already version 1's.
//
// trials and events are rebuilt as SQLite recommends for a change it cannot make in place (create the
// new table, copy, drop the old one, rename), so a migrated workspace has the schema of a new one.
// This step is frozen: it writes version 1 whatever the current schema is.
constexpr const char* kMigrate0To1 = R"sql(
CREATE TABLE trials_v1 (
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
INSERT INTO trials_v1 (id, started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash,
                       twin_params_json, drive_identity, software_version, operator, footwear_id, notes, config_json)
  SELECT id, started_utc, ended_utc,
         CASE WHEN status IN ('recording', 'complete', 'incomplete') THEN status ELSE 'incomplete' END,
         COALESCE(controller, ''), COALESCE(mode, ''), COALESCE(rate_hz, 1000.0), COALESCE(profile_name, ''),
         '', '', '', '', '', '', COALESCE(notes, ''), COALESCE(config_json, '')
  FROM trials;
DROP TABLE trials;
ALTER TABLE trials_v1 RENAME TO trials;
CREATE TABLE events_v1 (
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
INSERT INTO events_v1 (id, trial_id, cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint,
                       trip_value_si, trip_limit_si)
  SELECT id, trial_id, COALESCE(cycle, 0), t_s, COALESCE(kind, 0), COALESCE(joint, 0), COALESCE(a, 0), value_si,
         COALESCE(trip_cause, 0),
         CASE WHEN COALESCE(trip_cause, 0) <> 0 THEN COALESCE(cycle, 0) ELSE 0 END,
         CASE WHEN COALESCE(trip_cause, 0) <> 0 THEN t_s ELSE 0.0 END,
         CASE WHEN COALESCE(trip_cause, 0) <> 0 THEN COALESCE(joint, 0) ELSE 0 END,
         COALESCE(trip_value_si, 0.0), COALESCE(trip_limit_si, 0.0)
  FROM events;
DROP TABLE events;
ALTER TABLE events_v1 RENAME TO events;
CREATE TABLE trial_tags (
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  tag TEXT NOT NULL,
  PRIMARY KEY (trial_id, tag)
) STRICT, WITHOUT ROWID;
CREATE INDEX events_by_trial ON events (trial_id, id);
PRAGMA user_version = 1;
)sql";

void migrate0to1(const Db& db) { db.script(kMigrate0To1, "migrating the workspace from schema 0 to 1"); }

// Version 1 -> 2: how each trial ended (trial_outcome.hpp). Version 1 kept only whether the recording
// finished, so the outcome is the best that can be known from it: a finished trial whose events hold a
// trip ended in that trip (the first one; an E-stop when its cause is the E-stop), any other finished
// trial reads 'completed' (version 1 did not tell an operator's stop from a planned end), and an
// unfinished one 'incomplete'. This step is frozen: it writes version 2 whatever the current schema is.
constexpr const char* kMigrate1To2 = R"sql(
ALTER TABLE trials ADD COLUMN outcome TEXT
  CHECK (outcome IN ('completed', 'stopped', 'e-stop', 'trip', 'quit', 'incomplete'));
ALTER TABLE trials ADD COLUMN outcome_trip_cause INTEGER NOT NULL DEFAULT 0;
ALTER TABLE trials ADD COLUMN outcome_reason TEXT NOT NULL DEFAULT '';
UPDATE trials SET outcome = 'completed' WHERE status = 'complete';
UPDATE trials SET outcome = 'incomplete',
                  outcome_reason = 'no end was recorded (a workspace of schema 1 kept no outcome)'
  WHERE status = 'incomplete';
PRAGMA user_version = 2;
)sql";

// The event codes as schema 1 stored them (EventKind::Trip, TripCause::EStop).
static_assert(static_cast<int>(EventKind::Trip) == 5 && static_cast<int>(TripCause::EStop) == 5,
              "the 1 -> 2 migration reads schema 1's codes: keep them");

void migrate1to2(const Db& db) {
  const char* what = "migrating the workspace from schema 1 to 2";
  db.script(kMigrate1To2, what);
  // Finished trials that tripped: the first Trip event of each.
  struct Tripped {
    std::int64_t trial;
    TripRecord trip;
  };
  std::vector<Tripped> tripped;
  {
    Stmt st(db,
            "SELECT e.trial_id, e.trip_cause, e.trip_cycle, e.trip_t_s, e.trip_joint, e.a FROM events e "
            "JOIN trials t ON t.id = e.trial_id "
            "WHERE t.status = 'complete' AND e.kind = 5 AND e.id = "
            "(SELECT MIN(f.id) FROM events f WHERE f.trial_id = e.trial_id AND f.kind = 5)");
    while (st.step(what)) {
      Tripped t{st.int64(0), {}};
      t.trip.cause = static_cast<TripCause>(st.int64(1) & 0xff);
      t.trip.cycle = static_cast<std::uint64_t>(st.int64(2));
      t.trip.t_s = st.exact(3);
      t.trip.joint = st.int64(4) == 0 ? Joint::Ankle : Joint::Mtp;
      t.trip.detail = static_cast<std::uint32_t>(st.int64(5));
      tripped.push_back(t);
    }
  }
  Stmt up(db, "UPDATE trials SET outcome = ?1, outcome_trip_cause = ?2, outcome_reason = ?3 WHERE id = ?4");
  for (const Tripped& t : tripped) {
    const std::string reason = tripReasonText(t.trip);
    up.bind(1, t.trip.cause == TripCause::EStop ? std::string_view("e-stop") : std::string_view("trip"))
        .bind(2, static_cast<std::int64_t>(t.trip.cause))
        .bind(3, reason)
        .bind(4, t.trial)
        .run(what);
  }
}

// Version 2 -> 3, sample batches: each gets the CRC-32C of its BLOB (data_crc32c). The column is added
// with a placeholder default, then sample_batches is rebuilt without the default (as 0 -> 1 rebuilds its
// tables), so that a migrated workspace has exactly a new one's columns; the checksums are computed
// below from the bytes as they are. This text is frozen: it writes version 3's sample_batches.
constexpr const char* kMigrate2To3Batches = R"sql(
ALTER TABLE sample_batches ADD COLUMN data_crc32c INTEGER NOT NULL DEFAULT 0;
CREATE TABLE sample_batches_v3 (
  trial_id INTEGER NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  seq INTEGER NOT NULL,
  first_cycle INTEGER NOT NULL,
  last_cycle INTEGER NOT NULL,
  first_t_s REAL,
  last_t_s REAL,
  sample_count INTEGER NOT NULL,
  data BLOB NOT NULL,
  data_crc32c INTEGER NOT NULL,
  PRIMARY KEY (trial_id, seq)
) STRICT;
INSERT INTO sample_batches_v3 (trial_id, seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data,
                               data_crc32c)
  SELECT trial_id, seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data, data_crc32c
  FROM sample_batches;
DROP TABLE sample_batches;
ALTER TABLE sample_batches_v3 RENAME TO sample_batches;
)sql";

// Version 2 -> 3: the durability runs' tables, and the sample batches' checksums. It shares
// kDurabilityTables with the current schema; a later version that changes those tables must give this
// step a frozen copy of them.
void migrate2to3(const Db& db) {
  const char* what = "migrating the workspace from schema 2 to 3";
  db.script(kDurabilityTables, what);
  db.script(kMigrate2To3Batches, what);
  // The checksum of each existing batch, of its bytes as stored: a batch damaged before this step is
  // not detected by it (its decoding still is), one damaged after it is. Collected first and written
  // after, one batch in memory at a time.
  struct Sum {
    std::int64_t trial, seq, crc;
  };
  std::vector<Sum> sums;
  {
    Stmt st(db, "SELECT trial_id, seq, data FROM sample_batches");
    while (st.step(what)) sums.push_back({st.int64(0), st.int64(1), static_cast<std::int64_t>(crc32c(st.blob(2)))});
  }
  Stmt up(db, "UPDATE sample_batches SET data_crc32c = ?1 WHERE trial_id = ?2 AND seq = ?3");
  for (const Sum& s : sums) up.bind(1, s.crc).bind(2, s.trial).bind(3, s.seq).run(what);
  db.script("PRAGMA user_version = 3;", what);
}

// Version 3 -> 4: trial uids, rigs, the workspace's identity and its sync records. Every existing
// trial gets a new random uid; its rig is unknown (''), since the file may have been recorded on
// another PC than the one that opens it now.
void migrate3to4(const Db& db) {
  const char* what = "migrating the workspace from schema 3 to 4";
  db.script(kSchemaV4Additions, what);
  std::vector<std::int64_t> ids;
  {
    Stmt st(db, "SELECT id FROM trials ORDER BY id");
    while (st.step(what)) ids.push_back(st.int64(0));
  }
  Stmt up(db, "UPDATE trials SET trial_uid = ?1 WHERE id = ?2");
  for (const std::int64_t id : ids) {
    const std::string uid = randomUid("tr-");
    up.bind(1, uid).bind(2, id).run(what);
  }
  db.script(kSchemaV4UidIndex, what);
  writeStoreUid(db, what);
  db.script("PRAGMA user_version = 4;", what);
}

// kMigrationSteps[v] upgrades version v to v + 1.
using MigrationStep = void (*)(const Db&);
constexpr std::array<MigrationStep, TrialStore::kSchemaVersion> kMigrationSteps{&migrate0to1, &migrate1to2,
                                                                                &migrate2to3, &migrate3to4};

std::int64_t pragmaInt(const Db& db, const char* sql, const char* what) {
  Stmt st(db, sql);
  if (!st.step(what)) db.fail(Kind::Corrupt, std::string(what) + ": no result");
  return st.int64(0);
}

}  // namespace

WorkspaceHeader readHeader(const Db& db) {
  WorkspaceHeader h;
  try {
    h.application_id = pragmaInt(db, "PRAGMA application_id", "reading the application id");
    h.schema_version = pragmaInt(db, "PRAGMA user_version", "reading the schema version");
    h.schema_objects = pragmaInt(db, "SELECT count(*) FROM sqlite_schema", "reading the schema");
  } catch (const TrialStoreError& e) {
    if (e.kind() == Kind::NotSqlite)
      throw TrialStoreError(
          Kind::NotSqlite,
          "trial store " + db.path() + ": not an RRF workspace: the file is not an SQLite database (left unchanged)",
          e.sqliteCode());
    if (e.kind() == Kind::Corrupt)
      throw TrialStoreError(Kind::Corrupt, std::string(e.what()) + " - the SQLite file is damaged (left unchanged)",
                            e.sqliteCode());
    throw;
  }
  return h;
}

void checkHeader(const Db& db, const WorkspaceHeader& h) {
  if (h.empty()) return;
  if (h.application_id != TrialStore::kApplicationId) {
    char id[16];
    std::snprintf(id, sizeof id, "0x%08llx",
                  static_cast<unsigned long long>(static_cast<std::uint32_t>(h.application_id)));
    db.fail(Kind::ForeignDatabase, h.application_id == 0
                                       ? "not an RRF workspace: an SQLite database without an application id (another "
                                         "program's file; left unchanged)"
                                       : std::string("not an RRF workspace: an SQLite database of another application "
                                                     "(application id ") +
                                             id + "; left unchanged)");
  }
  if (h.schema_version > TrialStore::kSchemaVersion)
    db.fail(Kind::NewerSchema, "workspace schema version " + std::to_string(h.schema_version) +
                                   " is newer than this build reads (" + std::to_string(TrialStore::kSchemaVersion) +
                                   "); open it with a newer RRF Workbench (left unchanged)");
  if (h.schema_version < 0)
    db.fail(Kind::Corrupt, "invalid workspace schema version " + std::to_string(h.schema_version));
}

void createSchema(const Db& db) {
  db.script(kSchemaV3Trials, "creating the workspace schema");
  db.script(kDurabilityTables, "creating the workspace schema");
  db.script(kSchemaV4Additions, "creating the workspace schema");
  db.script(kSchemaV4UidIndex, "creating the workspace schema");
  writeStoreUid(db, "creating the workspace schema");
  db.script(kSchemaHeader, "creating the workspace schema");
  const WorkspaceHeader h = readHeader(db);
  if (h.application_id != TrialStore::kApplicationId || h.schema_version != TrialStore::kSchemaVersion)
    db.fail(Kind::Sql, "creating the workspace schema: the header did not read back");
}

void migrate(const Db& db, std::int64_t from) {
  for (std::int64_t v = from; v < TrialStore::kSchemaVersion; ++v) {
    kMigrationSteps[static_cast<std::size_t>(v)](db);
    if (readHeader(db).schema_version != v + 1)
      db.fail(Kind::Sql, "migration step " + std::to_string(v) + " -> " + std::to_string(v + 1) +
                             " did not set the schema version");
  }
  // Table rebuilds run with foreign keys off: check what they would have enforced.
  Stmt fk(db, "PRAGMA foreign_key_check");
  if (fk.step("checking foreign keys after the migration"))
    db.fail(Kind::Corrupt, "migrating the workspace: rows refer to missing trials (table " + fk.text(0) + ")");
}

}  // namespace rrf::store_detail
