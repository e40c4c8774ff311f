#include "trial/store/trial_store.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <mutex>
#include <set>
#include <system_error>

#include "common/version.hpp"
#include "trial/store/crc32c.hpp"
#include "trial/store/sample_batch_codec.hpp"
#include "trial/store/sqlite_db.hpp"
#include "trial/store/workspace_schema.hpp"

namespace rrf {

using store_detail::Db;
using store_detail::Stmt;
using store_detail::Transaction;
using Kind = TrialStoreError::Kind;
using SteadyClock = std::chrono::steady_clock;

std::string_view trialStatusName(TrialStatus s) noexcept {
  switch (s) {
    case TrialStatus::Recording:
      return "recording";
    case TrialStatus::Complete:
      return "complete";
    case TrialStatus::Incomplete:
      return "incomplete";
  }
  return "incomplete";
}

namespace {

std::string trialName(TrialId id) { return "trial " + std::to_string(id.value); }

TrialStatus parseStatus(const Db& db, const std::string& s) {
  if (s == "recording") return TrialStatus::Recording;
  if (s == "complete") return TrialStatus::Complete;
  if (s == "incomplete") return TrialStatus::Incomplete;
  db.fail(Kind::Corrupt, "unknown trial status '" + s + "'");
}

TrialEnd readEnd(const Db& db, const Stmt& st, int col) {
  TrialEnd e;
  const std::string code = st.text(col);
  const auto o = parseTrialOutcome(code);
  if (!o) db.fail(Kind::Corrupt, "unknown trial outcome '" + code + "'");
  e.outcome = *o;
  e.trip_cause = static_cast<TripCause>(st.int64(col + 1) & 0xff);
  e.reason = st.text(col + 2);
  return e;
}

// A trip cause this build can name (tripName knows it): new causes are accepted as soon as the engine
// names them, a code no build wrote is corruption.
bool knownTripCause(std::int64_t v) noexcept {
  return v >= 0 && v <= 0xff && std::string_view(tripName(static_cast<TripCause>(v))) != "?";
}

constexpr const char* kDiedReason = "no end was recorded: the process ended during the trial";
constexpr const char* kRunDiedReason =
    "the process running it ended without closing it (a crash or a power cut); resume it from its last complete cycle";

// Sorted, without duplicates (the order tags read back in).
std::vector<std::string> normalisedTags(const std::vector<std::string>& tags) {
  std::vector<std::string> t = tags;
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

// Statements used on every batch and event, prepared once.
constexpr const char* kInsertBatchSql =
    "INSERT INTO sample_batches (trial_id, seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data, "
    "data_crc32c) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)";
// What every reader of batches selects, in this column order (readBatchRow).
constexpr const char* kSelectBatchesSql =
    "SELECT seq, first_cycle, last_cycle, first_t_s, last_t_s, sample_count, data_crc32c, data FROM sample_batches "
    "WHERE trial_id = ?1 ORDER BY seq";
constexpr const char* kInsertEventSql =
    "INSERT INTO events (trial_id, cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint, "
    "trip_value_si, trip_limit_si) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)";

std::int64_t asInt(std::uint64_t v) noexcept { return static_cast<std::int64_t>(v); }  // bit pattern kept
std::uint64_t asUint(std::int64_t v) noexcept { return static_cast<std::uint64_t>(v); }

std::string hex32(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%08llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string seconds(double t) {
  if (!std::isfinite(t)) return "?";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", t);
  return buf;
}

// A time column and a sample's time agree: equal, or both unknown (a NaN is stored as NULL).
bool sameTime(double column, double sample) noexcept {
  return column == sample || (std::isnan(column) && std::isnan(sample));
}

// One row of kSelectBatchesSql.
struct BatchRow {
  std::int64_t seq = 0;
  std::uint64_t first_cycle = 0, last_cycle = 0;
  double first_t_s = 0.0, last_t_s = 0.0;
  std::int64_t sample_count = 0;
  std::int64_t stored_crc = 0;
  std::span<const std::uint8_t> data;  // valid until the statement steps again
};

BatchRow readBatchRow(const Stmt& st) {
  return BatchRow{st.int64(0), asUint(st.int64(1)), asUint(st.int64(2)), st.real(3),
                  st.real(4),  st.int64(5),         st.int64(6),         st.blob(7)};
}

DamagedBatch damagedBatch(TrialId id, const BatchRow& row, std::string problem) {
  return DamagedBatch{id,
                      row.seq,
                      row.first_t_s,
                      row.last_t_s,
                      asUint(std::max<std::int64_t>(0, row.sample_count)),
                      std::move(problem)};
}

// Appends the batch's samples to out when it reads back as written: its checksum first (it covers
// every byte, so a flipped bit in a double is caught, which the decoder's checks of the codes cannot
// see), then the format, then the row's sample count and range against the samples. Returns what is
// wrong otherwise (out is then left as it was).
std::optional<std::string> checkBatch(const BatchRow& row, std::vector<EngineSample>& out) {
  const std::uint32_t computed = crc32c(row.data);
  if (row.stored_crc != static_cast<std::int64_t>(computed))
    return "checksum mismatch (stored " + hex32(asUint(row.stored_crc)) + ", computed " + hex32(computed) + ")";
  const std::size_t before = out.size();
  if (auto err = decodeSampleBatch(row.data, out)) return err;
  const std::size_t n = out.size() - before;
  const auto wrong = [&](std::string why) {
    out.resize(before);
    return std::optional<std::string>(std::move(why));
  };
  if (row.sample_count < 0 || n != asUint(row.sample_count))
    return wrong("it holds " + std::to_string(n) + " samples, its row says " + std::to_string(row.sample_count));
  if (n > 0) {
    const EngineSample& a = out[before];
    const EngineSample& b = out.back();
    if (a.cycle != row.first_cycle || b.cycle != row.last_cycle || !sameTime(row.first_t_s, a.t_s) ||
        !sameTime(row.last_t_s, b.t_s))
      return wrong("its samples span cycles " + std::to_string(a.cycle) + "-" + std::to_string(b.cycle) +
                   " (t = " + seconds(a.t_s) + "-" + seconds(b.t_s) + " s), its row says cycles " +
                   std::to_string(row.first_cycle) + "-" + std::to_string(row.last_cycle));
  }
  return std::nullopt;
}

// "3", "3 and 5", "3, 5 and 8".
std::string joinIds(const std::set<std::int64_t>& ids) {
  std::string s;
  std::size_t i = 0;
  for (const std::int64_t id : ids) {
    s += (i == 0 ? "" : i + 1 == ids.size() ? " and " : ", ") + std::to_string(id);
    ++i;
  }
  return s;
}

std::string counted(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

}  // namespace

std::string DamagedBatch::describe() const {
  return trialName(trial) + ", sample batch " + std::to_string(seq) + " (t = " + seconds(first_t_s) + "-" +
         seconds(last_t_s) + " s): " + problem + ": the batch is damaged";
}

std::string WorkspaceCheck::summary() const {
  std::string s = counted(trials, "trial", "trials") + ", " + counted(batches, "batch", "batches") + ": ";
  if (intact()) return s + "all intact";
  std::vector<std::string> parts;
  if (!damaged.empty()) {
    std::set<std::int64_t> ids;
    for (const DamagedBatch& d : damaged) ids.insert(d.trial.value);
    parts.push_back(counted(damaged.size(), "damaged batch", "damaged batches") + " in " +
                    (ids.size() == 1 ? "trial " : "trials ") + joinIds(ids));
  }
  if (!problems.empty()) parts.push_back(counted(problems.size(), "other problem", "other problems"));
  if (!integrity.empty()) parts.push_back("integrity_check: " + counted(integrity.size(), "finding", "findings"));
  for (std::size_t i = 0; i < parts.size(); ++i) s += (i == 0 ? "" : "; ") + parts[i];
  return s;
}

struct TrialStore::Impl {
  struct Recording {
    std::vector<EngineSample> buffer;  // appended, not yet written
    std::size_t max_batch = 1000;
    std::int64_t next_seq = 0;
    SteadyClock::time_point first_buffered_at{};
  };

  std::filesystem::path file;
  TrialStoreOptions options;
  std::unique_ptr<Db> db;  // destroyed after the statements below
  std::unique_ptr<Stmt> insert_batch;
  std::unique_ptr<Stmt> insert_event;
  std::map<std::int64_t, Recording> recordings;
  std::vector<std::uint8_t> scratch;
  mutable std::mutex mutex;

  ~Impl() {
    if (!db) return;
    for (auto& [id, rec] : recordings) {
      try {
        pump(TrialId{id}, rec, true);
      } catch (...) {  // what was committed stays; the rest is lost, as after a crash
      }
      try {
        const std::string now = store_detail::utcNow();
        Stmt st(*db,
                "UPDATE trials SET status = 'incomplete', ended_utc = ?1, outcome = 'incomplete', outcome_reason = "
                "'the workspace was closed while the trial recorded' WHERE id = ?2 AND status = 'recording'");
        st.bind(1, now).bind(2, id).run("closing an unfinished trial");
      } catch (...) {  // the next open marks it
      }
    }
    insert_event.reset();
    insert_batch.reset();
  }

  // A trial's committed samples into out. A damaged batch is added to damaged and skipped, or with
  // damaged null thrown (Corrupt, naming the workspace, trial, batch and time range).
  void readSamples(TrialId id, std::vector<EngineSample>& out, std::vector<DamagedBatch>* damaged) const {
    const std::string what = "reading the samples of " + trialName(id);
    requireTrial(id);
    {
      Stmt count(*db, "SELECT COALESCE(SUM(sample_count), 0) FROM sample_batches WHERE trial_id = ?1");
      count.bind(1, id.value);
      if (count.step(what)) out.reserve(static_cast<std::size_t>(std::max<std::int64_t>(0, count.int64(0))));
    }
    Stmt st(*db, kSelectBatchesSql);
    st.bind(1, id.value);
    while (st.step(what)) {
      const BatchRow row = readBatchRow(st);
      if (auto problem = checkBatch(row, out)) {
        DamagedBatch d = damagedBatch(id, row, std::move(*problem));
        if (damaged == nullptr) db->fail(Kind::Corrupt, d.describe());
        damaged->push_back(std::move(d));
      }
    }
  }

  Recording& recording(TrialId id) {
    const auto it = recordings.find(id.value);
    if (it == recordings.end())
      db->fail(Kind::InvalidArgument,
               trialName(id) + " is not recording in this store (finished, incomplete or unknown)");
    return it->second;
  }

  void requireTrial(TrialId id) const {
    Stmt st(*db, "SELECT 1 FROM trials WHERE id = ?1");
    st.bind(1, id.value);
    if (!st.step("looking up " + trialName(id))) db->fail(Kind::NotFound, trialName(id) + " does not exist");
  }

  void writeBatch(TrialId id, Recording& rec, const EngineSample* s, std::size_t n) {
    try {
      writeBatchOnce(id, rec, s, n);
    } catch (const TrialStoreError& e) {
      if (e.kind() != Kind::DiskFull && e.kind() != Kind::Io) throw;
      throw TrialStoreError(e.kind(),
                            std::string(e.what()) + "; the batch's " + std::to_string(n) +
                                " samples stay buffered, the batches written before are kept",
                            e.sqliteCode());
    }
  }

  void writeBatchOnce(TrialId id, Recording& rec, const EngineSample* s, std::size_t n) {
    const std::string what = "writing samples of " + trialName(id);
    encodeSampleBatch({s, n}, scratch);
    Transaction tx(*db, what);
    insert_batch->bind(1, id.value)
        .bind(2, rec.next_seq)
        .bind(3, asInt(s[0].cycle))
        .bind(4, asInt(s[n - 1].cycle))
        .bind(5, s[0].t_s)
        .bind(6, s[n - 1].t_s)
        .bind(7, static_cast<std::int64_t>(n))
        .bindBlob(8, scratch)
        .bind(9, static_cast<std::int64_t>(crc32c(scratch)));
    insert_batch->run(what);
    tx.commit();
    ++rec.next_seq;
  }

  // Writes every batch that is due: full ones (max_batch samples, or max_batch_span_s of trial time),
  // and with all also the last, partial one. What is written leaves the buffer, even on a failure.
  void pump(TrialId id, Recording& rec, bool all) {
    auto& b = rec.buffer;
    std::size_t head = 0;
    const auto drop_written = [&] {
      if (head == 0) return;
      b.erase(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(head));
      rec.first_buffered_at = SteadyClock::now();  // the rest was appended in this call at the latest
    };
    try {
      while (head < b.size()) {
        std::size_t k = std::min(b.size() - head, rec.max_batch);
        bool full = k == rec.max_batch;
        for (std::size_t j = head + 1; j < head + k; ++j) {
          if (b[j].t_s - b[head].t_s >= options.max_batch_span_s) {
            k = j - head;
            full = true;
            break;
          }
        }
        if (!full && !all) break;
        writeBatch(id, rec, b.data() + head, k);
        head += k;
      }
    } catch (...) {
      drop_written();
      throw;
    }
    drop_written();
  }
};

TrialStore::TrialStore(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
TrialStore::TrialStore(TrialStore&&) noexcept = default;
TrialStore& TrialStore::operator=(TrialStore&&) noexcept = default;
TrialStore::~TrialStore() = default;

const std::filesystem::path& TrialStore::file() const noexcept { return impl_->file; }

TrialStore TrialStore::open(const std::filesystem::path& file, const TrialStoreOptions& options) {
  const std::string name = file.string();
  const auto cannot = [&](const std::string& why) {
    throw TrialStoreError(Kind::CannotOpen, "trial store " + name + ": cannot open: " + why);
  };
  if (!(options.max_batch_span_s > 0.0) || !std::isfinite(options.max_batch_span_s))
    throw TrialStoreError(Kind::InvalidArgument, "trial store " + name + ": max_batch_span_s must be > 0");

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
      store_detail::checkHeader(probe, store_detail::readHeader(probe));
    }
  }

  auto impl = std::make_unique<Impl>();
  impl->file = file;
  impl->options = options;
  impl->db = std::make_unique<Db>(file, SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0));
  const Db& db = *impl->db;
  sqlite3_busy_timeout(db.get(), static_cast<int>(std::clamp<std::int64_t>(options.busy_timeout.count(), 0, 1 << 30)));

  const auto journal_wal = [&] {
    Stmt wal(db, "PRAGMA journal_mode = WAL");
    const std::string mode = wal.step("switching to WAL") ? wal.text(0) : std::string();
    if (mode != "wal") db.fail(Kind::Io, "cannot use the WAL journal (journal mode is '" + mode + "')");
  };
  if (create) {
    // 16 KiB pages: a one-second batch (328 kB at 1 kHz) spans 20 overflow pages instead of 80 at
    // the default 4 KiB, which saves a 60 s trial in about half the time (rrf-bench-store).
    db.script("PRAGMA page_size = 16384", "creating the workspace");
    // A new workspace starts in WAL, so a crash while it is created leaves an empty database, which
    // the next open initialises.
    journal_wal();
  }
  db.script("PRAGMA foreign_keys = OFF", "opening the workspace");  // migrations rebuild tables
  {
    Transaction tx(db, "opening the workspace");
    // Again under the write lock: the authoritative check before the first write.
    const auto h = store_detail::readHeader(db);
    store_detail::checkHeader(db, h);
    if (h.empty()) {
      store_detail::createSchema(db);
    } else if (h.schema_version < kSchemaVersion) {
      store_detail::migrate(db, h.schema_version);
    }
    // Trials still recording were left by a process that died (or is still running: one recorder
    // per workspace). They keep what was committed.
    Stmt died(db,
              "UPDATE trials SET status = 'incomplete', outcome = 'incomplete', outcome_reason = ?1 "
              "WHERE status = 'recording'");
    died.bind(1, std::string_view(kDiedReason)).run("marking unfinished trials");
    // So were durability runs still running (durability_log.hpp): they can be resumed.
    Stmt runs(db, "UPDATE durability_runs SET status = 'interrupted', status_reason = ?1 WHERE status = 'running'");
    runs.bind(1, std::string_view(kRunDiedReason)).run("marking interrupted durability runs");
    tx.commit();
  }
  if (!create) journal_wal();
  db.script("PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON;", "configuring the workspace");
  if (options.max_workspace_bytes > 0) {
    Stmt ps(db, "PRAGMA page_size");
    const std::int64_t page = ps.step("reading the page size") ? ps.int64(0) : 4096;
    const std::uint64_t pages = std::max<std::uint64_t>(1, options.max_workspace_bytes / asUint(page));
    // A PRAGMA argument cannot be bound; this is an integer the store computed, not caller text.
    db.script("PRAGMA max_page_count = " + std::to_string(pages), "limiting the workspace size");
  }
  impl->insert_batch = std::make_unique<Stmt>(db, kInsertBatchSql);
  impl->insert_event = std::make_unique<Stmt>(db, kInsertEventSql);
  return TrialStore(std::move(impl));
}

TrialId TrialStore::beginTrial(const TrialMeta& m) {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  if (!(m.rate_hz > 0.0) || !std::isfinite(m.rate_hz))
    db.fail(Kind::InvalidArgument, "beginning a trial: rate_hz must be a positive number");
  const std::string started = m.started_utc.empty() ? store_detail::utcNow() : m.started_utc;
  const std::string version = m.software_version.empty() ? std::string(kVersion) : m.software_version;
  const std::vector<std::string> tags = normalisedTags(m.tags);

  Transaction tx(db, "beginning a trial");
  Stmt ins(db,
           "INSERT INTO trials (started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
           "twin_params_json, drive_identity, software_version, operator, footwear_id, notes, config_json) "
           "VALUES (?1, NULL, 'recording', ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)");
  ins.bind(1, started)
      .bind(2, m.controller)
      .bind(3, m.mode)
      .bind(4, m.rate_hz)
      .bind(5, m.profile_name)
      .bind(6, m.profile_hash)
      .bind(7, m.twin_params_json)
      .bind(8, m.drive_identity)
      .bind(9, version)
      .bind(10, m.operator_name)
      .bind(11, m.footwear_id)
      .bind(12, m.notes)
      .bind(13, m.config_json)
      .run("beginning a trial");
  const TrialId id{sqlite3_last_insert_rowid(db.get())};
  Stmt tag(db, "INSERT INTO trial_tags (trial_id, tag) VALUES (?1, ?2)");
  for (const std::string& t : tags) tag.bind(1, id.value).bind(2, t).run("tagging a trial");
  tx.commit();

  Impl::Recording rec;
  const double per_batch = std::floor(m.rate_hz * impl_->options.max_batch_span_s + 1e-9);
  rec.max_batch = impl_->options.max_batch_samples > 0
                      ? impl_->options.max_batch_samples
                      : static_cast<std::size_t>(std::clamp(per_batch, 1.0, 1048576.0));
  impl_->recordings.emplace(id.value, std::move(rec));
  return id;
}

void TrialStore::appendSamples(TrialId id, const EngineSample* samples, std::size_t n) {
  std::lock_guard lock(impl_->mutex);
  Impl::Recording& rec = impl_->recording(id);
  if (n == 0) return;
  if (samples == nullptr) impl_->db->fail(Kind::InvalidArgument, "appending samples: null pointer");
  const auto now = SteadyClock::now();
  const bool aged = !rec.buffer.empty() && now - rec.first_buffered_at >= impl_->options.max_batch_age;
  if (rec.buffer.empty()) rec.first_buffered_at = now;
  rec.buffer.insert(rec.buffer.end(), samples, samples + n);
  impl_->pump(id, rec, aged);
}

void TrialStore::appendEvents(TrialId id, const EngineEvent* events, std::size_t n) {
  std::lock_guard lock(impl_->mutex);
  impl_->recording(id);
  if (n == 0) return;
  if (events == nullptr) impl_->db->fail(Kind::InvalidArgument, "appending events: null pointer");
  const std::string what = "writing events of " + trialName(id);
  Transaction tx(*impl_->db, what);
  Stmt& ins = *impl_->insert_event;
  for (std::size_t i = 0; i < n; ++i) {
    const EngineEvent& e = events[i];
    ins.bind(1, id.value)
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
    ins.run(what);
  }
  tx.commit();
}

void TrialStore::flush(TrialId id) {
  std::lock_guard lock(impl_->mutex);
  impl_->pump(id, impl_->recording(id), true);
}

void TrialStore::finishTrial(TrialId id, const TrialEnd& end) {
  std::lock_guard lock(impl_->mutex);
  Impl::Recording& rec = impl_->recording(id);
  if (end.outcome == TrialOutcome::Unknown || end.outcome == TrialOutcome::Incomplete)
    impl_->db->fail(Kind::InvalidArgument, "finishing " + trialName(id) +
                                               ": a finished trial needs an outcome (completed, stopped, e-stop, "
                                               "trip or quit; abandonTrial records 'incomplete')");
  impl_->pump(id, rec, true);
  const std::string now = store_detail::utcNow();
  Stmt st(*impl_->db,
          "UPDATE trials SET status = 'complete', ended_utc = ?1, outcome = ?2, outcome_trip_cause = ?3, "
          "outcome_reason = ?4 WHERE id = ?5");
  st.bind(1, now)
      .bind(2, trialOutcomeName(end.outcome))
      .bind(3, static_cast<std::int64_t>(end.trip_cause))
      .bind(4, end.reason)
      .bind(5, id.value)
      .run("finishing " + trialName(id));
  impl_->recordings.erase(id.value);
}

void TrialStore::abandonTrial(TrialId id, std::string_view why) {
  std::lock_guard lock(impl_->mutex);
  impl_->recording(id);
  impl_->recordings.erase(id.value);  // first: the recording ends even when the update below fails
  const std::string now = store_detail::utcNow();
  Stmt st(*impl_->db,
          "UPDATE trials SET status = 'incomplete', ended_utc = ?1, outcome = 'incomplete', outcome_reason = ?2 "
          "WHERE id = ?3");
  st.bind(1, now).bind(2, why).bind(3, id.value).run("marking " + trialName(id) + " incomplete");
}

void TrialStore::deleteTrial(TrialId id) {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  const std::string what = "deleting " + trialName(id);
  if (impl_->recordings.count(id.value) != 0)
    db.fail(Kind::InvalidArgument, "cannot delete " + trialName(id) + ": it is being recorded");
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
                          "DELETE FROM trial_tags WHERE trial_id = ?1", "DELETE FROM trials WHERE id = ?1"}) {
    Stmt del(db, sql);
    del.bind(1, id.value).run(what);
  }
  tx.commit();
}

