// TrialStore's contract on every backend (store_contract.hpp): how a trial ended is stored with it and
// read back, an abandoned trial is incomplete with its reason, deleting a trial takes its samples, events
// and tags with it and nothing else, and a trip keeps its I/O fault detail.
#include <gtest/gtest.h>

#include "../store_test_support.hpp"
#include "engine/io_fault.hpp"
#include "store_contract.hpp"
#include "trial/store/trial_outcome.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf::test {
namespace {

using Kind = TrialStoreError::Kind;

TEST_P(StoreContract, EveryOutcomeIsStoredAndReadBack) {
  const std::string file = location();
  const std::vector<TrialEnd> ends = {
      endOf(TrialOutcome::Completed),
      endOf(TrialOutcome::Stopped),
      endOf(TrialOutcome::EStop, TripCause::EStop, "software E-stop on the ankle at t = 2.000 s (cycle 2000)"),
      endOf(TrialOutcome::Trip, TripCause::TrackingError,
            "tracking-error watchdog on the mtp: 11.2 deg (limit 10 deg)"),
      endOf(TrialOutcome::Quit),
  };
  std::vector<TrialId> ids;
  {
    auto store = TrialStore::open(file);
    for (const TrialEnd& e : ends) {
      const TrialId id = store.beginTrial(TrialMeta{});
      EXPECT_EQ(store.listTrials().back().end.outcome, TrialOutcome::Unknown);  // recording: no end yet
      store.finishTrial(id, e);
      ids.push_back(id);
    }
  }
  auto store = TrialStore::open(file);  // read back from the file, not from memory
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), ends.size());
  for (std::size_t i = 0; i < ends.size(); ++i) {
    EXPECT_EQ(list[i].status, TrialStatus::Complete);
    EXPECT_EQ(list[i].end, ends[i]) << i;
    EXPECT_EQ(store.meta(ids[i]).end, ends[i]) << i;
  }
  EXPECT_EQ(describeTrialEnd(list[1].end), "stopped by the operator");
  EXPECT_EQ(describeTrialEnd(list[3].end), "trip: " + ends[3].reason);
}

