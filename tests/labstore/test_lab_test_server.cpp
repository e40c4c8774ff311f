// The lab store tests' server itself (lab_test_server.hpp): a fresh database per test, separate from
// every other, password files over TCP, and a server crash with its restart.
#include <libpq-fe.h>
#include <sys/stat.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <string>

#include "lab_test_server.hpp"

namespace rrf::test {
namespace {

struct ConnDeleter {
  void operator()(PGconn* c) const { PQfinish(c); }
};
using Conn = std::unique_ptr<PGconn, ConnDeleter>;

Conn connect(const std::string& conninfo) { return Conn(PQconnectdb(conninfo.c_str())); }

std::string scalar(PGconn* c, const char* sql) {
  PGresult* r = PQexec(c, sql);
  std::string v;
  if (PQresultStatus(r) == PGRES_TUPLES_OK && PQntuples(r) == 1) v = PQgetvalue(r, 0, 0);
  PQclear(r);
  return v;
}

using LabTestServerSmoke = LabTestServer;

TEST_F(LabTestServerSmoke, ConnectsToItsFreshDatabaseAndCreatesATable) {
  EXPECT_THAT(databaseName(), ::testing::StartsWith("rrf_t_"));
  EXPECT_EQ(queryValue("SELECT current_database()"), databaseName());
  EXPECT_EQ(queryValue("SELECT count(*) FROM pg_tables WHERE schemaname = 'public'"), "0");

  exec("CREATE TABLE t (id int PRIMARY KEY, v text); INSERT INTO t VALUES (1, 'one'), (2, NULL)");
  const auto rows = query("SELECT id, v FROM t ORDER BY id");
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0][1], "one");
  EXPECT_EQ(rows[1][1], std::nullopt);

  // The conninfo is the superuser's, for code under test to connect with.
  Conn c = connect(conninfo());
  ASSERT_EQ(PQstatus(c.get()), CONNECTION_OK) << PQerrorMessage(c.get());
  EXPECT_EQ(scalar(c.get(), "SELECT current_database()"), databaseName());
  EXPECT_EQ(scalar(c.get(), "SELECT count(*) FROM t"), "2");
  EXPECT_EQ(scalar(c.get(), "SELECT rolsuper::text FROM pg_roles WHERE rolname = current_user"), "true");

  EXPECT_THROW(exec("SELECT * FROM no_such_table"), LabTestServerError);
}

TEST_F(LabTestServerSmoke, DatabasesOfTwoTestsAreSeparate) {
  // Another test's database, made the same way (each ctest case is a process with a LabTestDatabase).
  LabTestDatabase other(cluster());
  EXPECT_NE(other.name(), databaseName());
  exec("CREATE TABLE mine (x int)");
  other.exec("CREATE TABLE theirs (y int)");
  EXPECT_EQ(queryValue("SELECT to_regclass('theirs') IS NULL"), "t");
  EXPECT_EQ(other.queryValue("SELECT to_regclass('mine') IS NULL"), "t");
  EXPECT_EQ(other.queryValue("SELECT current_database()"), other.name());

  const std::string name = other.name();
  other.drop();
  EXPECT_EQ(queryValue("SELECT count(*) FROM pg_database WHERE datname = " + quoteLiteral(name)), "0");
  EXPECT_EQ(queryValue("SELECT count(*) FROM pg_database WHERE datname = " + quoteLiteral(databaseName())), "1");
}

