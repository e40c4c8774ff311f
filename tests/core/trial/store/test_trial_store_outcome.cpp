// How a trial ended is stored with it and read back; a trial left open by a dead process reads
// 'incomplete' on the next open; deleting a trial takes its samples, events and tags with it.
#include <gtest/gtest.h>

#include "store_test_support.hpp"
#include "trial/store/trial_outcome.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using test::RawDb;
using test::syntheticSamples;
using test::TempDir;
using Kind = TrialStoreError::Kind;

TrialEnd endOf(TrialOutcome o, TripCause cause = TripCause::None, std::string reason = {}) {
  TrialEnd e;
  e.outcome = o;
  e.trip_cause = cause;
  e.reason = std::move(reason);
  return e;
}

TEST(TrialStoreOutcome, EveryOutcomeIsStoredAndReadBack) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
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

TEST(TrialStoreOutcome, FinishingWithoutAnOutcomeIsRefusedAndTheTrialStaysOpen) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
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

TEST(TrialStoreOutcome, AnAbandonedTrialIsIncompleteWithItsReason) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
  const TrialId id = store.beginTrial(TrialMeta{});
  store.abandonTrial(id, "the recording failed: disk full");
  const auto t = store.listTrials()[0];
  EXPECT_EQ(t.status, TrialStatus::Incomplete);
  EXPECT_EQ(t.end, endOf(TrialOutcome::Incomplete, TripCause::None, "the recording failed: disk full"));
}

TEST(TrialStoreOutcome, ATrialLeftOpenByADeadProcessReadsIncompleteOnTheNextOpen) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  {
    auto store = TrialStore::open(file);
    const TrialId id = store.beginTrial(TrialMeta{});
    const auto s = syntheticSamples(0, 2000);
    store.appendSamples(id, s.data(), s.size());
    store.flush(id);
    const TrialId done = store.beginTrial(TrialMeta{});
    store.finishTrial(done, endOf(TrialOutcome::Stopped));
  }
  {
    // What a killed process leaves: the row still 'recording', no end (the store's destructor never ran).
    RawDb raw(file);
    raw.exec(
        "UPDATE trials SET status = 'recording', ended_utc = NULL, outcome = NULL, outcome_reason = '' "
        "WHERE id = 1");
  }
  auto store = TrialStore::open(file);
  const auto list = store.listTrials();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].status, TrialStatus::Incomplete);
  EXPECT_EQ(list[0].end.outcome, TrialOutcome::Incomplete);
  EXPECT_NE(list[0].end.reason.find("process ended during the trial"), std::string::npos) << list[0].end.reason;
  EXPECT_EQ(list[0].sample_count, 2000u);
  EXPECT_EQ(list[1].end.outcome, TrialOutcome::Stopped);  // untouched
}

TEST(TrialStoreOutcome, AnUnknownStoredOutcomeOrTripCauseIsCorruption) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
  {
    auto store = TrialStore::open(file);
    const TrialId id = store.beginTrial(TrialMeta{});
    EngineEvent e;
    e.kind = EventKind::Trip;
    e.trip.cause = TripCause::TorqueLimit;
    store.appendEvents(id, &e, 1);
    store.finishTrial(id);
  }
  {
    RawDb raw(file);
    raw.exec("UPDATE events SET trip_cause = 250");
  }
  {
    auto store = TrialStore::open(file);
    try {
      (void)store.loadEvents(TrialId{1});
      ADD_FAILURE() << "loaded";
    } catch (const TrialStoreError& e) {
      EXPECT_EQ(e.kind(), Kind::Corrupt);
      EXPECT_NE(std::string(e.what()).find("trip cause 250"), std::string::npos) << e.what();
    }
  }
  // The CHECK constraint keeps codes no build writes out of the file.
  RawDb raw(file);
  EXPECT_THROW(raw.exec("UPDATE trials SET outcome = 'exploded'"), std::runtime_error);
}

TEST(TrialStoreOutcome, TrackerTakesTheFirstTripAndTellsAnEStopFromATrip) {
  EngineEvent running;
  running.kind = EventKind::StateChanged;
  running.a = static_cast<std::uint32_t>(EngineState::Running);
  EngineEvent stopping = running;
  stopping.a = static_cast<std::uint32_t>(EngineState::Stopping);
  EngineEvent estop;
  estop.kind = EventKind::Trip;
  estop.trip.cause = TripCause::EStop;
  estop.trip.cycle = 4200;
  estop.trip.t_s = 4.2;
  EngineEvent torque = estop;
  torque.trip.cause = TripCause::TorqueLimit;
  torque.trip.joint = Joint::Mtp;

  TrialEndTracker t;
  t.observe(running);
  EXPECT_EQ(t.conclude(TrialOutcome::Completed).outcome, TrialOutcome::Completed);
  t.observe(stopping);
  EXPECT_TRUE(t.stopCommanded());
  EXPECT_EQ(t.conclude(TrialOutcome::Stopped), endOf(TrialOutcome::Stopped));

  t.reset();
  t.observe(running);
  t.observe(estop);
  t.observe(stopping);  // the trip's own stop is no command
  EXPECT_FALSE(t.stopCommanded());
  EXPECT_EQ(t.conclude(TrialOutcome::Stopped),
            endOf(TrialOutcome::EStop, TripCause::EStop, "software E-stop on the ankle at t = 4.200 s (cycle 4200)"));

  t.reset();
  t.observe(torque);
  t.observe(estop);  // pressed during the trip's stop: the torque trip is how the trial ended
  const TrialEnd e = t.conclude(TrialOutcome::Stopped);
  EXPECT_EQ(e.outcome, TrialOutcome::Trip);
  EXPECT_EQ(e.trip_cause, TripCause::TorqueLimit);
  EXPECT_EQ(e.reason, "torque limit on the mtp at t = 4.200 s (cycle 4200)");
}

TEST(TrialStoreDelete, DeletesTheTrialWithItsSamplesEventsAndTagsAndNothingElse) {
  TempDir dir;
  const auto file = dir / "ws.rrf";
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
    RawDb raw(file, SQLITE_OPEN_READONLY);
    const std::string id = std::to_string(ids[1].value);
    for (const char* table : {"sample_batches", "events", "trial_tags"})
      EXPECT_EQ(raw.value(std::string("SELECT count(*) FROM ") + table + " WHERE trial_id = " + id), "0") << table;
    EXPECT_EQ(raw.value("SELECT count(*) FROM trials WHERE id = " + id), "0");
    EXPECT_EQ(raw.value("SELECT count(*) FROM sample_batches"), "6");  // 3 batches each of the other two
  }
  // A new trial does not take the deleted one's id.
  const TrialId next = store.beginTrial(TrialMeta{});
  EXPECT_GT(next.value, ids[2].value);
  store.finishTrial(next);
}

TEST(TrialStoreDelete, RefusesTheTrialBeingRecordedAndAnUnknownId) {
  TempDir dir;
  auto store = TrialStore::open(dir / "ws.rrf");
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

}  // namespace
}  // namespace rrf
