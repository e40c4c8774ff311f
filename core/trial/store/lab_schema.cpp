// The PostgreSQL lab store's schema (version 4, the same number as the workspace schema this build
// writes, TrialStore::kSchemaVersion) and its roles.
//
// Tables (schema public):
//   rrf_store_info  key/value: application = 'rrf-lab-store', schema_version = '4', store_uid (made once)
//   trials          the workspace's trials columns with the same names (README.md), plus id (bigserial),
//                   trial_uid (unique), rig_id, rig_name, recorded_by (the role that pushed it: the
//                   server's current_user), content_sha256 (the sender's content hash) and imported_utc
//   trial_tags, sample_batches, events   as in the workspace; doubles are float8 (sent and read in
//                   binary, bit for bit); a uint64 cycle is stored as its int64 bit pattern
//
// Roles (cluster-wide NOLOGIN groups; users are login roles that are members, lab_admin.hpp):
//   rrf_operator  reads everything; inserts trials as itself (recorded_by = current_user) and batches,
//                 events and tags of the trials it recorded; updates only the notes of its own trials;
//                 adds and removes tags of its own trials except 'golden'; deletes nothing else
//   rrf_analyst   reads everything; adds and removes the tag 'golden' on any trial; nothing else
//   rrf_admin     everything on the tables (its logins get CREATEROLE to add users)
// The database enforces this (GRANTs, column privileges, ENABLE and FORCE ROW LEVEL SECURITY and the
// policies below), not the client.
#include <algorithm>
#include <array>
#include <cctype>
#include <set>

#include "trial/store/lab_admin.hpp"
#include "trial/store/lab_schema.hpp"