TEST_P(StoreContract, FinishingWithoutAnOutcomeIsRefusedAndTheTrialStaysOpen) {
  auto store = TrialStore::open(location());
  const TrialId id = store.beginTrial(TrialMeta{});
  for (TrialOutcome o : {TrialOutcome::Unknown, TrialOutcome::Incomplete}) {
    try {
      store.finishTrial(id, endOf(o));
      ADD_FAILURE() << "accepted " << trialOutcomeName(o);
    } catch (const TrialStoreError& e) {
      EXPECT_EQ(e.kind(), Kind::InvalidArgument);
      EXPECT_NE(std::string(e.what()).find("needs an outcome"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(store.listTrials()[0].status, TrialStatus::Recording);
  store.finishTrial(id);  // the default: completed
  EXPECT_EQ(store.listTrials()[0].end.outcome, TrialOutcome::Completed);
}

TEST_P(StoreContract, AnAbandonedTrialIsIncompleteWithItsReason) {
  auto store = TrialStore::open(location());
  const TrialId id = store.beginTrial(TrialMeta{});
  store.abandonTrial(id, "the recording failed: disk full");
  const auto t = store.listTrials()[0];
  EXPECT_EQ(t.status, TrialStatus::Incomplete);
  EXPECT_EQ(t.end, endOf(TrialOutcome::Incomplete, TripCause::None, "the recording failed: disk full"));
}

TEST_P(StoreContract, DeletesTheTrialWithItsSamplesEventsAndTagsAndNothingElse) {
  const std::string file = location();
  auto store = TrialStore::open(file);
  std::vector<TrialId> ids;
  for (int i = 0; i < 3; ++i) {
    TrialMeta m;
    m.tags = {"t" + std::to_string(i), "shared"};
    const TrialId id = store.beginTrial(m);
    const auto s = syntheticSamples(static_cast<std::uint64_t>(i) * 10000, 2500);
    store.appendSamples(id, s.data(), s.size());
    EngineEvent e;
    e.cycle = static_cast<std::uint64_t>(i);
    store.appendEvents(id, &e, 1);
    store.finishTrial(id);
    ids.push_back(id);
  }
  const auto kept_samples = store.loadSamples(ids[2]);
  store.deleteTrial(ids[1]);

  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].id, ids[0]);
  EXPECT_EQ(list[1].id, ids[2]);
  EXPECT_TRUE(test::sameBits(store.loadSamples(ids[2]), kept_samples));
  EXPECT_EQ(store.meta(ids[2]).tags, (std::vector<std::string>{"shared", "t2"}));
  EXPECT_THROW(store.meta(ids[1]), TrialStoreError);
  EXPECT_EQ(store.checkIntegrity(), "ok");
  {
    const std::string id = std::to_string(ids[1].value);
    for (const char* table : {"sample_batches", "events", "trial_tags"})
      EXPECT_EQ(value(std::string("SELECT count(*) FROM ") + table + " WHERE trial_id = " + id), "0") << table;
    EXPECT_EQ(value("SELECT count(*) FROM trials WHERE id = " + id), "0");
    EXPECT_EQ(value("SELECT count(*) FROM sample_batches"), "6");  // 3 batches each of the other two
  }
  // A new trial does not take the deleted one's id.
  const TrialId next = store.beginTrial(TrialMeta{});
  EXPECT_GT(next.value, ids[2].value);
  store.finishTrial(next);
}

TEST_P(StoreContract, RefusesTheTrialBeingRecordedAndAnUnknownId) {
  auto store = TrialStore::open(location());
  const TrialId id = store.beginTrial(TrialMeta{});
  const auto s = syntheticSamples(0, 1500);
  store.appendSamples(id, s.data(), s.size());
  try {
    store.deleteTrial(id);
    ADD_FAILURE() << "deleted a trial being recorded";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), Kind::InvalidArgument);
    EXPECT_NE(std::string(e.what()).find("being recorded"), std::string::npos) << e.what();
  }
  store.finishTrial(id);
  EXPECT_EQ(store.listTrials()[0].sample_count, 1500u);  // nothing was lost by the refusal
  try {
    store.deleteTrial(TrialId{77});
    ADD_FAILURE() << "deleted an unknown trial";
  } catch (const TrialStoreError& e) {
    EXPECT_EQ(e.kind(), Kind::NotFound);
    EXPECT_NE(std::string(e.what()).find("trial 77"), std::string::npos) << e.what();
  }
  store.deleteTrial(id);
  EXPECT_TRUE(store.listTrials().empty());
}

// A trip stored with a trial keeps its reason: the I/O fault code (kind + EMCY code or node id) of an
// IoFault trip survives the store, so a reloaded trial still says "drive emergency 0x2310 ...".
TEST_P(StoreContract, AnIoFaultTripKeepsItsDecodedReason) {
  const std::string file = location();
  const std::uint32_t detail = packIoFault(IoFaultKind::Emergency, 0x2310);
  TrialId id;
  {
    TrialStore store = TrialStore::open(file);
    TrialMeta meta;
    meta.controller = "pid";
    meta.mode = "position";
    id = store.beginTrial(meta);
    EngineEvent e;
    e.kind = EventKind::Trip;
    e.cycle = 77;
    e.trip = TripRecord{TripCause::IoFault, 77, 0.077, Joint::Mtp, 0.0, 0.0};
    e.trip.detail = detail;
    e.a = detail;  // as the engine emits it (engine_types.hpp: Trip)
    store.appendEvents(id, &e, 1);
    store.finishTrial(id);
  }
  TrialStore store = TrialStore::open(file);
  const auto events = store.loadEvents(id);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].trip.cause, TripCause::IoFault);
  EXPECT_EQ(events[0].trip.detail, detail);
  EXPECT_NE(describeIoFault(events[0].trip.detail).find("0x2310"), std::string::npos);
}

}  // namespace
}  // namespace rrf::test
