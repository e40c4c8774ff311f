// The PostgreSQL lab store as a StoreBackend (store_backend.hpp): the database several rig PCs sync
// their finished trials into and analysts read. Its schema and roles: lab_schema.cpp. What a user may
// do is the database's rule (row-level security); this backend turns a refusal into PermissionDenied
// naming the trial (and the tag, the owner).
//
// Shared by many: opening it marks nothing (another rig's trial still 'recording' may be recording).
#include <algorithm>
#include <functional>
#include <limits>
#include <map>
#include <set>

#include "trial/store/lab_schema.hpp"
#include "trial/store/pg_conn.hpp"
#include "trial/store/store_backend.hpp"
#include "trial/store/store_rows.hpp"

namespace rrf::store_detail {
namespace {

using Kind = TrialStoreError::Kind;

// The trials columns every insert writes, in this order ($1 .. $21).
constexpr const char* kTrialColumns =
    "trial_uid, started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
    "twin_params_json, drive_identity, software_version, \"operator\", footwear_id, notes, config_json, outcome, "
    "outcome_trip_cause, outcome_reason, rig_id, rig_name";
constexpr const char* kTrialValues =
    "$1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15, $16, $17, $18, $19, $20, $21";

PgParams trialParams(const TrialMeta& m, TrialStatus status, std::string_view ended_utc, const TrialEnd& end) {
  PgParams p;
  p.text(m.trial_uid)
      .text(m.started_utc)
      .textOrNull(ended_utc)
      .text(trialStatusName(status))
      .text(m.controller)
      .text(m.mode)
      .float8(m.rate_hz)
      .text(m.profile_name)
      .text(m.profile_hash)
      .text(m.twin_params_json)
      .text(m.drive_identity)
      .text(m.software_version)
      .text(m.operator_name)
      .text(m.footwear_id)
      .text(m.notes)
      .text(m.config_json)
      .textOrNull(trialOutcomeName(end.outcome))
      .int8(static_cast<std::int64_t>(end.trip_cause))
      .text(end.reason)
      .textOrNull(m.rig_id)
      .textOrNull(m.rig_name);
  return p;
}

const std::string kInsertBatchSql =
    "INSERT INTO sample_batches (trial_id, seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data, "
    "data_crc32c) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)";
const std::string kInsertEventSql =
    "INSERT INTO events (trial_id, cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint, "
    "trip_value_si, trip_limit_si) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13)";
const std::string kInsertTagSql =
    "INSERT INTO trial_tags (trial_id, tag) VALUES ($1, $2) ON CONFLICT (trial_id, tag) DO NOTHING";

// Batches are read a few at a time (a long trial is hundreds of MB).
constexpr int kBatchPage = 16;

class PgBackend final : public StoreBackend {
 public:
  PgBackend(const std::string& location, const TrialStoreOptions& options) : conn_(std::make_unique<PgConn>(location)) {
    conn_->exec("SET search_path = public", "opening the lab store");
    // A commit the server has acknowledged must survive a server crash: the sync marks a trial synced in
    // the rig's workspace once its copy is committed and hashed, and never pushes it again. A server
    // configured with synchronous_commit = off acknowledges commits it may lose in a crash (found by
    // the test that stops the server mid-sync), so this session asks for it on.
    conn_->exec("SET synchronous_commit = on", "opening the lab store");
    const auto ms = std::max<std::int64_t>(1, static_cast<std::int64_t>(options.busy_timeout.count()));
    const std::string timeout = std::to_string(ms) + "ms";
    conn_->query("SELECT set_config('lock_timeout', $1, false)", PgParams{}.text(timeout), "opening the lab store");
    store_uid_ = requireLabStore(*conn_).store_uid;
  }

  std::string describe() const override { return conn_->describe(); }
  [[noreturn]] void fail(Kind kind, std::string_view what) const override { conn_->fail(kind, what); }

  // --- recording ---

  TrialId insertTrial(const TrialMeta& meta) override {
    const std::string what = "beginning a trial";
    PgTransaction tx(*conn_, what);
    const PgResult r = conn_->query(
        std::string("INSERT INTO trials (") + kTrialColumns + ") VALUES (" + kTrialValues + ") RETURNING id",
        trialParams(meta, TrialStatus::Recording, {}, TrialEnd{}), what);
    const TrialId id{r.int8(0, 0)};
    insertTags(id, meta.tags);
    tx.commit();
    return id;
  }

