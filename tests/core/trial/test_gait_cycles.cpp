// Gait-cycle segmentation on a synthetic sine: exact cycle counts for each way of finding cycles, the
// mean cycle equals the sine, the SD is ~0 for identical cycles and > 0 with noise.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "synthetic_trial.hpp"
#include "trial/gait_cycles.hpp"

namespace rrf {
namespace {

using test::syntheticTrial;
using test::SyntheticTrialSpec;

// 1.25 Hz (0.8 s) for 10 s at 1 kHz; A = 0.4 rad. Linear interpolation between 1 ms samples is off by
// at most A (2 pi f dt)^2 / 8 = 3.1e-6 rad.
constexpr double kInterpTol = 4e-6;

void expectMeanIsTheSine(const JointGaitCycles& jc, const std::vector<double>& phase, double shift_pct) {
  ASSERT_EQ(jc.measured_rad.mean.size(), phase.size());
  for (std::size_t i = 0; i < phase.size(); ++i) {
    const double expected = 0.4 * std::sin(2.0 * std::numbers::pi * (phase[i] + shift_pct) / 100.0);
    ASSERT_NEAR(jc.reference_rad.mean[i], expected, kInterpTol) << "phase " << phase[i] << " %";
    ASSERT_NEAR(jc.measured_rad.mean[i], expected, kInterpTol) << "phase " << phase[i] << " %";
  }
}

TEST(GaitCycles, ByKnownPeriod) {
  SyntheticTrialSpec sp;
  const auto s = syntheticTrial(sp);
  GaitCycleOptions o;
  o.period_s = 0.8;
  const GaitCycleSet set = segmentGaitCycles(s, o);
  ASSERT_EQ(set.phase_pct.size(), 201u);
  EXPECT_DOUBLE_EQ(set.phase_pct.front(), 0.0);
  EXPECT_DOUBLE_EQ(set.phase_pct[1], 0.5);
  EXPECT_DOUBLE_EQ(set.phase_pct.back(), 100.0);
  ASSERT_TRUE(set.joints[0].has_value());
  EXPECT_FALSE(set.joints[1].has_value());
  const JointGaitCycles& jc = *set.joints[0];
  EXPECT_EQ(jc.source, CycleSource::Period);
  ASSERT_EQ(jc.cycles.size(), 12u);  // [0, 0.8) ... [8.8, 9.6); [9.6, 10.4) runs past the end
  EXPECT_NEAR(jc.cycles[0].start_s, 0.0, 1e-12);
  EXPECT_NEAR(jc.cycles.back().end_s, 9.6, 1e-9);
  EXPECT_NEAR(jc.mean_period_s, 0.8, 1e-12);
  expectMeanIsTheSine(jc, set.phase_pct, 0.0);
  for (std::size_t i = 0; i < set.phase_pct.size(); ++i) {
    ASSERT_LT(jc.measured_rad.sd[i], 1e-9);  // identical cycles
    ASSERT_LT(jc.error_rad.sd[i], 1e-12);
    ASSERT_NEAR(jc.error_rad.mean[i], 0.0, 1e-12);
  }

  o.start_s = 2.0;  // cycles from the first boundary at or after 2 s: 2.4, 3.2, ..., 8.8
  EXPECT_EQ(segmentGaitCycles(s, o).joints[0]->cycles.size(), 9u);
  o.grid_points = 11;
  EXPECT_EQ(segmentGaitCycles(s, o).joints[0]->cycles[0].measured_rad.size(), 11u);
}

TEST(GaitCycles, ByContactOnsets) {
  SyntheticTrialSpec sp;  // contact from 60 % of each cycle: onsets at 0.48 + 0.8 k
  const auto s = syntheticTrial(sp);
  const GaitCycleSet set = segmentGaitCycles(s);
  const JointGaitCycles& jc = *set.joints[0];
  EXPECT_EQ(jc.source, CycleSource::ContactOnsets);
  ASSERT_EQ(jc.cycles.size(), 11u);  // 12 onsets (0.48 ... 9.28): 11 cycles between them
  EXPECT_NEAR(jc.cycles[0].start_s, 0.48, 1e-9);
  EXPECT_NEAR(jc.mean_period_s, 0.8, 1e-9);
  expectMeanIsTheSine(jc, set.phase_pct, 60.0);  // a cycle starts at 60 % of the sine's
}

TEST(GaitCycles, ByReferencePhase) {
  SyntheticTrialSpec sp;
  sp.contact_from = 1.0;  // no contact flags
  const auto s = syntheticTrial(sp);
  const GaitCycleSet set = segmentGaitCycles(s);
  const JointGaitCycles& jc = *set.joints[0];
  EXPECT_EQ(jc.source, CycleSource::ReferencePhase);
  // Upward mid-range crossings at 0.8 k; the one at t = 0 has no lower sample before it: 0.8 ... 9.6,
  // 12 crossings, 11 cycles.
  ASSERT_EQ(jc.cycles.size(), 11u);
  EXPECT_NEAR(jc.cycles[0].start_s, 0.8, 1e-6);
  expectMeanIsTheSine(jc, set.phase_pct, 0.0);
}

TEST(GaitCycles, NoiseGivesAPositiveSdOfAboutTheNoise) {
  SyntheticTrialSpec sp;
  std::uint64_t state = 12345;
  // Uniform noise in [-1, 1] mrad (SD 0.577 mrad), deterministic.
  sp.error = [&state](double, bool) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return 1e-3 * (static_cast<double>(state >> 11) / 9007199254740992.0 * 2.0 - 1.0);
  };
  const auto s = syntheticTrial(sp);
  GaitCycleOptions o;
  o.period_s = 0.8;
  const JointGaitCycles jc = *segmentGaitCycles(s, o).joints[0];
  double mean_sd = 0.0;
  for (double v : jc.error_rad.sd) {
    ASSERT_GT(v, 0.0);
    mean_sd += v / static_cast<double>(jc.error_rad.sd.size());
  }
  EXPECT_NEAR(mean_sd, 1e-3 / std::sqrt(3.0), 0.2e-3);
  for (double v : jc.reference_rad.sd) ASSERT_LT(v, 1e-9);  // the reference is still identical
}

TEST(GaitCycles, BadOptionsAreRefused) {
  const auto s = syntheticTrial(SyntheticTrialSpec{});
  GaitCycleOptions o;
  o.grid_points = 1;
  EXPECT_THROW(segmentGaitCycles(s, o), std::invalid_argument);
  o.grid_points = 201;
  o.period_s = -1.0;
  EXPECT_THROW(segmentGaitCycles(s, o), std::invalid_argument);
  EXPECT_FALSE(segmentGaitCycles({}).joints[0].has_value());
}

}  // namespace
}  // namespace rrf
