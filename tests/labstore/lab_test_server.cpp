#include "lab_test_server.hpp"

#include <fcntl.h>
#include <libpq-fe.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <thread>

extern char** environ;

namespace rrf::test {
namespace {

std::string envOr(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

// Database and role names of this process: rrf_t_<pid>_<n>, rrf_r_<pid>_<n>_...
std::string uniqueSuffix() {
  static std::atomic<unsigned> counter{0};
  return std::to_string(static_cast<long>(::getpid())) + "_" + std::to_string(counter.fetch_add(1));
}

void ignoreNotice(void*, const char*) {}

// A conninfo value: bare when it needs no quotes, else single-quoted with \ and ' escaped.
std::string conninfoQuote(const std::string& v) {
  bool bare = !v.empty();
  for (char c : v) {
    if (c == ' ' || c == '\'' || c == '\\' || c == '=' || c == '\t' || c == '\n') bare = false;
  }
  if (bare) return v;
  std::string out = "'";
  for (char c : v) {
    if (c == '\\' || c == '\'') out += '\\';
    out += c;
  }
  return out + "'";
}

// A password-file field: \ and : escaped.
std::string passfileField(const std::string& v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == ':') out += '\\';
    out += c;
  }
  return out;
}

std::string shortSql(const std::string& sql) { return sql.size() <= 200 ? sql : sql.substr(0, 200) + "..."; }

struct ResultDeleter {
  void operator()(PGresult* r) const { PQclear(r); }
};
using Result = std::unique_ptr<PGresult, ResultDeleter>;

Result run(PGconn* conn, const std::string& sql, bool want_rows) {
  Result r(PQexec(conn, sql.c_str()));
  const ExecStatusType st = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
  const bool ok = st == PGRES_TUPLES_OK || (!want_rows && st == PGRES_COMMAND_OK);
  if (!ok) {
    std::string msg = r ? PQresultErrorMessage(r.get()) : PQerrorMessage(conn);
    if (msg.empty()) msg = std::string("unexpected result ") + PQresStatus(st);
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    throw LabTestServerError("lab test server: " + msg + " (SQL: " + shortSql(sql) + ")");
  }
  return r;
}

}  // namespace

// --- LabTestCluster ----------------------------------------------------------------------------

LabTestCluster LabTestCluster::fromEnvironment() {
  LabTestCluster c;
  c.conninfo = envOr("RRF_TEST_LAB_STORE");
  c.tcp_conninfo = envOr("RRF_TEST_LAB_STORE_TCP");
  c.script = envOr("RRF_TEST_PG_CLUSTER");
  c.dir = envOr("RRF_TEST_PG_DIR");
  const std::string req = envOr("RRF_TEST_LAB_STORE_REQUIRED");
  c.required = !req.empty() && req != "0";
  return c;
}

std::string LabTestCluster::howToStart() {
  return "start a throwaway cluster with\n"
         "  eval \"$(bash scripts/pg-test-cluster.sh start /tmp/rrf-pg)\"\n"
         "run the tests again (ctest -L labstore), then\n"
         "  bash scripts/pg-test-cluster.sh stop /tmp/rrf-pg\n"
         "(or set RRF_TEST_LAB_STORE to a superuser's conninfo)";
}

// --- conninfo and SQL quoting ------------------------------------------------------------------

std::string conninfoWith(const std::string& conninfo, const std::vector<std::pair<std::string, std::string>>& params) {
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(conninfo.c_str(), &err);
  if (!opts) {
    std::string msg = err ? err : "out of memory";
    PQfreemem(err);
    throw LabTestServerError("lab test server: cannot parse conninfo: " + msg);
  }
  std::vector<std::pair<std::string, std::string>> kv;
  for (PQconninfoOption* o = opts; o->keyword; ++o) {
    if (o->val) kv.emplace_back(o->keyword, o->val);
  }
  PQconninfoFree(opts);
  for (const auto& [key, value] : params) {
    bool replaced = false;
    for (auto& [k, v] : kv) {
      if (k == key) {
        v = value;
        replaced = true;
      }
    }
    if (!replaced) kv.emplace_back(key, value);
  }
  std::string out;
  for (const auto& [k, v] : kv) {
    if (!out.empty()) out += ' ';
    out += k + "=" + conninfoQuote(v);
  }
  return out;
}

std::string conninfoValue(const std::string& conninfo, const std::string& keyword) {
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(conninfo.c_str(), &err);
  if (!opts) {
    PQfreemem(err);
    return {};
  }
  std::string value;
  for (PQconninfoOption* o = opts; o->keyword; ++o) {
    if (keyword == o->keyword && o->val) value = o->val;
  }
  PQconninfoFree(opts);
  return value;
}