std::vector<TrialSummary> TrialStore::listTrials() const {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  std::map<std::int64_t, std::vector<std::string>> tags;
  {
    Stmt st(db, "SELECT trial_id, tag FROM trial_tags ORDER BY trial_id, tag");
    while (st.step("listing tags")) tags[st.int64(0)].push_back(st.text(1));
  }
  Stmt st(db,
          "SELECT t.id, t.started_utc, t.ended_utc, t.status, t.controller, t.mode, t.rate_hz, t.profile_name, "
          "t.operator, t.footwear_id, "
          "(SELECT COALESCE(SUM(b.sample_count), 0) FROM sample_batches b WHERE b.trial_id = t.id), "
          "(SELECT b.last_t_s FROM sample_batches b WHERE b.trial_id = t.id ORDER BY b.seq DESC LIMIT 1), "
          "(SELECT COUNT(*) FROM events e WHERE e.trial_id = t.id), "
          "t.outcome, t.outcome_trip_cause, t.outcome_reason "
          "FROM trials t ORDER BY t.id");
  std::vector<TrialSummary> out;
  while (st.step("listing trials")) {
    TrialSummary s;
    s.id = TrialId{st.int64(0)};
    s.started_utc = st.text(1);
    s.ended_utc = st.text(2);
    s.status = parseStatus(db, st.text(3));
    s.controller = st.text(4);
    s.mode = st.text(5);
    s.rate_hz = st.real(6);
    s.profile_name = st.text(7);
    s.operator_name = st.text(8);
    s.footwear_id = st.text(9);
    s.sample_count = asUint(st.int64(10));
    s.last_t_s = st.real(11);
    s.event_count = asUint(st.int64(12));
    s.end = readEnd(db, st, 13);
    if (const auto it = tags.find(s.id.value); it != tags.end()) s.tags = std::move(it->second);
    out.push_back(std::move(s));
  }
  return out;
}

