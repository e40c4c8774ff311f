#pragma once
// Internal to the trial store: the lab store's schema (PostgreSQL) and what a database says about it.
#include <string>

#include "trial/store/pg_conn.hpp"

namespace rrf::store_detail {

// rrf_store_info's application value, which marks a lab store.
inline constexpr const char* kLabApplication = "rrf-lab-store";

struct LabStoreInfo {
  bool present = false;     // the database has an rrf_store_info table
  std::string application;  // "rrf-lab-store" in a lab store
  int schema_version = 0;
  std::string store_uid;
};

// Reads rrf_store_info (present = false when the table does not exist). An unreadable version throws
// Corrupt.
LabStoreInfo readLabStoreInfo(PgConn& conn);

// Checks what open() needs: a lab store (ForeignDatabase otherwise, saying how an admin creates one)
// of a version this build reads (NewerSchema otherwise). Returns its info.
LabStoreInfo requireLabStore(PgConn& conn);

}  // namespace rrf::store_detail
