#pragma once
// The PostgreSQL server of the lab store tests: a GoogleTest fixture that gives each test a fresh
// database on the cluster the environment names, superuser SQL in it, login roles with passwords,
// libpq password files, and a server crash and restart for the fault tests.
//
// scripts/pg-test-cluster.sh starts a throwaway cluster and prints the variables read here:
//   RRF_TEST_LAB_STORE           conninfo of a superuser (Unix socket, trust authentication)
//   RRF_TEST_LAB_STORE_TCP       conninfo over TCP without a user (password authentication)
//   RRF_TEST_LAB_STORE_REQUIRED  1: without RRF_TEST_LAB_STORE the tests fail instead of skipping (CI)
//   RRF_TEST_PG_CLUSTER          the cluster script ("bash .../scripts/pg-test-cluster.sh")
//   RRF_TEST_PG_DIR              the cluster's directory, the script's DIR
//
// Tests whose name contains "ServerStop" stop the server: ctest runs them alone (label labstore-fault,
// RUN_SERIAL; tests/CMakeLists.txt). Every other test must leave the server running.
#include <gtest/gtest.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

struct pg_conn;  // libpq's PGconn

namespace rrf::test {

// A failed statement or connection of the helpers (the message has libpq's).
class LabTestServerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One row of a result; SQL NULL is std::nullopt.
using SqlRow = std::vector<std::optional<std::string>>;

// The variables above.
struct LabTestCluster {
  std::string conninfo;      // RRF_TEST_LAB_STORE (empty: no server)
  std::string tcp_conninfo;  // RRF_TEST_LAB_STORE_TCP
  std::string script;        // RRF_TEST_PG_CLUSTER
  std::string dir;           // RRF_TEST_PG_DIR
  bool required = false;     // RRF_TEST_LAB_STORE_REQUIRED set (and not 0)

  static LabTestCluster fromEnvironment();
  // What to do when conninfo is empty: how to start a cluster.
  static std::string howToStart();
};

// conninfo (keyword=value or URI) with the given keywords set (replaced or added), as keyword=value.
// Throws LabTestServerError when conninfo does not parse.
std::string conninfoWith(const std::string& conninfo, const std::vector<std::pair<std::string, std::string>>& params);
// The value of a keyword of conninfo, empty when it is not given.
std::string conninfoValue(const std::string& conninfo, const std::string& keyword);

// SQL quoting: "identifier", 'literal'.
std::string quoteIdentifier(const std::string& name);
std::string quoteLiteral(const std::string& value);

// An open libpq connection (closed on destruction). exec/query throw LabTestServerError.
class PgConnection {
 public:
  explicit PgConnection(const std::string& conninfo);  // throws when it cannot connect
  ~PgConnection();
  PgConnection(const PgConnection&) = delete;
  PgConnection& operator=(const PgConnection&) = delete;

  void exec(const std::string& sql);  // one or more statements
  std::vector<SqlRow> query(const std::string& sql);
  std::optional<std::string> queryValue(const std::string& sql);  // first column of the only row
  pg_conn* get() const { return conn_; }

 private:
  pg_conn* conn_ = nullptr;
};

// A database of its own on the cluster: CREATE DATABASE rrf_t_<pid>_<n> on construction,
// DROP DATABASE ... WITH (FORCE) on drop() or destruction. Two of them never see each other's tables.
class LabTestDatabase {
 public:
  explicit LabTestDatabase(const LabTestCluster& cluster);
  ~LabTestDatabase();
  LabTestDatabase(const LabTestDatabase&) = delete;
  LabTestDatabase& operator=(const LabTestDatabase&) = delete;

  const std::string& name() const { return name_; }
  // The superuser's conninfo (Unix socket) with dbname this database.
  const std::string& conninfo() const { return conninfo_; }
  // As the superuser in this database (one connection, kept open and reopened when it broke).
  void exec(const std::string& sql);
  std::vector<SqlRow> query(const std::string& sql);
  std::optional<std::string> queryValue(const std::string& sql);
  // Closes the kept connection (before a server stop).
  void disconnect();
  // Drops the database now; throws LabTestServerError when that fails.
  void drop();

