// The PostgreSQL lab store through the backend interface (openPgBackend): opening, round trips bit
// for bit, imports, text stored verbatim, and failures reported by kind.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "lab_test_data.hpp"
#include "lab_test_server.hpp"
#include "trial/store/lab_admin.hpp"
#include "trial/store/pg_conn.hpp"
#include "trial/store/store_backend.hpp"

namespace rrf {
namespace {

using labtest::bits;
using labtest::errorOf;
using store_detail::BatchRecord;
using store_detail::openPgBackend;
using store_detail::StoreBackend;
using store_detail::TrialCopy;
using Kind = TrialStoreError::Kind;

class PgBackendTest : public test::LabTestServer {
 protected:
  void SetUp() override {
    LabTestServer::SetUp();
    if (IsSkipped() || HasFatalFailure()) return;
    initLabStore(conninfo());
  }
  // The test's database as the superuser, or as another role (Unix socket, trust authentication).
  std::string location(const std::string& user = {}) const {
    return user.empty() ? conninfo() : test::conninfoWith(conninfo(), {{"user", user}});
  }
  std::unique_ptr<StoreBackend> open(const std::string& user = {}) { return openPgBackend(location(user), {}); }
  // The first column of the only row, as the superuser ("<null>" for NULL).
  std::string value(const std::string& sql) { return queryValue(sql).value_or("<null>"); }
  std::string superuserName() { return value("SELECT current_user"); }
};

TrialEnd completed() { return TrialEnd{TrialOutcome::Completed, TripCause::None, {}}; }

TEST_F(PgBackendTest, OpeningADatabaseWithoutALabStoreIsRefusedSayingHowToCreateOne) {
  ASSERT_NO_THROW(exec("DROP TABLE rrf_store_info"));
  const TrialStoreError e = errorOf([&] { open(); });
  EXPECT_EQ(e.kind(), Kind::ForeignDatabase) << e.what();
  EXPECT_NE(std::string(e.what()).find("holds no RRF lab store"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("rrf-trial lab-init --lab LOCATION"), std::string::npos) << e.what();
  EXPECT_NE(std::string(e.what()).find("lab store "), std::string::npos) << e.what();
}

TEST_F(PgBackendTest, ANewerSchemaIsRefusedByOpenAndByInit) {
  ASSERT_NO_THROW(exec("UPDATE rrf_store_info SET value = '5' WHERE key = 'schema_version'"));
  EXPECT_EQ(errorOf([&] { open(); }).kind(), Kind::NewerSchema);
  EXPECT_EQ(errorOf([&] { initLabStore(location()); }).kind(), Kind::NewerSchema);
  EXPECT_EQ(value("SELECT value FROM rrf_store_info WHERE key = 'schema_version'"), "5");
}

TEST_F(PgBackendTest, InitIsIdempotentAndKeepsTheStoreAndItsTrials) {
  auto b = open();
  const std::string uid = b->storeUid();
  EXPECT_EQ(uid.size(), 36u) << uid;
  const TrialId id = b->insertTrial(labtest::sampleMeta(1));
  b.reset();
  initLabStore(location());
  initLabStore(location());
  b = open();
  EXPECT_EQ(b->storeUid(), uid);
  EXPECT_EQ(b->meta(id).trial_uid, labtest::sampleMeta(1).trial_uid);
  EXPECT_EQ(value("SELECT count(*) FROM rrf_store_info"), "3");
  EXPECT_EQ(value("SELECT value FROM rrf_store_info WHERE key = 'application'"), "rrf-lab-store");
  EXPECT_EQ(value("SELECT value FROM rrf_store_info WHERE key = 'schema_version'"),
            std::to_string(TrialStore::kSchemaVersion));
  EXPECT_EQ(value("SELECT count(*) FROM pg_policies WHERE tablename = 'trial_tags'"), "6");
  EXPECT_EQ(value("SELECT bool_and(relrowsecurity AND relforcerowsecurity)::text FROM pg_class WHERE relname IN "
                  "('trials', 'trial_tags', 'sample_batches', 'events') AND relkind = 'r'"),
            "true");
}

TEST_F(PgBackendTest, InitRefusesADatabaseHoldingOtherTables) {
  const std::string other_db = databaseName() + "_other";
  ASSERT_NO_THROW(execOnCluster("CREATE DATABASE " + test::quoteIdentifier(other_db)));
  const std::string other = test::conninfoWith(conninfo(), {{"dbname", other_db}});
  {
    test::PgConnection o(other);
    ASSERT_NO_THROW(o.exec("CREATE TABLE customers (id int); INSERT INTO customers VALUES (1)"));
  }
  const TrialStoreError e = errorOf([&] { initLabStore(other); });
  EXPECT_EQ(e.kind(), Kind::ForeignDatabase) << e.what();
  EXPECT_NE(std::string(e.what()).find("customers"), std::string::npos) << e.what();
  {
    test::PgConnection o(other);
    EXPECT_EQ(o.queryValue("SELECT to_regclass('rrf_store_info') IS NULL"), "t");
    EXPECT_EQ(o.queryValue("SELECT count(*) FROM customers"), "1");
  }
  EXPECT_EQ(errorOf([&] { openPgBackend(other, {}); }).kind(), Kind::ForeignDatabase);
  // A lab store with a table of someone else's beside it is refused too (and left as it is).
  ASSERT_NO_THROW(exec("CREATE TABLE extra (x int)"));
  EXPECT_EQ(errorOf([&] { initLabStore(location()); }).kind(), Kind::ForeignDatabase);
  execOnCluster("DROP DATABASE " + test::quoteIdentifier(other_db) + " WITH (FORCE)");
}

TEST_F(PgBackendTest, ALocationWithAPasswordIsRefusedWithoutRepeatingIt) {
  const std::vector<std::string> locations{
      "postgresql://rrf:s3cr3tpw@db.example/rrf",       "postgres://rrf:s3cr3tpw@/rrf?host=db.invalid",
      "postgresql://db.example/rrf?password=s3cr3tpw",  "host=db.example dbname=rrf password=s3cr3tpw",
      "host=db.example password='s3cr3tpw' dbname=rrf", location() + " password=s3cr3tpw",
  };
  for (const std::string& loc : locations) {
    SCOPED_TRACE(loc);
    for (const auto& attempt :
         std::vector<std::function<void()>>{[&] { openPgBackend(loc, {}); }, [&] { initLabStore(loc); },
                                            [&] { addLabUser(loc, "someone", LabRole::Operator); }}) {
      const TrialStoreError e = errorOf(attempt);
      EXPECT_EQ(e.kind(), Kind::InvalidArgument) << e.what();
      const std::string msg = e.what();
      EXPECT_EQ(msg.find("s3cr3tpw"), std::string::npos) << msg;
      EXPECT_NE(msg.find(".pgpass"), std::string::npos) << msg;
      EXPECT_NE(msg.find("pg_service.conf"), std::string::npos) << msg;
    }
  }
  // A URI without a password is fine (here: it only fails to connect, as Unavailable).
  const TrialStoreError e = errorOf([&] { openPgBackend("postgresql://nobody@127.0.0.1:1/rrf", {}); });
  EXPECT_EQ(e.kind(), Kind::Unavailable) << e.what();
}

TEST_F(PgBackendTest, ALoginTheServerRefusesCannotOpen) {
  const TrialStoreError e = errorOf([&] { open("no_such_role_" + databaseName()); });
  EXPECT_EQ(e.kind(), Kind::CannotOpen) << e.what();
  EXPECT_NE(std::string(e.what()).find("no_such_role_" + databaseName()), std::string::npos) << e.what();
  const TrialStoreError d = errorOf([&] {
    openPgBackend(test::conninfoWith(conninfo(), {{"dbname", databaseName() + "_missing"}}), {});
  });
  EXPECT_EQ(d.kind(), Kind::CannotOpen) << d.what();
}

TEST_F(PgBackendTest, DescribeNamesUserHostPortAndDatabase) {
  auto b = open();
  const std::string d = b->describe();
  EXPECT_EQ(d.rfind("lab store " + superuserName() + "@", 0), 0u) << d;
  EXPECT_NE(d.find("/" + databaseName()), std::string::npos) << d;
  const TrialStoreError e = errorOf([&] { b->meta(TrialId{424242}); });
  EXPECT_EQ(e.kind(), Kind::NotFound);
  EXPECT_EQ(std::string(e.what()), d + ": trial 424242 does not exist");
}

TEST_F(PgBackendTest, MetaTagsAndNotesRoundTrip) {
  auto b = open();
  TrialMeta m = labtest::sampleMeta(7);
  m.rate_hz = 1000.0 + 1.0 / 3.0;
  m.recorded_by = "someone-else";  // the server's current_user is kept, never the caller's
  const TrialId id = b->insertTrial(m);
  TrialMeta got = b->meta(id);
  EXPECT_EQ(got.status, TrialStatus::Recording);
  EXPECT_EQ(got.end.outcome, TrialOutcome::Unknown);
  EXPECT_EQ(got.recorded_by, superuserName());
  b->setEnd(id, TrialStatus::Complete, "2025-01-31T14:06:00.000Z",
            TrialEnd{TrialOutcome::Trip, TripCause::TorqueLimit, "trip: torque"}, false);
  b->setNotes(id, "new notes");
  b->setTags(id, {"a", "golden", "z"}, {});
  got = b->meta(id);
  EXPECT_EQ(got.started_utc, m.started_utc);
  EXPECT_EQ(got.ended_utc, "2025-01-31T14:06:00.000Z");
  EXPECT_EQ(got.status, TrialStatus::Complete);
  EXPECT_EQ(got.controller, m.controller);
  EXPECT_EQ(got.mode, m.mode);
  EXPECT_EQ(bits(got.rate_hz), bits(m.rate_hz));
  EXPECT_EQ(got.profile_name, m.profile_name);
  EXPECT_EQ(got.profile_hash, m.profile_hash);
  EXPECT_EQ(got.twin_params_json, m.twin_params_json);
  EXPECT_EQ(got.drive_identity, m.drive_identity);
  EXPECT_EQ(got.software_version, m.software_version);
  EXPECT_EQ(got.operator_name, m.operator_name);
  EXPECT_EQ(got.footwear_id, m.footwear_id);
  EXPECT_EQ(got.notes, "new notes");
  EXPECT_EQ(got.config_json, m.config_json);
  EXPECT_EQ(got.tags, (std::vector<std::string>{"a", "golden", "z"}));
  EXPECT_EQ(got.end, (TrialEnd{TrialOutcome::Trip, TripCause::TorqueLimit, "trip: torque"}));
  EXPECT_EQ(got.trial_uid, m.trial_uid);
  EXPECT_EQ(got.rig_id, m.rig_id);
  EXPECT_EQ(got.rig_name, m.rig_name);
  EXPECT_EQ(got.recorded_by, superuserName());

  const auto list = b->listTrials();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].id, id);
  EXPECT_EQ(list[0].trial_uid, m.trial_uid);
  EXPECT_EQ(list[0].rig_id, m.rig_id);
  EXPECT_EQ(list[0].rig_name, m.rig_name);
  EXPECT_EQ(list[0].recorded_by, superuserName());
  EXPECT_EQ(list[0].tags, got.tags);
  EXPECT_TRUE(list[0].synced_to.empty());
  EXPECT_EQ(list[0].sample_count, 0u);
  EXPECT_TRUE(std::isnan(list[0].last_t_s));

