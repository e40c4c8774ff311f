// The SQLite workspace file as a trial store backend (store_backend.hpp): the rows of README.md's
// tables, read and written through sqlite_db.hpp's prepared statements.
#include <algorithm>
#include <cmath>
#include <map>
#include <system_error>

#include "trial/store/sqlite_db.hpp"
#include "trial/store/store_backend.hpp"
#include "trial/store/store_rows.hpp"
#include "trial/store/workspace_schema.hpp"

namespace rrf::store_detail {
namespace {

using Kind = TrialStoreError::Kind;

// The outcome, outcome_trip_cause and outcome_reason columns from col on.
TrialEnd readEnd(const StoreBackend& store, const Stmt& st, int col) {
  return trialEnd(store, st.text(col), st.int64(col + 1), st.text(col + 2));
}

constexpr const char* kDiedReason = "no end was recorded: the process ended during the trial";
constexpr const char* kRunDiedReason =
    "the process running it ended without closing it (a crash or a power cut); resume it from its last complete cycle";

constexpr const char* kInsertBatchSql =
    "INSERT INTO sample_batches (trial_id, seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data, "
    "data_crc32c) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)";
constexpr const char* kInsertEventSql =
    "INSERT INTO events (trial_id, cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint, "
    "trip_value_si, trip_limit_si) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)";
// Every column of a trial row a caller sets, in TrialMeta's order (insertTrial and importTrial).
constexpr const char* kInsertTrialSql =
    "INSERT INTO trials (started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
    "twin_params_json, drive_identity, software_version, operator, footwear_id, notes, config_json, outcome, "
    "outcome_trip_cause, outcome_reason, trial_uid, rig_id, rig_name) "
    "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21)";

class SqliteBackend final : public StoreBackend {
 public:
  SqliteBackend(std::unique_ptr<Db> db) : db_(std::move(db)) {
    insert_batch_ = std::make_unique<Stmt>(*db_, kInsertBatchSql);
    insert_event_ = std::make_unique<Stmt>(*db_, kInsertEventSql);
  }
  ~SqliteBackend() override {
    insert_event_.reset();
    insert_batch_.reset();
  }

  std::string describe() const override { return "trial store " + db_->path(); }
  [[noreturn]] void fail(Kind kind, std::string_view what) const override { db_->fail(kind, what); }

  TrialId insertTrial(const TrialMeta& m) override {
    Transaction tx(*db_, "beginning a trial");
    const TrialId id = insertTrialRow(m, "beginning a trial");
    tx.commit();
    return id;
  }

  void insertBatch(TrialId id, const BatchRecord& b) override {
    const std::string what = "writing samples of " + trialName(id);
    Transaction tx(*db_, what);
    bindBatch(*insert_batch_, id, b).run(what);
    tx.commit();
  }

  void insertEvents(TrialId id, std::span<const EngineEvent> events) override {
    const std::string what = "writing events of " + trialName(id);
    Transaction tx(*db_, what);
    for (const EngineEvent& e : events) bindEvent(*insert_event_, id, e).run(what);
    tx.commit();
  }

  void setEnd(TrialId id, TrialStatus status, std::string_view ended_utc, const TrialEnd& end,
              bool only_if_recording) override {
    const std::string what = (status == TrialStatus::Complete ? "finishing " : "marking incomplete ") + trialName(id);
    Stmt st(*db_, only_if_recording
                      ? "UPDATE trials SET status = ?1, ended_utc = ?2, outcome = ?3, outcome_trip_cause = ?4, "
                        "outcome_reason = ?5 WHERE id = ?6 AND status = 'recording'"
                      : "UPDATE trials SET status = ?1, ended_utc = ?2, outcome = ?3, outcome_trip_cause = ?4, "
                        "outcome_reason = ?5 WHERE id = ?6");
    st.bind(1, trialStatusName(status))
        .bind(2, ended_utc)
        .bind(3, trialOutcomeName(end.outcome))
        .bind(4, static_cast<std::int64_t>(end.trip_cause))
        .bind(5, end.reason)
        .bind(6, id.value)
        .run(what);
    if (!only_if_recording && sqlite3_changes(db_->get()) == 0)
      db_->fail(Kind::NotFound, trialName(id) + " does not exist");
  }

