#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "metrics/tracking_metrics.hpp"
#include "support/allocation_counter.hpp"
#include "support/engine_fixture.hpp"

namespace rrf {
namespace {

using test::armAndStart;
using test::drainEvents;
using test::drainSamples;
using test::makeTwinEngine;
using test::sineAnkleConfig;

TEST(Engine, RejectsAnInvalidConfigurationWithTheReason) {
  EngineConfig c = sineAnkleConfig();
  c.rate_hz = 50.0;
  EXPECT_THROW(makeTwinEngine(c), std::invalid_argument);
  c = sineAnkleConfig();
  c.axes[0].reference.reset();
  try {
    makeTwinEngine(c);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ankle: an enabled axis needs a reference"), std::string::npos);
  }
}

TEST(Engine, StateMachineFollowsIdleArmedRunningStoppingIdle) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  EXPECT_TRUE(e.start().has_value());  // not armed
  EXPECT_TRUE(e.reset().has_value());  // not faulted
  ASSERT_FALSE(e.arm());
  e.runCycles(1);
  EXPECT_EQ(e.status().state, EngineState::Armed);
  EXPECT_TRUE(e.arm().has_value());  // already armed
  ASSERT_FALSE(e.start());
  e.runCycles(500);
  EXPECT_EQ(e.status().state, EngineState::Running);
  ASSERT_FALSE(e.stop());
  e.runCycles(1000);
  EXPECT_EQ(e.status().state, EngineState::Idle);  // stopped at standstill, not faulted
  EXPECT_FALSE(e.status().last_trip.has_value());
  std::vector<EngineState> seen;
  for (const auto& ev : drainEvents(e))
    if (ev.kind == EventKind::StateChanged) seen.push_back(static_cast<EngineState>(ev.a));
  EXPECT_EQ(seen, (std::vector<EngineState>{EngineState::Armed, EngineState::Running, EngineState::Stopping,
                                            EngineState::Idle}));
}

TEST(Engine, TracksThePapersSineWithinTheCalibratedBand) {
  // The PID and the former adaptive law (projection at its former bounds) within the paper's band; the
  // default adaptive law tracks better than both (test_paper_calibration.cpp, docs/adaptive-law.md).
  struct Case {
    const char* name;
    PositionLaw law;
    bool former;
    double lo_deg, hi_deg;
  };
  for (const Case& k :
       {Case{"pid", PositionLaw::Pid, false, 0.5, 1.1}, Case{"former adaptive", PositionLaw::Adaptive, true, 0.5, 1.1},
        Case{"default adaptive", PositionLaw::Adaptive, false, 0.2, 0.7}}) {
    EngineConfig c = sineAnkleConfig(k.law);
    if (k.former) c.axes[0].adaptive = withFiltersForRate(legacyAdaptiveFromPaper(), c.rate_hz);
    auto t = makeTwinEngine(c, 3);
    Engine& e = *t.engine;
    armAndStart(e);
    TrackingMetricsAccumulator acc(5.0);
    for (int i = 0; i < 15; ++i) {  // 15 s, drained every second (the queue holds 16 s)
      e.runCycles(1000);
      for (const auto& s : drainSamples(e))
        if (s.state == EngineState::Running) acc.add(s.t_s, s.axes[0].ref_angle_rad, s.axes[0].joint_angle_rad, false);
    }
    const double rmse_deg = radToDeg(acc.result().steady_rmse_rad);
    EXPECT_GT(rmse_deg, k.lo_deg) << k.name;
    EXPECT_LT(rmse_deg, k.hi_deg) << k.name;
    EXPECT_EQ(e.status().samples_dropped, 0u);
  }
}

TEST(Engine, GainChangeIsValidatedAppliedAtACycleBoundaryAndRecordedAsAnEvent) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(100);
  drainEvents(e);
  PidGains bad = pidFromPaper();
  bad.kp_Nm_per_rad = -1.0;
  const auto why = e.setPidGains(Joint::Ankle, bad);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("ankle: PID K must be"), std::string::npos) << *why;
  EXPECT_DOUBLE_EQ(e.acceptedConfig().axes[0].pid.kp_Nm_per_rad, pidFromPaper().kp_Nm_per_rad);  // old value kept

  PidGains g = pidFromPaper();
  g.kp_Nm_per_rad *= 1.5;
  ASSERT_FALSE(e.setPidGains(Joint::Ankle, g));
  const std::uint64_t before = e.status().cycle;
  e.runCycles(1);
  const auto events = drainEvents(e);
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, EventKind::ParamsApplied);
  EXPECT_EQ(events[0].a, static_cast<std::uint32_t>(ParamKind::Pid));
  EXPECT_EQ(events[0].cycle, before);  // took effect at the start of the next cycle
  EXPECT_EQ(events[0].joint, Joint::Ankle);
}

