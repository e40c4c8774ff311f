#include "trial/store/sqlite_db.hpp"

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>

namespace rrf::store_detail {
namespace {

using Kind = TrialStoreError::Kind;

std::string message(const std::string& path, std::string_view what, std::string_view reason = {}) {
  std::string m = "trial store ";
  m += path;
  m += ": ";
  m += what;
  if (!reason.empty()) {
    m += ": ";
    m += reason;
  }
  return m;
}

}  // namespace

TrialStoreError::Kind kindOf(int sqlite_code) noexcept {
  switch (sqlite_code & 0xff) {
    case SQLITE_FULL:
      return Kind::DiskFull;
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_PROTOCOL:
      return Kind::Io;
    case SQLITE_CORRUPT:
      return Kind::Corrupt;
    case SQLITE_NOTADB:
      return Kind::NotSqlite;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return Kind::Busy;
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
    case SQLITE_AUTH:
      return Kind::CannotOpen;
    default:
      return Kind::Sql;
  }
}

std::string codeName(int sqlite_code) {
  const char* primary = "SQLITE_ERROR";
  switch (sqlite_code & 0xff) {
    case SQLITE_FULL:
      primary = "SQLITE_FULL";
      break;
    case SQLITE_IOERR:
      primary = "SQLITE_IOERR";
      break;
    case SQLITE_CORRUPT:
      primary = "SQLITE_CORRUPT";
      break;
    case SQLITE_NOTADB:
      primary = "SQLITE_NOTADB";
      break;
    case SQLITE_BUSY:
      primary = "SQLITE_BUSY";
      break;
    case SQLITE_LOCKED:
      primary = "SQLITE_LOCKED";
      break;
    case SQLITE_READONLY:
      primary = "SQLITE_READONLY";
      break;
    case SQLITE_CANTOPEN:
      primary = "SQLITE_CANTOPEN";
      break;
    case SQLITE_PERM:
      primary = "SQLITE_PERM";
      break;
    case SQLITE_CONSTRAINT:
      primary = "SQLITE_CONSTRAINT";
      break;
    case SQLITE_NOMEM:
      primary = "SQLITE_NOMEM";
      break;
    case SQLITE_TOOBIG:
      primary = "SQLITE_TOOBIG";
      break;
    case SQLITE_PROTOCOL:
      primary = "SQLITE_PROTOCOL";
      break;
    case SQLITE_MISUSE:
      primary = "SQLITE_MISUSE";
      break;
    default:
      break;
  }
  std::string name = primary;
  if (sqlite_code > 0xff) name += ", extended code " + std::to_string(sqlite_code);
  return name;
}

Db::Db(const std::filesystem::path& path, int flags) : Db(path.string(), path, flags) {}

Db Db::immutable(const std::filesystem::path& path) {
  // file: URI of the absolute path, every byte outside [A-Za-z0-9/._~-] percent-encoded.
  std::error_code ec;
  const std::string abs = std::filesystem::absolute(path, ec).string();
  std::string uri = "file:";
  static constexpr char kHex[] = "0123456789ABCDEF";
  for (const char ch : ec ? path.string() : abs) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '/' || c == '.' ||
        c == '_' || c == '~' || c == '-') {
      uri += ch;
    } else {
      uri += '%';
      uri += kHex[c >> 4];
      uri += kHex[c & 0xf];
    }
  }
  uri += "?mode=ro&immutable=1";
  return Db(uri, path, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI);
}

Db::Db(const std::string& name, const std::filesystem::path& path, int flags) : path_(path.string()) {
  const int rc = sqlite3_open_v2(name.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string reason = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw TrialStoreError(kindOf(rc), message(path_, "cannot open", reason + " (" + codeName(rc) + ")"), rc);
  }
  sqlite3_extended_result_codes(db_, 1);
}

Db::~Db() { sqlite3_close_v2(db_); }

TrialStoreError Db::error(int rc, std::string_view what) const {
  int code = rc;
  std::string reason;
  if (db_ != nullptr && sqlite3_errcode(db_) != SQLITE_OK) {
    code = sqlite3_extended_errcode(db_);
    reason = sqlite3_errmsg(db_);
  } else {
    reason = sqlite3_errstr(rc);
  }
  return TrialStoreError(kindOf(code), message(path_, what, reason + " (" + codeName(code) + ")"), code);
}

void Db::fail(int rc, std::string_view what) const { throw error(rc, what); }

void Db::fail(TrialStoreError::Kind kind, std::string_view what) const {
  throw TrialStoreError(kind, message(path_, what));
}