  void deleteTrial(TrialId id) override {
    const Db& db = *db_;
    const std::string what = "deleting " + trialName(id);
    Transaction tx(db, what);
    {
      Stmt st(db, "SELECT status FROM trials WHERE id = ?1");
      st.bind(1, id.value);
      if (!st.step(what)) db.fail(Kind::NotFound, trialName(id) + " does not exist");
      if (st.text(0) == "recording")
        db.fail(Kind::InvalidArgument, "cannot delete " + trialName(id) + ": another program is recording it");
    }
    // Explicitly, not through ON DELETE CASCADE: the rows go whether or not foreign keys are on.
    for (const char* sql : {"DELETE FROM sample_batches WHERE trial_id = ?1", "DELETE FROM events WHERE trial_id = ?1",
                            "DELETE FROM trial_tags WHERE trial_id = ?1", "DELETE FROM trial_sync WHERE trial_id = ?1",
                            "DELETE FROM trials WHERE id = ?1"}) {
      Stmt del(db, sql);
      del.bind(1, id.value).run(what);
    }
    tx.commit();
  }

  void setNotes(TrialId id, std::string_view notes) override {
    Stmt st(*db_, "UPDATE trials SET notes = ?1 WHERE id = ?2");
    st.bind(1, notes).bind(2, id.value).run("setting the notes of " + trialName(id));
    if (sqlite3_changes(db_->get()) == 0) db_->fail(Kind::NotFound, trialName(id) + " does not exist");
  }

  void setTags(TrialId id, const std::vector<std::string>& tags, std::string_view untouched) override {
    const Db& db = *db_;
    const std::string what = "setting the tags of " + trialName(id);
    Transaction tx(db, what);
    requireTrial(id);
    Stmt del(db, untouched.empty() ? "DELETE FROM trial_tags WHERE trial_id = ?1"
                                   : "DELETE FROM trial_tags WHERE trial_id = ?1 AND tag <> ?2");
    del.bind(1, id.value);
    if (!untouched.empty()) del.bind(2, untouched);
    del.run(what);
    Stmt ins(db, "INSERT INTO trial_tags (trial_id, tag) VALUES (?1, ?2)");
    for (const std::string& t : tags)
      if (untouched.empty() || t != untouched) ins.bind(1, id.value).bind(2, t).run(what);
    tx.commit();
  }

  std::vector<TrialSummary> listTrials() const override {
    const Db& db = *db_;
    std::map<std::int64_t, std::vector<std::string>> tags, synced;
    {
      Stmt st(db, "SELECT trial_id, tag FROM trial_tags ORDER BY trial_id, tag");
      while (st.step("listing tags")) tags[st.int64(0)].push_back(st.text(1));
      Stmt sy(db, "SELECT trial_id, store_name FROM trial_sync ORDER BY trial_id, synced_utc");
      while (sy.step("listing where trials were synced")) synced[sy.int64(0)].push_back(sy.text(1));
    }
    Stmt st(db,
            "SELECT t.id, t.started_utc, t.ended_utc, t.status, t.controller, t.mode, t.rate_hz, t.profile_name, "
            "t.operator, t.footwear_id, "
            "(SELECT COALESCE(SUM(b.sample_count), 0) FROM sample_batches b WHERE b.trial_id = t.id), "
            "(SELECT b.last_t_s FROM sample_batches b WHERE b.trial_id = t.id ORDER BY b.seq DESC LIMIT 1), "
            "(SELECT COUNT(*) FROM events e WHERE e.trial_id = t.id), "
            "t.outcome, t.outcome_trip_cause, t.outcome_reason, t.trial_uid, t.rig_id, t.rig_name "
            "FROM trials t ORDER BY t.id");
    std::vector<TrialSummary> out;
    while (st.step("listing trials")) {
      TrialSummary s;
      s.id = TrialId{st.int64(0)};
      s.started_utc = st.text(1);
      s.ended_utc = st.text(2);
      s.status = parseStatus(*this, st.text(3));
      s.controller = st.text(4);
      s.mode = st.text(5);
      s.rate_hz = st.real(6);
      s.profile_name = st.text(7);
      s.operator_name = st.text(8);
      s.footwear_id = st.text(9);
      s.sample_count = asUint(st.int64(10));
      s.last_t_s = st.real(11);
      s.event_count = asUint(st.int64(12));
      s.end = readEnd(*this, st, 13);
      s.trial_uid = st.text(16);
      s.rig_id = st.text(17);
      s.rig_name = st.text(18);
      if (const auto it = tags.find(s.id.value); it != tags.end()) s.tags = std::move(it->second);
      if (const auto it = synced.find(s.id.value); it != synced.end()) s.synced_to = std::move(it->second);
      out.push_back(std::move(s));
    }
    return out;
  }

