// Per-cycle figures on the digital twin: the engine in hybrid mode on the synthetic MTP running profile
// (position in swing, the synthetic half-sine contact torque in contact) bends the twin's
// visco-elastic ground contact every cycle; the sink must find that contact's stiffness in the
// torque-angle slope of each cycle's loading branch.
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
};

TwinRun runHybridMtp(double peak_Nm, int cycles) {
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
  auto t = test::makeTwinEngine(c);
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
  for (int done = 0; done < total; ++done) {
    // One cycle at a time: the twin's load torque of this cycle is read next to its sample.
    e.runCycles(1);
    auto s = test::drainSamples(e);
    sink.onSamples(s.data(), s.size());
    for (EngineSample& x : s) {
      if (x.state == EngineState::Running) run.samples.push_back(x);
      x.axes[kMtp].joint_torque_est_Nm = t.twin->lastLoadTorqueNm(Joint::Mtp);
    }
    shoe_sink.onSamples(s.data(), s.size());
  }
  EXPECT_EQ(e.status().state, EngineState::Running);
  return run;
}

struct Spread {
  double mean = 0.0, sd = 0.0;
};
Spread stiffnessSpread(const std::vector<CycleMetrics>& cycles) {
  double sum = 0.0, sum_sq = 0.0;
  for (const CycleMetrics& m : cycles) {
    sum += m.joints[kMtp].bending_stiffness_Nm_per_rad;
    sum_sq += m.joints[kMtp].bending_stiffness_Nm_per_rad * m.joints[kMtp].bending_stiffness_Nm_per_rad;
  }
  const double n = static_cast<double>(cycles.size());
  Spread s;
  s.mean = sum / n;
  s.sd = std::sqrt(std::max(0.0, (sum_sq - n * s.mean * s.mean) / (n - 1.0)));
  return s;
}

constexpr double kContactStiffness = 150.0;  // the twin's default contact under each joint (docs/digital-twin.md)

TEST(CycleMetricsTwin, StiffnessFromTheShoeTorqueIsTheContactStiffness) {
  // The twin's own shoe torque, tau_l = k d + c phi', against the encoder's angle: the fit finds k less
  // what the viscous part takes off the loading slope (c phi' falls as the bending slows towards the
  // peak: DampingLowersTheLoadingSlopeByTheViscousTorque) and what the encoder noise (0.05 deg against a
  // window ~1.1 deg wide) takes off a least-squares slope (~2 %). The strike is fast (the joint arrives at
  // some 0.5 rad/s), so c phi' is ~1 N m at the branch's start: measured ~131 N m/rad (SD ~3 across
  // cycles). Bound: 20 % of k below, none above it (both effects only lower the slope).
  const TwinRun run = runHybridMtp(5.0, 10);
  ASSERT_GE(run.shoe_cycles.size(), 10u);
  for (const CycleMetrics& m : run.shoe_cycles) {
    const JointCycleMetrics& j = m.joints[kMtp];
    SCOPED_TRACE("cycle " + std::to_string(m.index) + ": k = " + std::to_string(j.bending_stiffness_Nm_per_rad));
    EXPECT_TRUE(m.complete);
    EXPECT_GT(j.bending_stiffness_Nm_per_rad, 0.8 * kContactStiffness);
    EXPECT_LT(j.bending_stiffness_Nm_per_rad, 1.0 * kContactStiffness);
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
    SCOPED_TRACE("cycle " + std::to_string(m.index) + ": k = " + std::to_string(j.bending_stiffness_Nm_per_rad) +
                 " N m/rad, r^2 = " + std::to_string(j.stiffness_fit_r2) + ", loop " + std::to_string(j.energy_loop_J) +
                 " J, contact " + std::to_string(j.contact_duration_s) + " s");
    EXPECT_TRUE(m.complete);
    ASSERT_TRUE(j.present);
    EXPECT_GT(j.bending_stiffness_Nm_per_rad, 0.25 * kContactStiffness);
    EXPECT_LT(j.bending_stiffness_Nm_per_rad, 0.5 * kContactStiffness);
    EXPECT_GT(j.stiffness_fit_r2, 0.9);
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
    EXPECT_EQ(m.joints[kMtp].energy_loop_J, c.joints[kMtp].energy_loop_J);
  }
}

}  // namespace
}  // namespace rrf
