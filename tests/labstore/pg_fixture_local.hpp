#pragma once
// A fresh PostgreSQL database per test, on the cluster RRF_TEST_LAB_STORE names (a superuser's
// connection string or URI, e.g. "host=/tmp/pg port=55499 user=rrf_ci dbname=postgres"). Without it
// the tests skip, unless RRF_TEST_LAB_STORE_REQUIRED=1, when they fail. The cluster must let the
// test's login roles in without a password (a throwaway cluster with trust authentication).
//
// Each test gets its own database and its own login roles (the names carry the database's suffix,
// since roles are cluster-wide); both are dropped afterwards. The group roles rrf_operator,
// rrf_analyst and rrf_admin stay (initLabStore makes them when missing).
#include <gtest/gtest.h>
#include <libpq-fe.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rrf::labtest {

inline std::optional<std::string> superuserLocation() {
  const char* s = std::getenv("RRF_TEST_LAB_STORE");
  if (s == nullptr || *s == '\0') return std::nullopt;
  return std::string(s);
}

inline bool labStoreRequired() {
  const char* s = std::getenv("RRF_TEST_LAB_STORE_REQUIRED");
  return s != nullptr && std::string_view(s) == "1";
}

// A key=value connection string: the base one's settings with the given keys replaced.
inline std::string withKeys(const std::string& base, const std::vector<std::pair<std::string, std::string>>& keys) {
  char* err = nullptr;
  PQconninfoOption* opts = PQconninfoParse(base.c_str(), &err);
  if (opts == nullptr) {
    PQfreemem(err);
    return {};
  }
  const auto quote = [](const std::string& v) {
    std::string q = "'";
    for (const char c : v) {
      if (c == '\'' || c == '\\') q += '\\';
      q += c;
    }
    return q + "'";
  };
  std::string out;
  for (const PQconninfoOption* o = opts; o->keyword != nullptr; ++o) {
    bool replaced = false;
    for (const auto& kv : keys) replaced = replaced || kv.first == o->keyword;
    if (!replaced && o->val != nullptr) out += std::string(o->keyword) + "=" + quote(o->val) + " ";
  }
  PQconninfoFree(opts);
  for (const auto& kv : keys) out += kv.first + "=" + quote(kv.second) + " ";
  if (!out.empty()) out.pop_back();
  return out;
}

// What a raw SQL statement did.
struct RawResult {
  bool ok = false;
  std::string sqlstate;  // on failure
  std::string message;
  long affected = 0;
  std::vector<std::vector<std::string>> rows;  // text format; NULL reads as "<null>"
};

// A plain libpq connection for the tests' own SQL (as the superuser or as one of the test's roles).
class RawConn {
 public:
  explicit RawConn(const std::string& location) : c_(PQconnectdb(location.c_str())) {
    PQsetNoticeProcessor(
        c_, [](void*, const char*) {}, nullptr);  // "does not exist, skipping"
  }
  ~RawConn() { PQfinish(c_); }
  RawConn(const RawConn&) = delete;
  RawConn& operator=(const RawConn&) = delete;
  bool ok() const { return PQstatus(c_) == CONNECTION_OK; }
  std::string error() const { return PQerrorMessage(c_); }

  // Values go as text parameters ($1, $2, ...).
  RawResult run(const std::string& sql, const std::vector<std::string>& params = {}) {
    std::vector<const char*> values;
    for (const std::string& p : params) values.push_back(p.c_str());
    PGresult* r = params.empty() ? PQexec(c_, sql.c_str())
                                 : PQexecParams(c_, sql.c_str(), static_cast<int>(params.size()), nullptr,
                                                values.data(), nullptr, nullptr, 0);
    RawResult out;
    const ExecStatusType st = PQresultStatus(r);
    out.ok = st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK;
    if (!out.ok) {
      const char* s = PQresultErrorField(r, PG_DIAG_SQLSTATE);
      out.sqlstate = s != nullptr ? s : "";
      out.message = PQresultErrorMessage(r);
    } else {
      const char* n = PQcmdTuples(r);
      out.affected = n != nullptr && *n != '\0' ? std::strtol(n, nullptr, 10) : 0;
      for (int i = 0; i < PQntuples(r); ++i) {
        std::vector<std::string> row;
        for (int j = 0; j < PQnfields(r); ++j)
          row.push_back(PQgetisnull(r, i, j) != 0 ? std::string("<null>") : std::string(PQgetvalue(r, i, j)));
        out.rows.push_back(std::move(row));
      }
    }
    PQclear(r);
    return out;
  }
  // The first column of the first row ("" when none; the error message on failure).
  std::string value(const std::string& sql, const std::vector<std::string>& params = {}) {
    const RawResult r = run(sql, params);
    if (!r.ok) return "error: " + r.message;
    return r.rows.empty() || r.rows[0].empty() ? std::string() : r.rows[0][0];
  }

 private:
  PGconn* c_;
};

// The test's database: made in SetUp, dropped (with the test's roles) in TearDown.
class LabDbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto su = superuserLocation();
    if (!su) {
      if (labStoreRequired()) FAIL() << "RRF_TEST_LAB_STORE is not set but RRF_TEST_LAB_STORE_REQUIRED=1";
      GTEST_SKIP() << "RRF_TEST_LAB_STORE (a superuser connection string of a throwaway cluster) is not set";
    }
    superuser_ = *su;
    static std::atomic<int> counter{0};
    suffix_ = "t" + std::to_string(getpid()) + "_" + std::to_string(counter++);
    db_ = "rrf_lab_" + suffix_;
    RawConn admin(superuser_);
    ASSERT_TRUE(admin.ok()) << admin.error();
    admin.run("DROP DATABASE IF EXISTS " + db_ + " WITH (FORCE)");
    const RawResult r = admin.run("CREATE DATABASE " + db_);
    ASSERT_TRUE(r.ok) << r.message;
    created_ = true;
  }

  void TearDown() override {
    if (!created_) return;
    RawConn admin(superuser_);
    admin.run("DROP DATABASE IF EXISTS " + db_ + " WITH (FORCE)");
    for (const std::string& u : users_) admin.run("DROP ROLE IF EXISTS " + u);
  }

  // The test database as the superuser, or as one of the test's roles.
  std::string location(const std::string& user = {}) const {
    std::vector<std::pair<std::string, std::string>> keys{{"dbname", db_}};
    if (!user.empty()) keys.emplace_back("user", user);
    return withKeys(superuser_, keys);
  }
  std::string superuserName() {
    RawConn c(location());
    return c.value("SELECT current_user");
  }
  // A role name of this test's own ("alice" -> "alice_t123_0"), dropped in TearDown.
  std::string userName(const std::string& base) {
    std::string u = base + "_" + suffix_;
    users_.push_back(u);
    return u;
  }

  std::string superuser_, suffix_, db_;
  std::vector<std::string> users_;
  bool created_ = false;
};

}  // namespace rrf::labtest