  TrialMeta meta(TrialId id) const override {
    const Db& db = *db_;
    Stmt st(db,
            "SELECT started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
            "twin_params_json, drive_identity, software_version, operator, footwear_id, notes, config_json, "
            "outcome, outcome_trip_cause, outcome_reason, trial_uid, rig_id, rig_name FROM trials WHERE id = ?1");
    st.bind(1, id.value);
    if (!st.step("reading " + trialName(id))) db.fail(Kind::NotFound, trialName(id) + " does not exist");
    TrialMeta m;
    m.started_utc = st.text(0);
    m.ended_utc = st.text(1);
    m.status = parseStatus(*this, st.text(2));
    m.controller = st.text(3);
    m.mode = st.text(4);
    m.rate_hz = st.real(5);
    m.profile_name = st.text(6);
    m.profile_hash = st.text(7);
    m.twin_params_json = st.text(8);
    m.drive_identity = st.text(9);
    m.software_version = st.text(10);
    m.operator_name = st.text(11);
    m.footwear_id = st.text(12);
    m.notes = st.text(13);
    m.config_json = st.text(14);
    m.end = readEnd(*this, st, 15);
    m.trial_uid = st.text(18);
    m.rig_id = st.text(19);
    m.rig_name = st.text(20);
    Stmt tags(db, "SELECT tag FROM trial_tags WHERE trial_id = ?1 ORDER BY tag");
    tags.bind(1, id.value);
    while (tags.step("reading the tags of " + trialName(id))) m.tags.push_back(tags.text(0));
    return m;
  }

  std::uint64_t sampleCount(TrialId id) const override {
    Stmt count(*db_, "SELECT COALESCE(SUM(sample_count), 0) FROM sample_batches WHERE trial_id = ?1");
    count.bind(1, id.value);
    return count.step("counting the samples of " + trialName(id)) ? asUint(std::max<std::int64_t>(0, count.int64(0)))
                                                                  : 0;
  }

  void forEachBatch(TrialId id, const std::function<void(const BatchRecord&)>& visit) const override {
    const std::string what = "reading the samples of " + trialName(id);
    requireTrial(id);
    Stmt st(*db_,
            "SELECT seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data_crc32c, data FROM "
            "sample_batches WHERE trial_id = ?1 ORDER BY seq");
    st.bind(1, id.value);
    while (st.step(what))
      visit(BatchRecord{st.int64(0), asUint(st.int64(1)), asUint(st.int64(2)), st.real(3), st.real(4), st.int64(5),
                        st.int64(6), st.blob(7)});
  }

  std::vector<EngineEvent> loadEvents(TrialId id) const override {
    const Db& db = *db_;
    const std::string what = "reading the events of " + trialName(id);
    requireTrial(id);
    Stmt st(db,
            "SELECT cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint, "
            "trip_value_si, trip_limit_si FROM events WHERE trial_id = ?1 ORDER BY id");
    st.bind(1, id.value);
    std::vector<EngineEvent> out;
    const auto int64 = [&](int col) { return st.int64(col); };
    const auto real = [&](int col) { return st.exact(col); };
    while (st.step(what)) out.push_back(eventFromRow(*this, int64, real, what));
    return out;
  }

