// Per-cycle figures on the digital twin: the engine in hybrid mode on the synthetic MTP running profile
// (position in swing, the synthetic half-sine contact torque in contact) bends the twin's
// visco-elastic shoe every cycle; the sink must find that shoe's stiffness (the fit with the joint side's
// inertia and damping) and the strike's dynamic stiffness (the loading branch's slope).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "footwear/cycle_metrics.hpp"
#include "reference/contact_torque.hpp"
#include "reference/profile_csv.hpp"
#include "support/engine_fixture.hpp"

namespace rrf {
namespace {

constexpr std::size_t kMtp = jointIndex(Joint::Mtp);

struct TwinRun {
  std::vector<CycleMetrics> cycles;       // from the samples as the engine publishes them
  std::vector<CycleMetrics> shoe_cycles;  // the same samples with the shoe's own torque as the joint torque
  std::vector<EngineSample> samples;      // running samples, for the offline check
  double period_s = 0.0;
  double true_stiffness_Nm_per_rad = 0.0;  // the twin's MTP shoe, mean over the measured contacts
};

TwinRun runHybridMtp(double peak_Nm, int cycles, const RigTwinParams& twin = RigTwinParams{}) {
  const GaitProfile mtp =
      loadGaitProfileCsv(RRF_RESOURCES_DIR "/profiles/synthetic_mtp_running_3p5ms.csv",
                         parseColumnMapping("pct=pct_gait_cycle,stride=0.864,mtp=mtp_deg,contact=contact"));
  EngineConfig c;
  c.mode = ControlMode::Hybrid;
  c.lock_memory = false;
  c.axes[kMtp].enabled = true;
  c.axes[kMtp].law = PositionLaw::Pid;
  c.axes[kMtp].reference = mtp.joint(Joint::Mtp);
  c.axes[kMtp].torque_reference = syntheticContactTorque(*mtp.joint(Joint::Mtp), peak_Nm);
  auto t = test::makeTwinEngine(c, 1, std::make_unique<SimulatedClock>(), twin);
  Engine& e = *t.engine;
  test::armAndStart(e);

  TwinRun run;
  run.period_s = mtp.periodS();
  CycleMetricsOptions o;
  o.period_s = run.period_s;
  o.start_s = 2.0;  // after the 1 s ramp-in and the cycle it ends in
  CycleMetricsSink sink(o, [&](const CycleMetrics& m) { run.cycles.push_back(m); });
  CycleMetricsSink shoe_sink(o, [&](const CycleMetrics& m) { run.shoe_cycles.push_back(m); });
  const auto total = static_cast<int>(std::ceil((2.0 + (cycles + 1) * run.period_s) * 1000.0));
  double true_sum = 0.0;
  int true_n = 0;
  for (int done = 0; done < total; ++done) {
    // One cycle at a time: the twin's load torque of this cycle is read next to its sample.
    e.runCycles(1);
    auto s = test::drainSamples(e);
    sink.onSamples(s.data(), s.size());
    for (EngineSample& x : s) {
      if (x.state == EngineState::Running) run.samples.push_back(x);
      if (x.state == EngineState::Running && x.t_s >= o.start_s && x.axes[kMtp].in_contact) {
        true_sum += t.twin->shoe(Joint::Mtp).stiffnessNmPerRad();
        ++true_n;
      }
      x.axes[kMtp].joint_torque_est_Nm = t.twin->lastLoadTorqueNm(Joint::Mtp);
    }
    shoe_sink.onSamples(s.data(), s.size());
  }
  EXPECT_EQ(e.status().state, EngineState::Running);
  run.true_stiffness_Nm_per_rad = true_sum / true_n;
  return run;
}

struct Spread {
  double mean = 0.0, sd = 0.0;
};
Spread stiffnessSpread(const std::vector<CycleMetrics>& cycles,
                       double JointCycleMetrics::*field = &JointCycleMetrics::dynamic_stiffness_Nm_per_rad) {
  double sum = 0.0, sum_sq = 0.0;
  for (const CycleMetrics& m : cycles) {
    sum += m.joints[kMtp].*field;
    sum_sq += m.joints[kMtp].*field * (m.joints[kMtp].*field);
  }
  const double n = static_cast<double>(cycles.size());
  Spread s;
  s.mean = sum / n;
  s.sd = std::sqrt(std::max(0.0, (sum_sq - n * s.mean * s.mean) / (n - 1.0)));
  return s;
}

constexpr double kContactStiffness = 150.0;  // the twin's default contact under each joint (docs/digital-twin.md)

TEST(CycleMetricsTwin, StiffnessFromTheShoeTorqueIsTheContactStiffness) {
  // The loading branch's slope (the dynamic stiffness) of the twin's own shoe torque, tau_l = k d + c phi', against the
  // encoder's angle: the fit finds k less what the viscous part takes off the loading slope (c phi' falls as the
  // bending slows towards the peak: DampingLowersTheLoadingSlopeByTheViscousTorque) and what the encoder noise (0.05
  // deg against a window ~1.1 deg wide) takes off a least-squares slope (~2 %). The strike is fast (the joint arrives
  // at some 0.5 rad/s), so c phi' is ~1 N m at the branch's start: measured ~131 N m/rad (SD ~3 across cycles). Bound:
  // 20 % of k below, none above it (both effects only lower the slope).
  const TwinRun run = runHybridMtp(5.0, 10);
  ASSERT_GE(run.shoe_cycles.size(), 10u);
  for (const CycleMetrics& m : run.shoe_cycles) {
    const JointCycleMetrics& j = m.joints[kMtp];
    SCOPED_TRACE("cycle " + std::to_string(m.index) + ": k = " + std::to_string(j.dynamic_stiffness_Nm_per_rad));
    EXPECT_TRUE(m.complete);
    EXPECT_GT(j.dynamic_stiffness_Nm_per_rad, 0.8 * kContactStiffness);
    EXPECT_LT(j.dynamic_stiffness_Nm_per_rad, 1.0 * kContactStiffness);
    // The fit over the whole contact finds the shoe's k d + c d' (no inertia in this torque): measured
    // a mean of -2.5 %, the worst cycle -4.7 % (the encoder noise's errors in the regressors); bound 6 %.
    EXPECT_NEAR(j.bending_stiffness_Nm_per_rad, kContactStiffness, 0.06 * kContactStiffness);
    EXPECT_GT(j.stiffness_fit_r2, 0.95);
    EXPECT_GT(j.energy_loop_J, 0.0);  // the contact's damping dissipates
  }
  const Spread s = stiffnessSpread(run.shoe_cycles);
  std::printf("twin MTP stiffness from the shoe torque: mean %.1f N m/rad, SD %.2f over %zu cycles\n", s.mean, s.sd,
              run.shoe_cycles.size());
}

TEST(CycleMetricsTwin, StiffnessAtTheTorqueSensorIsTheDynamicStiffnessOfTheStrike) {
  // What the rig measures: n x (actuator torque sensor) against the joint angle. On the twin that is far
  // below the contact's k, and not by friction or noise (taking the CCM friction, the viscous terms and
  // the encoder noise out leaves it within 2 N m/rad): the foot strikes with the swing's velocity, and
  // the joint's inertia referred to the joint (J + n^2 J_p = 0.03 + 1.5^2 x 0.0158 = 0.066 kg m^2) on
  // the 150 N m/rad contact rings at 7.6 Hz; the loading branch lasts ~50 ms, well under that period,
  // so the sensor's torque carries J phi'' besides the shoe's k d: the figure is the strike's dynamic
  // stiffness. Measured ~52 N m/rad (a third of k) at the 5 N m moment; it is the same every cycle
  // (SD < 5 % of its mean), which is what a durability run compares. Band: 0.25 k .. 0.5 k.
  const TwinRun run = runHybridMtp(5.0, 10);
  ASSERT_GE(run.cycles.size(), 10u);
  for (const CycleMetrics& m : run.cycles) {
    const JointCycleMetrics& j = m.joints[kMtp];
    SCOPED_TRACE("cycle " + std::to_string(m.index) + ": k = " + std::to_string(j.dynamic_stiffness_Nm_per_rad) +
                 " N m/rad, loop " + std::to_string(j.energy_loop_J) + " J, contact " +
                 std::to_string(j.contact_duration_s) + " s");
    EXPECT_TRUE(m.complete);
    ASSERT_TRUE(j.present);
    EXPECT_GT(j.dynamic_stiffness_Nm_per_rad, 0.25 * kContactStiffness);
    EXPECT_LT(j.dynamic_stiffness_Nm_per_rad, 0.5 * kContactStiffness);
    // The contact phase is 0..34 % of the 0.864 s cycle: 35 % of it with the flag sampled each 1 ms.
    EXPECT_NEAR(j.contact_duration_s, 0.35 * 0.864, 0.01);
    EXPECT_FALSE(std::isnan(j.contact_torque_rmse_Nm));
    EXPECT_FALSE(std::isnan(j.swing_angle_rmse_rad));
  }
  const Spread s = stiffnessSpread(run.cycles);
  std::printf("twin MTP stiffness at the torque sensor: mean %.1f N m/rad, SD %.2f over %zu cycles\n", s.mean, s.sd,
              run.cycles.size());
  EXPECT_LT(s.sd, 0.05 * s.mean);
}

TEST(CycleMetricsTwin, ShoeStiffnessAtTheTorqueSensorIsTheShoes) {
  // The fit k d + c d' + m d'' + b over the contact phase on what the rig has (n x the actuator torque
  // sensor, the encoder angle). At the 20 N m contact moment: within 10 % of the shoe's k every cycle.
  // What is left is the CCM's hysteretic friction between the sensor and the joint (0.75 N m at the
  // joint), which reverses where the joint turns and so adds to the slope over the loop: measured
  // about +5 % at 20 N m, about +27 % at 5 N m (printed below), since under torque control the same
  // friction is a larger share of a smaller torque. The fitted m is about 0.09 kg m^2 (J + n^2 J_p =
  // 0.083 kg m^2 on the MTP).
  for (double peak_Nm : {20.0, 5.0}) {
    const TwinRun run = runHybridMtp(peak_Nm, 10);
    ASSERT_GE(run.cycles.size(), 10u);
    const Spread s = stiffnessSpread(run.cycles, &JointCycleMetrics::bending_stiffness_Nm_per_rad);
    std::printf("twin MTP shoe stiffness at the sensor, %.0f N m: mean %.1f N m/rad (true %.1f), SD %.2f\n", peak_Nm,
                s.mean, run.true_stiffness_Nm_per_rad, s.sd);
    if (peak_Nm != 20.0) continue;
    EXPECT_DOUBLE_EQ(run.true_stiffness_Nm_per_rad, kContactStiffness);
    for (const CycleMetrics& m : run.cycles) {
      const JointCycleMetrics& j = m.joints[kMtp];
      EXPECT_NEAR(j.bending_stiffness_Nm_per_rad, run.true_stiffness_Nm_per_rad, 0.1 * run.true_stiffness_Nm_per_rad)
          << "cycle " << m.index;
      EXPECT_GT(j.stiffness_fit_r2, 0.98);
    }
    EXPECT_LT(s.sd, 0.02 * s.mean);
  }
}

TEST(CycleMetricsTwin, ShoeStiffnessFollowsTheShoeAsItSoftens) {
  // A shoe that softens (20 % over a 300-touchdown scale), measured in two states: fresh (its
  // touchdowns 1..) and after 600 touchdowns (initial_cycles; s = 1 - 0.2 (1 - e^-2) = 0.827). The ratio
  // of the fitted k of the two states must be the ratio of the twin's true k within 2 %, at both
  // contact moments (the friction's share scales with k under torque control, see above).
  for (double peak_Nm : {20.0, 5.0}) {
    RigTwinParams fresh;
    fresh.mtp.shoe.softening_loss_fraction = 0.2;
    fresh.mtp.shoe.softening_cycles = 300.0;
    RigTwinParams worn = fresh;
    worn.mtp.shoe.initial_cycles = 600;
    const TwinRun a = runHybridMtp(peak_Nm, 10, fresh), b = runHybridMtp(peak_Nm, 10, worn);
    const double ka = stiffnessSpread(a.cycles, &JointCycleMetrics::bending_stiffness_Nm_per_rad).mean;
    const double kb = stiffnessSpread(b.cycles, &JointCycleMetrics::bending_stiffness_Nm_per_rad).mean;
    const double fitted = kb / ka, truth = b.true_stiffness_Nm_per_rad / a.true_stiffness_Nm_per_rad;
    const double dyn = stiffnessSpread(b.cycles).mean / stiffnessSpread(a.cycles).mean;
    std::printf(
        "%.0f N m: fitted %.1f -> %.1f N m/rad (ratio %.4f), true %.1f -> %.1f (ratio %.4f), dynamic ratio %.4f\n",
        peak_Nm, ka, kb, fitted, a.true_stiffness_Nm_per_rad, b.true_stiffness_Nm_per_rad, truth, dyn);
    EXPECT_LT(truth, 0.85);
    EXPECT_NEAR(fitted / truth, 1.0, 0.02) << peak_Nm << " N m";
  }
}

TEST(CycleMetricsTwin, OfflineMeasureOfTheTwinsCyclesAgrees) {
  const TwinRun run = runHybridMtp(5.0, 3);
  ASSERT_GE(run.cycles.size(), 3u);
  CycleMetricsOptions o;
  o.period_s = run.period_s;
  for (const CycleMetrics& c : run.cycles) {
    std::vector<EngineSample> mine;
    for (const EngineSample& s : run.samples)
      if (std::floor(s.t_s / run.period_s + 1e-9) == std::floor(c.start_s / run.period_s + 1e-9)) mine.push_back(s);
    const CycleMetrics m = measureCycle(mine.data(), mine.size(), o, c.index);
    EXPECT_EQ(m.samples, c.samples);
    EXPECT_EQ(m.complete, c.complete);
    EXPECT_EQ(m.joints[kMtp].bending_stiffness_Nm_per_rad, c.joints[kMtp].bending_stiffness_Nm_per_rad);
    EXPECT_EQ(m.joints[kMtp].dynamic_stiffness_Nm_per_rad, c.joints[kMtp].dynamic_stiffness_Nm_per_rad);
    EXPECT_EQ(m.joints[kMtp].stiffness_fit_r2, c.joints[kMtp].stiffness_fit_r2);
    EXPECT_EQ(m.joints[kMtp].energy_loop_J, c.joints[kMtp].energy_loop_J);
  }
}

}  // namespace
}  // namespace rrf