namespace rrf {
namespace store_detail {
namespace {

using Kind = TrialStoreError::Kind;

static_assert(TrialStore::kSchemaVersion == 4, "update the lab store's schema literals (kLabTables)");

constexpr std::array<const char*, 5> kLabTableNames{"rrf_store_info", "trials", "trial_tags", "sample_batches",
                                                    "events"};

// "operator" is quoted everywhere: it is a keyword in PostgreSQL (OPERATOR(...) syntax).
constexpr const char* kLabTables = R"sql(
CREATE TABLE rrf_store_info (
  key text PRIMARY KEY,
  value text NOT NULL
);
CREATE TABLE trials (
  id bigserial PRIMARY KEY,
  trial_uid text NOT NULL UNIQUE,
  started_utc text NOT NULL,
  ended_utc text,
  status text NOT NULL CHECK (status IN ('recording', 'complete', 'incomplete')),
  controller text NOT NULL,
  mode text NOT NULL,
  rate_hz float8 NOT NULL,
  profile_name text NOT NULL,
  profile_hash text NOT NULL,
  twin_params_json text NOT NULL,
  drive_identity text NOT NULL,
  software_version text NOT NULL,
  "operator" text NOT NULL,
  footwear_id text NOT NULL,
  notes text NOT NULL,
  config_json text NOT NULL,
  outcome text CHECK (outcome IN ('completed', 'stopped', 'e-stop', 'trip', 'quit', 'incomplete')),
  outcome_trip_cause bigint NOT NULL DEFAULT 0,
  outcome_reason text NOT NULL DEFAULT '',
  rig_id text,
  rig_name text,
  recorded_by text NOT NULL DEFAULT current_user,
  content_sha256 text NOT NULL DEFAULT '',
  imported_utc text
);
CREATE TABLE trial_tags (
  trial_id bigint NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  tag text NOT NULL,
  PRIMARY KEY (trial_id, tag)
);
CREATE TABLE sample_batches (
  trial_id bigint NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  seq bigint NOT NULL,
  first_cycle bigint NOT NULL,
  last_cycle bigint NOT NULL,
  first_t_s float8,
  last_t_s float8,
  sample_count bigint NOT NULL,
  data bytea NOT NULL,
  data_crc32c bigint NOT NULL,
  PRIMARY KEY (trial_id, seq)
);
CREATE TABLE events (
  id bigserial PRIMARY KEY,
  trial_id bigint NOT NULL REFERENCES trials (id) ON DELETE CASCADE,
  cycle bigint NOT NULL,
  t_s float8,
  kind bigint NOT NULL,
  joint bigint NOT NULL,
  a bigint NOT NULL,
  value_si float8,
  trip_cause bigint NOT NULL,
  trip_cycle bigint NOT NULL,
  trip_t_s float8,
  trip_joint bigint NOT NULL,
  trip_value_si float8,
  trip_limit_si float8
);
CREATE INDEX events_by_trial ON events (trial_id, id);
CREATE INDEX trials_by_rig ON trials (rig_id);
CREATE INDEX trials_by_footwear ON trials (footwear_id);
CREATE INDEX trials_by_operator ON trials ("operator");
CREATE INDEX trials_by_controller ON trials (controller);
CREATE INDEX trials_by_profile ON trials (profile_name);
CREATE INDEX trials_by_started ON trials (started_utc);
CREATE INDEX trials_by_recorder ON trials (recorded_by);
INSERT INTO rrf_store_info (key, value) VALUES
  ('application', 'rrf-lab-store'),
  ('schema_version', '4'),
  ('store_uid', gen_random_uuid()::text);
)sql";

// The group roles, made when missing (cluster-wide: another database's lab store may have made them,
// or a concurrent init may make them at the same moment).
constexpr const char* kLabRoles = R"sql(
DO $$
DECLARE
  r text;
BEGIN
  FOREACH r IN ARRAY ARRAY['rrf_operator', 'rrf_analyst', 'rrf_admin'] LOOP
    IF NOT EXISTS (SELECT 1 FROM pg_roles WHERE rolname = r) THEN
      BEGIN
        EXECUTE format('CREATE ROLE %I NOLOGIN', r);
      EXCEPTION WHEN duplicate_object OR unique_violation THEN
        NULL;
      END;
    END IF;
  END LOOP;
END
$$;
)sql";

// Grants and policies, applied from scratch on every init (revoke all, drop every policy, grant and
// create again), so that a store's rules are exactly this build's.
constexpr const char* kLabGrants = R"sql(
REVOKE ALL ON rrf_store_info, trials, trial_tags, sample_batches, events FROM PUBLIC, rrf_operator, rrf_analyst, rrf_admin;
REVOKE ALL ON SEQUENCE trials_id_seq, events_id_seq FROM PUBLIC, rrf_operator, rrf_analyst, rrf_admin;
GRANT USAGE ON SCHEMA public TO rrf_operator, rrf_analyst, rrf_admin;
GRANT SELECT ON rrf_store_info, trials, trial_tags, sample_batches, events TO rrf_operator, rrf_analyst, rrf_admin;

GRANT INSERT ON trials, trial_tags, sample_batches, events TO rrf_operator;
GRANT UPDATE (notes) ON trials TO rrf_operator;
GRANT DELETE ON trial_tags TO rrf_operator;
GRANT USAGE ON SEQUENCE trials_id_seq, events_id_seq TO rrf_operator;

GRANT INSERT, DELETE ON trial_tags TO rrf_analyst;

GRANT ALL ON trials, trial_tags, sample_batches, events TO rrf_admin;
GRANT ALL ON SEQUENCE trials_id_seq, events_id_seq TO rrf_admin;

ALTER TABLE trials ENABLE ROW LEVEL SECURITY;
ALTER TABLE trials FORCE ROW LEVEL SECURITY;
ALTER TABLE trial_tags ENABLE ROW LEVEL SECURITY;
ALTER TABLE trial_tags FORCE ROW LEVEL SECURITY;
ALTER TABLE sample_batches ENABLE ROW LEVEL SECURITY;
ALTER TABLE sample_batches FORCE ROW LEVEL SECURITY;
ALTER TABLE events ENABLE ROW LEVEL SECURITY;
ALTER TABLE events FORCE ROW LEVEL SECURITY;

DO $$
DECLARE
  p record;
BEGIN
  FOR p IN SELECT policyname, tablename FROM pg_policies
           WHERE schemaname = 'public' AND tablename IN ('trials', 'trial_tags', 'sample_batches', 'events') LOOP
    EXECUTE format('DROP POLICY %I ON public.%I', p.policyname, p.tablename);
  END LOOP;
END
$$;

CREATE POLICY rrf_read ON trials FOR SELECT TO rrf_operator, rrf_analyst, rrf_admin USING (true);
CREATE POLICY rrf_operator_insert ON trials FOR INSERT TO rrf_operator WITH CHECK (recorded_by = current_user);
CREATE POLICY rrf_operator_update ON trials FOR UPDATE TO rrf_operator
  USING (recorded_by = current_user) WITH CHECK (recorded_by = current_user);
CREATE POLICY rrf_admin_all ON trials FOR ALL TO rrf_admin USING (true) WITH CHECK (true);

CREATE POLICY rrf_read ON sample_batches FOR SELECT TO rrf_operator, rrf_analyst, rrf_admin USING (true);
CREATE POLICY rrf_operator_insert ON sample_batches FOR INSERT TO rrf_operator
  WITH CHECK (EXISTS (SELECT 1 FROM trials t WHERE t.id = sample_batches.trial_id AND t.recorded_by = current_user));
CREATE POLICY rrf_admin_all ON sample_batches FOR ALL TO rrf_admin USING (true) WITH CHECK (true);

CREATE POLICY rrf_read ON events FOR SELECT TO rrf_operator, rrf_analyst, rrf_admin USING (true);
CREATE POLICY rrf_operator_insert ON events FOR INSERT TO rrf_operator
  WITH CHECK (EXISTS (SELECT 1 FROM trials t WHERE t.id = events.trial_id AND t.recorded_by = current_user));
CREATE POLICY rrf_admin_all ON events FOR ALL TO rrf_admin USING (true) WITH CHECK (true);

CREATE POLICY rrf_read ON trial_tags FOR SELECT TO rrf_operator, rrf_analyst, rrf_admin USING (true);
CREATE POLICY rrf_operator_insert ON trial_tags FOR INSERT TO rrf_operator
  WITH CHECK (tag <> 'golden' AND
              EXISTS (SELECT 1 FROM trials t WHERE t.id = trial_tags.trial_id AND t.recorded_by = current_user));
CREATE POLICY rrf_operator_delete ON trial_tags FOR DELETE TO rrf_operator
  USING (tag <> 'golden' AND
         EXISTS (SELECT 1 FROM trials t WHERE t.id = trial_tags.trial_id AND t.recorded_by = current_user));
CREATE POLICY rrf_analyst_insert ON trial_tags FOR INSERT TO rrf_analyst WITH CHECK (tag = 'golden');
CREATE POLICY rrf_analyst_delete ON trial_tags FOR DELETE TO rrf_analyst USING (tag = 'golden');
CREATE POLICY rrf_admin_all ON trial_tags FOR ALL TO rrf_admin USING (true) WITH CHECK (true);
)sql";