  void insertBatch(TrialId id, const BatchRecord& b) override {
    const std::string what = "writing samples of " + trialName(id);
    denied(what, [&] { writeBatch(id, b, what); });
  }

  void insertEvents(TrialId id, std::span<const EngineEvent> events) override {
    const std::string what = "writing events of " + trialName(id);
    denied(what, [&] {
      PgTransaction tx(*conn_, what);
      writeEvents(id, events, what);
      tx.commit();
    });
  }

  void setEnd(TrialId id, TrialStatus status, std::string_view ended_utc, const TrialEnd& end,
              bool only_if_recording) override {
    const std::string what = "ending " + trialName(id);
    PgParams p;
    p.text(trialStatusName(status))
        .textOrNull(ended_utc)
        .textOrNull(trialOutcomeName(end.outcome))
        .int8(static_cast<std::int64_t>(end.trip_cause))
        .text(end.reason)
        .int8(id.value);
    const std::string sql = std::string(
                                "UPDATE trials SET status = $1, ended_utc = $2, outcome = $3, outcome_trip_cause = $4, "
                                "outcome_reason = $5 WHERE id = $6") +
                            (only_if_recording ? " AND status = 'recording'" : "");
    std::int64_t n = 0;
    denied(what, [&] { n = conn_->query(sql, p, what).affected(); });
    if (n == 0 && !only_if_recording) {
      const std::string owner = ownerOf(id);  // NotFound for an unknown id
      fail(Kind::PermissionDenied,
           what + ": " + trialName(id) + " was pushed by " + owner + ": only " + owner + " (or an admin) may end it");
    }
  }

  // --- editing ---

  void deleteTrial(TrialId id) override {
    const std::string what = "deleting " + trialName(id);
    PgTransaction tx(*conn_, what);
    {
      const PgResult r =
          conn_->query("SELECT status, recorded_by FROM trials WHERE id = $1", PgParams{}.int8(id.value), what);
      if (r.rows() == 0) fail(Kind::NotFound, trialName(id) + " does not exist");
      if (r.text(0, 0) == "recording")
        fail(Kind::InvalidArgument,
             "cannot delete " + trialName(id) + ": it is marked 'recording' (pushed by " + r.text(0, 1) + ")");
    }
    std::int64_t n = 0;
    try {
      // Explicitly, not only through ON DELETE CASCADE, as the workspace does.
      for (const char* sql : {"DELETE FROM sample_batches WHERE trial_id = $1",
                              "DELETE FROM events WHERE trial_id = $1", "DELETE FROM trial_tags WHERE trial_id = $1"})
        conn_->query(sql, PgParams{}.int8(id.value), what);
      n = conn_->query("DELETE FROM trials WHERE id = $1", PgParams{}.int8(id.value), what).affected();
    } catch (const TrialStoreError& e) {
      if (e.kind() != Kind::PermissionDenied) throw;
      rethrowDenied(e, what + ": only an admin may delete trials");
    }
    if (n == 0) fail(Kind::PermissionDenied, what + ": only an admin may delete trials");
    tx.commit();
  }

  void setNotes(TrialId id, std::string_view notes) override {
    const std::string what = "setting the notes of " + trialName(id);
    std::int64_t n = 0;
    try {
      n = conn_->query("UPDATE trials SET notes = $1 WHERE id = $2", PgParams{}.text(notes).int8(id.value), what)
              .affected();
    } catch (const TrialStoreError& e) {
      if (e.kind() != Kind::PermissionDenied) throw;
      const std::string owner = ownerOf(id);
      rethrowDenied(
          e, trialName(id) + " was pushed by " + owner + ": only " + owner + " (or an admin) may edit its notes");
    }
    if (n == 0) {
      const std::string owner = ownerOf(id);  // NotFound for an unknown id
      fail(Kind::PermissionDenied,
           trialName(id) + " was pushed by " + owner + ": only " + owner + " (or an admin) may edit its notes");
    }
  }

