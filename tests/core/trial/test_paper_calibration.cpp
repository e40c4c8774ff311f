// The twin's calibration target (issue: foundation, section 4): the paper's published gains, in the
// unit convention of paper_presets.hpp, on the paper's sine give the paper's accuracy on the default
// twin. Table 3: PID 0.8001 +- 0.0051 deg, adaptive 0.8109 +- 0.0305 deg; the bands accepted here
// are PID 0.6-1.0 deg and adaptive 0.55-1.1 deg, with a spread over seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"

namespace rrf {
namespace {

std::vector<double> paperTrialsDeg(ControllerKind kind) {
  std::vector<double> rmse;
  for (std::uint64_t seed = 1; seed <= 9; ++seed) {
    SimTrialConfig cfg;
    cfg.controller = kind;
    cfg.joints[jointIndex(Joint::Ankle)] =
        JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(), adaptiveFromPaper()};
    cfg.duration_s = 30.0;
    cfg.steady_start_s = 5.0;
    cfg.seed = seed;
    const SimTrialResult r = runSimTrial(cfg);
    EXPECT_FALSE(r.joints.at(0).unstable) << "seed " << seed;
    rmse.push_back(radToDeg(r.joints.at(0).metrics.steady_rmse_rad));
  }
  return rmse;
}

TEST(PaperCalibration, PidWithTable2GainsHitsThePapersAccuracy) {
  const auto rmse = paperTrialsDeg(ControllerKind::Pid);
  const TrialStatistics s = summarize(rmse.data(), rmse.size());
  EXPECT_GE(s.mean, 0.6);
  EXPECT_LE(s.mean, 1.0);
  EXPECT_GT(s.sd, 0.0);  // the seed changes the trial
  EXPECT_LT(s.sd, 0.1);  // ... but not its character
}

TEST(PaperCalibration, AdaptiveWithTable1GainsIsStableAndHitsThePapersAccuracy) {
  const auto rmse = paperTrialsDeg(ControllerKind::Adaptive);
  const TrialStatistics s = summarize(rmse.data(), rmse.size());
  EXPECT_GE(s.mean, 0.55);
  EXPECT_LE(s.mean, 1.1);
  EXPECT_GT(s.sd, 0.0);
  EXPECT_LT(s.sd, 0.15);
}

TEST(PaperCalibration, AdaptiveWithXiTakenInDegreesIsHeldByProjection) {
  // The other reading of Table 1 (proximal signals in degrees) adapts theta ~3000x faster. The paper
  // notes' reduced model diverged; with projection the loop must stay bounded (it may track worse).
  SimTrialConfig cfg;
  cfg.controller = ControllerKind::Adaptive;
  PaperUnitConvention literal;
  literal.xi_in_degrees = true;
  cfg.joints[0] = JointTrialSetup{std::make_shared<SineReference>(paperSine()), pidFromPaper(),
                                  adaptiveFromPaper(PaperAdaptiveTable{}, literal)};
  cfg.duration_s = 20.0;
  const auto r = runSimTrial(cfg);
  EXPECT_FALSE(r.joints[0].unstable);
  EXPECT_LT(radToDeg(r.joints[0].metrics.max_abs_error_rad), 10.0);
}

}  // namespace
}  // namespace rrf
