// TrialRecorder records how an engine trial ended: from its events (an E-stop, a trip with its reason)
// or, without a trip, the outcome it is given; a failed write records 'incomplete' with the reason.
#include <gtest/gtest.h>

#include "store/store_test_support.hpp"
#include "trial/trial_metadata.hpp"
#include "trial_test_support.hpp"

namespace rrf {
namespace {

using test::TempDir;

struct RecordedEngine {
  explicit RecordedEngine(const std::filesystem::path& file)
      : store(TrialStore::open(file)), config(test::sineAnkleConfig()), twin(test::makeTwinEngine(config)) {
    hub.emplace(*twin.engine, 256);
    rec.emplace(store);
    hub->addSink(&*rec);
  }
  ~RecordedEngine() { hub->removeSink(&*rec); }
  Engine& engine() { return *twin.engine; }
  TrialId start() {
    const TrialId id = rec->begin(buildTrialMeta(config, TrialContext{}));
    test::armAndStart(engine());
    test::runRecorded(engine(), *hub, *rec, 1500);
    return id;
  }
  void settle() {
    test::runRecorded(engine(), *hub, *rec, 1500);
    hub->pump();
  }

  TrialStore store;
  EngineConfig config;
  test::TwinEngine twin;
  std::optional<SampleHub> hub;
  std::optional<TrialRecorder> rec;
};

TEST(TrialRecorderOutcome, AStoppedTrialWithoutATripTakesTheOutcomeGiven) {
  TempDir dir;
  RecordedEngine r(dir / "ws.rrf");
  const TrialId a = r.start();
  ASSERT_FALSE(r.engine().stop());
  r.settle();
  EXPECT_EQ(r.rec->finish().end.outcome, TrialOutcome::Completed);  // the default: a planned end
  const TrialId b = r.start();
  ASSERT_FALSE(r.engine().stop());
  r.settle();
  const RecorderStatus st = r.rec->finish(TrialOutcome::Stopped);
  EXPECT_EQ(st.state, RecorderState::Finished);
  EXPECT_EQ(st.end.outcome, TrialOutcome::Stopped);
  EXPECT_EQ(r.store.meta(a).end.outcome, TrialOutcome::Completed);
  EXPECT_EQ(r.store.meta(b).end.outcome, TrialOutcome::Stopped);
}

TEST(TrialRecorderOutcome, AnEStopIsRecordedAsTheEStopWhateverTheCallerSays) {
  TempDir dir;
  RecordedEngine r(dir / "ws.rrf");
  const TrialId id = r.start();
  r.engine().eStop();
  r.settle();
  ASSERT_EQ(r.engine().status().state, EngineState::Faulted);
  const RecorderStatus st = r.rec->finish(TrialOutcome::Stopped);
  EXPECT_EQ(st.end.outcome, TrialOutcome::EStop);
  const TrialEnd stored = r.store.meta(id).end;
  EXPECT_EQ(stored.outcome, TrialOutcome::EStop);
  EXPECT_EQ(stored.trip_cause, TripCause::EStop);
  EXPECT_NE(stored.reason.find(tripName(TripCause::EStop)), std::string::npos) << stored.reason;
}

TEST(TrialRecorderOutcome, ATripIsRecordedWithItsCauseAndReason) {
  TempDir dir;
  RecordedEngine r(dir / "ws.rrf");
  const TrialId id = r.start();
  // An angle limit well inside the sine's swing (25 deg): the supervisor trips on it.
  AxisSafetyLimits l = r.config.axes[jointIndex(Joint::Ankle)].limits;
  l.max_angle_rad = 0.05;
  ASSERT_FALSE(r.engine().setLimits(Joint::Ankle, l));
  r.settle();
  ASSERT_EQ(r.engine().status().state, EngineState::Faulted);
  const TripRecord trip = *r.engine().status().last_trip;
  ASSERT_NE(trip.cause, TripCause::EStop);
  r.rec->finish(TrialOutcome::Stopped);
  const TrialEnd stored = r.store.meta(id).end;
  EXPECT_EQ(stored.outcome, TrialOutcome::Trip);
  EXPECT_EQ(stored.trip_cause, trip.cause);
  EXPECT_EQ(stored.reason, tripReasonText(trip));
}

TEST(TrialRecorderOutcome, TheCallersOwnVerdictIsRecordedAsGiven) {
  TempDir dir;
  RecordedEngine r(dir / "ws.rrf");
  const TrialId id = r.start();
  ASSERT_FALSE(r.engine().stop());
  r.settle();
  TrialEnd quit;
  quit.outcome = TrialOutcome::Quit;
  r.rec->finish(quit);
  EXPECT_EQ(r.store.meta(id).end, quit);
}

TEST(TrialRecorderOutcome, AFailedWriteRecordsIncompleteWithTheStoresMessage) {
  TempDir dir;
  TrialStoreOptions o;
  o.max_workspace_bytes = 1u << 20;
  auto store = TrialStore::open(dir / "small.rrf", o);
  EngineConfig c = test::sineAnkleConfig();
  auto t = test::makeTwinEngine(c);
  SampleHub hub(*t.engine, 256);
  TrialRecorder rec(store);
  hub.addSink(&rec);
  const TrialId id = rec.begin(buildTrialMeta(c, TrialContext{}));
  test::armAndStart(*t.engine);
  for (int i = 0; i < 40 && !rec.failed(); ++i) test::runRecorded(*t.engine, hub, rec, 1000);
  ASSERT_TRUE(rec.failed());
  const RecorderStatus st = rec.finish(TrialOutcome::Stopped);
  hub.removeSink(&rec);
  EXPECT_EQ(st.end.outcome, TrialOutcome::Incomplete);
  const TrialEnd stored = store.meta(id).end;
  EXPECT_EQ(stored.outcome, TrialOutcome::Incomplete);
  EXPECT_NE(stored.reason.find("the recording failed"), std::string::npos) << stored.reason;
  EXPECT_NE(stored.reason.find("small.rrf"), std::string::npos) << stored.reason;
}

}  // namespace
}  // namespace rrf
