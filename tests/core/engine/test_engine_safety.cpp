// Fault injection: each case must end in the expected state with a safe command (zero torque, speed
// limit 0) from the cycle the trip is detected in, and a trip record saying what, when and the values.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>

#include "support/engine_fixture.hpp"
#include "support/late_clock.hpp"

namespace rrf {
namespace {

using test::armAndStart;
using test::drainEvents;
using test::drainSamples;
using test::LateClock;
using test::makeTwinEngine;
using test::sineAnkleConfig;

// Runs until the first sample of the trial (armed or running) whose state is not Running; returns the
// samples from there on.
std::vector<EngineSample> runUntilTrip(Engine& e, int max_cycles) {
  std::vector<EngineSample> after;
  const EngineState s0 = e.status().state;
  bool ran = s0 == EngineState::Running || s0 == EngineState::Armed, tripped = false;
  for (int i = 0; i < max_cycles; ++i) {
    e.runCycles(1);
    for (const auto& s : drainSamples(e)) {
      ran = ran || s.state == EngineState::Running;
      if (ran && (s.state == EngineState::Stopping || s.state == EngineState::Faulted)) tripped = true;
      if (tripped) after.push_back(s);
    }
    if (tripped && e.status().state == EngineState::Faulted) {
      e.runCycles(5);
      for (const auto& s : drainSamples(e)) after.push_back(s);
      break;
    }
  }
  return after;
}

void expectSafeFromTheTripOn(const std::vector<EngineSample>& after) {
  ASSERT_FALSE(after.empty()) << "never tripped";
  for (const auto& s : after) {
    EXPECT_EQ(s.axes[0].torque_cmd_Nm, 0.0) << "cycle " << s.cycle;
    EXPECT_EQ(s.axes[0].speed_limit_motor_rad_s, 0.0) << "cycle " << s.cycle;
  }
}

TEST(EngineSafety, EStopMidTrialStopsWithinOneCycleAndNeedsAReset) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(2000);
  drainSamples(e);
  const std::uint64_t pressed_at = e.status().cycle;
  e.eStop();
  const auto after = runUntilTrip(e, 3000);
  expectSafeFromTheTripOn(after);
  EXPECT_EQ(after.front().cycle, pressed_at);  // the very next cycle
  EXPECT_EQ(e.status().state, EngineState::Faulted);
  ASSERT_TRUE(e.status().last_trip.has_value());
  EXPECT_EQ(e.status().last_trip->cause, TripCause::EStop);
  EXPECT_TRUE(e.arm().has_value());  // faulted: no arming before a reset
  ASSERT_FALSE(e.reset());
  e.runCycles(1);
  EXPECT_EQ(e.status().state, EngineState::Idle);
  ASSERT_FALSE(e.arm());  // and the E-stop latch was cleared by the reset
  e.runCycles(2);
  EXPECT_EQ(e.status().state, EngineState::Armed);
}

TEST(EngineSafety, JointAngleLimitTripsWithTheValueAndTheLimit) {
  EngineConfig c = sineAnkleConfig();
  c.axes[0].limits.max_angle_rad = degToRad(10.0);  // the 25 deg sine must cross it
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  const auto after = runUntilTrip(e, 2000);
  expectSafeFromTheTripOn(after);
  const auto trip = e.status().last_trip;
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->cause, TripCause::JointAngleLimit);
  EXPECT_GT(trip->value, degToRad(10.0));
  EXPECT_DOUBLE_EQ(trip->limit, degToRad(10.0));
  EXPECT_EQ(e.status().state, EngineState::Faulted);
  bool trip_event = false;
  for (const auto& ev : drainEvents(e))
    trip_event = trip_event || (ev.kind == EventKind::Trip && ev.trip.cause == TripCause::JointAngleLimit);
  EXPECT_TRUE(trip_event);
}

TEST(EngineSafety, EncoderJumpTrips) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(500);
  drainSamples(e);
  t.twin->inject(Joint::Ankle, InjectedFault::EncoderJump);
  const auto after = runUntilTrip(e, 2000);
  expectSafeFromTheTripOn(after);
  EXPECT_EQ(e.status().last_trip->cause, TripCause::SensorJump);
  EXPECT_NEAR(e.status().last_trip->value, 0.5, 0.05);
}

TEST(EngineSafety, StuckSensorTripsWithinItsTime) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(500);
  drainSamples(e);
  const std::uint64_t stuck_at = e.status().cycle;
  t.twin->inject(Joint::Ankle, InjectedFault::StuckSensor);
  const auto after = runUntilTrip(e, 3000);
  expectSafeFromTheTripOn(after);
  const auto trip = e.status().last_trip;
  ASSERT_TRUE(trip.has_value());
  // Either the stuck-sensor check or the tracking watchdog may see it first; both are right.
  EXPECT_TRUE(trip->cause == TripCause::SensorStuck || trip->cause == TripCause::TrackingError)
      << tripName(trip->cause);
  EXPECT_LT(trip->cycle - stuck_at, 400u);  // 0.25 s stuck time + detection
}

TEST(EngineSafety, IoFaultCutsTorqueAtOnce) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(300);
  drainSamples(e);
  t.twin->inject(Joint::Ankle, InjectedFault::IoFailure);
  e.runCycles(1);
  const auto s = drainSamples(e);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].axes[0].torque_cmd_Nm, 0.0);
  EXPECT_EQ(e.status().state, EngineState::Faulted);  // torque off: no waiting for standstill
  EXPECT_EQ(e.status().last_trip->cause, TripCause::IoFault);
}