TEST(Engine, ReferenceCannotChangeMidTrial) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(10);
  const auto why = e.setReference(Joint::Ankle, std::make_shared<SineReference>(SineParams{0.1, 1.0, 0.0}));
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("stop first"), std::string::npos);
}

TEST(Engine, ModeNeedingATorqueReferenceIsRejected) {
  auto t = makeTwinEngine(sineAnkleConfig());
  const auto why = t.engine->setMode(ControlMode::Torque);
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("torque reference"), std::string::npos);
  EXPECT_EQ(t.engine->acceptedConfig().mode, ControlMode::Position);
}

TEST(Engine, TrialRampsInFromWhereTheJointStands) {
  EngineConfig c = sineAnkleConfig();
  c.axes[0].reference = std::make_shared<SineReference>(SineParams{degToRad(20.0), 1.0, degToRad(-10.0)});
  auto t = makeTwinEngine(c);  // the twin's joint rests at 0; the reference starts at -10 deg
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(2000);
  std::vector<EngineSample> run;
  for (const auto& s : drainSamples(e))
    if (s.state == EngineState::Running) run.push_back(s);
  ASSERT_GT(run.size(), 1500u);
  // At the start the set-point is where the joint is, at rest: no step for the controller to chase.
  EXPECT_NEAR(run.front().axes[0].ref_angle_rad, 0.0, 1e-3);
  EXPECT_NEAR(run.front().axes[0].ref_velocity_rad_s, 0.0, 1e-9);
  // After the 1 s ramp it is the reference itself.
  const auto& late = run[1500].axes[0];
  EXPECT_NEAR(late.ref_angle_rad, degToRad(20.0) * std::sin(2.0 * M_PI * 1.0 * run[1500].t_s) + degToRad(-10.0), 1e-9);
  EXPECT_EQ(e.status().state, EngineState::Running);
}

TEST(Engine, CycleNeverAllocates) {
  EngineConfig c = sineAnkleConfig(PositionLaw::Adaptive);
  c.axes[1].enabled = true;
  c.axes[1].reference = std::make_shared<SineReference>(SineParams{0.2, 1.157, 0.1});
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(100);
  PidGains g = pidFromPaper();
  ASSERT_FALSE(e.setPidGains(Joint::Mtp, g));  // a change in flight, applied inside the counted cycles
  test::CountAllocations allocs;
  e.runCycles(2000);
  EXPECT_EQ(allocs.count(), 0u);
}

TEST(Engine, DropsAreCountedWhenNobodyDrainsAndTheLoopNeverBlocks) {
  auto t = makeTwinEngine(sineAnkleConfig());
  Engine& e = *t.engine;
  e.runCycles(Engine::kSampleQueueCapacity + 100);
  EXPECT_EQ(e.status().samples_dropped, 100u);
  const auto s = drainSamples(e);
  ASSERT_EQ(s.size(), Engine::kSampleQueueCapacity);
  EXPECT_EQ(s.front().cycle, 0u);  // the oldest are kept, the newest dropped
}

}  // namespace
}  // namespace rrf
