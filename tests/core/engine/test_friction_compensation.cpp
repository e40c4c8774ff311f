// The position laws' CCM friction feed-forward in the engine: switched on and off mid-trial without a
// step in the command, through the parameter mailbox, validated before it is queued, without
// allocation in the cycle; and the handovers between laws stay bumpless with it on.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/axis_controller.hpp"
#include "reference/profile_csv.hpp"
#include "reference/torque_reference.hpp"
#include "support/allocation_counter.hpp"
#include "support/engine_fixture.hpp"
#include "trial/sim_trial.hpp"

namespace rrf {
namespace {

using test::armAndStart;
using test::drainEvents;
using test::drainSamples;
using test::makeTwinEngine;

FrictionCompensation ankleCompensation(bool on, double blend_s = 0.2) {
  FrictionCompensation c;
  c.enabled = on;
  c.blend_s = blend_s;
  c.model = frictionModelFromTwin(defaultAnkleTwin());
  return c;
}

// The quiet twin (no vibration) with encoders fine enough that a count flip does not kick the adaptive
// law's high-gain inner loop (a joint count through the 100 Hz velocity filter moves its command by up
// to 1 N m in one cycle): the switching tests look at the switch, not at the quantisation.
RigTwinParams smoothTwin() {
  RigTwinParams p = test::quietTwin();
  for (Joint j : kAllJoints)
    p.axis(j).encoder.joint_counts_per_rev = p.axis(j).encoder.proximal_counts_per_rev = 1 << 24;
  return p;
}

double maxStep(const std::vector<EngineSample>& s, std::size_t from, std::size_t to) {
  double m = 0.0;
  for (std::size_t i = std::max<std::size_t>(from, 1); i < std::min(to, s.size()); ++i)
    m = std::max(m, std::abs(s[i].axes[0].torque_cmd_Nm - s[i - 1].axes[0].torque_cmd_Nm));
  return m;
}

struct SwitchResult {
  double at_switch = 0.0;  // max command change per cycle over the 300 cycles after the switch
  double before = 0.0;     // max over the 1000 cycles before it (the law's own motion, as it was)
  double after = 0.0;      // max over cycles 500-1300 after it (the law's own motion, as it is now)
};

// Runs the law 4 s (friction compensation as `start`), switches it to `after` mid-trial (at t = 4 s,
// 4.6 sine periods: the CCM slides, |T_fric| near kappa_eta), runs 1.3 s more.
SwitchResult switchMidTrial(PositionLaw law, bool start, bool after, double blend_s) {
  EngineConfig c = test::sineAnkleConfig(law);
  c.axes[0].friction = ankleCompensation(start, blend_s);
  auto t = makeTwinEngine(c, 1, std::make_unique<SimulatedClock>(), smoothTwin());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(3000);
  drainSamples(e);
  e.runCycles(1000);
  std::vector<EngineSample> s = drainSamples(e);
  EXPECT_FALSE(e.setFrictionCompensation(Joint::Ankle, ankleCompensation(after, blend_s)));
  e.runCycles(1300);
  const std::vector<EngineSample> post = drainSamples(e);
  const std::size_t k0 = s.size();
  s.insert(s.end(), post.begin(), post.end());
  SwitchResult r;
  r.before = maxStep(s, 1, k0);
  r.at_switch = maxStep(s, k0, k0 + 300);
  r.after = maxStep(s, k0 + 500, k0 + 1300);
  EXPECT_EQ(e.status().state, EngineState::Running);
  bool applied = false;
  for (const auto& ev : drainEvents(e))
    applied = applied || (ev.kind == EventKind::ParamsApplied &&
                          ev.a == static_cast<std::uint32_t>(ParamKind::FrictionCompensation));
  EXPECT_TRUE(applied);
  return r;
}

// Bumpless: over the 300 cycles after the switch the command changes per cycle by no more than the
// law moves it by itself, with the compensation as it was before or as it is after (plus the ramp's
// |T_fric^| dt / blend_s = 0.6 N m x 1 ms / 0.2 s = 3 mN m), for both laws, on and off. Without the
// ramp (blend 0) the same switch steps the command by the friction torque at that instant, which the
// bound catches: the check can fail.
TEST(FrictionCompensationInEngine, SwitchingOnOrOffMidTrialDoesNotStepTheCommand) {
  for (PositionLaw law : {PositionLaw::Pid, PositionLaw::Adaptive})
    for (bool on : {true, false}) {
      SCOPED_TRACE(std::string(lawName(law)) + (on ? ": on" : ": off"));
      const SwitchResult r = switchMidTrial(law, !on, on, 0.2);
      SCOPED_TRACE("max step at the switch " + std::to_string(r.at_switch) + " N m, before " +
                   std::to_string(r.before) + " N m, after " + std::to_string(r.after) + " N m");
      EXPECT_LE(r.at_switch, std::max(r.before, r.after) + 0.005);
    }
  for (bool on : {true, false}) {
    const SwitchResult hard = switchMidTrial(PositionLaw::Pid, !on, on, 0.0);
    SCOPED_TRACE(std::string("blend 0, ") + (on ? "on" : "off") + ": step " + std::to_string(hard.at_switch) +
                 " N m, before " + std::to_string(hard.before) + ", after " + std::to_string(hard.after));
    EXPECT_GT(hard.at_switch, std::max(hard.before, hard.after) + 0.2);
  }
}

// The ramp itself, on one axis: the gain moves by dt / blend_s per cycle, from 0 to the set gain in
// blend_s, and the feed-forward is that gain times the observer's estimate.
TEST(FrictionCompensationInEngine, TheGainRampsLinearlyOverTheBlendTime) {
  AxisController ax(pidFromPaper(), adaptiveFromPaper(), TorqueGains{});
  FrictionCompensation c = ankleCompensation(false, 0.05);
  c.gain = 0.8;
  ax.setFrictionCompensation(c);
  ax.reset();
  ControlInput in;
  in.dt_s = 1e-3;
  in.ref.angle_rad = 0.0;
  double angle = 0.0;
  const auto step = [&] {
    angle += 1e-3 * 3.0;  // sliding at 3 rad/s at the pulley
    in.proximal_angle_rad = angle;
    in.joint_angle_rad = angle / 3.0;
    ax.step(in, ControlMode::Position, PositionLaw::Pid);
  };
  for (int k = 0; k < 200; ++k) step();
  EXPECT_EQ(ax.frictionGain(), 0.0);
  EXPECT_EQ(ax.frictionFeedForwardNm(), 0.0);
  c.enabled = true;
  ax.setFrictionCompensation(c);
  for (int k = 1; k <= 60; ++k) {
    step();
    EXPECT_NEAR(ax.frictionGain(), std::min(0.8, k * 1e-3 / 0.05), 1e-12) << "cycle " << k;
    EXPECT_NEAR(ax.frictionFeedForwardNm(), ax.frictionGain() * ax.frictionEstimateNm(), 1e-12);
  }
  EXPECT_GT(ax.frictionEstimateNm(), 0.6);  // sliding: about kappa_eta + T_0 + ...
}

// With the compensation on, the hybrid handovers (PID <-> torque law at the contact flags) stay within
// the bound the handover test without it holds: the PID aligns to the applied torque less the feed-forward.
// The running samples of 5 s of hybrid mode on the Fukuchi ankle profile, with or without compensation.
std::vector<EngineSample> hybridRun(bool compensated) {
  const GaitProfile p = loadGaitProfileCsv(
      RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  EngineConfig c = test::sineAnkleConfig();
  c.mode = ControlMode::Hybrid;
  c.axes[0].reference = p.joint(Joint::Ankle);
  c.axes[0].torque_reference = std::make_shared<HalfSineContactTorque>(
      p.periodS(), contactPhases(p.samples().time_s, p.samples().contact, p.periodS()), 5.0);
  c.axes[0].friction = ankleCompensation(compensated);
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  std::vector<EngineSample> all;
  for (int k = 0; k < 5; ++k) {
    e.runCycles(1000);
    for (const auto& s : drainSamples(e))
      if (s.state == EngineState::Running) all.push_back(s);
  }
  EXPECT_EQ(e.status().state, EngineState::Running);
  return all;
}

TEST(FrictionCompensationInEngine, HybridHandoversStayBumplessWithCompensationOn) {
  const std::vector<EngineSample> all = hybridRun(true), plain = hybridRun(false);
  ASSERT_GT(all.size(), 4000u);
  ASSERT_EQ(all.size(), plain.size());
  double at_switch = 0.0, elsewhere = 0.0, max_difference = 0.0;
  int switches = 0;
  for (std::size_t i = 1; i < all.size(); ++i) {
    const auto& a = all[i].axes[0];
    max_difference = std::max(max_difference, std::abs(a.torque_cmd_Nm - plain[i].axes[0].torque_cmd_Nm));
    bool near = false;
    for (std::size_t k = (i > 25 ? i - 25 : 1); k <= i; ++k)
      near = near || all[k].axes[0].in_contact != all[k - 1].axes[0].in_contact;
    switches += a.in_contact != all[i - 1].axes[0].in_contact ? 1 : 0;
    const double step = std::abs(a.torque_cmd_Nm - all[i - 1].axes[0].torque_cmd_Nm);
    (near ? at_switch : elsewhere) = std::max(near ? at_switch : elsewhere, step);
  }
  EXPECT_GE(switches, 10);
  EXPECT_GT(max_difference, 0.3);  // the feed-forward was there (same seed, same profile)
  SCOPED_TRACE("max step at switch " + std::to_string(at_switch) + " N m, elsewhere " + std::to_string(elsewhere));
  EXPECT_LE(at_switch, elsewhere + 0.05);
}

TEST(FrictionCompensationInEngine, RefusedSettingsNameTheJointAndKeepTheOldOnes) {
  auto t = makeTwinEngine(test::sineAnkleConfig());
  Engine& e = *t.engine;
  FrictionCompensation bad = ankleCompensation(true);
  bad.gain = 2.0;
  EXPECT_EQ(e.setFrictionCompensation(Joint::Ankle, bad).value_or(""),
            "ankle: friction compensation: gain = 2 is outside [0, 1]");
  bad = ankleCompensation(true);
  bad.model.kappa_eta_Nm = -0.5;
  EXPECT_EQ(e.setFrictionCompensation(Joint::Mtp, bad).value_or(""),
            "mtp: friction model: ccm.kappa_eta_Nm = -0.5 is outside [0, 10] N m");
  EXPECT_FALSE(e.acceptedConfig().axes[0].friction.enabled);
  EXPECT_FALSE(e.setFrictionCompensation(Joint::Ankle, ankleCompensation(true)));
  EXPECT_TRUE(e.acceptedConfig().axes[0].friction.enabled);
  // An engine configured with an unusable model is refused at construction.
  EngineConfig c = test::sineAnkleConfig();
  c.axes[1].friction.model.bw_sigma = 2.0;
  try {
    makeTwinEngine(c);
    FAIL() << "an engine with sigma = 2 was accepted";
  } catch (const std::invalid_argument& x) {
    EXPECT_NE(std::string(x.what()).find("mtp: friction model: ccm.bw_sigma = 2 is outside [0.5, 1]"),
              std::string::npos)
        << x.what();
  }
}

TEST(FrictionCompensationInEngine, TheCycleWithCompensationNeverAllocates) {
  EngineConfig c = test::sineAnkleConfig(PositionLaw::Adaptive);
  c.axes[0].friction = ankleCompensation(true);
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(100);
  ASSERT_FALSE(e.setFrictionCompensation(Joint::Ankle, ankleCompensation(false)));  // applied inside the count
  test::CountAllocations allocs;
  e.runCycles(2000);
  EXPECT_EQ(allocs.count(), 0u);
}

}  // namespace
}  // namespace rrf