std::string quoteIdentifier(const std::string& name) {
  std::string out = "\"";
  for (char c : name) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string quoteLiteral(const std::string& value) {
  // E'' so that a backslash means the same whatever standard_conforming_strings says.
  std::string out = "E'";
  for (char c : value) {
    if (c == '\'' || c == '\\') out += c;
    out += c;
  }
  return out + "'";
}

// --- PgConnection ------------------------------------------------------------------------------

PgConnection::PgConnection(const std::string& conninfo) : conn_(PQconnectdb(conninfo.c_str())) {
  if (!conn_ || PQstatus(conn_) != CONNECTION_OK) {
    std::string msg = conn_ ? PQerrorMessage(conn_) : "out of memory";
    while (!msg.empty() && msg.back() == '\n') msg.pop_back();
    PQfinish(conn_);
    conn_ = nullptr;
    throw LabTestServerError("lab test server: cannot connect: " + msg);
  }
  PQsetNoticeProcessor(conn_, ignoreNotice, nullptr);
}

PgConnection::~PgConnection() { PQfinish(conn_); }

void PgConnection::exec(const std::string& sql) { run(conn_, sql, false); }

std::vector<SqlRow> PgConnection::query(const std::string& sql) {
  Result r = run(conn_, sql, false);
  std::vector<SqlRow> rows;
  if (PQresultStatus(r.get()) != PGRES_TUPLES_OK) return rows;
  const int n = PQntuples(r.get());
  const int cols = PQnfields(r.get());
  rows.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    SqlRow row;
    row.reserve(static_cast<std::size_t>(cols));
    for (int j = 0; j < cols; ++j) {
      if (PQgetisnull(r.get(), i, j)) {
        row.emplace_back(std::nullopt);
      } else {
        row.emplace_back(std::string(PQgetvalue(r.get(), i, j), static_cast<std::size_t>(PQgetlength(r.get(), i, j))));
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

std::optional<std::string> PgConnection::queryValue(const std::string& sql) {
  auto rows = query(sql);
  if (rows.size() != 1 || rows[0].empty()) {
    throw LabTestServerError("lab test server: expected one row, got " + std::to_string(rows.size()) +
                             " (SQL: " + shortSql(sql) + ")");
  }
  return rows[0][0];
}

// --- LabTestDatabase ---------------------------------------------------------------------------

namespace {
std::string adminConninfo(const std::string& conninfo) {
  std::vector<std::pair<std::string, std::string>> params{{"application_name", "rrf_labstore_tests"}};
  if (conninfoValue(conninfo, "connect_timeout").empty()) params.emplace_back("connect_timeout", "10");
  return conninfoWith(conninfo, params);
}
}  // namespace

LabTestDatabase::LabTestDatabase(const LabTestCluster& cluster)
    : admin_conninfo_(adminConninfo(cluster.conninfo)), name_("rrf_t_" + uniqueSuffix()) {
  conninfo_ = conninfoWith(cluster.conninfo, {{"dbname", name_}});
  PgConnection admin(admin_conninfo_);
  // A database of this name can only be left over from a dead process that had this pid.
  admin.exec("DROP DATABASE IF EXISTS " + quoteIdentifier(name_) + " WITH (FORCE)");
  admin.exec("CREATE DATABASE " + quoteIdentifier(name_) + " TEMPLATE template0");
}

LabTestDatabase::~LabTestDatabase() {
  try {
    drop();
  } catch (const std::exception& e) {
    std::cerr << "lab test server: database " << name_ << " not dropped: " << e.what() << "\n";
  }
}

PgConnection& LabTestDatabase::connection() {
  if (dropped_) throw LabTestServerError("lab test server: database " + name_ + " was dropped");
  if (conn_ && PQstatus(conn_->get()) != CONNECTION_OK) conn_.reset();
  if (!conn_) {
    std::vector<std::pair<std::string, std::string>> params{{"dbname", name_}};
    conn_ = std::make_unique<PgConnection>(conninfoWith(admin_conninfo_, params));
  }
  return *conn_;
}

void LabTestDatabase::exec(const std::string& sql) { connection().exec(sql); }

std::vector<SqlRow> LabTestDatabase::query(const std::string& sql) { return connection().query(sql); }

std::optional<std::string> LabTestDatabase::queryValue(const std::string& sql) { return connection().queryValue(sql); }

void LabTestDatabase::disconnect() { conn_.reset(); }

void LabTestDatabase::drop() {
  if (dropped_) return;
  conn_.reset();
  PgConnection admin(admin_conninfo_);
  admin.exec("DROP DATABASE IF EXISTS " + quoteIdentifier(name_) + " WITH (FORCE)");
  dropped_ = true;
}

// --- LabTestServer -----------------------------------------------------------------------------

void LabTestServer::SetUp() {
  cluster_ = LabTestCluster::fromEnvironment();
  if (cluster_.conninfo.empty()) {
    if (cluster_.required) {
      FAIL() << "RRF_TEST_LAB_STORE is not set but RRF_TEST_LAB_STORE_REQUIRED=1: the lab store tests need "
                "their PostgreSQL server; "
             << LabTestCluster::howToStart();
    }
    GTEST_SKIP() << "no PostgreSQL server for the lab store tests (RRF_TEST_LAB_STORE is not set); "
                 << LabTestCluster::howToStart();
  }
  try {
    database_ = std::make_unique<LabTestDatabase>(cluster_);
  } catch (const LabTestServerError& e) {
    FAIL() << "the lab store tests' PostgreSQL server (RRF_TEST_LAB_STORE=\"" << cluster_.conninfo
           << "\") gives no fresh database: " << e.what();
  }
}

void LabTestServer::TearDown() {
  if (pgpassfile_set_) {
    if (old_pgpassfile_) {
      ::setenv("PGPASSFILE", old_pgpassfile_->c_str(), 1);
    } else {
      ::unsetenv("PGPASSFILE");
    }
    pgpassfile_set_ = false;
  }
  if (database_) {
    try {
      database_->drop();
    } catch (const LabTestServerError& e) {
      ADD_FAILURE() << "the test's database " << database_->name() << " could not be dropped: " << e.what();
    }
    database_.reset();
  }
  if (!roles_.empty()) {
    try {
      PgConnection admin(adminConninfo(cluster_.conninfo));
      for (const auto& role : roles_) admin.exec("DROP ROLE IF EXISTS " + quoteIdentifier(role));
    } catch (const LabTestServerError& e) {
      std::cerr << "lab test server: roles of the test left behind: " << e.what() << "\n";
    }
    roles_.clear();
  }
  if (!passfile_dir_.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(passfile_dir_, ec);
    passfile_dir_.clear();
    passfiles_.clear();
  }
}

namespace {
LabTestServerError noDatabase() {
  return LabTestServerError("lab test server: the test has no database (LabTestServer::SetUp skipped or failed)");
}
}  // namespace

const LabTestDatabase& LabTestServer::databaseChecked() const {
  if (!database_) throw noDatabase();
  return *database_;
}

LabTestDatabase& LabTestServer::database() {
  if (!database_) throw noDatabase();
  return *database_;
}

const std::string& LabTestServer::databaseName() const { return databaseChecked().name(); }

const std::string& LabTestServer::conninfo() const { return databaseChecked().conninfo(); }

// RRF_TEST_LAB_STORE_TCP, else 127.0.0.1 on RRF_TEST_LAB_STORE's port.
std::string LabTestServer::tcpBase() const {
  if (!cluster_.tcp_conninfo.empty()) return cluster_.tcp_conninfo;
  std::string base = "host=127.0.0.1";
  const std::string port = conninfoValue(cluster_.conninfo, "port");
  if (!port.empty()) base += " port=" + port;
  return base;
}

std::string LabTestServer::tcpConninfo(const std::string& user, const std::string& passfile) const {
  std::vector<std::pair<std::string, std::string>> params{{"dbname", databaseName()}, {"user", user}};
  if (!passfile.empty()) params.emplace_back("passfile", passfile);
  return conninfoWith(tcpBase(), params);
}

std::string LabTestServer::tcpHost() const {
  const std::string host = conninfoValue(tcpBase(), "host");
  return host.empty() ? conninfoValue(tcpBase(), "hostaddr") : host;
}

std::string LabTestServer::tcpPort() const {
  const std::string port = conninfoValue(tcpBase(), "port");
  return port.empty() ? std::string("5432") : port;
}

void LabTestServer::execOnCluster(const std::string& sql) {
  PgConnection admin(adminConninfo(cluster_.conninfo));
  admin.exec(sql);
}

std::string LabTestServer::createLoginRole(const std::string& prefix, const std::string& password,
                                           const std::string& options) {
  std::string clean;
  for (char c : prefix) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '_') clean += static_cast<char>(std::tolower(u));
  }
  std::string name = "rrf_r_" + uniqueSuffix() + (clean.empty() ? "" : "_" + clean);
  if (name.size() > 63) name.resize(63);
  roles_.push_back(name);
  execOnCluster("CREATE ROLE " + quoteIdentifier(name) + " LOGIN PASSWORD " + quoteLiteral(password) +
                (options.empty() ? "" : " " + options));
  return name;
}

void LabTestServer::ensureLoginRole(const std::string& name, const std::string& password) {
  const std::string sql =
      "DO $rrf$ BEGIN\n"
      "  IF NOT EXISTS (SELECT FROM pg_roles WHERE rolname = " +
      quoteLiteral(name) +
      ") THEN\n"
      "    CREATE ROLE " +
      quoteIdentifier(name) +
      " LOGIN;\n"
      "  END IF;\n"
      "EXCEPTION WHEN duplicate_object OR unique_violation THEN NULL;\n"
      "END $rrf$;\n"
      "ALTER ROLE " +
      quoteIdentifier(name) + " LOGIN PASSWORD " + quoteLiteral(password);
  // Two tests doing this at once may collide on the role's row ("tuple concurrently updated").
  for (int attempt = 0;; ++attempt) {
    try {
      execOnCluster(sql);
      return;
    } catch (const LabTestServerError&) {
      if (attempt >= 4) throw;
      std::this_thread::sleep_for(std::chrono::milliseconds(50 * (attempt + 1)));
    }
  }
}

std::string LabTestServer::writePasswordFile(const std::vector<PasswordEntry>& entries) {
  if (passfile_dir_.empty()) {
    std::string templ = ::testing::TempDir() + "rrf_pgpass_XXXXXX";
    if (!::mkdtemp(templ.data())) {
      throw LabTestServerError("lab test server: mkdtemp " + templ + ": " + std::strerror(errno));
    }
    passfile_dir_ = templ;
  }
  const std::string path = passfile_dir_ + "/pgpass" + std::to_string(passfiles_.size());
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) throw LabTestServerError("lab test server: create " + path + ": " + std::strerror(errno));
  passfiles_.push_back(path);
  std::string text;
  for (const auto& e : entries) {
    text += passfileField(e.host) + ":" + passfileField(e.port) + ":" + passfileField(e.database) + ":" +
            passfileField(e.user) + ":" + passfileField(e.password) + "\n";
  }
  bool ok = ::fchmod(fd, 0600) == 0;  // whatever the umask: libpq ignores a file others may read
  std::size_t done = 0;
  while (ok && done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  const int saved = errno;
  ::close(fd);
  if (!ok) throw LabTestServerError("lab test server: write " + path + ": " + std::strerror(saved));
  return path;
}

std::string LabTestServer::writePasswordFile(const std::string& user, const std::string& password) {
  PasswordEntry e;
  e.host = tcpHost().empty() ? std::string("*") : tcpHost();
  e.port = tcpPort();
  e.user = user;
  e.password = password;
  return writePasswordFile(std::vector<PasswordEntry>{e});
}

void LabTestServer::usePasswordFile(const std::string& path) {
  if (!pgpassfile_set_) {
    const char* old = std::getenv("PGPASSFILE");
    old_pgpassfile_ = old ? std::optional<std::string>(old) : std::nullopt;
    pgpassfile_set_ = true;
  }
  ::setenv("PGPASSFILE", path.c_str(), 1);
}

bool LabTestServer::canControlServer() const { return !cluster_.script.empty() && !cluster_.dir.empty(); }

void LabTestServer::stopImmediate() {
  if (database_) database_->disconnect();
  runClusterScript("stop-immediate");
}

void LabTestServer::restart() { runClusterScript("restart"); }

void LabTestServer::runClusterScript(const std::string& action) {
  if (!canControlServer()) {
    throw LabTestServerError(
        "lab test server: RRF_TEST_PG_CLUSTER and RRF_TEST_PG_DIR are not set, so the server "
        "cannot be stopped or restarted (scripts/pg-test-cluster.sh sets them)");
  }
  // RRF_TEST_PG_CLUSTER is a command ("bash .../pg-test-cluster.sh"): the shell splits it; the action
  // and the directory go in as arguments, unsplit.
  const std::string command = cluster_.script + " \"$1\" \"$2\"";
  std::vector<std::string> args{"sh", "-c", command, "sh", action, cluster_.dir};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), environ);
  if (rc != 0) throw LabTestServerError("lab test server: cannot run /bin/sh: " + std::string(std::strerror(rc)));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw LabTestServerError("lab test server: waitpid: " + std::string(std::strerror(errno)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw LabTestServerError("lab test server: '" + cluster_.script + " " + action + " " + cluster_.dir +
                             "' failed (status " + std::to_string(status) + ")");
  }
}

}  // namespace rrf::test