  // A diff: only the removed tags are deleted and only the added ones inserted, so that an analyst
  // toggling 'golden' touches that row alone (and the roles' rules apply to exactly what changes). The
  // diff is taken inside the transaction, so `untouched` keeps what it has at that moment.
  void setTags(TrialId id, const std::vector<std::string>& tags, std::string_view untouched) override {
    const std::string what = "setting the tags of " + trialName(id);
    PgTransaction tx(*conn_, what);
    requireTrial(id, what);
    std::set<std::string> have;
    {
      const PgResult r =
          conn_->query("SELECT tag FROM trial_tags WHERE trial_id = $1", PgParams{}.int8(id.value), what);
      for (int i = 0; i < r.rows(); ++i) have.insert(r.text(i, 0));
    }
    const std::set<std::string> want(tags.begin(), tags.end());
    for (const std::string& t : have) {
      if (want.count(t) != 0 || (!untouched.empty() && t == untouched)) continue;
      const std::string step = "removing the tag '" + t + "' from " + trialName(id);
      std::int64_t n = 0;
      denied(step, [&] {
        n = conn_
                ->query("DELETE FROM trial_tags WHERE trial_id = $1 AND tag = $2", PgParams{}.int8(id.value).text(t),
                        step)
                .affected();
      });
      if (n == 0) {
        // Row-level security hides a row it does not let this role delete: the delete touches nothing.
        const PgResult still = conn_->query("SELECT 1 FROM trial_tags WHERE trial_id = $1 AND tag = $2",
                                            PgParams{}.int8(id.value).text(t), step);
        if (still.rows() != 0)
          fail(Kind::PermissionDenied,
               step + ": the lab store's roles do not let " + conn_->user() + " remove it" + ownerNote(id));
      }
    }
    for (const std::string& t : want) {
      if (have.count(t) != 0 || (!untouched.empty() && t == untouched)) continue;
      const std::string step = "adding the tag '" + t + "' to " + trialName(id);
      try {
        conn_->query(kInsertTagSql, PgParams{}.int8(id.value).text(t), step);
      } catch (const TrialStoreError& e) {
        if (e.kind() != Kind::PermissionDenied) throw;
        rethrowDenied(e, "the lab store's roles do not let " + conn_->user() + " add it" + ownerNote(id));
      }
    }
    tx.commit();
  }

  // --- reading ---

  std::vector<TrialSummary> listTrials() const override {
    std::map<std::int64_t, std::vector<std::string>> tags;
    {
      const PgResult r = conn_->query("SELECT trial_id, tag FROM trial_tags ORDER BY trial_id, tag", "listing tags");
      for (int i = 0; i < r.rows(); ++i) tags[r.int8(i, 0)].push_back(r.text(i, 1));
    }
    const PgResult r = conn_->query(
        "SELECT t.id, t.started_utc, t.ended_utc, t.status, t.controller, t.mode, t.rate_hz, t.profile_name, "
        "t.\"operator\", t.footwear_id, "
        "(SELECT COALESCE(SUM(b.sample_count), 0)::int8 FROM sample_batches b WHERE b.trial_id = t.id), "
        "(SELECT b.last_t_s FROM sample_batches b WHERE b.trial_id = t.id ORDER BY b.seq DESC LIMIT 1), "
        "(SELECT COUNT(*) FROM events e WHERE e.trial_id = t.id), "
        "t.outcome, t.outcome_trip_cause, t.outcome_reason, t.trial_uid, t.rig_id, t.rig_name, t.recorded_by "
        "FROM trials t ORDER BY t.id",
        "listing trials");
    std::vector<TrialSummary> out;
    out.reserve(static_cast<std::size_t>(r.rows()));
    for (int i = 0; i < r.rows(); ++i) {
      TrialSummary s;
      s.id = TrialId{r.int8(i, 0)};
      s.started_utc = r.text(i, 1);
      s.ended_utc = r.text(i, 2);
      s.status = parseStatus(*this, r.text(i, 3));
      s.controller = r.text(i, 4);
      s.mode = r.text(i, 5);
      s.rate_hz = r.float8(i, 6);
      s.profile_name = r.text(i, 7);
      s.operator_name = r.text(i, 8);
      s.footwear_id = r.text(i, 9);
      s.sample_count = asUint(r.int8(i, 10));
      s.last_t_s = r.float8(i, 11);
      s.event_count = asUint(r.int8(i, 12));
      s.end = readEnd(r, i, 13);
      s.trial_uid = r.text(i, 16);
      s.rig_id = r.text(i, 17);
      s.rig_name = r.text(i, 18);
      s.recorded_by = r.text(i, 19);
      if (const auto it = tags.find(s.id.value); it != tags.end()) s.tags = std::move(it->second);
      out.push_back(std::move(s));
    }
    return out;
  }

