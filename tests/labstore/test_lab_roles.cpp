// The lab store's roles, enforced by the database: through the backend (PermissionDenied) and
// through raw SQL as each role (the server refuses, or its row-level security touches no row).
#include <gtest/gtest.h>

#include <libpq-fe.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "lab_test_data.hpp"
#include "lab_test_server.hpp"
#include "trial/store/lab_admin.hpp"
#include "trial/store/store_backend.hpp"

namespace rrf {
namespace {

using labtest::errorOf;
using store_detail::openPgBackend;
using store_detail::StoreBackend;
using store_detail::TrialCopy;
using Kind = TrialStoreError::Kind;

// What a statement run as one of the lab store's roles did: the server's refusal (SQLSTATE) or the
// rows it touched.
struct SqlOutcome {
  bool ok = false;
  std::string sqlstate;  // on failure
  std::string message;
  long affected = 0;
};

// Runs sql on c, the values as text parameters ($1, $2, ...); a refusal is an outcome, not a throw.
SqlOutcome run(test::PgConnection& c, const std::string& sql, const std::vector<std::string>& params = {}) {
  std::vector<const char*> values;
  for (const std::string& p : params) values.push_back(p.c_str());
  PGresult* r =
      PQexecParams(c.get(), sql.c_str(), static_cast<int>(values.size()), nullptr, values.data(), nullptr, nullptr, 0);
  SqlOutcome out;
  const ExecStatusType st = PQresultStatus(r);
  out.ok = st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK;
  if (out.ok) {
    const char* n = PQcmdTuples(r);
    out.affected = n != nullptr && *n != '\0' ? std::strtol(n, nullptr, 10) : 0;
  } else {
    const char* state = PQresultErrorField(r, PG_DIAG_SQLSTATE);
    out.sqlstate = state != nullptr ? state : "";
    out.message = r != nullptr ? PQresultErrorMessage(r) : PQerrorMessage(c.get());
  }
  PQclear(r);
  return out;
}

class LabRolesTest : public test::LabTestServer {
 protected:
  void SetUp() override {
    LabTestServer::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    initLabStore(location());
    alice_ = userName("alice");
    bob_ = userName("bob");
    ann_ = userName("ann");
    root_ = userName("root");
    addLabUser(location(), alice_, LabRole::Operator);
    addLabUser(location(), bob_, LabRole::Operator);
    addLabUser(location(), ann_, LabRole::Analyst);
    addLabUser(location(), root_, LabRole::Admin);
    // alice pushes a finished trial with batches, events and tags.
    auto a = as(alice_);
    TrialCopy c;
    c.meta = labtest::sampleMeta(1);
    c.meta.status = TrialStatus::Complete;
    c.meta.ended_utc = "2025-02-01T10:00:00.000Z";
    c.meta.end = TrialEnd{TrialOutcome::Completed, TripCause::None, {}};
    c.meta.tags = {"walk"};
    c.events = labtest::awkwardEvents();
    batch_ = labtest::sampleBatch(0, 64);
    c.batches.push_back(batch_.rec);
    c.batch_data.push_back(batch_.bytes);
    trial_ = a->importTrial(c, "hash");
  }

  // The test's login roles go after its database.
  void TearDown() override {
    LabTestServer::TearDown();
    for (const std::string& u : users_) {
      try {
        execOnCluster("DROP ROLE IF EXISTS " + test::quoteIdentifier(u));
      } catch (const test::LabTestServerError& e) {
        ADD_FAILURE() << "the test's role " << u << " could not be dropped: " << e.what();
      }
    }
  }

  // The test's database as the superuser, or as one of the test's roles (Unix socket, trust
  // authentication in the test cluster).
  std::string location(const std::string& user = {}) const {
    return user.empty() ? conninfo() : test::conninfoWith(conninfo(), {{"user", user}});
  }
  // A role name of this test's own ("alice" -> "alice_rrf_t_123_0"), dropped in TearDown. addLabUser
  // creates the role (without a password).
  std::string userName(const std::string& base) {
    users_.push_back(base + "_" + databaseName());
    return users_.back();
  }
  // The first column of the only row, as the superuser ("<null>" for NULL).
  std::string value(const std::string& sql) { return queryValue(sql).value_or("<null>"); }
  std::unique_ptr<StoreBackend> as(const std::string& user) { return openPgBackend(location(user), {}); }
  std::string trialSql() const { return std::to_string(trial_.value); }

