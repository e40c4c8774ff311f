#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "reference/profile_csv.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"

namespace rrf {
namespace {

SimTrialConfig sineTrial(ControllerKind kind, std::uint64_t seed) {
  SimTrialConfig cfg;
  cfg.controller = kind;
  cfg.joints[0] = JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(), adaptiveFromPaper()};
  cfg.duration_s = 3.0;
  cfg.steady_start_s = 1.0;
  cfg.seed = seed;
  cfg.record_trace = true;
  return cfg;
}

TEST(SimTrial, SameSeedGivesBitIdenticalTraces) {
  for (auto kind : {ControllerKind::Pid, ControllerKind::Adaptive}) {
    const auto a = runSimTrial(sineTrial(kind, 5));
    const auto b = runSimTrial(sineTrial(kind, 5));
    const auto& ta = a.joints[0].trace.measured_rad;
    const auto& tb = b.joints[0].trace.measured_rad;
    ASSERT_EQ(ta.size(), 3000u);
    ASSERT_EQ(ta.size(), tb.size());
    EXPECT_EQ(0, std::memcmp(ta.data(), tb.data(), ta.size() * sizeof(double)));
    EXPECT_NE(ta, runSimTrial(sineTrial(kind, 6)).joints[0].trace.measured_rad);
  }
}

TEST(SimTrial, AdaptiveTraceRecordsTheEstimatesEveryCycle) {
  const auto r = runSimTrial(sineTrial(ControllerKind::Adaptive, 1));
  const auto& tr = r.joints[0].trace;
  ASSERT_EQ(tr.estimates.size(), tr.t_s.size());
  EXPECT_NE(tr.estimates.front().H, tr.estimates.back().H);  // they adapt
}

TEST(SimTrial, RejectsBadConfigurationWithAReason) {
  SimTrialConfig cfg = sineTrial(ControllerKind::Pid, 1);
  cfg.joints[0]->pid.kp_Nm_per_rad = -5.0;
  try {
    runSimTrial(cfg);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ankle: PID K"), std::string::npos) << e.what();
  }
  SimTrialConfig none;
  EXPECT_THROW(runSimTrial(none), std::invalid_argument);
  cfg = sineTrial(ControllerKind::Pid, 1);
  cfg.duration_s = 0.0;
  EXPECT_THROW(runSimTrial(cfg), std::invalid_argument);
}

TEST(SimTrial, RunawayIsStoppedAndReportedUnstable) {
  SimTrialConfig cfg = sineTrial(ControllerKind::Pid, 1);
  cfg.joints[0]->pid.kp_Nm_per_rad = 0.0;  // no position feedback: the joint drifts away
  cfg.joints[0]->pid.ki_Nm_per_rad_s = 0.0;
  cfg.joints[0]->pid.kd_Nm_s_per_rad = 0.0;
  cfg.twin.ankle.ccm.offset_T0_Nm = -2.0;  // a friction offset pushes the joint off
  cfg.twin.ankle.ccm.kappa_phi_Nm_per_rad = 0.0;
  cfg.duration_s = 10.0;
  const auto r = runSimTrial(cfg);
  EXPECT_TRUE(r.joints[0].unstable);
  EXPECT_GT(r.joints[0].unstable_at_s, 0.0);
}

TEST(SimTrial, RealRunningProfileRunsOnBothJoints) {
  ColumnMapping ankle_map =
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms");
  const GaitProfile ankle =
      loadGaitProfileCsv(RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv", ankle_map);
  const GaitProfile mtp =
      loadGaitProfileCsv(RRF_RESOURCES_DIR "/profiles/synthetic_mtp_running_3p5ms.csv",
                         parseColumnMapping("pct=pct_gait_cycle,stride=0.864,mtp=mtp_deg,contact=contact"));
  SimTrialConfig cfg;
  cfg.controller = ControllerKind::Pid;
  cfg.joints[0] = JointTrialSetup{ankle.joint(Joint::Ankle), pidFromPaper(), adaptiveFromPaper()};
  cfg.ramp_in_s = 1.0;
  cfg.joints[1] = JointTrialSetup{mtp.joint(Joint::Mtp), pidFromPaper(), adaptiveFromPaper()};
  cfg.duration_s = 10.0;
  cfg.steady_start_s = 2.0;
  const auto r = runSimTrial(cfg);
  ASSERT_EQ(r.joints.size(), 2u);
  for (const auto& j : r.joints) {
    EXPECT_FALSE(j.unstable) << jointName(j.joint);
    // At the paper's 0.864 s cycle. The paper's PID on its (different) real profile: 1.14 deg ankle,
    // 0.97 deg MTP; this forefoot-strike profile is steeper, so the bound is looser (measured ~2-2.3 deg).
    EXPECT_LT(radToDeg(j.metrics.steady_rmse_rad), 3.0) << jointName(j.joint);
    EXPECT_FALSE(std::isnan(j.metrics.contact_rmse_rad));
    EXPECT_FALSE(std::isnan(j.metrics.swing_rmse_rad));
  }
}

}  // namespace
}  // namespace rrf