  TrialMeta meta(TrialId id) const override {
    const std::string what = "reading " + trialName(id);
    const PgResult r = conn_->query(
        "SELECT started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
        "twin_params_json, drive_identity, software_version, \"operator\", footwear_id, notes, config_json, outcome, "
        "outcome_trip_cause, outcome_reason, trial_uid, rig_id, rig_name, recorded_by FROM trials WHERE id = $1",
        PgParams{}.int8(id.value), what);
    if (r.rows() == 0) fail(Kind::NotFound, trialName(id) + " does not exist");
    TrialMeta m;
    m.started_utc = r.text(0, 0);
    m.ended_utc = r.text(0, 1);
    m.status = parseStatus(*this, r.text(0, 2));
    m.controller = r.text(0, 3);
    m.mode = r.text(0, 4);
    m.rate_hz = r.float8(0, 5);
    m.profile_name = r.text(0, 6);
    m.profile_hash = r.text(0, 7);
    m.twin_params_json = r.text(0, 8);
    m.drive_identity = r.text(0, 9);
    m.software_version = r.text(0, 10);
    m.operator_name = r.text(0, 11);
    m.footwear_id = r.text(0, 12);
    m.notes = r.text(0, 13);
    m.config_json = r.text(0, 14);
    m.end = readEnd(r, 0, 15);
    m.trial_uid = r.text(0, 18);
    m.rig_id = r.text(0, 19);
    m.rig_name = r.text(0, 20);
    m.recorded_by = r.text(0, 21);
    const PgResult t = conn_->query("SELECT tag FROM trial_tags WHERE trial_id = $1 ORDER BY tag",
                                    PgParams{}.int8(id.value), "reading the tags of " + trialName(id));
    for (int i = 0; i < t.rows(); ++i) m.tags.push_back(t.text(i, 0));
    return m;
  }

  std::uint64_t sampleCount(TrialId id) const override {
    const PgResult r =
        conn_->query("SELECT COALESCE(SUM(sample_count), 0)::int8 FROM sample_batches WHERE trial_id = $1",
                     PgParams{}.int8(id.value), "counting the samples of " + trialName(id));
    return r.rows() == 1 ? asUint(std::max<std::int64_t>(0, r.int8(0, 0))) : 0;
  }

  void forEachBatch(TrialId id, const std::function<void(const BatchRecord&)>& visit) const override {
    const std::string what = "reading the samples of " + trialName(id);
    requireTrial(id, what);
    std::int64_t next = std::numeric_limits<std::int64_t>::min();
    for (;;) {
      const PgResult r = conn_->query(
          "SELECT seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data_crc32c, data FROM "
          "sample_batches WHERE trial_id = $1 AND seq >= $2 ORDER BY seq LIMIT " +
              std::to_string(kBatchPage),
          PgParams{}.int8(id.value).int8(next), what);
      for (int i = 0; i < r.rows(); ++i) {
        BatchRecord b;
        b.seq = r.int8(i, 0);
        b.first_cycle = asUint(r.int8(i, 1));
        b.last_cycle = asUint(r.int8(i, 2));
        b.first_t_s = r.float8(i, 3);
        b.last_t_s = r.float8(i, 4);
        b.sample_count = r.int8(i, 5);
        b.crc32c = r.int8(i, 6);
        b.data = r.bytea(i, 7);
        visit(b);
        next = b.seq;
      }
      if (r.rows() < kBatchPage || next == std::numeric_limits<std::int64_t>::max()) break;
      ++next;
    }
  }