  // alice's trial as it was pushed: every row still there and unchanged.
  void expectAliceTrialIntact() {
    EXPECT_EQ(value("SELECT notes || '|' || footwear_id || '|' || status || '|' || recorded_by FROM trials WHERE "
                    "id = " +
                    trialSql()),
              labtest::sampleMeta(1).notes + "|" + labtest::sampleMeta(1).footwear_id + "|complete|" + alice_);
    EXPECT_EQ(value("SELECT count(*) FROM sample_batches WHERE trial_id = " + trialSql()), "1");
    EXPECT_EQ(value("SELECT count(*) FROM events WHERE trial_id = " + trialSql()),
              std::to_string(labtest::awkwardEvents().size()));
    EXPECT_EQ(value("SELECT string_agg(tag, ',' ORDER BY tag) FROM trial_tags WHERE trial_id = " + trialSql()), "walk");
  }

  std::string alice_, bob_, ann_, root_;
  std::vector<std::string> users_;
  TrialId trial_;
  labtest::OwnedBatch batch_;
};

TEST_F(LabRolesTest, TheServerRecordsWhoPushedATrial) {
  auto a = as(alice_);
  EXPECT_EQ(a->meta(trial_).recorded_by, alice_);
  TrialMeta m = labtest::sampleMeta(2);
  m.recorded_by = bob_;  // ignored: the server's current_user is kept
  const TrialId id = a->insertTrial(m);
  EXPECT_EQ(a->meta(id).recorded_by, alice_);
  EXPECT_EQ(a->listTrials().at(1).recorded_by, alice_);
  // Raw SQL cannot claim another's name either.
  test::PgConnection raw(location(alice_));
  const SqlOutcome r = run(
      raw,
      "INSERT INTO trials (trial_uid, started_utc, status, controller, mode, rate_hz, profile_name, profile_hash, "
      "twin_params_json, drive_identity, software_version, \"operator\", footwear_id, notes, config_json, recorded_by) "
      "VALUES ('tr-x', 'now', 'complete', '', '', 1, '', '', '', '', '', '', '', '', '', $1)",
      {bob_});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.sqlstate, "42501") << r.message;
}

TEST_F(LabRolesTest, AnOperatorCannotChangeAnotherOperatorsTrialThroughTheBackend) {
  auto b = as(bob_);
  TrialStoreError e = errorOf([&] { b->setNotes(trial_, "bob was here"); });
  EXPECT_EQ(e.kind(), Kind::PermissionDenied) << e.what();
  EXPECT_NE(std::string(e.what()).find("trial " + trialSql() + " was pushed by " + alice_ + ": only " + alice_ +
                                       " (or an admin) may edit its notes"),
            std::string::npos)
      << e.what();
  e = errorOf([&] { b->setTags(trial_, {"bob", "walk"}, {}); });
  EXPECT_EQ(e.kind(), Kind::PermissionDenied) << e.what();
  EXPECT_NE(std::string(e.what()).find("'bob'"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("trial " + trialSql()), std::string::npos) << e.what();
  e = errorOf([&] { b->setTags(trial_, {}, {}); });
  EXPECT_EQ(e.kind(), Kind::PermissionDenied) << e.what();
  EXPECT_NE(std::string(e.what()).find("'walk'"), std::string::npos) << e.what();
  EXPECT_EQ(errorOf([&] { b->deleteTrial(trial_); }).kind(), Kind::PermissionDenied);
  const auto more = labtest::sampleBatch(1, 64);
  EXPECT_EQ(errorOf([&] { b->insertBatch(trial_, more.rec); }).kind(), Kind::PermissionDenied);
  const auto ev = labtest::awkwardEvents();
  EXPECT_EQ(errorOf([&] { b->insertEvents(trial_, ev); }).kind(), Kind::PermissionDenied);
  EXPECT_EQ(errorOf([&] {
              b->setEnd(trial_, TrialStatus::Incomplete, "x", TrialEnd{TrialOutcome::Incomplete, TripCause::None, "x"},
                        false);
            }).kind(),
            Kind::PermissionDenied);
  expectAliceTrialIntact();
  // bob reads it all the same.
  EXPECT_EQ(b->meta(trial_).trial_uid, labtest::sampleMeta(1).trial_uid);
  labtest::expectSameEvents(b->loadEvents(trial_), labtest::awkwardEvents());
}

TEST_F(LabRolesTest, AnOperatorCannotChangeAnotherOperatorsTrialThroughRawSql) {
  std::unique_ptr<test::PgConnection> bob_conn;
  ASSERT_NO_THROW(bob_conn = std::make_unique<test::PgConnection>(location(bob_)));
  test::PgConnection& bob = *bob_conn;
  const std::string t = trialSql();
  // Row-level security hides alice's rows from bob's UPDATE and DELETE of tags: no row is touched.
  for (const std::string& sql :
       {"UPDATE trials SET notes = 'bob' WHERE id = " + t, "DELETE FROM trial_tags WHERE trial_id = " + t}) {
    SCOPED_TRACE(sql);
    const SqlOutcome r = run(bob, sql);
    EXPECT_TRUE(r.ok) << r.message;
    EXPECT_EQ(r.affected, 0);
  }
  // Everything else is refused outright.
  for (const std::string& sql : std::vector<std::string>{
           "DELETE FROM trials WHERE id = " + t,
           "DELETE FROM sample_batches WHERE trial_id = " + t,
           "DELETE FROM events WHERE trial_id = " + t,
           "UPDATE sample_batches SET data = '\\x00' WHERE trial_id = " + t,
           "UPDATE events SET t_s = 0 WHERE trial_id = " + t,
           "UPDATE trial_tags SET tag = 'x' WHERE trial_id = " + t,
           "UPDATE trials SET footwear_id = 'x' WHERE id = " + t,
           "UPDATE trials SET recorded_by = current_user WHERE id = " + t,
           "INSERT INTO trial_tags (trial_id, tag) VALUES (" + t + ", 'bob')",
           "INSERT INTO sample_batches (trial_id, seq, first_cycle, last_cycle, sample_count, data, data_crc32c) "
           "VALUES (" +
               t + ", 9, 0, 0, 0, '\\x00', 0)",
           "INSERT INTO events (trial_id, cycle, kind, joint, a, trip_cause, trip_cycle, trip_joint) VALUES (" + t +
               ", 0, 0, 0, 0, 0, 0, 0)",
           "TRUNCATE trials CASCADE",
           "DROP TABLE trials",
           "UPDATE rrf_store_info SET value = 'x'",
       }) {
    SCOPED_TRACE(sql);
    const SqlOutcome r = run(bob, sql);
    EXPECT_FALSE(r.ok) << "affected " << r.affected;
    EXPECT_EQ(r.sqlstate.substr(0, 2), "42") << r.message;
  }
  expectAliceTrialIntact();
}

TEST_F(LabRolesTest, AnOperatorChangesOnlyTheNotesAndNonGoldenTagsOfItsOwnTrials) {
  auto a = as(alice_);
  a->setNotes(trial_, "alice's notes");
  a->setTags(trial_, {"walk", "wet"}, {});
  a->setTags(trial_, {"wet"}, {});
  EXPECT_EQ(a->meta(trial_).notes, "alice's notes");
  EXPECT_EQ(a->meta(trial_).tags, std::vector<std::string>{"wet"});
  TrialStoreError e = errorOf([&] { a->setTags(trial_, {"golden", "wet"}, {}); });
  EXPECT_EQ(e.kind(), Kind::PermissionDenied) << e.what();
  EXPECT_NE(std::string(e.what()).find("'golden'"), std::string::npos) << e.what();
  EXPECT_EQ(errorOf([&] { a->deleteTrial(trial_); }).kind(), Kind::PermissionDenied);
  test::PgConnection raw(location(alice_));
  const std::string t = trialSql();
  for (const char* col :
       {"footwear_id = 'x'", "status = 'incomplete'", "\"operator\" = 'x'", "started_utc = 'x'", "recorded_by = 'x'",
        "content_sha256 = 'x'", "rig_id = 'x'", "trial_uid = 'x'", "outcome = 'trip'", "rate_hz = 1"}) {
    SCOPED_TRACE(col);
    const SqlOutcome r = run(raw, "UPDATE trials SET " + std::string(col) + " WHERE id = " + t);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sqlstate, "42501") << r.message;
  }
  for (const std::string& sql :
       {"DELETE FROM sample_batches WHERE trial_id = " + t, "DELETE FROM events WHERE trial_id = " + t,
        "DELETE FROM trials WHERE id = " + t, "UPDATE sample_batches SET data_crc32c = 0 WHERE trial_id = " + t}) {
    SCOPED_TRACE(sql);
    const SqlOutcome r = run(raw, sql);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sqlstate, "42501") << r.message;
  }
  // 'golden' stays an analyst's: alice can neither add it nor remove it from her own trial.
  ASSERT_NO_THROW(exec("INSERT INTO trial_tags VALUES (" + t + ", 'golden')"));
  EXPECT_EQ(run(raw, "DELETE FROM trial_tags WHERE tag = 'golden'").affected, 0);
  e = errorOf([&] { a->setTags(trial_, {"wet"}, {}); });
  EXPECT_EQ(e.kind(), Kind::PermissionDenied) << e.what();
  EXPECT_EQ(a->meta(trial_).tags, (std::vector<std::string>{"golden", "wet"}));
}