  std::vector<std::string> integrityFindings() const override {
    std::vector<std::string> out;
    try {
      Stmt st(*db_, "PRAGMA integrity_check");
      while (st.step("checking integrity")) {
        const std::string line = st.text(0);
        if (line != "ok") out.push_back(line);
      }
    } catch (const TrialStoreError& e) {
      out.push_back(e.what());
    }
    return out;
  }

  std::vector<std::string> orphanFindings() const override {
    std::vector<std::string> out;
    Stmt orphans(*db_,
                 "SELECT trial_id, COUNT(*) FROM sample_batches WHERE trial_id NOT IN (SELECT id FROM trials) "
                 "GROUP BY trial_id ORDER BY trial_id");
    while (orphans.step("looking for sample batches without their trial")) {
      const std::int64_t n = orphans.int64(1);
      out.push_back(std::to_string(n) + (n == 1 ? " sample batch of " : " sample batches of ") +
                    trialName(TrialId{orphans.int64(0)}) + ", which does not exist");
    }
    return out;
  }

  std::string storeUid() const override {
    Stmt st(*db_, "SELECT value FROM workspace_info WHERE key = 'store_uid'");
    if (!st.step("reading the workspace's identity")) db_->fail(Kind::Corrupt, "the workspace has no store_uid");
    return st.text(0);
  }

  std::optional<TrialId> findTrial(std::string_view trial_uid) const override {
    Stmt st(*db_, "SELECT id FROM trials WHERE trial_uid = ?1");
    st.bind(1, trial_uid);
    if (!st.step("looking up a trial by its uid")) return std::nullopt;
    return TrialId{st.int64(0)};
  }

  TrialId importTrial(const TrialCopy& copy, std::string_view /*content_sha256: kept by lab stores only*/) override {
    const Db& db = *db_;
    const std::string what = "copying trial " + copy.meta.trial_uid + " in";
    Transaction tx(db, what);
    if (const auto existing = findTrial(copy.meta.trial_uid)) return *existing;  // rolls back: nothing written
    const TrialId id = insertTrialRow(copy.meta, what);
    Stmt batch(db, kInsertBatchSql);
    for (const BatchRecord& b : copy.batches) {
      bindBatch(batch, id, b).run(what);
    }
    Stmt ev(db, kInsertEventSql);
    for (const EngineEvent& e : copy.events) bindEvent(ev, id, e).run(what);
    tx.commit();
    return id;
  }

  std::string importedContentHash(TrialId) const override { return {}; }

  void recordSync(TrialId id, const SyncMark& m) override {
    Stmt st(*db_,
            "INSERT INTO trial_sync (trial_id, store_uid, store_name, remote_id, content_sha256, synced_utc, "
            "notes_sha256, tags_sha256) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) ON CONFLICT (trial_id, store_uid) DO "
            "UPDATE SET store_name = excluded.store_name, remote_id = excluded.remote_id, content_sha256 = "
            "excluded.content_sha256, synced_utc = excluded.synced_utc, notes_sha256 = excluded.notes_sha256, "
            "tags_sha256 = excluded.tags_sha256");
    st.bind(1, id.value)
        .bind(2, m.store_uid)
        .bind(3, m.store_name)
        .bind(4, m.remote_id)
        .bind(5, m.content_sha256)
        .bind(6, m.synced_utc)
        .bind(7, m.notes_sha256)
        .bind(8, m.tags_sha256)
        .run("recording where " + trialName(id) + " was synced");
  }

