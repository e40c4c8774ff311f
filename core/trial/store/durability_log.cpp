#include "trial/store/durability_log.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <random>

#include "footwear/cycle_fields.hpp"
#include "trial/store/sqlite_db.hpp"

namespace rrf {

using store_detail::Db;
using store_detail::Stmt;
using store_detail::Transaction;
using Kind = TrialStoreError::Kind;

namespace {

constexpr std::array<std::string_view, 6> kRunStatusNames{"running", "paused", "completed",
                                                          "stopped", "failed", "interrupted"};
constexpr std::array<std::string_view, 11> kNoticeNames{
    "start",       "pause",    "resume",           "stop",        "end",    "detection",
    "maintenance", "operator", "reidentification", "interrupted", "failure"};

RunStatus runStatusNamed(const std::string& s, const Db& db) {
  for (std::size_t i = 0; i < kRunStatusNames.size(); ++i)
    if (kRunStatusNames[i] == s) return static_cast<RunStatus>(i);
  db.fail(Kind::Corrupt, "durability run with unknown status '" + s + "'");
}

NoticeKind noticeNamed(const std::string& s, const Db& db) {
  for (std::size_t i = 0; i < kNoticeNames.size(); ++i)
    if (kNoticeNames[i] == s) return static_cast<NoticeKind>(i);
  db.fail(Kind::Corrupt, "durability notice of unknown kind '" + s + "'");
}

std::int64_t asInt(std::uint64_t v) { return static_cast<std::int64_t>(std::min<std::uint64_t>(v, INT64_MAX)); }

std::string newRunUid() {
  std::random_device rd;
  const std::uint64_t r = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  const auto ns = std::chrono::system_clock::now().time_since_epoch().count();
  char buf[64];
  std::snprintf(buf, sizeof buf, "run-%llx-%016llx", static_cast<unsigned long long>(ns),
                static_cast<unsigned long long>(r));
  return buf;
}

std::string jointColumns() {
  std::string s = "run_id, cycle, joint, present";
  for (const CycleField& f : kCycleFields) s += std::string(", ") + f.name;
  return s + ", speed_limited_samples";
}

constexpr const char* kRunColumns =
    "r.id, r.run_uid, r.name, r.footwear_id, r.operator, r.created_utc, r.updated_utc, r.status, r.status_reason, "
    "r.planned_cycles, r.stride_s, r.protocol_json, r.setup_json, "
    "(SELECT count(*) FROM durability_cycles c WHERE c.run_id = r.id)";

DurabilityRun runOf(const Stmt& st, const Db& db) {
  DurabilityRun r;
  r.id = st.int64(0);
  r.run_uid = st.text(1);
  r.name = st.text(2);
  r.footwear_id = st.text(3);
  r.operator_name = st.text(4);
  r.created_utc = st.text(5);
  r.updated_utc = st.text(6);
  r.status = runStatusNamed(st.text(7), db);
  r.status_reason = st.text(8);
  r.planned_cycles = static_cast<std::uint64_t>(st.int64(9));
  r.stride_s = st.real(10);
  r.protocol_json = st.text(11);
  r.setup_json = st.text(12);
  r.cycles_done = static_cast<std::uint64_t>(st.int64(13));
  return r;
}

}  // namespace

std::string_view runStatusName(RunStatus s) noexcept { return kRunStatusNames[static_cast<std::size_t>(s)]; }
std::string_view noticeKindName(NoticeKind k) noexcept { return kNoticeNames[static_cast<std::size_t>(k)]; }

struct DurabilityLog::Impl {
  std::unique_ptr<Db> db;
};

DurabilityLog::DurabilityLog(std::unique_ptr<Impl> impl) noexcept : impl_(std::move(impl)) {}
DurabilityLog::DurabilityLog(DurabilityLog&&) noexcept = default;
DurabilityLog& DurabilityLog::operator=(DurabilityLog&&) noexcept = default;
DurabilityLog::~DurabilityLog() = default;

DurabilityLog DurabilityLog::open(const std::filesystem::path& workspace) {
  auto impl = std::make_unique<Impl>();
  impl->db = std::make_unique<Db>(workspace, SQLITE_OPEN_READWRITE);
  const Db& db = *impl->db;
  sqlite3_busy_timeout(db.get(), 5000);
  db.script("PRAGMA synchronous = NORMAL; PRAGMA foreign_keys = ON;", "opening the durability runs");
  Stmt v(db, "PRAGMA user_version");
  const std::int64_t version = v.step("reading the schema version") ? v.int64(0) : 0;
  if (version < 3)
    db.fail(Kind::InvalidArgument, "the workspace has no durability tables (schema " + std::to_string(version) +
                                       "): open it with TrialStore first, which migrates it");
  return DurabilityLog(std::move(impl));
}

std::int64_t DurabilityLog::createRun(const DurabilityRun& run) {
  const Db& db = *impl_->db;
  const std::string now = store_detail::utcNow();
  const std::string uid = run.run_uid.empty() ? newRunUid() : run.run_uid;
  Transaction tx(db, "creating a durability run");
  Stmt st(db,
          "INSERT INTO durability_runs (run_uid, name, footwear_id, operator, created_utc, updated_utc, status, "
          "status_reason, planned_cycles, stride_s, protocol_json, setup_json) "
          "VALUES (?1, ?2, ?3, ?4, ?5, ?5, 'running', '', ?6, ?7, ?8, ?9)");
  st.bind(1, uid)
      .bind(2, run.name)
      .bind(3, run.footwear_id)
      .bind(4, run.operator_name)
      .bind(5, run.created_utc.empty() ? now : run.created_utc)
      .bind(6, asInt(run.planned_cycles))
      .bind(7, run.stride_s)
      .bind(8, run.protocol_json)
      .bind(9, run.setup_json)
      .run("creating a durability run");
  const std::int64_t id = sqlite3_last_insert_rowid(db.get());
  tx.commit();
  return id;
}

std::int64_t DurabilityLog::beginSegment(std::int64_t run, TrialId trial, std::uint64_t first_cycle) {
  const Db& db = *impl_->db;
  const char* what = "starting a durability run segment";
  Transaction tx(db, what);
  Stmt n(db, "SELECT count(*) FROM durability_segments WHERE run_id = ?1");
  n.bind(1, run);
  const std::int64_t seq = n.step(what) ? n.int64(0) : 0;
  Stmt st(
      db,
      "INSERT INTO durability_segments (run_id, seq, trial_id, first_cycle, started_utc) VALUES (?1, ?2, ?3, ?4, ?5)");
  const std::string now = store_detail::utcNow();
  st.bind(1, run).bind(2, seq).bind(3, trial.value).bind(4, asInt(first_cycle)).bind(5, now).run(what);
  Stmt up(db, "UPDATE durability_runs SET status = 'running', status_reason = '', updated_utc = ?2 WHERE id = ?1");
  up.bind(1, run).bind(2, now).run(what);
  tx.commit();
  return seq;
}

void DurabilityLog::appendCycles(std::int64_t run, const StoredCycle* cycles, std::size_t n) {
  if (n == 0) return;
  const Db& db = *impl_->db;
  const char* what = "storing durability cycles";
  Transaction tx(db, what);
  const std::uint64_t done = cyclesDone(run);
  if (cycles[0].metrics.index != done)
    db.fail(Kind::InvalidArgument, "durability run " + std::to_string(run) + ": cycle " +
                                       std::to_string(cycles[0].metrics.index) + " appended after " +
                                       std::to_string(done) + " stored cycles (cycles must be consecutive)");
  Stmt c(db,
         "INSERT INTO durability_cycles (run_id, cycle, segment, start_s, end_s, samples, complete, flags, raw_kept) "
         "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  std::string sql = "INSERT INTO durability_cycle_joints (" + jointColumns() + ") VALUES (?1";
  const int nj = 4 + static_cast<int>(kCycleFields.size()) + 1;
  for (int i = 2; i <= nj; ++i) sql += ", ?" + std::to_string(i);
  sql += ")";
  Stmt jt(db, sql);
  for (std::size_t k = 0; k < n; ++k) {
    const StoredCycle& s = cycles[k];
    const CycleMetrics& m = s.metrics;
    if (m.index != done + k)
      db.fail(Kind::InvalidArgument,
              "durability run " + std::to_string(run) + ": cycles not consecutive at " + std::to_string(m.index));
    c.bind(1, run)
        .bind(2, asInt(m.index))
        .bind(3, s.segment)
        .bind(4, m.start_s)
        .bind(5, m.end_s)
        .bind(6, static_cast<std::int64_t>(m.samples))
        .bind(7, static_cast<std::int64_t>(m.complete))
        .bind(8, static_cast<std::int64_t>(s.flags))
        .bind(9, static_cast<std::int64_t>(s.raw_kept ? 1 : 0))
        .run(what);
    c.reset();
    for (Joint j : kAllJoints) {
      const JointCycleMetrics& jm = m.joints[jointIndex(j)];
      int col = 1;
      jt.bind(col++, run);
      jt.bind(col++, asInt(m.index));
      jt.bind(col++, static_cast<std::int64_t>(jointIndex(j)));
      jt.bind(col++, static_cast<std::int64_t>(jm.present));
      for (const CycleField& f : kCycleFields) jt.bind(col++, jm.*(f.member));
      jt.bind(col++, static_cast<std::int64_t>(jm.speed_limited_samples));
      jt.run(what);
      jt.reset();
    }
  }
  Stmt up(db, "UPDATE durability_runs SET updated_utc = ?2 WHERE id = ?1");
  up.bind(1, run).bind(2, store_detail::utcNow()).run(what);
  tx.commit();
}

void DurabilityLog::markRawKept(std::int64_t run, std::uint64_t first_cycle, std::uint64_t last_cycle) {
  const Db& db = *impl_->db;
  Stmt st(db, "UPDATE durability_cycles SET raw_kept = 1 WHERE run_id = ?1 AND cycle BETWEEN ?2 AND ?3");
  st.bind(1, run).bind(2, asInt(first_cycle)).bind(3, asInt(last_cycle)).run("marking kept raw cycles");
}

void DurabilityLog::addNotice(std::int64_t run, const DurabilityNotice& n) {
  const Db& db = *impl_->db;
  const char* what = "storing a durability notice";
  const std::string utc = n.utc.empty() ? store_detail::utcNow() : n.utc;
  Stmt st(db,
          "INSERT INTO durability_notices (run_id, cycle, utc, kind, text, data_json) VALUES (?1, ?2, ?3, ?4, ?5, ?6)");
  st.bind(1, run)
      .bind(2, asInt(n.cycle))
      .bind(3, utc)
      .bind(4, noticeKindName(n.kind))
      .bind(5, n.text)
      .bind(6, n.data_json.empty() ? std::string_view("{}") : std::string_view(n.data_json))
      .run(what);
}

void DurabilityLog::setStatus(std::int64_t run, RunStatus status, std::string_view reason) {
  const Db& db = *impl_->db;
  Stmt st(db, "UPDATE durability_runs SET status = ?2, status_reason = ?3, updated_utc = ?4 WHERE id = ?1");
  const std::string now = store_detail::utcNow();
  st.bind(1, run).bind(2, runStatusName(status)).bind(3, reason).bind(4, now).run("setting a durability run's status");
  if (sqlite3_changes(db.get()) == 0) db.fail(Kind::NotFound, "no durability run " + std::to_string(run));
}

std::vector<DurabilityRun> DurabilityLog::listRuns() const {
  const Db& db = *impl_->db;
  Stmt st(db, std::string("SELECT ") + kRunColumns + " FROM durability_runs r ORDER BY r.id");
  std::vector<DurabilityRun> out;
  while (st.step("listing durability runs")) out.push_back(runOf(st, db));
  return out;
}

DurabilityRun DurabilityLog::run(std::int64_t id) const {
  const Db& db = *impl_->db;
  Stmt st(db, std::string("SELECT ") + kRunColumns + " FROM durability_runs r WHERE r.id = ?1");
  st.bind(1, id);
  if (!st.step("reading a durability run")) db.fail(Kind::NotFound, "no durability run " + std::to_string(id));
  return runOf(st, db);
}

std::vector<DurabilitySegment> DurabilityLog::segments(std::int64_t run) const {
  const Db& db = *impl_->db;
  Stmt st(db, "SELECT seq, trial_id, first_cycle, started_utc FROM durability_segments WHERE run_id = ?1 ORDER BY seq");
  st.bind(1, run);
  std::vector<DurabilitySegment> out;
  while (st.step("reading durability segments")) {
    DurabilitySegment s;
    s.seq = st.int64(0);
    if (!st.isNull(1)) s.trial = TrialId{st.int64(1)};
    s.first_cycle = static_cast<std::uint64_t>(st.int64(2));
    s.started_utc = st.text(3);
    out.push_back(s);
  }
  return out;
}

std::vector<StoredCycle> DurabilityLog::cycles(std::int64_t run, std::uint64_t from, std::uint64_t to) const {
  const Db& db = *impl_->db;
  const char* what = "reading durability cycles";
  std::vector<StoredCycle> out;
  {
    Stmt st(db,
            "SELECT cycle, segment, start_s, end_s, samples, complete, flags, raw_kept FROM durability_cycles "
            "WHERE run_id = ?1 AND cycle >= ?2 AND cycle < ?3 ORDER BY cycle");
    st.bind(1, run).bind(2, asInt(from)).bind(3, asInt(to));
    while (st.step(what)) {
      StoredCycle s;
      s.metrics.index = static_cast<std::uint64_t>(st.int64(0));
      s.segment = st.int64(1);
      s.metrics.start_s = st.real(2);
      s.metrics.end_s = st.real(3);
      s.metrics.samples = static_cast<std::uint32_t>(st.int64(4));
      s.metrics.complete = static_cast<std::uint8_t>(st.int64(5));
      s.flags = static_cast<std::uint32_t>(st.int64(6));
      s.raw_kept = st.int64(7) != 0;
      out.push_back(s);
    }
  }
  if (out.empty()) return out;
  Stmt st(db,
          "SELECT " + jointColumns() +
              " FROM durability_cycle_joints WHERE run_id = ?1 AND cycle >= ?2 AND cycle < ?3 ORDER BY cycle, joint");
  st.bind(1, run).bind(2, asInt(from)).bind(3, asInt(to));
  const std::uint64_t first = out.front().metrics.index;
  while (st.step(what)) {
    const auto cycle = static_cast<std::uint64_t>(st.int64(1));
    const auto joint = static_cast<std::size_t>(st.int64(2));
    if (cycle < first || cycle - first >= out.size() || joint >= kJointCount)
      db.fail(Kind::Corrupt, "durability cycle row for cycle " + std::to_string(cycle) + " joint " +
                                 std::to_string(joint) + " has no cycle");
    JointCycleMetrics& jm = out[cycle - first].metrics.joints[joint];
    int col = 3;
    jm.present = static_cast<std::uint8_t>(st.int64(col++));
    for (const CycleField& f : kCycleFields) jm.*(f.member) = st.real(col++);
    jm.speed_limited_samples = static_cast<std::uint32_t>(st.int64(col++));
  }
  return out;
}

std::vector<DurabilityNotice> DurabilityLog::notices(std::int64_t run) const {
  const Db& db = *impl_->db;
  Stmt st(db, "SELECT cycle, utc, kind, text, data_json FROM durability_notices WHERE run_id = ?1 ORDER BY id");
  st.bind(1, run);
  std::vector<DurabilityNotice> out;
  while (st.step("reading durability notices")) {
    DurabilityNotice n;
    n.cycle = static_cast<std::uint64_t>(st.int64(0));
    n.utc = st.text(1);
    n.kind = noticeNamed(st.text(2), db);
    n.text = st.text(3);
    n.data_json = st.text(4);
    out.push_back(n);
  }
  return out;
}

std::uint64_t DurabilityLog::cyclesDone(std::int64_t run) const {
  const Db& db = *impl_->db;
  Stmt st(db, "SELECT count(*) FROM durability_cycles WHERE run_id = ?1");
  st.bind(1, run);
  return st.step("counting durability cycles") ? static_cast<std::uint64_t>(st.int64(0)) : 0;
}

}  // namespace rrf
