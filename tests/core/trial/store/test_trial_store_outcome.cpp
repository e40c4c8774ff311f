// A trial left open by a dead process reads 'incomplete' on the next open of its workspace file; an
// unknown stored outcome is corruption; the tracker reads how a trial ended from its events. (How an
// outcome is stored and read back, and deleting, are the store contract's: contract/.)
#include <gtest/gtest.h>

#include "store_test_support.hpp"
#include "trial/store/trial_outcome.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {
namespace {

using test::endOf;
using test::RawDb;
using test::syntheticSamples;
using test::TempDir;
using Kind = TrialStoreError::Kind;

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

}  // namespace
}  // namespace rrf