// Tables in the database's own schemas (not the system's) that are not the lab store's.
std::vector<std::string> foreignTables(PgConn& conn) {
  const PgResult r = conn.query(
      "SELECT n.nspname::text, c.relname::text FROM pg_class c JOIN pg_namespace n ON n.oid = c.relnamespace "
      "WHERE c.relkind IN ('r', 'p', 'v', 'm', 'f') AND n.nspname NOT IN ('pg_catalog', 'information_schema') "
      "AND n.nspname NOT LIKE 'pg\\_toast%' AND n.nspname NOT LIKE 'pg\\_temp\\_%' "
      "ORDER BY n.nspname, c.relname",
      "listing the database's tables");
  std::vector<std::string> out;
  for (int i = 0; i < r.rows(); ++i) {
    const std::string schema = r.text(i, 0), table = r.text(i, 1);
    const bool ours =
        schema == "public" && std::find(kLabTableNames.begin(), kLabTableNames.end(), table) != kLabTableNames.end();
    if (!ours) out.push_back(schema == "public" ? table : schema + "." + table);
  }
  return out;
}

std::string joined(const std::vector<std::string>& v, std::size_t max = 8) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < max; ++i) s += (i == 0 ? "" : ", ") + v[i];
  if (v.size() > max) s += ", ... (" + std::to_string(v.size()) + " in all)";
  return s;
}