  std::vector<SyncMark> syncMarks(TrialId id) const override {
    Stmt st(*db_,
            "SELECT store_uid, store_name, remote_id, content_sha256, synced_utc, notes_sha256, tags_sha256 FROM "
            "trial_sync WHERE trial_id = ?1 ORDER BY synced_utc");
    st.bind(1, id.value);
    std::vector<SyncMark> out;
    while (st.step("reading where " + trialName(id) + " was synced"))
      out.push_back(SyncMark{st.text(0), st.text(1), st.int64(2), st.text(3), st.text(4), st.text(5), st.text(6)});
    return out;
  }

 private:
  void requireTrial(TrialId id) const {
    Stmt st(*db_, "SELECT 1 FROM trials WHERE id = ?1");
    st.bind(1, id.value);
    if (!st.step("looking up " + trialName(id))) db_->fail(Kind::NotFound, trialName(id) + " does not exist");
  }

  // Inside the caller's transaction: the row and its tags.
  TrialId insertTrialRow(const TrialMeta& m, const std::string& what) {
    const Db& db = *db_;
    Stmt ins(db, kInsertTrialSql);
    ins.bind(1, m.started_utc);
    if (m.ended_utc.empty()) {
      // ?2 stays NULL: no end yet
    } else {
      ins.bind(2, m.ended_utc);
    }
    ins.bind(3, trialStatusName(m.status))
        .bind(4, m.controller)
        .bind(5, m.mode)
        .bind(6, m.rate_hz)
        .bind(7, m.profile_name)
        .bind(8, m.profile_hash)
        .bind(9, m.twin_params_json)
        .bind(10, m.drive_identity)
        .bind(11, m.software_version)
        .bind(12, m.operator_name)
        .bind(13, m.footwear_id)
        .bind(14, m.notes)
        .bind(15, m.config_json);
    if (m.status != TrialStatus::Recording) ins.bind(16, trialOutcomeName(m.end.outcome));  // else NULL
    ins.bind(17, static_cast<std::int64_t>(m.end.trip_cause))
        .bind(18, m.end.reason)
        .bind(19, m.trial_uid)
        .bind(20, m.rig_id)
        .bind(21, m.rig_name)
        .run(what);
    const TrialId id{sqlite3_last_insert_rowid(db.get())};
    Stmt tag(db, "INSERT OR IGNORE INTO trial_tags (trial_id, tag) VALUES (?1, ?2)");
    for (const std::string& t : m.tags) tag.bind(1, id.value).bind(2, t).run(what);
    return id;
  }

  static Stmt& bindBatch(Stmt& st, TrialId id, const BatchRecord& b) {
    return st.bind(1, id.value)
        .bind(2, b.seq)
        .bind(3, asInt(b.first_cycle))
        .bind(4, asInt(b.last_cycle))
        .bind(5, b.first_t_s)
        .bind(6, b.last_t_s)
        .bind(7, b.sample_count)
        .bindBlob(8, b.data)
        .bind(9, b.crc32c);
  }

  static Stmt& bindEvent(Stmt& st, TrialId id, const EngineEvent& e) {
    return st.bind(1, id.value)
        .bind(2, asInt(e.cycle))
        .bindExact(3, e.t_s)
        .bind(4, static_cast<std::int64_t>(e.kind))
        .bind(5, static_cast<std::int64_t>(e.joint))
        .bind(6, static_cast<std::int64_t>(e.a))
        .bindExact(7, e.value)
        .bind(8, static_cast<std::int64_t>(e.trip.cause))
        .bind(9, asInt(e.trip.cycle))
        .bindExact(10, e.trip.t_s)
        .bind(11, static_cast<std::int64_t>(e.trip.joint))
        .bindExact(12, e.trip.value)
        .bindExact(13, e.trip.limit);
  }

