#pragma once
// Internal to the trial store: a thin RAII layer over libpq (the PostgreSQL C API) for the lab store.
// Every failure becomes a TrialStoreError naming the store ("lab store user@host:port/db"), the
// operation, the server's message and its SQLSTATE (TrialStoreError::sqlstate). Include only from .cpp
// files of core/trial/store (it pulls in libpq-fe.h).
//
// Values are never formatted into SQL: every statement with values is prepared once per connection
// (PQprepare, by its SQL text) and run with PQexecPrepared, its parameters sent in binary (int8 and
// float8 in network byte order, float8 bit for bit with NaN and -0.0 kept; text and bytea as their
// bytes) and its results asked for in binary. Only fixed SQL without values (BEGIN, DDL) goes through
// PQexec.
#include <libpq-fe.h>

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "trial/store/trial_store.hpp"

namespace rrf::store_detail {

// Maps an SQLSTATE to the store's error kind (class 08 and 57P01-57P03: Unavailable; 53100: DiskFull;
// other class 53: Io; 42501: PermissionDenied; class 28: CannotOpen; 40001, 40P01, 55P03: Busy; class
// 23: InvalidArgument; anything else: Sql).
TrialStoreError::Kind kindOfSqlstate(std::string_view sqlstate) noexcept;

// Throws TrialStoreError InvalidArgument when the location (a postgresql:// or postgres:// URI or a
// key=value connection string) holds a password, or cannot be parsed. The message never repeats it.
void refusePasswordInLocation(const std::string& location);

// Parameters of one statement, $1, $2, ... in the order they are added. Text and bytea values are
// referred to, not copied: they must outlive the call that runs the statement.
class PgParams {
 public:
  PgParams& int8(std::int64_t v);
  PgParams& float8(double v);        // bit for bit (NaN, -0.0 and denormals kept)
  PgParams& float8OrNull(double v);  // a NaN is sent as NULL (sample_batches' time columns)
  PgParams& text(std::string_view v);
  PgParams& textOrNull(std::string_view v);  // "" is sent as NULL
  PgParams& bytea(std::span<const std::uint8_t> v);

  int count() const noexcept { return static_cast<int>(types_.size()); }
  const std::vector<Oid>& types() const noexcept { return types_; }
  // The arrays PQexecPrepared takes (pointers into this object and the referred values).
  void arrays(std::vector<const char*>& values, std::vector<int>& lengths, std::vector<int>& formats) const;

 private:
  struct Value {
    bool null = false;
    char fixed[8] = {};         // int8 / float8 in network byte order
    const char* ptr = nullptr;  // text / bytea
    int length = 0;
    bool is_fixed = false;
  };
  PgParams& add(Oid type, Value v);
  std::vector<Oid> types_;
  std::vector<Value> values_;
};

// A result in binary format, freed on destruction.
class PgResult {
 public:
  PgResult() = default;
  // name: how type errors name the store (PgConn::describe(); must outlive the result).
  PgResult(PGresult* r, const std::string* name) noexcept : r_(r), name_(name) {}
  ~PgResult();
  PgResult(PgResult&& o) noexcept : r_(o.r_), name_(o.name_) { o.r_ = nullptr; }
  PgResult& operator=(PgResult&& o) noexcept;
  PgResult(const PgResult&) = delete;
  PgResult& operator=(const PgResult&) = delete;

  int rows() const noexcept;
  std::int64_t affected() const noexcept;  // rows an INSERT / UPDATE / DELETE touched
  bool isNull(int row, int col) const noexcept;
  // Typed readers; a column of another type throws (Corrupt) through the connection that made it.
  std::int64_t int8(int row, int col) const;                    // int2, int4 or int8
  double float8(int row, int col) const;                        // NULL reads as NaN
  std::string text(int row, int col) const;                     // NULL reads as ""
  bool boolean(int row, int col) const;                         // NULL reads as false
  std::span<const std::uint8_t> bytea(int row, int col) const;  // valid while the result lives
  PGresult* get() const noexcept { return r_; }

 private:
  const char* field(int row, int col, std::initializer_list<Oid> types, int size) const;
  PGresult* r_ = nullptr;
  const std::string* name_ = nullptr;
};

class PgConn {
 public:
  // Connects (refusing a location with a password first). Throws TrialStoreError: CannotOpen for a
  // refused login or a missing database, Unavailable when the server cannot be reached.
  explicit PgConn(const std::string& location);
  ~PgConn();
  PgConn(const PgConn&) = delete;
  PgConn& operator=(const PgConn&) = delete;

  PGconn* get() const noexcept { return conn_; }
  // "lab store user@host:port/db" (never a password).
  const std::string& describe() const noexcept { return name_; }
  std::string user() const;  // the login role (PQuser)

  // "<describe()>: <what>" as a TrialStoreError of that kind.
  [[noreturn]] void fail(TrialStoreError::Kind kind, std::string_view what) const;

  // Fixed SQL without values (one or more statements): PQexec.
  void exec(std::string_view sql, std::string_view what) const;
  // A statement with (or without) values: prepared once per connection, run with binary parameters
  // and binary results.
  PgResult query(const std::string& sql, const PgParams& params, std::string_view what);
  PgResult query(const std::string& sql, std::string_view what) { return query(sql, PgParams{}, what); }

  // An identifier quoted for DDL (PQescapeIdentifier), for the few statements that cannot bind one.
  std::string quoteIdentifier(std::string_view name) const;

 private:
  // Throws the error of a failed result (or of the connection when r is null).
  [[noreturn]] void failResult(const PGresult* r, std::string_view what) const;
  PGconn* conn_ = nullptr;
  std::string name_;
  std::unordered_map<std::string, std::string> prepared_;  // SQL text -> statement name
};

// RAII transaction: BEGIN on construction, ROLLBACK unless commit() was called.
class PgTransaction {
 public:
  PgTransaction(PgConn& conn, std::string_view what);
  ~PgTransaction();
  PgTransaction(const PgTransaction&) = delete;
  PgTransaction& operator=(const PgTransaction&) = delete;
  void commit();

 private:
  PgConn& conn_;
  std::string what_;
  bool done_ = false;
};

}  // namespace rrf::store_detail
