// Logging in to the lab store with a password, through the public API (TrialStore::open): the password
// lives only in libpq's password file (PGPASSFILE or passfile=) or comes with a service file; a wrong
// or missing one is refused as CannotOpen without repeating it, and a location holding one is refused
// before connecting.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "../core/trial/store/store_test_support.hpp"
#include "lab_test_data.hpp"
#include "lab_test_server.hpp"
#include "trial/store/lab_admin.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using labtest::errorOf;
using Kind = TrialStoreError::Kind;

// The operator's password: distinctive, so that a message repeating it is easy to tell.
constexpr const char* kPassword = "Op-pw_7qZ!s3cr3t";

class LabPasswordsTest : public test::LabTestServer {
 protected:
  void SetUp() override {
    LabTestServer::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    // Only what a test gives libpq counts: no password, service or service file from the environment.
    setEnv("PGPASSWORD", std::nullopt);
    setEnv("PGSERVICE", std::nullopt);
    setEnv("PGSERVICEFILE", std::nullopt);
    initLabStore(conninfo());
    operator_ = createLoginRole("op", kPassword);
    addLabUser(conninfo(), operator_, LabRole::Operator);
  }

  void TearDown() override {
    for (auto it = saved_env_.rbegin(); it != saved_env_.rend(); ++it) {
      if (it->second) {
        ::setenv(it->first.c_str(), it->second->c_str(), 1);
      } else {
        ::unsetenv(it->first.c_str());
      }
    }
    saved_env_.clear();
    LabTestServer::TearDown();
  }

  // Sets (or, with nullopt, unsets) an environment variable until TearDown.
  void setEnv(const std::string& name, const std::optional<std::string>& value) {
    const char* old = std::getenv(name.c_str());
    saved_env_.emplace_back(name, old != nullptr ? std::optional<std::string>(old) : std::nullopt);
    if (value) {
      ::setenv(name.c_str(), value->c_str(), 1);
    } else {
      ::unsetenv(name.c_str());
    }
  }

  // A rig's workspace with one finished trial of synthetic samples.
  TrialStore makeWorkspace(TrialId& id) {
    TrialStore ws = TrialStore::open(dir_ / "rig.rrfw");
    TrialMeta m = test::sampleMeta();
    m.notes = "pushed with a password";
    id = ws.beginTrial(m);
    const auto samples = test::syntheticSamples(0, 1500);
    ws.appendSamples(id, samples.data(), samples.size());
    ws.finishTrial(id);
    return ws;
  }

  // The refusal of a login at location: CannotOpen, saying authentication failed, never repeating a
  // password.
  void expectAuthenticationRefused(const std::string& location, const std::string& wrong_password = {}) {
    const TrialStoreError e = errorOf([&] { TrialStore::open(location); });
    EXPECT_EQ(e.kind(), Kind::CannotOpen) << e.what();
    const std::string msg = e.what();
    EXPECT_NE(msg.find("authentication failed"), std::string::npos) << msg;
    EXPECT_NE(msg.find(operator_), std::string::npos) << msg;
    EXPECT_EQ(msg.find(kPassword), std::string::npos) << msg;
    if (!wrong_password.empty()) {
      EXPECT_EQ(msg.find(wrong_password), std::string::npos) << msg;
    }
  }

  std::string operator_;
  test::TempDir dir_;
  std::vector<std::pair<std::string, std::optional<std::string>>> saved_env_;
};

TEST_F(LabPasswordsTest, AnOperatorWithThePasswordInPGPASSFILEListsAndPushesOverTcp) {
  usePasswordFile(writePasswordFile(operator_, kPassword));
  const std::string location = tcpConninfo(operator_);
  ASSERT_EQ(location.find(kPassword), std::string::npos) << location;
  TrialStore lab = TrialStore::open(location);
  EXPECT_TRUE(lab.isLabStore());
  EXPECT_NE(lab.describe().find(operator_), std::string::npos) << lab.describe();
  EXPECT_TRUE(lab.listTrials().empty());

  TrialId local{};
  const TrialStore ws = makeWorkspace(local);
  const TrialId remote = lab.copyTrialFrom(ws, local);
  const auto list = lab.listTrials();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].id, remote);
  EXPECT_EQ(list[0].trial_uid, ws.meta(local).trial_uid);
  EXPECT_EQ(list[0].recorded_by, operator_);
  EXPECT_EQ(list[0].sample_count, 1500u);
  EXPECT_EQ(lab.importedContentHash(remote), ws.contentHash(local));
  // The server agrees on who pushed it, and the login came over TCP (a client address).
  EXPECT_EQ(queryValue("SELECT recorded_by FROM trials"), operator_);
  EXPECT_EQ(queryValue("SELECT count(*) FROM pg_stat_activity WHERE usename = " + test::quoteLiteral(operator_) +
                       " AND client_addr IS NOT NULL"),
            "1");
  // Pushing again stores it once.
  EXPECT_EQ(lab.copyTrialFrom(ws, local), remote);
  EXPECT_EQ(lab.listTrials().size(), 1u);
}