  std::vector<EngineEvent> loadEvents(TrialId id) const override {
    const std::string what = "reading the events of " + trialName(id);
    requireTrial(id, what);
    const PgResult r = conn_->query(
        "SELECT cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint, trip_value_si, "
        "trip_limit_si FROM events WHERE trial_id = $1 ORDER BY id",
        PgParams{}.int8(id.value), what);
    std::vector<EngineEvent> out;
    out.reserve(static_cast<std::size_t>(r.rows()));
    for (int i = 0; i < r.rows(); ++i) {
      const auto int8 = [&](int col) { return r.int8(i, col); };
      const auto float8 = [&](int col) { return r.float8(i, col); };
      out.push_back(eventFromRow(*this, int8, float8, what));
    }
    return out;
  }

  // --- checking ---

  std::vector<std::string> integrityFindings() const override { return {}; }

  std::vector<std::string> orphanFindings() const override {
    const PgResult r = conn_->query(
        "SELECT trial_id, COUNT(*) FROM sample_batches WHERE trial_id NOT IN (SELECT id FROM trials) GROUP BY trial_id "
        "ORDER BY trial_id",
        "looking for sample batches without their trial");
    std::vector<std::string> out;
    for (int i = 0; i < r.rows(); ++i) {
      const std::int64_t n = r.int8(i, 1);
      out.push_back(std::to_string(n) + (n == 1 ? " sample batch" : " sample batches") + " of " +
                    trialName(TrialId{r.int8(i, 0)}) + ", which does not exist");
    }
    return out;
  }

  // --- sync ---

  std::string storeUid() const override { return store_uid_; }

  std::optional<TrialId> findTrial(std::string_view trial_uid) const override {
    const PgResult r = conn_->query("SELECT id FROM trials WHERE trial_uid = $1", PgParams{}.text(trial_uid),
                                    "looking up the trial " + std::string(trial_uid));
    if (r.rows() == 0) return std::nullopt;
    return TrialId{r.int8(0, 0)};
  }

  TrialId importTrial(const TrialCopy& copy, std::string_view content_sha256) override {
    const TrialMeta& m = copy.meta;
    const std::string what = "importing the trial " + m.trial_uid;
    if (m.trial_uid.empty()) fail(Kind::InvalidArgument, what + ": the trial has no uid");
    if (m.status == TrialStatus::Recording) fail(Kind::InvalidArgument, what + ": it is still recording");
    if (copy.batches.size() != copy.batch_data.size())
      fail(Kind::InvalidArgument, what + ": " + std::to_string(copy.batches.size()) + " batches but " +
                                      std::to_string(copy.batch_data.size()) + " buffers");
    PgTransaction tx(*conn_, what);
    PgParams p = trialParams(m, m.status, m.ended_utc, m.end);
    p.text(content_sha256);
    // imported_utc: the server's clock, as the store's other timestamps are the recording PC's.
    const PgResult r =
        conn_->query(std::string("INSERT INTO trials (") + kTrialColumns + ", content_sha256, imported_utc) VALUES (" +
                         kTrialValues +
                         ", $22, to_char(now() AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')) "
                         "ON CONFLICT (trial_uid) DO NOTHING RETURNING id",
                     p, what);
    if (r.rows() == 0) {  // pushed before (by this or another process): nothing is written
      const std::optional<TrialId> existing = findTrial(m.trial_uid);
      if (!existing) fail(Kind::Busy, what + ": its uid is taken but the trial cannot be read; try again");
      tx.commit();
      return *existing;
    }
    const TrialId id{r.int8(0, 0)};
    denied(what, [&] {
      insertTags(id, m.tags);
      for (std::size_t i = 0; i < copy.batches.size(); ++i) {
        BatchRecord b = copy.batches[i];
        b.data = copy.batch_data[i];
        writeBatch(id, b, what);
      }
      writeEvents(id, copy.events, what);
    });
    tx.commit();
    return id;
  }

  std::string importedContentHash(TrialId id) const override {
    const PgResult r = conn_->query("SELECT content_sha256 FROM trials WHERE id = $1", PgParams{}.int8(id.value),
                                    "reading the content hash of " + trialName(id));
    if (r.rows() == 0) fail(Kind::NotFound, trialName(id) + " does not exist");
    return r.text(0, 0);
  }

  void recordSync(TrialId id, const SyncMark&) override {
    fail(Kind::InvalidArgument, "recording a sync of " + trialName(id) + ": a lab store keeps no sync marks");
  }
  std::vector<SyncMark> syncMarks(TrialId) const override { return {}; }