TEST(EngineSafety, TrackingErrorWatchdogTrips) {
  EngineConfig c = sineAnkleConfig();
  c.axes[0].pid.kp_Nm_per_rad = 1.0;  // far too soft to follow the sine
  c.axes[0].pid.ki_Nm_per_rad_s = 0.0;
  c.axes[0].pid.kd_Nm_s_per_rad = 0.0;
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  const auto after = runUntilTrip(e, 5000);
  expectSafeFromTheTripOn(after);
  const auto trip = e.status().last_trip;
  ASSERT_TRUE(trip.has_value());
  EXPECT_EQ(trip->cause, TripCause::TrackingError);
  EXPECT_GT(std::abs(trip->value), degToRad(10.0));
}

// Runs the paper's sine with one limit set below what the sine needs; the trial must trip on it, end
// faulted with a safe command from the trip on, and record the value that crossed the limit.
TripRecord runIntoLimit(AxisSafetyLimits& (*limits)(EngineConfig&), void (*tighten)(AxisSafetyLimits&)) {
  EngineConfig c = sineAnkleConfig();
  tighten(limits(c));
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  expectSafeFromTheTripOn(runUntilTrip(e, 2000));
  EXPECT_EQ(e.status().state, EngineState::Faulted);
  const auto trip = e.status().last_trip;
  EXPECT_TRUE(trip.has_value());
  return trip.value_or(TripRecord{});
}

AxisSafetyLimits& ankleLimits(EngineConfig& c) { return c.axes[0].limits; }

TEST(EngineSafety, MotorSpeedLimitTrips) {
  // The sine needs about 76 motor rad/s at its peak.
  const TripRecord trip = runIntoLimit(ankleLimits, [](AxisSafetyLimits& l) { l.max_motor_speed_rad_s = 40.0; });
  EXPECT_EQ(trip.cause, TripCause::MotorSpeedLimit);
  EXPECT_GT(std::abs(trip.value), 40.0);
}

TEST(EngineSafety, TorqueCommandLimitTrips) {
  // The sine needs about 1.6 N m rms.
  const TripRecord trip = runIntoLimit(ankleLimits, [](AxisSafetyLimits& l) { l.max_torque_cmd_Nm = 0.5; });
  EXPECT_EQ(trip.cause, TripCause::TorqueLimit);
  EXPECT_GT(std::abs(trip.value), 0.5);
  EXPECT_DOUBLE_EQ(trip.limit, 0.5);
}

TEST(EngineSafety, NormalStopEndsIdleNotFaulted) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(1500);
  ASSERT_FALSE(e.stop());
  e.runCycles(1500);
  EXPECT_EQ(e.status().state, EngineState::Idle);
  EXPECT_FALSE(e.status().last_trip.has_value());
  const auto s = drainSamples(e);
  EXPECT_EQ(s.back().axes[0].torque_cmd_Nm, 0.0);
  EXPECT_LT(std::abs(s.back().axes[0].motor_velocity_rad_s), 2.0);  // braked to standstill
}

// The twin advances in lockstep with the cycle, so late cycles cannot move a joint: with the default
// policy (max_stall_s = 0) they are counted, never tripped on, and never caught up in a burst.
TEST(EngineSafety, OverrunsOnALockstepRigAreCountedNeverTripped) {
  EngineConfig c = sineAnkleConfig();
  ASSERT_EQ(c.supervisor.max_stall_s, 0.0);
  auto t = makeTwinEngine(c, 1, std::make_unique<LateClock>(600, 1'500'000));  // 1.5 ms late at 1 kHz
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(3000);
  EXPECT_EQ(e.status().state, EngineState::Running);
  EXPECT_FALSE(e.status().last_trip.has_value());
  const auto stats = e.cycleStats();
  EXPECT_GE(stats.overruns, 2000u);
  // No burst: every executed cycle is one sample; cycles did not run back to back to catch up.
  EXPECT_EQ(stats.cycles, 3001u);
}

// A real-time rig's drives go without commands while the cycle stalls: lateness is measured in time
// (the gap between two cycles beyond one period) and trips beyond max_stall_s, however few cycles it is.
// One stall of stall_ns at cycle 600 of 1000, with a 20 ms limit.
struct StallRun {
  std::optional<TripRecord> trip;
  EngineState state;
  std::uint64_t overruns;
};
StallRun runWithOneStall(std::int64_t stall_ns) {
  EngineConfig c = sineAnkleConfig();
  c.supervisor.max_stall_s = 0.020;
  auto t = makeTwinEngine(c, 1, std::make_unique<LateClock>(599, stall_ns, 1));
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(1000);
  return {e.status().last_trip, e.status().state, e.cycleStats().overruns};
}

TEST(EngineSafety, AStallLongerThanTheLimitTripsWithItsLengthInTime) {
  const StallRun r = runWithOneStall(30'000'000);
  ASSERT_TRUE(r.trip.has_value());
  EXPECT_EQ(r.trip->cause, TripCause::Overrun);
  EXPECT_NEAR(r.trip->value, 0.030, 0.0011);  // the stall, to within one period
  EXPECT_DOUBLE_EQ(r.trip->limit, 0.020);
}

TEST(EngineSafety, AStallShorterThanTheLimitDoesNotTrip) {
  const StallRun r = runWithOneStall(15'000'000);
  EXPECT_FALSE(r.trip.has_value());
  EXPECT_EQ(r.state, EngineState::Running);
  EXPECT_GE(r.overruns, 14u);
}

TEST(EngineSafety, AnAbsurdOverrunLimitIsRefused) {
  EngineConfig c = sineAnkleConfig();
  c.supervisor.max_stall_s = -1.0;
  EXPECT_FALSE(validate(c) == std::nullopt);
  c.supervisor.max_stall_s = std::nan("");
  EXPECT_FALSE(validate(c) == std::nullopt);
}

}  // namespace
}  // namespace rrf