bool validUserName(std::string_view u) noexcept {
  if (u.empty() || u.size() > 63) return false;
  const auto lower = [](char c) { return c >= 'a' && c <= 'z'; };
  const auto digit = [](char c) { return c >= '0' && c <= '9'; };
  if (!lower(u[0]) && u[0] != '_') return false;
  return std::all_of(u.begin(), u.end(), [&](char c) { return lower(c) || digit(c) || c == '_'; });
}

}  // namespace

LabStoreInfo readLabStoreInfo(PgConn& conn) {
  LabStoreInfo info;
  {
    const PgResult r =
        conn.query("SELECT to_regclass('public.rrf_store_info') IS NOT NULL", "looking for the lab store's header");
    info.present = r.rows() == 1 && r.boolean(0, 0);
  }
  if (!info.present) return info;
  const PgResult r = conn.query("SELECT key, value FROM public.rrf_store_info", "reading the lab store's header");
  std::string version;
  for (int i = 0; i < r.rows(); ++i) {
    const std::string key = r.text(i, 0);
    if (key == "application") info.application = r.text(i, 1);
    if (key == "schema_version") version = r.text(i, 1);
    if (key == "store_uid") info.store_uid = r.text(i, 1);
  }
  if (info.application != kLabApplication) return info;
  if (version.empty() || version.size() > 6 ||
      !std::all_of(version.begin(), version.end(), [](char c) { return c >= '0' && c <= '9'; }))
    conn.fail(Kind::Corrupt, "rrf_store_info holds no readable schema_version ('" + version + "')");
  info.schema_version = std::stoi(version);
  return info;
}

LabStoreInfo requireLabStore(PgConn& conn) {
  const LabStoreInfo info = readLabStoreInfo(conn);
  if (!info.present || info.application != kLabApplication)
    conn.fail(Kind::ForeignDatabase,
              "the database holds no RRF lab store: an admin creates one with `rrf-trial lab-init --lab LOCATION`");
  if (info.schema_version > TrialStore::kSchemaVersion)
    conn.fail(Kind::NewerSchema, "the lab store's schema version " + std::to_string(info.schema_version) +
                                     " is newer than this build reads (" + std::to_string(TrialStore::kSchemaVersion) +
                                     "): update the workbench");
  if (info.schema_version < TrialStore::kSchemaVersion)
    conn.fail(Kind::ForeignDatabase,
              "the lab store's schema version " + std::to_string(info.schema_version) + " is not one this build knows");
  if (info.store_uid.empty()) conn.fail(Kind::Corrupt, "rrf_store_info holds no store_uid");
  return info;
}

}  // namespace store_detail

using store_detail::PgConn;
using store_detail::PgParams;
using store_detail::PgResult;
using store_detail::PgTransaction;
using Kind = TrialStoreError::Kind;