TEST_F(LabRolesTest, AnAnalystSetsAndClearsGoldenOnAnyTrialAndNothingElse) {
  auto n = as(ann_);
  n->setTags(trial_, {"golden", "walk"}, {});
  EXPECT_EQ(n->meta(trial_).tags, (std::vector<std::string>{"golden", "walk"}));
  n->setTags(trial_, {"walk"}, {});
  EXPECT_EQ(n->meta(trial_).tags, std::vector<std::string>{"walk"});
  EXPECT_EQ(errorOf([&] { n->setTags(trial_, {"walk", "other"}, {}); }).kind(), Kind::PermissionDenied);
  EXPECT_EQ(errorOf([&] { n->setTags(trial_, {}, {}); }).kind(), Kind::PermissionDenied);
  EXPECT_EQ(errorOf([&] { n->insertTrial(labtest::sampleMeta(5)); }).kind(), Kind::PermissionDenied);
  TrialCopy c;
  c.meta = labtest::sampleMeta(6);
  c.meta.status = TrialStatus::Complete;
  EXPECT_EQ(errorOf([&] { n->importTrial(c, "h"); }).kind(), Kind::PermissionDenied);
  EXPECT_EQ(errorOf([&] { n->setNotes(trial_, "ann"); }).kind(), Kind::PermissionDenied);
  EXPECT_EQ(errorOf([&] { n->deleteTrial(trial_); }).kind(), Kind::PermissionDenied);
  const auto more = labtest::sampleBatch(1, 64);
  EXPECT_EQ(errorOf([&] { n->insertBatch(trial_, more.rec); }).kind(), Kind::PermissionDenied);
  test::PgConnection raw(location(ann_));
  for (const std::string& sql :
       {std::string("UPDATE trials SET notes = 'x'"), std::string("DELETE FROM trials"),
        std::string("DELETE FROM events"), std::string("UPDATE trial_tags SET tag = 'golden'")}) {
    SCOPED_TRACE(sql);
    const SqlOutcome r = run(raw, sql);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.sqlstate, "42501") << r.message;
  }
  EXPECT_EQ(run(raw, "DELETE FROM trial_tags WHERE tag = 'walk'").affected, 0);
  expectAliceTrialIntact();
  EXPECT_EQ(n->listTrials().size(), 1u);
}

