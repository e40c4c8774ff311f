// Torque mode, hybrid per gait phase, and bumpless switching between them.
#include <gtest/gtest.h>

#include <cmath>

#include "reference/profile_csv.hpp"
#include "reference/ramp_in.hpp"
#include "support/engine_fixture.hpp"

namespace rrf {
namespace {

using test::armAndStart;
using test::drainEvents;
using test::drainSamples;
using test::makeTwinEngine;

struct ProfileRefs {
  std::shared_ptr<const Reference> angle;
  std::shared_ptr<const TorqueReference> torque;
};

// The shipped real ankle profile at the paper's 0.864 s cycle, with the synthetic half-sine moment over
// its contact phases (peak 5 N m).
ProfileRefs ankleProfile() {
  const GaitProfile p = loadGaitProfileCsv(
      RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  ProfileRefs r;
  r.angle = p.joint(Joint::Ankle);
  r.torque = std::make_shared<HalfSineContactTorque>(
      p.periodS(), contactPhases(p.samples().time_s, p.samples().contact, p.periodS()), 5.0);
  return r;
}

TEST(EngineModes, TorqueModeHoldsTheJointTorqueWithinTheCcmFrictionBound) {
  EngineConfig c = test::sineAnkleConfig();
  c.mode = ControlMode::Torque;
  c.axes[0].torque_reference = std::make_shared<ConstantTorque>(-5.0);
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(2000);
  const auto s = drainSamples(e);
  ASSERT_EQ(s.back().axes[0].active, ActiveLaw::Torque);
  EXPECT_EQ(e.status().state, EngineState::Running);
  // The law closes the loop on n x (actuator torque sensor): that estimate meets the reference ...
  EXPECT_NEAR(s.back().axes[0].joint_torque_est_Nm, -5.0, 0.05);
  // ... and the true joint torque (the ground's load) misses it by what the CCM friction takes between
  // sensor and joint: at most n (kappa_eta + |T_0| + drift) = 3 x (0.6 + 0.02) x 1.2 = 2.2 N m.
  const double true_Nm = t.twin->lastLoadTorqueNm(Joint::Ankle);
  EXPECT_LT(true_Nm, 0.0);
  EXPECT_NEAR(true_Nm, -5.0, 2.2);
}

TEST(EngineModes, HybridSwitchesLawsAtTheContactFlagsBumplessly) {
  const ProfileRefs refs = ankleProfile();
  EngineConfig c = test::sineAnkleConfig();
  c.mode = ControlMode::Hybrid;
  c.axes[0].reference = refs.angle;
  c.axes[0].torque_reference = refs.torque;
  auto t = makeTwinEngine(c);
  Engine& e = *t.engine;
  armAndStart(e);
  std::vector<EngineSample> all;
  for (int k = 0; k < 5; ++k) {
    e.runCycles(1000);
    for (const auto& s : drainSamples(e))
      if (s.state == EngineState::Running) all.push_back(s);
  }
  ASSERT_GT(all.size(), 4000u);
  EXPECT_EQ(e.status().state, EngineState::Running);

  int switches = 0;
  double max_step_at_switch = 0.0, max_step_elsewhere = 0.0;
  for (std::size_t i = 1; i < all.size(); ++i) {
    const auto& a = all[i].axes[0];
    EXPECT_EQ(a.active, a.in_contact ? ActiveLaw::Torque : ActiveLaw::Pid) << "t = " << all[i].t_s;
    const bool near_switch = [&] {
      for (std::size_t k = (i > 25 ? i - 25 : 1); k <= i; ++k)
        if (all[k].axes[0].in_contact != all[k - 1].axes[0].in_contact) return true;
      return false;
    }();
    if (a.in_contact != all[i - 1].axes[0].in_contact) ++switches;
    const double step = std::abs(a.torque_cmd_Nm - all[i - 1].axes[0].torque_cmd_Nm);
    (near_switch ? max_step_at_switch : max_step_elsewhere) =
        std::max(near_switch ? max_step_at_switch : max_step_elsewhere, step);
  }
  // 5 s of a 0.864 s cycle: 5-6 contact phases, two switches each.
  EXPECT_GE(switches, 10);
  // Bumpless: within the 25 cycles after a switch the command moves no more per cycle than the laws
  // move it between switches (the documented bound: the remaining mismatch spread over the 20-cycle
  // blend plus the new law's own rate).
  SCOPED_TRACE("max step at switch " + std::to_string(max_step_at_switch) + " N m, elsewhere " +
               std::to_string(max_step_elsewhere) + " N m");
  EXPECT_LE(max_step_at_switch, max_step_elsewhere + 0.05);

  int phase_events = 0;
  for (const auto& ev : drainEvents(e)) phase_events += ev.kind == EventKind::GaitPhaseSwitch ? 1 : 0;
  EXPECT_EQ(phase_events, switches + 1);  // +1: the first contact at t = 0 counts as a switch from swing
}

TEST(EngineModes, LiveSwitchFromPidToAdaptiveIsBumpless) {
  auto t =
      makeTwinEngine(test::sineAnkleConfig(PositionLaw::Pid), 1, std::make_unique<SimulatedClock>(), test::quietTwin());
  Engine& e = *t.engine;
  armAndStart(e);
  e.runCycles(5000);
  drainSamples(e);
  ASSERT_FALSE(e.setPositionLaw(Joint::Ankle, PositionLaw::Adaptive));
  e.runCycles(1000);
  const auto s = drainSamples(e);
  ASSERT_EQ(s.size(), 1000u);
  auto maxStep = [&](std::size_t from, std::size_t to) {
    double m = 0.0;
    for (std::size_t i = from; i < to; ++i)
      m = std::max(m, std::abs(s[i].axes[0].torque_cmd_Nm - s[i - 1].axes[0].torque_cmd_Nm));
    return m;
  };
  const double during_blend = maxStep(1, 25);
  const double settled = maxStep(100, 1000);  // the adaptive law's own motion once it drives alone
  EXPECT_EQ(s.back().axes[0].active, ActiveLaw::Adaptive);
  SCOPED_TRACE("max step during the handover " + std::to_string(during_blend) + " N m, adaptive alone " +
               std::to_string(settled) + " N m");
  EXPECT_LE(during_blend, settled + 0.05);
  EXPECT_EQ(e.status().state, EngineState::Running);
}

}  // namespace
}  // namespace rrf