void Db::script(std::string_view sql, std::string_view what) const {
  const char* p = sql.data();
  const char* const end = sql.data() + sql.size();
  while (p < end) {
    sqlite3_stmt* st = nullptr;
    const char* tail = nullptr;
    const int rc = sqlite3_prepare_v2(db_, p, static_cast<int>(end - p), &st, &tail);
    if (rc != SQLITE_OK) fail(rc, what);
    p = tail;
    if (st == nullptr) continue;  // whitespace or a comment
    int s = SQLITE_ROW;
    while (s == SQLITE_ROW) s = sqlite3_step(st);
    if (s != SQLITE_DONE) {
      const int code = sqlite3_extended_errcode(db_);
      std::string reason = sqlite3_errmsg(db_);
      sqlite3_finalize(st);
      throw TrialStoreError(kindOf(code), message(path_, what, reason + " (" + codeName(code) + ")"), code);
    }
    sqlite3_finalize(st);
  }
}

Stmt::Stmt(const Db& db, std::string_view sql) : db_(&db) {
  const int rc = sqlite3_prepare_v3(db.get(), sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT,
                                    &stmt_, nullptr);
  if (rc != SQLITE_OK) db.fail(rc, "preparing a statement");
}

Stmt::~Stmt() { sqlite3_finalize(stmt_); }

Stmt& Stmt::bind(int i, std::int64_t v) {
  const int rc = sqlite3_bind_int64(stmt_, i, v);
  if (rc != SQLITE_OK) db_->fail(rc, "binding a value");
  return *this;
}

Stmt& Stmt::bind(int i, double v) {
  const int rc = std::isnan(v) ? sqlite3_bind_null(stmt_, i) : sqlite3_bind_double(stmt_, i, v);
  if (rc != SQLITE_OK) db_->fail(rc, "binding a value");
  return *this;
}

Stmt& Stmt::bind(int i, std::string_view v) {
  // SQLITE_STATIC (a null destructor): the caller keeps the text alive until reset().
  const int rc = sqlite3_bind_text64(stmt_, i, v.empty() ? "" : v.data(), v.size(), nullptr, SQLITE_UTF8);
  if (rc != SQLITE_OK) db_->fail(rc, "binding a value");
  return *this;
}

Stmt& Stmt::bindBlob(int i, std::span<const std::uint8_t> v) {
  const int rc = sqlite3_bind_blob64(stmt_, i, v.empty() ? "" : static_cast<const void*>(v.data()), v.size(), nullptr);
  if (rc != SQLITE_OK) db_->fail(rc, "binding a value");
  return *this;
}

Stmt& Stmt::bindExact(int i, double v) {
  if (!std::isnan(v)) return bind(i, v);
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
  std::uint8_t be[8];
  for (int k = 0; k < 8; ++k) be[k] = static_cast<std::uint8_t>(bits >> (56 - 8 * k));
  const int rc = sqlite3_bind_blob64(stmt_, i, be, 8, SQLITE_TRANSIENT);  // SQLite copies the 8 bytes
  if (rc != SQLITE_OK) db_->fail(rc, "binding a value");
  return *this;
}

bool Stmt::step(std::string_view what) {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  // Take the message before the reset, which leaves the statement ready for its next use.
  TrialStoreError e = db_->error(rc, what);
  reset();
  throw e;
}

void Stmt::run(std::string_view what) {
  while (step(what)) {
  }
  reset();
}

void Stmt::reset() noexcept {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Stmt::isNull(int col) const noexcept { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

std::int64_t Stmt::int64(int col) const noexcept { return sqlite3_column_int64(stmt_, col); }

double Stmt::real(int col) const noexcept {
  if (isNull(col)) return std::numeric_limits<double>::quiet_NaN();
  return sqlite3_column_double(stmt_, col);
}

double Stmt::exact(int col) const noexcept {
  if (sqlite3_column_type(stmt_, col) == SQLITE_BLOB && sqlite3_column_bytes(stmt_, col) == 8) {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt_, col));
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits = (bits << 8) | p[k];
    return std::bit_cast<double>(bits);
  }
  return real(col);
}

std::string Stmt::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  if (p == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)));
}

std::span<const std::uint8_t> Stmt::blob(int col) const noexcept {
  const void* p = sqlite3_column_blob(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  if (p == nullptr || n <= 0) return {};
  return {static_cast<const std::uint8_t*>(p), static_cast<std::size_t>(n)};
}

Transaction::Transaction(const Db& db, std::string_view what) : db_(db), what_(what) {
  Stmt(db_, "BEGIN IMMEDIATE").run(what_);
}

Transaction::~Transaction() {
  // SQLite may already have rolled back (it does on SQLITE_FULL and some I/O errors).
  if (done_ || !db_.inTransaction()) return;
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_.get(), "ROLLBACK", -1, &st, nullptr) == SQLITE_OK) sqlite3_step(st);
  sqlite3_finalize(st);
}

void Transaction::commit() {
  Stmt(db_, "COMMIT").run(what_);
  done_ = true;
}

std::string utcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1, tm.tm_mday,
                tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

}  // namespace rrf::store_detail