TrialMeta TrialStore::meta(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  Stmt st(db,
          "SELECT started_utc, ended_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
          "twin_params_json, drive_identity, software_version, operator, footwear_id, notes, config_json, "
          "outcome, outcome_trip_cause, outcome_reason FROM trials WHERE id = ?1");
  st.bind(1, id.value);
  if (!st.step("reading " + trialName(id))) db.fail(Kind::NotFound, trialName(id) + " does not exist");
  TrialMeta m;
  m.started_utc = st.text(0);
  m.ended_utc = st.text(1);
  m.status = parseStatus(db, st.text(2));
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
  m.end = readEnd(db, st, 15);
  Stmt tags(db, "SELECT tag FROM trial_tags WHERE trial_id = ?1 ORDER BY tag");
  tags.bind(1, id.value);
  while (tags.step("reading the tags of " + trialName(id))) m.tags.push_back(tags.text(0));
  return m;
}

std::vector<EngineSample> TrialStore::loadSamples(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  std::vector<EngineSample> out;
  impl_->readSamples(id, out, nullptr);
  return out;
}

CheckedSamples TrialStore::loadSamplesChecked(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  CheckedSamples c;
  impl_->readSamples(id, c.samples, &c.damaged);
  return c;
}

std::vector<EngineEvent> TrialStore::loadEvents(TrialId id) const {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  const std::string what = "reading the events of " + trialName(id);
  impl_->requireTrial(id);
  Stmt st(db,
          "SELECT cycle, t_s, kind, joint, a, value_si, trip_cause, trip_cycle, trip_t_s, trip_joint, trip_value_si, "
          "trip_limit_si FROM events WHERE trial_id = ?1 ORDER BY id");
  st.bind(1, id.value);
  std::vector<EngineEvent> out;
  const auto code = [&](int col, std::int64_t max) {
    const std::int64_t v = st.int64(col);
    if (v < 0 || v > max) db.fail(Kind::Corrupt, what + ": code " + std::to_string(v) + " out of range");
    return v;
  };
  while (st.step(what)) {
    EngineEvent e;
    e.cycle = asUint(st.int64(0));
    e.t_s = st.exact(1);
    e.kind = static_cast<EventKind>(code(2, static_cast<std::int64_t>(EventKind::OverrunsDropped)));
    e.joint = static_cast<Joint>(code(3, static_cast<std::int64_t>(kJointCount) - 1));
    e.a = static_cast<std::uint32_t>(code(4, 0xffffffffLL));
    e.value = st.exact(5);
    if (!knownTripCause(st.int64(6)))
      db.fail(Kind::Corrupt, what + ": trip cause " + std::to_string(st.int64(6)) + " is not one this build knows");
    e.trip.cause = static_cast<TripCause>(st.int64(6));
    e.trip.cycle = asUint(st.int64(7));
    e.trip.t_s = st.exact(8);
    e.trip.joint = static_cast<Joint>(code(9, static_cast<std::int64_t>(kJointCount) - 1));
    e.trip.value = st.exact(10);
    e.trip.limit = st.exact(11);
    // A trip's I/O fault code travels in `a` (engine_types.hpp), which schema 1 stores.
    if (e.kind == EventKind::Trip) e.trip.detail = e.a;
    out.push_back(e);
  }
  return out;
}

