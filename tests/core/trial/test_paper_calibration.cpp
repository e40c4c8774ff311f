// The twin's calibration target (docs/digital-twin.md, "Calibration"): the paper's published gains,
// in the unit convention of paper_presets.hpp, on the paper's sine give the paper's accuracy on the default
// twin. Table 3: PID 0.8001 +- 0.0051 deg, adaptive 0.8109 +- 0.0305 deg; the bands accepted here
// are PID 0.6-1.0 deg and, for the former adaptive law (projection at its former bounds, the law the twin
// was calibrated with), 0.55-1.1 deg, with a spread over seeds.
//
// The default adaptive law (desired compensation, docs/adaptive-law.md) is held to what it was chosen
// for instead: no estimate pinned at a projection bound (at most 10 % of the steady window, on the sine
// and on the shipped real profile), stable, and at least as accurate as the PID. It tracks the sine
// better than the paper reports (0.37 deg against 0.81): a measured gap, not a band it is tuned into.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "reference/profile_csv.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"

namespace rrf {
namespace {

struct CommandStats {
  double max_fraction_at_clamp = 0.0;  // over the trials
  double max_rms_Nm = 0.0;
  std::array<double, 6> max_at_bound{};  // per estimate, over the trials
};

std::vector<double> paperTrialsDeg(ControllerKind kind, const AdaptiveGains& adaptive, CommandStats* cmd = nullptr) {
  std::vector<double> rmse;
  for (std::uint64_t seed = 1; seed <= 9; ++seed) {
    SimTrialConfig cfg;
    cfg.controller = kind;
    cfg.joints[jointIndex(Joint::Ankle)] =
        JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(), adaptive};
    cfg.duration_s = 30.0;
    cfg.steady_start_s = 5.0;
    cfg.seed = seed;
    const SimTrialResult r = runSimTrial(cfg);
    EXPECT_FALSE(r.joints.at(0).unstable) << "seed " << seed;
    if (cmd) {
      const JointRunFigures& f = r.joints.at(0).figures;
      cmd->max_fraction_at_clamp = std::max(cmd->max_fraction_at_clamp, f.command_at_clamp_fraction);
      cmd->max_rms_Nm = std::max(cmd->max_rms_Nm, f.command_rms_Nm);
      for (std::size_t b = 0; b < 6; ++b) cmd->max_at_bound[b] = std::max(cmd->max_at_bound[b], f.at_bound_fraction[b]);
    }
    rmse.push_back(radToDeg(r.joints.at(0).metrics.steady_rmse_rad));
  }
  return rmse;
}

TEST(PaperCalibration, PidWithTable2GainsHitsThePapersAccuracy) {
  const auto rmse = paperTrialsDeg(ControllerKind::Pid, adaptiveFromPaper());
  const TrialStatistics s = summarize(rmse.data(), rmse.size());
  EXPECT_GE(s.mean, 0.6);
  EXPECT_LE(s.mean, 1.0);
  EXPECT_GT(s.sd, 0.0);  // the seed changes the trial
  EXPECT_LT(s.sd, 0.1);  // ... but not its character
}

TEST(PaperCalibration, FormerAdaptiveLawWithTable1GainsIsStableAndHitsThePapersAccuracy) {
  CommandStats cmd;
  const auto rmse = paperTrialsDeg(ControllerKind::Adaptive, legacyAdaptiveFromPaper(), &cmd);
  const TrialStatistics s = summarize(rmse.data(), rmse.size());
  // Stable means no limit cycle, not only a small RMSE: with psi^ free to drift (the paper's law
  // without projection, or a bound of 1.5 psi_0 or more) the loop tracks at 0.7 deg while its command
  // saws between the +-20 N m clamps (rms 19 N m, at the clamp most of the time). With the projection
  // the encoder noise amplified by k + lambda = 303.5 still touches the clamp now and then: measured
  // 1.6 % of samples, rms 8.6 N m (docs/digital-twin.md); a limit cycle is an order of magnitude more.
  SCOPED_TRACE("command at the clamp " + std::to_string(100.0 * cmd.max_fraction_at_clamp) + " % of samples, rms " +
               std::to_string(cmd.max_rms_Nm) + " N m");
  EXPECT_LT(cmd.max_fraction_at_clamp, 0.05);
  EXPECT_LT(cmd.max_rms_Nm, 12.0);  // the PID needs 1.6 N m rms; encoder noise through k + lambda adds the rest
  EXPECT_GE(s.mean, 0.55);
  EXPECT_LE(s.mean, 1.1);
  EXPECT_GT(s.sd, 0.0);
  EXPECT_LT(s.sd, 0.15);
  // ... and this is the law whose psi^ sits at its upper bound: what the default law was chosen to fix.
  EXPECT_GT(cmd.max_at_bound[0], 0.9);
}

TEST(PaperCalibration, DefaultAdaptiveLawKeepsEveryEstimateOffItsBoundsOnThePaperSine) {
  CommandStats cmd;
  const auto rmse = paperTrialsDeg(ControllerKind::Adaptive, adaptiveFromPaper(), &cmd);
  const auto pid = paperTrialsDeg(ControllerKind::Pid, adaptiveFromPaper());
  const TrialStatistics s = summarize(rmse.data(), rmse.size());
  const TrialStatistics p = summarize(pid.data(), pid.size());
  for (std::size_t b = 0; b < 6; ++b)
    EXPECT_LE(cmd.max_at_bound[b], 0.10) << estimateName(b) << " at a bound in the steady window";
  EXPECT_LT(cmd.max_fraction_at_clamp, 0.01);
  EXPECT_LT(cmd.max_rms_Nm, 8.0);  // measured 3.8 N m; the former law's 8.6 N m came from a pinned psi^
  EXPECT_LT(s.mean, p.mean);       // measured 0.37 against 0.82 deg
  EXPECT_GT(s.mean, 0.2);          // not a twin without noise or friction
  EXPECT_LT(s.sd, 0.05);
}

TEST(PaperCalibration, DefaultAdaptiveLawMeetsThePapersRealProfileAccuracyOnTheShippedProfile) {
  // The paper's real profile: 1.1437 deg at the ankle. The shipped Fukuchi ankle profile at the paper's
  // 0.864 s stride, 3 seeds: the default adaptive law within 1.14 deg (measured 0.53), its contact phase
  // within 1.25 deg (measured 0.71), no estimate at a bound more than 10 % of the steady window.
  const GaitProfile ankle = loadGaitProfileCsv(
      RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SimTrialConfig cfg;
    cfg.controller = ControllerKind::Adaptive;
    cfg.joints[0] = JointTrialSetup{ankle.joint(Joint::Ankle), pidFromPaper(), adaptiveFromPaper()};
    cfg.ramp_in_s = 1.0;
    cfg.seed = seed;
    const SimTrialResult r = runSimTrial(cfg);
    ASSERT_FALSE(r.joints[0].unstable) << "seed " << seed;
    EXPECT_LE(radToDeg(r.joints[0].metrics.steady_rmse_rad), 1.14) << "seed " << seed;
    EXPECT_LE(radToDeg(r.joints[0].metrics.contact_rmse_rad), 1.25) << "seed " << seed;
    for (std::size_t b = 0; b < 6; ++b)
      EXPECT_LE(r.joints[0].figures.at_bound_fraction[b], 0.10) << estimateName(b) << ", seed " << seed;
    EXPECT_EQ(r.joints[0].figures.speed_limited_fraction, 0.0) << "seed " << seed;
  }
}

TEST(PaperCalibration, AdaptiveWithXiTakenInDegreesLimitCyclesAndTheSupervisorStopsIt) {
  // The other reading of Table 1 (proximal signals in degrees) adapts theta ~3000x faster: the reduced
  // model of docs/paper-units.md diverged, and on the twin the command saws between its clamps at once.
  // The engine's supervisor stops such a trial with its reason before the joint goes anywhere: evidence
  // against that reading, and a check that a diverging law is caught.
  SimTrialConfig cfg;
  cfg.controller = ControllerKind::Adaptive;
  PaperUnitConvention literal;
  literal.xi_in_degrees = true;
  cfg.joints[0] = JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(),
                                  adaptiveFromPaper(PaperAdaptiveTable{}, literal)};
  cfg.duration_s = 20.0;
  cfg.record_trace = true;
  const auto r = runSimTrial(cfg);
  ASSERT_TRUE(r.trip.has_value());
  EXPECT_EQ(r.trip->cause, TripCause::TorqueChattering);
  EXPECT_LT(r.trip->t_s, 1.0);
  EXPECT_TRUE(r.joints[0].unstable);
  for (double a : r.joints[0].trace.measured_rad) ASSERT_LT(std::abs(radToDeg(a)), 30.0);
}

}  // namespace
}  // namespace rrf