  std::unique_ptr<Db> db_;  // destroyed after the statements
  std::unique_ptr<Stmt> insert_batch_;
  std::unique_ptr<Stmt> insert_event_;
};

}  // namespace

std::unique_ptr<StoreBackend> openSqliteBackend(const std::filesystem::path& file, const TrialStoreOptions& options) {
  const std::string name = file.string();
  const auto cannot = [&](const std::string& why) {
    throw TrialStoreError(Kind::CannotOpen, "trial store " + name + ": cannot open: " + why);
  };
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  bool create = false;
  if (!std::filesystem::exists(status)) {
    if (ec && ec != std::errc::no_such_file_or_directory) cannot(ec.message());
    const auto dir = file.parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir)) cannot("the folder " + dir.string() + " does not exist");
    create = true;
  } else if (!std::filesystem::is_regular_file(status)) {
    cannot("not a regular file");
  } else {
    const auto size = std::filesystem::file_size(file, ec);
    if (ec) cannot(ec.message());
    if (size == 0) {
      create = true;  // nothing to lose: becomes a workspace
    } else {
      // Read-only first: a file that is not ours is rejected before anything could write to it.
      // Without a -wal file the main file is the whole database: read it as immutable, so that not
      // even a -shm file appears beside a file we refuse.
      const bool has_wal = std::filesystem::exists(std::filesystem::path(name + "-wal"), ec);
      const Db probe = has_wal ? Db(file, SQLITE_OPEN_READONLY) : Db::immutable(file);
      checkHeader(probe, readHeader(probe));
    }
  }

  auto db = std::make_unique<Db>(file, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0));
  sqlite3_busy_timeout(db->get(), static_cast<int>(std::clamp<std::int64_t>(options.busy_timeout.count(), 0, 1 << 30)));

  const auto journal_wal = [&] {
    Stmt wal(*db, "PRAGMA journal_mode = WAL");
    const std::string mode = wal.step("switching to WAL") ? wal.text(0) : std::string();
    if (mode != "wal") db->fail(Kind::Io, "cannot use the WAL journal (journal mode is '" + mode + "')");
  };
  if (create) {
    // 16 KiB pages: a one-second batch (328 kB at 1 kHz) spans 20 overflow pages instead of 80 at
    // the default 4 KiB, which saves a 60 s trial in about half the time (rrf-bench-store).
    db->script("PRAGMA page_size = 16384", "creating the workspace");
    // A new workspace starts in WAL, so a crash while it is created leaves an empty database, which
    // the next open initialises.
    journal_wal();
  }
  db->script("PRAGMA foreign_keys = OFF", "opening the workspace");  // migrations rebuild tables
  {
    Transaction tx(*db, "opening the workspace");
    // Again under the write lock: the authoritative check before the first write.
    const auto h = readHeader(*db);
    checkHeader(*db, h);
    if (h.empty()) {
      createSchema(*db);
    } else if (h.schema_version < TrialStore::kSchemaVersion) {
      migrate(*db, h.schema_version);
    }
    // Trials still recording were left by a process that died (or is still running: one recorder
    // per workspace). They keep what was committed.
    Stmt died(*db,
              "UPDATE trials SET status = 'incomplete', outcome = 'incomplete', outcome_reason = ?1 "
              "WHERE status = 'recording'");
    died.bind(1, std::string_view(kDiedReason)).run("marking unfinished trials");
    // So were durability runs still running (durability_log.hpp): they can be resumed.
    Stmt runs(*db, "UPDATE durability_runs SET status = 'interrupted', status_reason = ?1 WHERE status = 'running'");
    runs.bind(1, std::string_view(kRunDiedReason)).run("marking interrupted durability runs");
    tx.commit();
  }
  if (!create) journal_wal();
  db->script("PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON;", "configuring the workspace");
  if (options.max_workspace_bytes > 0) {
    Stmt ps(*db, "PRAGMA page_size");
    const std::int64_t page = ps.step("reading the page size") ? ps.int64(0) : 4096;
    const std::uint64_t pages = std::max<std::uint64_t>(1, options.max_workspace_bytes / asUint(page));
    // A PRAGMA argument cannot be bound; this is an integer the store computed, not caller text.
    db->script("PRAGMA max_page_count = " + std::to_string(pages), "limiting the workspace size");
  }
  return std::make_unique<SqliteBackend>(std::move(db));
}

}  // namespace rrf::store_detail
