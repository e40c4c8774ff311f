#pragma once
// Internal to the trial store: a thin RAII layer over the SQLite C API that turns every failure into
// a TrialStoreError naming the workspace file, the operation and SQLite's reason. Every statement is a
// prepared statement; values are always bound, never formatted into SQL. Include only from .cpp files
// of core/trial/store (it pulls in sqlite3.h).
#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "trial/store/trial_store.hpp"

namespace rrf::store_detail {

// Maps an SQLite result code to the store's error kind.
TrialStoreError::Kind kindOf(int sqlite_code) noexcept;

// Now, as the store writes timestamps: ISO 8601 UTC with milliseconds, "2025-01-31T14:05:09.123Z".
std::string utcNow();

// "SQLITE_FULL", "SQLITE_IOERR_WRITE", ... (the symbolic name of a result code).
std::string codeName(int sqlite_code);

class Db {
 public:
  // flags: SQLITE_OPEN_READONLY or SQLITE_OPEN_READWRITE [| SQLITE_OPEN_CREATE].
  Db(const std::filesystem::path& path, int flags);
  // Read-only, with SQLite told the file cannot change (URI immutable=1): no locks, and no -wal or
  // -shm file is created beside it. Only right when no -wal file exists (the main file is then the
  // whole database).
  static Db immutable(const std::filesystem::path& path);
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  sqlite3* get() const noexcept { return db_; }
  const std::string& path() const noexcept { return path_; }

  // "trial store <file>: <what>: <sqlite message> (<code name>)", of the connection's last error.
  TrialStoreError error(int rc, std::string_view what) const;
  [[noreturn]] void fail(int rc, std::string_view what) const;
  // The same, for a failure of the store's own (not SQLite's).
  [[noreturn]] void fail(TrialStoreError::Kind kind, std::string_view what) const;

  // Runs fixed SQL (one or more statements, no values to bind), each as a prepared statement.
  void script(std::string_view sql, std::string_view what) const;

  bool inTransaction() const noexcept { return sqlite3_get_autocommit(db_) == 0; }

 private:
  Db(const std::string& name, const std::filesystem::path& path, int flags);
  sqlite3* db_ = nullptr;
  std::string path_;
};

class Stmt {
 public:
  Stmt(const Db& db, std::string_view sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;

  // Binds are 1-based, as in SQL. Text and blobs are bound without a copy: they must stay alive and
  // unchanged until the statement is reset.
  Stmt& bind(int i, std::int64_t v);
  Stmt& bind(int i, double v);  // NaN binds as NULL (SQLite has no NaN)
  Stmt& bind(int i, std::string_view v);
  Stmt& bindBlob(int i, std::span<const std::uint8_t> v);
  // A double kept bit for bit in an ANY column: REAL, or for NaN its 8 bytes (big-endian) as a BLOB.
  Stmt& bindExact(int i, double v);

  // Returns true while there is a row; false when done. Throws on error, naming what.
  bool step(std::string_view what);
  // step() for statements without rows.
  void run(std::string_view what);
  void reset() noexcept;

  bool isNull(int col) const noexcept;
  std::int64_t int64(int col) const noexcept;
  double real(int col) const noexcept;   // NULL reads as NaN
  double exact(int col) const noexcept;  // reads what bindExact wrote
  std::string text(int col) const;       // NULL reads as ""
  std::span<const std::uint8_t> blob(int col) const noexcept;

 private:
  const Db* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// RAII transaction: BEGIN IMMEDIATE on construction, ROLLBACK unless commit() was called.
class Transaction {
 public:
  Transaction(const Db& db, std::string_view what);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  const Db& db_;
  std::string what_;
  bool done_ = false;
};

}  // namespace rrf::store_detail