 private:
  // The outcome, outcome_trip_cause and outcome_reason columns from col on.
  TrialEnd readEnd(const PgResult& r, int row, int col) const {
    return trialEnd(*this, r.text(row, col), r.int8(row, col + 1), r.text(row, col + 2));
  }

  void requireTrial(TrialId id, const std::string& what) const {
    const PgResult r = conn_->query("SELECT 1 FROM trials WHERE id = $1", PgParams{}.int8(id.value), what);
    if (r.rows() == 0) fail(Kind::NotFound, trialName(id) + " does not exist");
  }

  // Who pushed the trial (NotFound for an unknown id).
  std::string ownerOf(TrialId id) const {
    const PgResult r = conn_->query("SELECT recorded_by FROM trials WHERE id = $1", PgParams{}.int8(id.value),
                                    "looking up " + trialName(id));
    if (r.rows() == 0) fail(Kind::NotFound, trialName(id) + " does not exist");
    return r.text(0, 0);
  }

  // " (trial N was pushed by X)", or "" when it cannot be read.
  std::string ownerNote(TrialId id) const {
    try {
      return " (" + trialName(id) + " was pushed by " + ownerOf(id) + ")";
    } catch (const TrialStoreError&) {
      return {};
    }
  }

  // A refusal of the server's (SQLSTATE 42501) rethrown with what it means for this store.
  [[noreturn]] void rethrowDenied(const TrialStoreError& e, const std::string& why) const {
    TrialStoreError out(Kind::PermissionDenied, std::string(e.what()) + ": " + why);
    out.withSqlstate(e.sqlstate());
    throw out;
  }

  // Runs f; a PermissionDenied from it is rethrown saying that the roles refused `what`.
  template <class F>
  void denied(const std::string& what, F&& f) const {
    try {
      f();
    } catch (const TrialStoreError& e) {
      if (e.kind() != Kind::PermissionDenied) throw;
      rethrowDenied(e, "the lab store's roles do not let " + conn_->user() + " do that (" + what + ")");
    }
  }

  void insertTags(TrialId id, const std::vector<std::string>& tags) {
    for (const std::string& t : tags) {
      const std::string step = "adding the tag '" + t + "' to " + trialName(id);
      try {
        conn_->query(kInsertTagSql, PgParams{}.int8(id.value).text(t), step);
      } catch (const TrialStoreError& e) {
        if (e.kind() != Kind::PermissionDenied) throw;
        rethrowDenied(e, "the lab store's roles do not let " + conn_->user() + " add it");
      }
    }
  }

  void writeBatch(TrialId id, const BatchRecord& b, const std::string& what) {
    PgParams p;
    p.int8(id.value)
        .int8(b.seq)
        .int8(asInt(b.first_cycle))
        .int8(asInt(b.last_cycle))
        .float8OrNull(b.first_t_s)
        .float8OrNull(b.last_t_s)
        .int8(b.sample_count)
        .bytea(b.data)
        .int8(b.crc32c);
    conn_->query(kInsertBatchSql, p, what);
  }

  void writeEvents(TrialId id, std::span<const EngineEvent> events, const std::string& what) {
    for (const EngineEvent& e : events) {
      PgParams p;
      p.int8(id.value)
          .int8(asInt(e.cycle))
          .float8(e.t_s)
          .int8(static_cast<std::int64_t>(e.kind))
          .int8(static_cast<std::int64_t>(e.joint))
          .int8(static_cast<std::int64_t>(e.a))
          .float8(e.value)
          .int8(static_cast<std::int64_t>(e.trip.cause))
          .int8(asInt(e.trip.cycle))
          .float8(e.trip.t_s)
          .int8(static_cast<std::int64_t>(e.trip.joint))
          .float8(e.trip.value)
          .float8(e.trip.limit);
      conn_->query(kInsertEventSql, p, what);
    }
  }

  std::unique_ptr<PgConn> conn_;
  std::string store_uid_;
};

}  // namespace

std::unique_ptr<StoreBackend> openPgBackend(const std::string& location, const TrialStoreOptions& options) {
  return std::make_unique<PgBackend>(location, options);
}

}  // namespace rrf::store_detail
