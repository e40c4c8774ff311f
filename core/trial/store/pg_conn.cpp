#include "trial/store/pg_conn.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace rrf::store_detail {
namespace {

using Kind = TrialStoreError::Kind;

// Type OIDs (pg_type.dat; fixed since PostgreSQL 7).
constexpr Oid kBoolOid = 16;
constexpr Oid kByteaOid = 17;
constexpr Oid kNameOid = 19;
constexpr Oid kInt8Oid = 20;
constexpr Oid kInt2Oid = 21;
constexpr Oid kInt4Oid = 23;
constexpr Oid kTextOid = 25;
constexpr Oid kFloat8Oid = 701;
constexpr Oid kVarcharOid = 1043;

void putBigEndian(std::uint64_t v, char* out) noexcept {
  for (int i = 7; i >= 0; --i) {
    out[i] = static_cast<char>(v & 0xffU);
    v >>= 8;
  }
}

std::uint64_t getBigEndian(const char* in, int n) noexcept {
  std::uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<std::uint8_t>(in[i]);
  return v;
}

// libpq's messages end with a newline; some hold several lines ("FATAL: ...\n").
std::string trimmed(const char* msg) {
  std::string s = msg != nullptr ? msg : "";
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  for (char& c : s)
    if (c == '\n') c = ' ';
  return s.empty() ? std::string("no message from libpq") : s;
}

std::string orUnknown(const char* s) { return s != nullptr && *s != '\0' ? std::string(s) : std::string("?"); }

std::string connName(const PGconn* c) {
  if (c == nullptr) return "lab store ?";
  return "lab store " + orUnknown(PQuser(c)) + "@" + orUnknown(PQhost(c)) + ":" + orUnknown(PQport(c)) + "/" +
         orUnknown(PQdb(c));
}

TrialStoreError makeError(Kind kind, const std::string& message, std::string_view sqlstate) {
  TrialStoreError e(kind, message);
  if (!sqlstate.empty()) e.withSqlstate(std::string(sqlstate));
  return e;
}

}  // namespace

TrialStoreError::Kind kindOfSqlstate(std::string_view s) noexcept {
  if (s.size() != 5) return Kind::Sql;
  const std::string_view cls = s.substr(0, 2);
  if (cls == "08" || s == "57P01" || s == "57P02" || s == "57P03") return Kind::Unavailable;
  if (s == "53100") return Kind::DiskFull;
  if (cls == "53") return Kind::Io;
  if (s == "42501") return Kind::PermissionDenied;
  if (cls == "28") return Kind::CannotOpen;
  if (s == "40001" || s == "40P01" || s == "55P03") return Kind::Busy;
  if (cls == "23") return Kind::InvalidArgument;
  return Kind::Sql;
}

void refusePasswordInLocation(const std::string& location) {
  constexpr const char* kWhere =
      "passwords belong in ~/.pgpass (or the file PGPASSFILE names) or a service file (~/.pg_service.conf or "
      "PGSERVICEFILE), never on the command line";
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(location.c_str(), &err);
  if (opts == nullptr) {
    // libpq's message names the part it could not parse; it does not repeat the location.
    const std::string why = err != nullptr ? trimmed(err) : std::string("out of memory");
    PQfreemem(err);
    throw TrialStoreError(Kind::InvalidArgument,
                          "lab store: the location cannot be read as a PostgreSQL connection "
                          "string or URI: " +
                              why);
  }
  bool has_password = false;
  for (const PQconninfoOption* o = opts; o->keyword != nullptr; ++o)
    if (std::strcmp(o->keyword, "password") == 0 && o->val != nullptr) has_password = true;
  PQconninfoFree(opts);
  if (has_password)
    throw TrialStoreError(Kind::InvalidArgument,
                          std::string("lab store: the location holds a password, which is refused: ") + kWhere);
}

// --- PgParams ---

PgParams& PgParams::add(Oid type, Value v) {
  types_.push_back(type);
  values_.push_back(v);
  return *this;
}

PgParams& PgParams::int8(std::int64_t v) {
  Value x;
  x.is_fixed = true;
  x.length = 8;
  putBigEndian(static_cast<std::uint64_t>(v), x.fixed);
  return add(kInt8Oid, x);
}

PgParams& PgParams::float8(double v) {
  Value x;
  x.is_fixed = true;
  x.length = 8;
  putBigEndian(std::bit_cast<std::uint64_t>(v), x.fixed);
  return add(kFloat8Oid, x);
}

PgParams& PgParams::float8OrNull(double v) {
  if (!std::isnan(v)) return float8(v);
  Value x;
  x.null = true;
  return add(kFloat8Oid, x);
}

PgParams& PgParams::text(std::string_view v) {
  Value x;
  x.ptr = v.data() != nullptr ? v.data() : "";
  x.length = static_cast<int>(v.size());
  return add(kTextOid, x);
}

PgParams& PgParams::textOrNull(std::string_view v) {
  if (!v.empty()) return text(v);
  Value x;
  x.null = true;
  return add(kTextOid, x);
}