TEST_F(LabRolesTest, AnAdminEditsAndDeletesAnyTrialAndAddsUsers) {
  auto r = as(root_);
  r->setNotes(trial_, "admin's notes");
  r->setTags(trial_, {"golden", "x"}, {});
  EXPECT_EQ(r->meta(trial_).notes, "admin's notes");
  r->deleteTrial(trial_);
  EXPECT_EQ(value("SELECT count(*) FROM trials"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM sample_batches"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM events"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM trial_tags"), "0");
  // The admin (CREATEROLE) adds an operator, who can then push.
  const std::string carl = userName("carl");
  addLabUser(location(root_), carl, LabRole::Operator);
  const TrialId id = as(carl)->insertTrial(labtest::sampleMeta(9));
  EXPECT_EQ(as(root_)->meta(id).recorded_by, carl);
  // An operator cannot add users.
  const std::string dave = userName("dave");
  EXPECT_EQ(errorOf([&] { addLabUser(location(alice_), dave, LabRole::Admin); }).kind(), Kind::PermissionDenied);
  EXPECT_EQ(value("SELECT count(*) FROM pg_roles WHERE rolname = " + test::quoteLiteral(dave)), "0");
}

TEST_F(LabRolesTest, AddLabUserValidatesNamesAndIsIdempotent) {
  for (const std::string& bad : {std::string(""), std::string("Robert'); DROP TABLE trials; --"), std::string("a b"),
                                 std::string("Alice"), std::string("9lives"), std::string("pg_monitor"),
                                 std::string("rrf_admin"), std::string(64, 'a'), std::string("\xc3\xa9t\xc3\xa9")}) {
    SCOPED_TRACE(bad);
    EXPECT_EQ(errorOf([&] { addLabUser(location(), bad, LabRole::Operator); }).kind(), Kind::InvalidArgument);
  }
  addLabUser(location(), alice_, LabRole::Operator);
  addLabUser(location(), alice_, LabRole::Analyst);  // a second group for an existing user
  EXPECT_EQ(value("SELECT string_agg(g.rolname, ',' ORDER BY g.rolname) FROM pg_auth_members m JOIN pg_roles g ON "
                  "g.oid = m.roleid JOIN pg_roles u ON u.oid = m.member WHERE u.rolname = " +
                  test::quoteLiteral(alice_)),
            "rrf_analyst,rrf_operator");
  EXPECT_EQ(value("SELECT rolcanlogin::text || rolcreaterole::text FROM pg_roles WHERE rolname = " +
                  test::quoteLiteral(alice_)),
            "truefalse");
  EXPECT_EQ(value("SELECT rolcreaterole::text FROM pg_roles WHERE rolname = " + test::quoteLiteral(root_)), "true");
  EXPECT_EQ(value("SELECT rolpassword IS NULL FROM pg_authid WHERE rolname = " + test::quoteLiteral(alice_)), "t");
  EXPECT_EQ(labRoleName(LabRole::Operator), "rrf_operator");
  EXPECT_EQ(labRoleName(LabRole::Analyst), "rrf_analyst");
  EXPECT_EQ(labRoleName(LabRole::Admin), "rrf_admin");
  // A database that is no lab store is refused.
  ASSERT_NO_THROW(exec("DROP TABLE rrf_store_info"));
  EXPECT_EQ(errorOf([&] { addLabUser(location(), userName("eve"), LabRole::Operator); }).kind(), Kind::ForeignDatabase);
}

// Roles are cluster-wide, so two admins (or two lab stores' lab-user on one server) may add the same
// user at the same moment. Both must succeed and leave one role with one membership. Each round
// starts its threads together on a spin barrier so that their look-then-create steps overlap.
TEST_F(LabRolesTest, AdminsAddingTheSameUserAtOnceAllSucceed) {
  constexpr int kRounds = 8;
  constexpr int kThreads = 6;
  const std::vector<LabRole> kRoles = {LabRole::Operator, LabRole::Analyst, LabRole::Admin};
  for (int round = 0; round < kRounds; ++round) {
    const std::string user = userName("same" + std::to_string(round));
    std::atomic<int> ready{0};
    std::vector<std::string> failures(kThreads);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
      threads.emplace_back([&, t] {
        ready.fetch_add(1);
        while (ready.load() < kThreads) std::this_thread::yield();
        try {
          addLabUser(location(), user, kRoles[static_cast<std::size_t>(t) % kRoles.size()]);
        } catch (const TrialStoreError& e) {
          failures[static_cast<std::size_t>(t)] = e.what();
        }
      });
    for (std::thread& th : threads) th.join();
    for (int t = 0; t < kThreads; ++t) EXPECT_EQ(failures[static_cast<std::size_t>(t)], "") << "round " << round;
    EXPECT_EQ(value("SELECT count(*) FROM pg_roles WHERE rolname = " + test::quoteLiteral(user)), "1");
    EXPECT_EQ(value("SELECT string_agg(g.rolname, ',' ORDER BY g.rolname) FROM pg_auth_members m JOIN pg_roles g ON "
                    "g.oid = m.roleid JOIN pg_roles u ON u.oid = m.member WHERE u.rolname = " +
                    test::quoteLiteral(user)),
              "rrf_admin,rrf_analyst,rrf_operator");
    EXPECT_EQ(value("SELECT rolcreaterole::text FROM pg_roles WHERE rolname = " + test::quoteLiteral(user)), "true");
  }
}

}  // namespace
}  // namespace rrf