void TrialStore::setNotes(TrialId id, std::string_view notes) {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  Stmt st(db, "UPDATE trials SET notes = ?1 WHERE id = ?2");
  st.bind(1, notes).bind(2, id.value).run("setting the notes of " + trialName(id));
  if (sqlite3_changes(db.get()) == 0) db.fail(Kind::NotFound, trialName(id) + " does not exist");
}

void TrialStore::setTags(TrialId id, const std::vector<std::string>& tags) {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  const std::string what = "setting the tags of " + trialName(id);
  const std::vector<std::string> sorted = normalisedTags(tags);
  Transaction tx(db, what);
  impl_->requireTrial(id);
  Stmt del(db, "DELETE FROM trial_tags WHERE trial_id = ?1");
  del.bind(1, id.value).run(what);
  Stmt ins(db, "INSERT INTO trial_tags (trial_id, tag) VALUES (?1, ?2)");
  for (const std::string& t : sorted) ins.bind(1, id.value).bind(2, t).run(what);
  tx.commit();
}

WorkspaceCheck TrialStore::verify() const {
  std::lock_guard lock(impl_->mutex);
  const Db& db = *impl_->db;
  WorkspaceCheck c;
  try {
    Stmt st(db, "PRAGMA integrity_check");
    while (st.step("checking integrity")) {
      const std::string line = st.text(0);
      if (line != "ok") c.integrity.push_back(line);
    }
  } catch (const TrialStoreError& e) {
    c.integrity.push_back(e.what());
  }
  std::vector<std::int64_t> ids;
  try {
    Stmt st(db, "SELECT id FROM trials ORDER BY id");
    while (st.step("listing the trials")) ids.push_back(st.int64(0));
    Stmt orphans(db,
                 "SELECT trial_id, COUNT(*) FROM sample_batches WHERE trial_id NOT IN (SELECT id FROM trials) "
                 "GROUP BY trial_id ORDER BY trial_id");
    while (orphans.step("looking for sample batches without their trial"))
      c.problems.push_back(counted(asUint(orphans.int64(1)), "sample batch", "sample batches") + " of " +
                           trialName(TrialId{orphans.int64(0)}) + ", which does not exist");
  } catch (const TrialStoreError& e) {
    c.problems.push_back(std::string("the trial list cannot be read: ") + e.what());
  }
  c.trials = ids.size();
  std::vector<EngineSample> scratch;
  for (const std::int64_t v : ids) {
    const TrialId id{v};
    const std::string what = "checking the samples of " + trialName(id);
    std::int64_t expected = 0;
    double previous_last_t_s = std::numeric_limits<double>::quiet_NaN();
    try {
      Stmt st(db, kSelectBatchesSql);
      st.bind(1, v);
      while (st.step(what)) {
        const BatchRow row = readBatchRow(st);
        ++c.batches;
        if (row.seq != expected) {
          const std::string after =
              expected == 0 ? std::string("at the start") : "after t = " + seconds(previous_last_t_s) + " s";
          c.problems.push_back(trialName(id) + ": " +
                               (row.seq > expected ? (row.seq == expected + 1
                                                          ? "sample batch " + std::to_string(expected) + " is missing"
                                                          : "sample batches " + std::to_string(expected) + "-" +
                                                                std::to_string(row.seq - 1) + " are missing")
                                                   : "sample batch " + std::to_string(row.seq) + " is out of order") +
                               " (" + after + ", before batch " + std::to_string(row.seq) +
                               " at t = " + seconds(row.first_t_s) + " s)");
        }
        expected = row.seq + 1;
        previous_last_t_s = row.last_t_s;
        scratch.clear();
        if (auto problem = checkBatch(row, scratch)) c.damaged.push_back(damagedBatch(id, row, std::move(*problem)));
      }
    } catch (const TrialStoreError& e) {
      c.problems.push_back(trialName(id) + ": its sample batches cannot be read: " + e.what());
    }
  }
  return c;
}

std::string TrialStore::checkIntegrity() const {
  std::lock_guard lock(impl_->mutex);
  Stmt st(*impl_->db, "PRAGMA integrity_check");
  std::string out;
  while (st.step("checking integrity")) {
    if (!out.empty()) out += '\n';
    out += st.text(0);
  }
  return out;
}

}  // namespace rrf