PgParams& PgParams::bytea(std::span<const std::uint8_t> v) {
  Value x;
  static const char kEmpty = 0;
  x.ptr = v.empty() ? &kEmpty : reinterpret_cast<const char*>(v.data());
  x.length = static_cast<int>(v.size());
  return add(kByteaOid, x);
}

void PgParams::arrays(std::vector<const char*>& values, std::vector<int>& lengths, std::vector<int>& formats) const {
  values.clear();
  lengths.clear();
  formats.clear();
  for (const Value& v : values_) {
    values.push_back(v.null ? nullptr : v.is_fixed ? v.fixed : v.ptr);
    lengths.push_back(v.null ? 0 : v.length);
    formats.push_back(1);  // binary
  }
}

// --- PgResult ---

PgResult::~PgResult() {
  if (r_ != nullptr) PQclear(r_);
}

PgResult& PgResult::operator=(PgResult&& o) noexcept {
  if (this != &o) {
    if (r_ != nullptr) PQclear(r_);
    r_ = o.r_;
    name_ = o.name_;
    o.r_ = nullptr;
  }
  return *this;
}

int PgResult::rows() const noexcept { return r_ != nullptr ? PQntuples(r_) : 0; }

std::int64_t PgResult::affected() const noexcept {
  if (r_ == nullptr) return 0;
  const char* n = PQcmdTuples(r_);
  return n != nullptr && *n != '\0' ? std::strtoll(n, nullptr, 10) : 0;
}

bool PgResult::isNull(int row, int col) const noexcept { return PQgetisnull(r_, row, col) != 0; }

const char* PgResult::field(int row, int col, std::initializer_list<Oid> types, int size) const {
  const auto wrong = [&](const std::string& why) {
    throw TrialStoreError(Kind::Corrupt, (name_ != nullptr ? *name_ : std::string("lab store")) + ": column " +
                                             std::to_string(col) + " of a result: " + why);
  };
  if (row < 0 || row >= PQntuples(r_) || col < 0 || col >= PQnfields(r_)) wrong("no such row or column");
  const Oid t = PQftype(r_, col);
  bool ok = false;
  for (const Oid x : types) ok = ok || x == t;
  if (!ok) wrong("unexpected type (oid " + std::to_string(t) + ")");
  if (PQfformat(r_, col) != 1) wrong("not in binary format");
  if (size >= 0 && PQgetlength(r_, row, col) != size) wrong("unexpected length");
  return PQgetvalue(r_, row, col);
}

std::int64_t PgResult::int8(int row, int col) const {
  if (isNull(row, col)) return 0;
  const Oid t = PQftype(r_, col);
  const int size = t == kInt8Oid ? 8 : t == kInt4Oid ? 4 : 2;
  const char* v = field(row, col, {kInt8Oid, kInt4Oid, kInt2Oid}, size);
  const std::uint64_t raw = getBigEndian(v, size);
  if (size == 8) return static_cast<std::int64_t>(raw);
  if (size == 4) return static_cast<std::int32_t>(static_cast<std::uint32_t>(raw));
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(raw));
}

double PgResult::float8(int row, int col) const {
  if (isNull(row, col)) return std::numeric_limits<double>::quiet_NaN();
  return std::bit_cast<double>(getBigEndian(field(row, col, {kFloat8Oid}, 8), 8));
}

std::string PgResult::text(int row, int col) const {
  if (isNull(row, col)) return {};
  const char* v = field(row, col, {kTextOid, kVarcharOid, kNameOid}, -1);
  return std::string(v, static_cast<std::size_t>(PQgetlength(r_, row, col)));
}

bool PgResult::boolean(int row, int col) const {
  if (isNull(row, col)) return false;
  return *field(row, col, {kBoolOid}, 1) != 0;
}

std::span<const std::uint8_t> PgResult::bytea(int row, int col) const {
  if (isNull(row, col)) return {};
  const char* v = field(row, col, {kByteaOid}, -1);
  return {reinterpret_cast<const std::uint8_t*>(v), static_cast<std::size_t>(PQgetlength(r_, row, col))};
}

// --- PgConn ---