 private:
  PgConnection& connection();

  std::string admin_conninfo_;  // the cluster's superuser conninfo as given (maintenance database)
  std::string name_;
  std::string conninfo_;
  std::unique_ptr<PgConnection> conn_;
  bool dropped_ = false;
};

// One line of a libpq password file: host:port:database:user:password ("*" matches anything).
struct PasswordEntry {
  std::string host = "*";
  std::string port = "*";
  std::string database = "*";
  std::string user;
  std::string password;
};

// The fixture. SetUp skips the test when RRF_TEST_LAB_STORE is unset (saying how to start a
// cluster) or fails it when RRF_TEST_LAB_STORE_REQUIRED=1; it fails the test when the server does
// not answer. A fixture deriving from it calls LabTestServer::SetUp() first and returns when
// IsSkipped() || HasFatalFailure().
class LabTestServer : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  const LabTestCluster& cluster() const { return cluster_; }
  // The test's fresh database (throws LabTestServerError when SetUp skipped or failed).
  LabTestDatabase& database();
  const std::string& databaseName() const;
  // Superuser (Unix socket, trust) conninfo of the fresh database.
  const std::string& conninfo() const;
  // TCP conninfo (password authentication) of the fresh database as user; with passfile=FILE when
  // passfile is given (else libpq reads PGPASSFILE or ~/.pgpass).
  std::string tcpConninfo(const std::string& user, const std::string& passfile = {}) const;
  // RRF_TEST_LAB_STORE_TCP's host and port.
  std::string tcpHost() const;
  std::string tcpPort() const;

  // As the superuser in the fresh database (set-up, corrupting rows).
  void exec(const std::string& sql) { database().exec(sql); }
  std::vector<SqlRow> query(const std::string& sql) { return database().query(sql); }
  std::optional<std::string> queryValue(const std::string& sql) { return database().queryValue(sql); }
  // As the superuser in the maintenance database (cluster-wide statements).
  void execOnCluster(const std::string& sql);

  // CREATE ROLE <unique name> LOGIN PASSWORD ... [options]: the name is rrf_r_<pid>_<n>_<prefix>,
  // dropped in TearDown (after the database). Returns the name.
  std::string createLoginRole(const std::string& prefix, const std::string& password, const std::string& options = {});
  // A LOGIN role of exactly this name, created if missing (cluster-wide, never dropped), password set.
  void ensureLoginRole(const std::string& name, const std::string& password);

  // Writes a libpq password file (mode 0600, in a directory of the test's, removed in TearDown).
  std::string writePasswordFile(const std::vector<PasswordEntry>& entries);
  // One line for user on the TCP host and port, any database.
  std::string writePasswordFile(const std::string& user, const std::string& password);
  // Sets PGPASSFILE to path until TearDown.
  void usePasswordFile(const std::string& path);

  // The cluster script's stop-immediate (a server crash) and restart (crash recovery); the fresh
  // database's kept connection is closed first. canControlServer(): RRF_TEST_PG_CLUSTER and
  // RRF_TEST_PG_DIR are set. Throw LabTestServerError when the script fails or cannot be run.
  bool canControlServer() const;
  void stopImmediate();
  void restart();

 private:
  const LabTestDatabase& databaseChecked() const;
  std::string tcpBase() const;
  void runClusterScript(const std::string& action);

  LabTestCluster cluster_;
  std::unique_ptr<LabTestDatabase> database_;
  std::vector<std::string> roles_;
  std::string passfile_dir_;
  std::vector<std::string> passfiles_;
  bool pgpassfile_set_ = false;
  std::optional<std::string> old_pgpassfile_;
};

}  // namespace rrf::test