  // only_if_recording leaves a finished trial alone.
  b->setEnd(id, TrialStatus::Incomplete, "x", TrialEnd{TrialOutcome::Incomplete, TripCause::None, "why"}, true);
  EXPECT_EQ(b->meta(id).status, TrialStatus::Complete);
  EXPECT_EQ(errorOf([&] { b->setEnd(TrialId{999}, TrialStatus::Complete, "x", completed(), false); }).kind(),
            Kind::NotFound);
  EXPECT_EQ(errorOf([&] { b->setNotes(TrialId{999}, "x"); }).kind(), Kind::NotFound);
  EXPECT_EQ(errorOf([&] { b->setTags(TrialId{999}, {"x"}, {}); }).kind(), Kind::NotFound);
}

TEST_F(PgBackendTest, EventsRoundTripBitForBit) {
  auto b = open();
  const TrialId id = b->insertTrial(labtest::sampleMeta(1));
  const auto events = labtest::awkwardEvents();
  b->insertEvents(id, {events.data(), 4});
  b->insertEvents(id, {events.data() + 4, events.size() - 4});
  labtest::expectSameEvents(b->loadEvents(id), events);
  // Another connection reads the same bits.
  labtest::expectSameEvents(open()->loadEvents(id), events);
  EXPECT_EQ(b->listTrials().at(0).event_count, events.size());
  EXPECT_EQ(errorOf([&] { b->loadEvents(TrialId{999}); }).kind(), Kind::NotFound);
}

TEST_F(PgBackendTest, BatchesKeepTheirBytesAndChecksumsInSeqOrder) {
  auto b = open();
  const TrialId id = b->insertTrial(labtest::sampleMeta(1));
  std::vector<labtest::OwnedBatch> batches;
  for (std::int64_t seq = 0; seq < 40; ++seq)
    batches.push_back(labtest::sampleBatch(seq, 1000 + 97 * static_cast<std::size_t>(seq)));
  batches[5].rec.first_t_s = std::numeric_limits<double>::quiet_NaN();  // stored as NULL, read as NaN
  batches[39].rec.last_t_s = -0.0;
  batches[39].rec.crc32c = 0xffffffffLL;  // as given, even when it does not match (TrialStore checks it)
  // Written out of order: read back in seq order.
  for (std::size_t i = batches.size(); i-- > 0;) b->insertBatch(id, batches[i].rec);
  std::vector<std::int64_t> seqs;
  b->forEachBatch(id, [&](const BatchRecord& r) {
    const auto& want = batches.at(static_cast<std::size_t>(r.seq)).rec;
    seqs.push_back(r.seq);
    EXPECT_EQ(r.first_cycle, want.first_cycle);
    EXPECT_EQ(r.last_cycle, want.last_cycle);
    EXPECT_EQ(r.sample_count, want.sample_count);
    EXPECT_EQ(r.crc32c, want.crc32c);
    if (r.seq == 5) {
      EXPECT_TRUE(std::isnan(r.first_t_s));
    } else {
      EXPECT_EQ(bits(r.first_t_s), bits(want.first_t_s));
    }
    EXPECT_EQ(bits(r.last_t_s), bits(want.last_t_s));
    EXPECT_TRUE(std::equal(r.data.begin(), r.data.end(), want.data.begin(), want.data.end())) << "seq " << r.seq;
  });
  std::vector<std::int64_t> expected(40);
  for (std::int64_t i = 0; i < 40; ++i) expected[static_cast<std::size_t>(i)] = i;
  EXPECT_EQ(seqs, expected);
  EXPECT_EQ(b->sampleCount(id), 40000u);
  EXPECT_EQ(b->sampleCount(TrialId{999}), 0u);
  const auto list = b->listTrials();
  EXPECT_EQ(list.at(0).sample_count, 40000u);
  EXPECT_EQ(bits(list.at(0).last_t_s), bits(-0.0));
  // A duplicate seq is refused and changes nothing.
  EXPECT_EQ(errorOf([&] { b->insertBatch(id, batches[3].rec); }).kind(), Kind::InvalidArgument);
  EXPECT_EQ(errorOf([&] { b->forEachBatch(TrialId{999}, [](const BatchRecord&) {}); }).kind(), Kind::NotFound);
  EXPECT_TRUE(b->orphanFindings().empty());
  EXPECT_TRUE(b->integrityFindings().empty());
}

TrialCopy sampleCopy(int n, std::vector<labtest::OwnedBatch>& owned) {
  TrialCopy c;
  c.meta = labtest::sampleMeta(n);
  c.meta.status = TrialStatus::Complete;
  c.meta.ended_utc = "2025-02-01T10:00:00.000Z";
  c.meta.end = TrialEnd{TrialOutcome::EStop, TripCause::EStop, "E-stop pressed"};
  c.events = labtest::awkwardEvents();
  for (std::int64_t s = 0; s < 3; ++s) owned.push_back(labtest::sampleBatch(s, 500));
  for (auto& o : owned) {
    c.batches.push_back(o.rec);
    c.batch_data.push_back(o.bytes);
  }
  return c;
}

TEST_F(PgBackendTest, ImportingATrialTwiceStoresItOnce) {
  auto b = open();
  std::vector<labtest::OwnedBatch> owned;
  const TrialCopy c = sampleCopy(3, owned);
  const std::string hash(64, 'a');
  const TrialId id = b->importTrial(c, hash);
  EXPECT_EQ(open()->importTrial(c, std::string(64, 'b')), id);  // another process pushing it again
  EXPECT_EQ(b->importTrial(c, hash), id);
  EXPECT_EQ(value("SELECT count(*) FROM trials"), "1");
  EXPECT_EQ(value("SELECT count(*) FROM sample_batches"), "3");
  EXPECT_EQ(value("SELECT count(*) FROM events"), std::to_string(c.events.size()));
  EXPECT_EQ(value("SELECT imported_utc ~ '^\\d{4}-\\d\\d-\\d\\dT\\d\\d:\\d\\d:\\d\\d\\.\\d{3}Z$' FROM trials"), "t");
  EXPECT_EQ(b->importedContentHash(id), hash);
  EXPECT_EQ(b->findTrial(c.meta.trial_uid), id);
  EXPECT_EQ(b->findTrial("tr-none"), std::nullopt);
  const TrialMeta m = b->meta(id);
  EXPECT_EQ(m.status, TrialStatus::Complete);
  EXPECT_EQ(m.ended_utc, c.meta.ended_utc);
  EXPECT_EQ(m.started_utc, c.meta.started_utc);
  EXPECT_EQ(m.end, c.meta.end);
  EXPECT_EQ(m.rig_id, c.meta.rig_id);
  EXPECT_EQ(m.rig_name, c.meta.rig_name);
  EXPECT_EQ(m.tags, c.meta.tags);
  labtest::expectSameEvents(b->loadEvents(id), c.events);
  std::size_t n = 0;
  b->forEachBatch(id, [&](const BatchRecord& r) {
    EXPECT_TRUE(std::equal(r.data.begin(), r.data.end(), owned.at(n).bytes.begin(), owned.at(n).bytes.end()));
    EXPECT_EQ(r.crc32c, owned.at(n).rec.crc32c);
    ++n;
  });
  EXPECT_EQ(n, 3u);
  // A lab store keeps no sync marks.
  EXPECT_EQ(errorOf([&] { b->recordSync(id, SyncMark{}); }).kind(), Kind::InvalidArgument);
  EXPECT_TRUE(b->syncMarks(id).empty());
  EXPECT_EQ(errorOf([&] { b->importedContentHash(TrialId{999}); }).kind(), Kind::NotFound);
}

TEST_F(PgBackendTest, AFailedImportWritesNothing) {
  auto b = open();
  std::vector<labtest::OwnedBatch> owned;
  TrialCopy c = sampleCopy(4, owned);
  c.batches.push_back(c.batches[0]);  // a duplicate seq fails after the trial row was inserted
  c.batch_data.push_back(c.batch_data[0]);
  EXPECT_EQ(errorOf([&] { b->importTrial(c, "h"); }).kind(), Kind::InvalidArgument);
  EXPECT_EQ(value("SELECT count(*) FROM trials"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM sample_batches"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM trial_tags"), "0");
  // The connection is usable afterwards.
  c.batches.pop_back();
  c.batch_data.pop_back();
  EXPECT_GT(b->importTrial(c, "h").value, 0);
}

TEST_F(PgBackendTest, DeleteRemovesEverythingButRefusesARecordingTrial) {
  auto b = open();
  std::vector<labtest::OwnedBatch> owned;
  const TrialId done = b->importTrial(sampleCopy(5, owned), "h");
  const TrialId recording = b->insertTrial(labtest::sampleMeta(6));
  const TrialStoreError e = errorOf([&] { b->deleteTrial(recording); });
  EXPECT_EQ(e.kind(), Kind::InvalidArgument) << e.what();
  b->deleteTrial(done);
  EXPECT_EQ(errorOf([&] { b->deleteTrial(done); }).kind(), Kind::NotFound);
  EXPECT_EQ(value("SELECT count(*) FROM trials"), "1");
  EXPECT_EQ(value("SELECT count(*) FROM sample_batches"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM events"), "0");
  EXPECT_EQ(value("SELECT count(*) FROM trial_tags WHERE trial_id = " + std::to_string(done.value)), "0");
}

TEST_F(PgBackendTest, SetTagsChangesOnlyTheRowsThatDiffer) {
  auto b = open();
  TrialMeta m = labtest::sampleMeta(1);
  m.tags = {"a", "b", "c"};
  const TrialId id = b->insertTrial(m);
  const auto xmins = [&] {
    return value("SELECT string_agg(tag || ':' || xmin::text, ',' ORDER BY tag) FROM trial_tags");
  };
  const std::string before = xmins();
  b->setTags(id, {"a", "b", "c"}, {});
  EXPECT_EQ(xmins(), before);  // nothing written
  b->setTags(id, {"a", "b", "c", "golden"}, {});
  const std::string after = xmins();
  EXPECT_EQ(after.substr(0, before.size()), before) << after;  // a, b and c untouched
  b->setTags(id, {"b", "c", "golden"}, {});
  EXPECT_EQ(b->meta(id).tags, (std::vector<std::string>{"b", "c", "golden"}));
  EXPECT_EQ(xmins(), after.substr(after.find(',') + 1));  // only 'a' went
}

TEST_F(PgBackendTest, HostileTextIsStoredVerbatimInEveryField) {
  const std::vector<std::string> nasty{
      "'; DROP TABLE trials; --",
      "Robert'); DELETE FROM trial_tags; --",
      "\"quoted\" 'single' `back`",
      "back\\slash \\x00 \\\\ $1 $$ E'\\n'",
      "unicode: \xc3\xa9\xe2\x82\xac\xf0\x9f\x91\x9f \xe6\x97\xa5\xe6\x9c\xac",
      "%s %n {} ${x} \t tab \n newline",
  };
  auto b = open();
  std::vector<TrialId> ids;
  for (std::size_t i = 0; i < nasty.size(); ++i) {
    const std::string& s = nasty[i];
    TrialMeta m = labtest::sampleMeta(static_cast<int>(i) + 1);
    m.operator_name = s;
    m.footwear_id = s;
    m.notes = s;
    m.profile_name = s;
    m.controller = s;
    m.rig_name = s;
    m.rig_id = s;
    m.tags = {s, s + " 2"};
    ids.push_back(b->insertTrial(m));
    b->setNotes(ids.back(), s + " (edited)");
    b->setTags(ids.back(), {s, s + " 3"}, {});
  }
  EXPECT_EQ(value("SELECT count(*) FROM pg_tables WHERE schemaname = 'public'"), "5");
  EXPECT_EQ(value("SELECT count(*) FROM trials"), std::to_string(nasty.size()));
  EXPECT_EQ(value("SELECT count(*) FROM trial_tags"), std::to_string(2 * nasty.size()));
  for (std::size_t i = 0; i < nasty.size(); ++i) {
    const std::string& s = nasty[i];
    SCOPED_TRACE(s);
    const TrialMeta m = b->meta(ids[i]);
    EXPECT_EQ(m.operator_name, s);
    EXPECT_EQ(m.footwear_id, s);
    EXPECT_EQ(m.notes, s + " (edited)");
    EXPECT_EQ(m.profile_name, s);
    EXPECT_EQ(m.controller, s);
    EXPECT_EQ(m.rig_name, s);
    EXPECT_EQ(m.rig_id, s);
    std::vector<std::string> tags{s, s + " 3"};
    std::sort(tags.begin(), tags.end());
    EXPECT_EQ(m.tags, tags);
    EXPECT_EQ(value("SELECT count(*) FROM trials WHERE \"operator\" = " + test::quoteLiteral(s) +
                    " AND footwear_id = " + test::quoteLiteral(s)),
              "1");
    EXPECT_EQ(b->findTrial(s), std::nullopt);  // a uid that is a hostile string finds nothing, harmlessly
  }
}

TEST_F(PgBackendTest, AFullDiskIsReportedAsDiskFull) {
  auto b = open();
  const TrialId id = b->insertTrial(labtest::sampleMeta(1));
  const auto first = labtest::sampleBatch(0, 100);
  b->insertBatch(id, first.rec);
  // The trigger stands for the server's own disk-full error: PostgreSQL reports a full disk with
  // SQLSTATE 53100 (disk_full) when it cannot extend a file, which a test cannot provoke safely.
  ASSERT_NO_THROW(
      exec("CREATE FUNCTION rrf_test_full() RETURNS trigger LANGUAGE plpgsql AS $$ BEGIN RAISE EXCEPTION "
           "'could not extend file \"base/1/2\": No space left on device' USING ERRCODE = '53100'; END $$; "
           "CREATE TRIGGER rrf_test_full BEFORE INSERT ON sample_batches FOR EACH ROW EXECUTE FUNCTION "
           "rrf_test_full()"));
  const auto second = labtest::sampleBatch(1, 100);
  const TrialStoreError e = errorOf([&] { b->insertBatch(id, second.rec); });
  EXPECT_EQ(e.kind(), Kind::DiskFull) << e.what();
  EXPECT_EQ(e.sqlstate(), "53100");
  const std::string msg = e.what();
  EXPECT_EQ(msg.rfind(b->describe() + ": writing samples of trial " + std::to_string(id.value) + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("No space left on device"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(SQLSTATE 53100)"), std::string::npos) << msg;
  // What was committed stays, and the connection still works.
  EXPECT_EQ(b->sampleCount(id), 1000u);
  ASSERT_NO_THROW(exec("DROP TRIGGER rrf_test_full ON sample_batches"));
  b->insertBatch(id, second.rec);
  EXPECT_EQ(b->sampleCount(id), 2000u);
}

TEST_F(PgBackendTest, AServerThatGoesAwayIsReportedAsUnavailable) {
  auto b = open();
  const TrialId id = b->insertTrial(labtest::sampleMeta(1));
  // Every connection to the database but the fixture's own (which runs this).
  std::vector<test::SqlRow> r;
  ASSERT_NO_THROW(
      r = query("SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE datname = current_database() AND pid <> "
                "pg_backend_pid()"));
  ASSERT_EQ(r.size(), 1u);
  const TrialStoreError e = errorOf([&] { b->meta(id); });
  EXPECT_EQ(e.kind(), Kind::Unavailable) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind(b->describe() + ": reading trial ", 0), 0u) << e.what();
  // And stays so (no crash, no hang).
  EXPECT_EQ(errorOf([&] { b->listTrials(); }).kind(), Kind::Unavailable);
}

// Needs no server.
TEST(PgConnTest, SqlstatesMapToKinds) {
  using store_detail::kindOfSqlstate;
  EXPECT_EQ(kindOfSqlstate("08006"), Kind::Unavailable);
  EXPECT_EQ(kindOfSqlstate("57P01"), Kind::Unavailable);
  EXPECT_EQ(kindOfSqlstate("57P03"), Kind::Unavailable);
  EXPECT_EQ(kindOfSqlstate("53100"), Kind::DiskFull);
  EXPECT_EQ(kindOfSqlstate("53200"), Kind::Io);
  EXPECT_EQ(kindOfSqlstate("42501"), Kind::PermissionDenied);
  EXPECT_EQ(kindOfSqlstate("28P01"), Kind::CannotOpen);
  EXPECT_EQ(kindOfSqlstate("40001"), Kind::Busy);
  EXPECT_EQ(kindOfSqlstate("40P01"), Kind::Busy);
  EXPECT_EQ(kindOfSqlstate("55P03"), Kind::Busy);
  EXPECT_EQ(kindOfSqlstate("23505"), Kind::InvalidArgument);
  EXPECT_EQ(kindOfSqlstate("42P01"), Kind::Sql);
}

}  // namespace
}  // namespace rrf