TEST_F(LabPasswordsTest, AnOperatorWithThePasswordInAPassfileOfTheLocationListsAndPushes) {
  const std::string location = tcpConninfo(operator_, writePasswordFile(operator_, kPassword));
  ASSERT_EQ(location.find(kPassword), std::string::npos) << location;
  TrialStore lab = TrialStore::open(location);
  EXPECT_TRUE(lab.listTrials().empty());
  TrialId local{};
  const TrialStore ws = makeWorkspace(local);
  const TrialId remote = lab.copyTrialFrom(ws, local);
  ASSERT_EQ(lab.listTrials().size(), 1u);
  EXPECT_EQ(lab.meta(remote).recorded_by, operator_);
}

TEST_F(LabPasswordsTest, AWrongPasswordInThePasswordFileCannotOpenWithoutRepeatingIt) {
  const std::string wrong = "Wrong-pw_4kX!guess";
  usePasswordFile(writePasswordFile(operator_, wrong));
  expectAuthenticationRefused(tcpConninfo(operator_), wrong);
  // The same through passfile= in the location.
  expectAuthenticationRefused(tcpConninfo(operator_, writePasswordFile(operator_, wrong)), wrong);
}

TEST_F(LabPasswordsTest, NoPasswordFileCannotOpenRatherThanHanging) {
  // PGPASSFILE naming a file that does not exist: libpq has no password (and ~/.pgpass is not read).
  const std::filesystem::path missing = dir_ / "no-such-pgpass";
  usePasswordFile(missing.string());
  const auto start = std::chrono::steady_clock::now();
  expectAuthenticationRefused(tcpConninfo(operator_));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  EXPECT_FALSE(std::filesystem::exists(missing));
}

TEST_F(LabPasswordsTest, ALocationHoldingThePasswordIsRefusedPointingToThePasswordFile) {
  // The right password: the refusal is the location's, not the server's.
  const std::vector<std::string> locations{
      "postgresql://" + operator_ + ":" + kPassword + "@" + tcpHost() + ":" + tcpPort() + "/" + databaseName(),
      tcpConninfo(operator_) + " password=" + kPassword,
  };
  for (const std::string& location : locations) {
    SCOPED_TRACE(location);
    const TrialStoreError e = errorOf([&] { TrialStore::open(location); });
    EXPECT_EQ(e.kind(), Kind::InvalidArgument) << e.what();
    const std::string msg = e.what();
    EXPECT_EQ(msg.find(kPassword), std::string::npos) << msg;
    EXPECT_NE(msg.find(".pgpass"), std::string::npos) << msg;
    EXPECT_NE(msg.find("PGPASSFILE"), std::string::npos) << msg;
  }
}

TEST_F(LabPasswordsTest, AServiceFileGivesTheConnection) {
  usePasswordFile(writePasswordFile(operator_, kPassword));
  const std::filesystem::path services = dir_ / "pg_service.conf";
  {
    std::ofstream out(services);
    out << "[rrf-other]\nhost=db.invalid\ndbname=nothing\n\n"
        << "[rrf-test]\nhost=" << tcpHost() << "\nport=" << tcpPort() << "\ndbname=" << databaseName()
        << "\nuser=" << operator_ << "\n";
    ASSERT_TRUE(out.good());
  }
  setEnv("PGSERVICEFILE", services.string());
  TrialStore lab = TrialStore::open("service=rrf-test");
  EXPECT_TRUE(lab.isLabStore());
  const std::string d = lab.describe();
  EXPECT_NE(d.find(operator_), std::string::npos) << d;
  EXPECT_NE(d.find(databaseName()), std::string::npos) << d;
  EXPECT_TRUE(lab.listTrials().empty());
  TrialId local{};
  const TrialStore ws = makeWorkspace(local);
  const TrialId remote = lab.copyTrialFrom(ws, local);
  EXPECT_EQ(lab.meta(remote).recorded_by, operator_);
  EXPECT_EQ(queryValue("SELECT count(*) FROM trials"), "1");
}

}  // namespace
}  // namespace rrf