PgConn::PgConn(const std::string& location) {
  refusePasswordInLocation(location);
  // expand_dbname: the location is a whole connection string or URI; the application name is a
  // fallback, so one the location sets wins.
  const char* const keywords[] = {"dbname", "fallback_application_name", nullptr};
  const char* const values[] = {location.c_str(), "rrf-workbench", nullptr};
  conn_ = PQconnectdbParams(keywords, values, 1);
  if (conn_ == nullptr) throw TrialStoreError(Kind::Io, "lab store: out of memory connecting");
  name_ = connName(conn_);
  if (PQstatus(conn_) != CONNECTION_OK) {
    const std::string msg = trimmed(PQerrorMessage(conn_));
    PQfinish(conn_);
    conn_ = nullptr;
    // libpq reports no SQLSTATE for a failed connection: its message tells a refused login or a
    // missing database (the server answered) from a server that cannot be reached.
    const bool auth = msg.find("authentication failed") != std::string::npos ||
                      msg.find("no password supplied") != std::string::npos ||
                      msg.find("password") != std::string::npos;
    if (auth) throw TrialStoreError(Kind::CannotOpen, name_ + ": connecting: authentication failed: " + msg);
    if (msg.find("does not exist") != std::string::npos || msg.find("not permitted to log in") != std::string::npos ||
        msg.find("no pg_hba.conf entry") != std::string::npos || msg.find("permission denied") != std::string::npos)
      throw TrialStoreError(Kind::CannotOpen, name_ + ": connecting: " + msg);
    throw TrialStoreError(Kind::Unavailable, name_ + ": connecting: the server cannot be reached: " + msg);
  }
  // libpq prints the server's notices and warnings on stderr by default ("role ... is already a member",
  // "terminating connection due to immediate shutdown"); what matters reaches the caller as an error.
  PQsetNoticeProcessor(
      conn_, [](void*, const char*) {}, nullptr);
}

PgConn::~PgConn() {
  if (conn_ != nullptr) PQfinish(conn_);
}

std::string PgConn::user() const { return orUnknown(PQuser(conn_)); }

void PgConn::fail(Kind kind, std::string_view what) const {
  throw TrialStoreError(kind, name_ + ": " + std::string(what));
}

void PgConn::failResult(const PGresult* r, std::string_view what) const {
  const char* state_c = r != nullptr ? PQresultErrorField(r, PG_DIAG_SQLSTATE) : nullptr;
  const char* primary = r != nullptr ? PQresultErrorField(r, PG_DIAG_MESSAGE_PRIMARY) : nullptr;
  const std::string state = state_c != nullptr ? state_c : "";
  std::string msg = primary != nullptr ? trimmed(primary) : trimmed(PQerrorMessage(conn_));
  Kind kind = state.empty() ? Kind::Sql : kindOfSqlstate(state);
  // A failure without an SQLSTATE is libpq's own: mostly a connection that broke. libpq may only notice
  // on its next read (a send that failed because the server process died leaves the status OK), so
  // read once to find out; a server that went away answers with end of file.
  if (state.empty() && PQstatus(conn_) == CONNECTION_OK) (void)PQconsumeInput(conn_);
  if (PQstatus(conn_) == CONNECTION_BAD) kind = Kind::Unavailable;  // the connection is gone
  if (kind == Kind::Unavailable) msg = "the connection to the server was lost: " + msg;
  if (state.size() == 5 && state.compare(0, 2, "28") == 0) msg = "authentication failed: " + msg;
  std::string full = name_ + ": " + std::string(what) + ": " + msg;
  if (!state.empty()) full += " (SQLSTATE " + state + ")";
  throw makeError(kind, full, state);
}

void PgConn::exec(std::string_view sql, std::string_view what) const {
  PgResult r(PQexec(conn_, std::string(sql).c_str()), &name_);
  const ExecStatusType st = r.get() != nullptr ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) failResult(r.get(), what);
}

PgResult PgConn::query(const std::string& sql, const PgParams& params, std::string_view what) {
  auto it = prepared_.find(sql);
  if (it == prepared_.end()) {
    std::string name = "rrf_" + std::to_string(prepared_.size() + 1);
    PgResult p(PQprepare(conn_, name.c_str(), sql.c_str(), params.count(), params.types().data()), &name_);
    if (p.get() == nullptr || PQresultStatus(p.get()) != PGRES_COMMAND_OK) failResult(p.get(), what);
    it = prepared_.emplace(sql, std::move(name)).first;
  }
  std::vector<const char*> values;
  std::vector<int> lengths, formats;
  params.arrays(values, lengths, formats);
  PgResult r(
      PQexecPrepared(conn_, it->second.c_str(), params.count(), values.data(), lengths.data(), formats.data(), 1),
      &name_);
  const ExecStatusType st = r.get() != nullptr ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
  if (st != PGRES_COMMAND_OK && st != PGRES_TUPLES_OK) failResult(r.get(), what);
  return r;
}

std::string PgConn::quoteIdentifier(std::string_view name) const {
  char* q = PQescapeIdentifier(conn_, name.data(), name.size());
  if (q == nullptr) fail(Kind::InvalidArgument, "cannot quote the name: " + trimmed(PQerrorMessage(conn_)));
  std::string out(q);
  PQfreemem(q);
  return out;
}

// --- PgTransaction ---

PgTransaction::PgTransaction(PgConn& conn, std::string_view what) : conn_(conn), what_(what) {
  conn_.exec("BEGIN", what_);
}

PgTransaction::~PgTransaction() {
  if (done_) return;
  try {
    conn_.exec("ROLLBACK", what_);
  } catch (...) {  // the connection is gone: the server rolls back on its own
  }
}

void PgTransaction::commit() {
  conn_.exec("COMMIT", what_);
  done_ = true;
}

}  // namespace rrf::store_detail