TEST_F(LabTestServerSmoke, PasswordFileOverTcp) {
  const std::string password = "s3cret: with \\ and 'quotes'";
  const std::string role = createLoginRole("smoke", password);
  const std::string passfile = writePasswordFile(role, password);

  struct stat st {};
  ASSERT_EQ(::stat(passfile.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);

  // With the file: in, over TCP, as the role.
  Conn c = connect(tcpConninfo(role, passfile));
  ASSERT_EQ(PQstatus(c.get()), CONNECTION_OK) << PQerrorMessage(c.get());
  EXPECT_EQ(scalar(c.get(), "SELECT current_user"), role);
  EXPECT_EQ(scalar(c.get(), "SELECT current_database()"), databaseName());
  EXPECT_EQ(scalar(c.get(), "SELECT inet_client_addr() IS NOT NULL"), "t");  // TCP, not the socket
  EXPECT_TRUE(PQconnectionUsedPassword(c.get()));

  // Through PGPASSFILE as well.
  usePasswordFile(passfile);
  Conn viaEnv = connect(tcpConninfo(role));
  EXPECT_EQ(PQstatus(viaEnv.get()), CONNECTION_OK) << PQerrorMessage(viaEnv.get());

  // Without a password, or with a wrong one: refused.
  Conn none = connect(tcpConninfo(role, passfile + ".missing"));
  EXPECT_EQ(PQstatus(none.get()), CONNECTION_BAD);
  EXPECT_TRUE(PQconnectionNeedsPassword(none.get()));
  PasswordEntry wrong;
  wrong.user = role;
  wrong.password = "wrong";
  Conn bad = connect(tcpConninfo(role, writePasswordFile({wrong})));
  EXPECT_EQ(PQstatus(bad.get()), CONNECTION_BAD);
  EXPECT_THAT(PQerrorMessage(bad.get()), ::testing::HasSubstr("password authentication failed"));
}

TEST_F(LabTestServerSmoke, EnsureLoginRoleIsIdempotent) {
  const std::string name = "rrf_smoke_ensured_role";
  ensureLoginRole(name, "first");
  ensureLoginRole(name, "second");
  const std::string passfile = writePasswordFile(name, "second");
  Conn c = connect(tcpConninfo(name, passfile));
  EXPECT_EQ(PQstatus(c.get()), CONNECTION_OK) << PQerrorMessage(c.get());
}

TEST_F(LabTestServerSmoke, ServerStopImmediateThenRestart) {
  ASSERT_TRUE(canControlServer()) << "RRF_TEST_PG_CLUSTER and RRF_TEST_PG_DIR are not set";
  // The cluster runs with synchronous_commit=off (scripts/pg-test-cluster.sh): ask for it on, as the
  // lab store client does, so that the commit survives the crash.
  exec("SET synchronous_commit = on; CREATE TABLE kept (x int); INSERT INTO kept VALUES (42)");
  Conn before = connect(conninfo());
  ASSERT_EQ(PQstatus(before.get()), CONNECTION_OK) << PQerrorMessage(before.get());

  stopImmediate();
  EXPECT_EQ(scalar(before.get(), "SELECT 1"), "");  // the server is gone
  Conn during = connect(conninfo());
  EXPECT_EQ(PQstatus(during.get()), CONNECTION_BAD);

  restart();
  Conn after = connect(conninfo());
  ASSERT_EQ(PQstatus(after.get()), CONNECTION_OK) << PQerrorMessage(after.get());
  EXPECT_EQ(scalar(after.get(), "SELECT x FROM kept"), "42");  // committed before the crash
  EXPECT_EQ(queryValue("SELECT count(*) FROM kept"), "1");     // the helper's connection is reopened
}

TEST(LabTestConninfo, KeywordsAreReplacedOrAddedAndQuoted) {
  const std::string c = conninfoWith("host=/tmp/x port=5 dbname=postgres", {{"dbname", "d b"}, {"user", "it's"}});
  EXPECT_THAT(c, ::testing::HasSubstr("dbname='d b'"));
  EXPECT_THAT(c, ::testing::HasSubstr("user='it\\'s'"));
  EXPECT_EQ(conninfoValue(c, "host"), "/tmp/x");
  EXPECT_EQ(conninfoValue(c, "port"), "5");
  EXPECT_EQ(conninfoValue(c, "dbname"), "d b");
  EXPECT_EQ(conninfoValue(c, "user"), "it's");
  EXPECT_EQ(conninfoValue("postgresql://u@h:7/db", "port"), "7");
  EXPECT_THROW(conninfoWith("not a conninfo", {}), LabTestServerError);
  EXPECT_EQ(quoteIdentifier("a\"b"), "\"a\"\"b\"");
  EXPECT_EQ(quoteLiteral("a'b\\c"), "E'a''b\\\\c'");
}

}  // namespace
}  // namespace rrf::test