void initLabStore(const std::string& location) {
  PgConn conn(location);
  PgTransaction tx(conn, "creating the lab store");
  conn.exec("SET LOCAL search_path = public", "creating the lab store");
  // One init at a time per database (a transaction-scoped advisory lock; the key is fixed: "RRFL").
  conn.query("SELECT pg_advisory_xact_lock(1381123660)", "waiting for another lab-init");
  const store_detail::LabStoreInfo info = store_detail::readLabStoreInfo(conn);
  if (info.present && info.application != store_detail::kLabApplication)
    conn.fail(Kind::ForeignDatabase, "the database's rrf_store_info belongs to another application ('" +
                                         info.application + "'): a lab store needs a database of its own");
  if (info.present && info.schema_version > TrialStore::kSchemaVersion)
    conn.fail(Kind::NewerSchema, "the lab store's schema version " + std::to_string(info.schema_version) +
                                     " is newer than this build writes (" + std::to_string(TrialStore::kSchemaVersion) +
                                     "): nothing was changed");
  if (info.present && info.schema_version < TrialStore::kSchemaVersion)
    conn.fail(Kind::ForeignDatabase, "the lab store's schema version " + std::to_string(info.schema_version) +
                                         " is not one this build knows: nothing was changed");
  const std::vector<std::string> others = store_detail::foreignTables(conn);
  if (!others.empty())
    conn.fail(Kind::ForeignDatabase, "the database holds tables that are not a lab store's (" +
                                         store_detail::joined(others) +
                                         "): a lab store needs a database of its own; nothing was changed");
  if (!info.present) {
    // A database with some of our table names but no header is not ours either.
    const PgResult r = conn.query(
        "SELECT count(*) FROM pg_class c JOIN pg_namespace n ON n.oid = c.relnamespace WHERE n.nspname = 'public' "
        "AND c.relname IN ('trials', 'trial_tags', 'sample_batches', 'events')",
        "listing the database's tables");
    if (r.int8(0, 0) != 0)
      conn.fail(Kind::ForeignDatabase,
                "the database holds trial tables but no rrf_store_info: not a lab store; nothing was changed");
    conn.exec(store_detail::kLabTables, "creating the lab store's tables");
  }
  conn.exec(store_detail::kLabRoles, "creating the lab store's roles");
  conn.exec(store_detail::kLabGrants, "granting the lab store's roles");
  tx.commit();
}

std::string labRoleName(LabRole role) {
  switch (role) {
    case LabRole::Operator:
      return "rrf_operator";
    case LabRole::Analyst:
      return "rrf_analyst";
    case LabRole::Admin:
      return "rrf_admin";
  }
  return "rrf_operator";
}

void addLabUser(const std::string& location, std::string_view user, LabRole role) {
  const std::string name(user);
  if (!store_detail::validUserName(name) || name.rfind("pg_", 0) == 0 || name == "rrf_operator" ||
      name == "rrf_analyst" || name == "rrf_admin")
    throw TrialStoreError(Kind::InvalidArgument,
                          "lab store: '" + name +
                              "' is not a user name a lab store takes: lower-case letters, digits and '_', starting "
                              "with a letter or '_', at most 63 characters, not starting with pg_ and not a group "
                              "role's name");
  PgConn conn(location);
  store_detail::requireLabStore(conn);
  const std::string what = "adding the user " + name + " as " + labRoleName(role);
  // DDL cannot bind parameters: the role name goes into the statement as an identifier quoted by
  // PQescapeIdentifier (and was checked against [a-z_][a-z0-9_]{0,62} above).
  const std::string quoted = conn.quoteIdentifier(name);
  // Roles and memberships are cluster-wide and "look, then create" is not atomic: another admin (or
  // another lab store's lab-user on the same server) may create the same role or grant the same
  // membership between our look and our CREATE/GRANT. The loser's statement fails with a unique
  // violation (23505) or duplicate_object (42710) once the winner commits, and two ALTER ROLEs of the
  // same role fail with "tuple concurrently updated" (XX000, internal_error: the server has no code of
  // its own for it). The transaction is then rolled back whole and run
  // again, and the next look sees what the winner made. Each lost race means a winner committed one
  // of the three things made here, so a few attempts suffice.
  constexpr int kAttempts = 5;
  for (int attempt = 1;; ++attempt) {
    try {
      PgTransaction tx(conn, what);
      const PgResult r = conn.query("SELECT 1 FROM pg_roles WHERE rolname = $1", PgParams{}.text(name), what);
      if (r.rows() == 0) conn.exec("CREATE ROLE " + quoted + " LOGIN", what);
      if (role == LabRole::Admin) conn.exec("ALTER ROLE " + quoted + " CREATEROLE", what);
      conn.exec("GRANT " + labRoleName(role) + " TO " + quoted, what);
      tx.commit();
      return;
    } catch (const TrialStoreError& e) {
      // XX000 is matched by code alone: its text is translated when the server's lc_messages is not
      // English. Another internal error is retried a few times too and then thrown as it was.
      const bool made_concurrently = e.sqlstate() == "23505" || e.sqlstate() == "42710" || e.sqlstate() == "XX000";
      if (!made_concurrently || attempt == kAttempts) throw;
    }
  }
}

}  // namespace rrf
