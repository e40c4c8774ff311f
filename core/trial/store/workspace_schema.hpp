#pragma once
// Internal to the trial store: the workspace schema, its versions and the migration steps between
// them (README.md in this folder describes the tables).
#include <cstdint>

#include "trial/store/sqlite_db.hpp"

namespace rrf::store_detail {

struct WorkspaceHeader {
  std::int64_t application_id = 0;
  std::int64_t schema_version = 0;  // PRAGMA user_version
  std::int64_t schema_objects = 0;  // tables, indexes, ... in sqlite_schema
  bool empty() const noexcept { return application_id == 0 && schema_version == 0 && schema_objects == 0; }
};

// Reads the header through SQLite (so a WAL-mode workspace reads as its last commit). Throws
// TrialStoreError (NotSqlite, Corrupt, Io, ...) when SQLite cannot read the file.
WorkspaceHeader readHeader(const Db& db);

// Throws TrialStoreError unless the header is an RRF workspace of this version or an older one (an
// empty database passes: it becomes a workspace). Reads nothing, writes nothing.
void checkHeader(const Db& db, const WorkspaceHeader& h);

// Creates the current schema in an empty database; inside the caller's transaction.
void createSchema(const Db& db);

// Upgrades a workspace from schema version `from` to TrialStore::kSchemaVersion, one step function per
// version, inside the caller's transaction (with foreign keys off, as table rebuilds need).
void migrate(const Db& db, std::int64_t from);

}  // namespace rrf::store_detail
