// The adaptation variants of the robust adaptive law (AdaptationVariant, adaptive_controller.hpp): each
// update law against one Euler step worked by hand, what each variant does at its bounds, the
// divergence guard, and the default law on the twin through the engine (estimates off their bounds).
#include <gtest/gtest.h>

#include "adaptive_test_gains.hpp"

#include <cmath>
#include <limits>

#include "common/units.hpp"
#include "control/adaptive_controller.hpp"
#include "control/paper_presets.hpp"
#include "support/engine_fixture.hpp"

namespace rrf {
namespace {

using test::handGains;

// The state of test_adaptive_controller's first-step test: z1 = 0.01, z2 = -0.065, x2 = 0,
// xi = (0.06, 0, 0), phi_r' = 0.1, phi_r'' = 2.0; u_bar = 22.846.
ControlInput handInput() {
  ControlInput in;
  in.joint_angle_rad = 0.02;
  in.proximal_angle_rad = 0.06;
  in.dt_s = 1e-3;
  in.ref = ReferenceSample{0.01, 0.1, 2.0, false};
  return in;
}
constexpr double kUBar = 19.7275 + 0.1125 + 2.0 + 0.006 + 1.0;

TEST(AdaptationVariant, NamesRoundTripAndUnknownNamesAreRefused) {
  for (AdaptationVariant v : kAllAdaptationVariants) EXPECT_EQ(parseAdaptationVariant(adaptationVariantName(v)), v);
  EXPECT_EQ(std::string(adaptationVariantName(AdaptationVariant::Literal)), "literal");
  EXPECT_EQ(std::string(adaptationVariantName(AdaptationVariant::Projection)), "projection");
  EXPECT_EQ(std::string(adaptationVariantName(AdaptationVariant::DesiredCompensation)), "desired-compensation");
  EXPECT_FALSE(parseAdaptationVariant("Projection"));
  EXPECT_FALSE(parseAdaptationVariant(""));
  EXPECT_EQ(std::string(estimateName(0)), "psi");
  EXPECT_EQ(std::string(estimateName(5)), "theta_3");
}

TEST(AdaptationVariant, LiteralStepIsEq16AsPrinted) {
  AdaptiveController c(handGains(AdaptationVariant::Literal));
  const ControlOutput out = c.step(handInput());
  EXPECT_NEAR(out.torque_cmd_Nm, 0.05 * kUBar, 1e-12);
  const auto& e = c.estimates();
  EXPECT_NEAR(e.psi, 0.05 + 1e-3 * (-0.2 * -0.065 * kUBar - 0.01 * 0.05), 1e-15);
  EXPECT_NEAR(e.b, 0.5 + 1e-3 * (-0.01 * 0.5), 1e-15);
  EXPECT_NEAR(e.H, 1.0 + 1e-3 * (0.4 * 0.065 - 0.01 * 1.0), 1e-15);
  EXPECT_NEAR(e.theta[0], 0.1 + 1e-3 * (-0.1 * -0.065 * 0.06 - 0.01 * 0.1), 1e-15);
}

TEST(AdaptationVariant, DesiredCompensationStepUsesTheReferenceAndLeaksTowardTheInitialValues) {
  AdaptiveGains g = handGains(AdaptationVariant::DesiredCompensation);
  g.dead_zone_rad_s = 0.015;  // |z2| = 0.065: z2 as the laws see it is -0.05
  AdaptiveController c(g);
  // From the initial values the leakage toward them is 0: the step is the regressors' alone.
  const ControlOutput out = c.step(handInput());
  EXPECT_NEAR(out.torque_cmd_Nm, 0.05 * kUBar, 1e-12);  // the control is Eq. 15 whatever the variant
  const double z2a = -0.05;
  // u_d = phi_r'' + b^ phi_r' + theta^ . xi = 2.0 + 0.5 * 0.1 + 0.1 * 0.06 = 2.056
  const double u_d = 2.0 + 0.05 + 0.006;
  const auto& e = c.estimates();
  EXPECT_NEAR(e.psi, 0.05 + 1e-3 * (-0.2 * z2a * u_d), 1e-15);
  EXPECT_NEAR(e.b, 0.5 + 1e-3 * (-0.05 * z2a * 0.1), 1e-15);  // regressor phi_r', not x2 = 0
  EXPECT_NEAR(e.H, 1.0 + 1e-3 * (0.4 * 0.05), 1e-15);
  EXPECT_NEAR(e.theta[0], 0.1 + 1e-3 * (-0.1 * z2a * 0.06), 1e-15);
  EXPECT_NEAR(e.theta[1], 0.2, 1e-15);
  EXPECT_NEAR(e.theta[2], 0.3, 1e-15);
}

TEST(AdaptationVariant, DesiredCompensationLeaksTowardTheInitialEstimatesNotZero) {
  AdaptiveGains g = handGains(AdaptationVariant::DesiredCompensation);
  g.sigma_psi_per_s = g.sigma_b_per_s = g.sigma_H_per_s = 0.5;
  g.sigma_theta_per_s = {0.5, 0.5, 0.5};
  g.dead_zone_rad_s = 1.0;  // no adaptation: leakage alone
  AdaptiveController c(g);
  ControlInput in = handInput();
  for (int i = 0; i < 5000; ++i) c.step(in);
  const auto& e = c.estimates();
  EXPECT_NEAR(e.psi, 0.05, 1e-12);
  EXPECT_NEAR(e.b, 0.5, 1e-12);
  EXPECT_NEAR(e.H, 1.0, 1e-12);
  EXPECT_NEAR(e.theta[2], 0.3, 1e-12);
}

TEST(AdaptationVariant, DeadZoneStopsAdaptationInsideAndShiftsItOutside) {
  AdaptiveGains g = handGains(AdaptationVariant::Projection);
  g.sigma_psi_per_s = g.sigma_b_per_s = g.sigma_H_per_s = 0.0;
  g.sigma_theta_per_s = {0, 0, 0};
  g.dead_zone_rad_s = 0.1;  // |z2| = 0.065 inside
  AdaptiveController inside(g);
  inside.step(handInput());
  EXPECT_EQ(inside.estimates().psi, 0.05);
  EXPECT_EQ(inside.estimates().H, 1.0);
  g.dead_zone_rad_s = 0.015;  // outside: the laws see z2 = -0.05
  AdaptiveController outside(g);
  outside.step(handInput());
  EXPECT_NEAR(outside.estimates().psi, 0.05 + 1e-3 * (-0.2 * -0.05 * kUBar), 1e-15);
  EXPECT_NEAR(outside.estimates().H, 1.0 + 1e-3 * 0.4 * 0.05, 1e-15);
}

// A constant error with the joint at rest: -delta z2 u_bar > 0 every step, so psi^ only climbs.
ControlInput constantError() {
  ControlInput in;
  in.dt_s = 1e-3;
  in.joint_angle_rad = 0.01;
  in.proximal_angle_rad = 100.0;  // absurd proximal angle: the theta laws push hard
  return in;
}

TEST(AdaptationVariant, LiteralHasNoProjection) {
  AdaptiveGains g = adaptiveFromPaper();
  g.variant = AdaptationVariant::Literal;
  AdaptiveController c(g);
  for (int i = 0; i < 20000; ++i) c.step(constantError());
  const auto& e = c.estimates();
  EXPECT_GT(e.psi, g.upper.psi * 2.0);                              // far beyond the bound projection would hold
  EXPECT_LT(e.theta[0], legacyAdaptiveFromPaper().lower.theta[0]);  // -gamma z2 xi < 0: below the bound 0
  EXPECT_FALSE(c.diverged());
  for (bool b : estimatesAtBound(e, g)) EXPECT_FALSE(b);  // no bounds, so never "at" one
}

TEST(AdaptationVariant, ProjectionRespectsTheGivenBounds) {
  AdaptiveGains g = adaptiveFromPaper();
  g.variant = AdaptationVariant::Projection;
  g.dead_zone_rad_s = 0.0;  // |z2| = 0.035 rad/s would sit inside the default dead zone
  g.lower.psi = 0.9 * g.initial.psi;
  g.upper.psi = 1.05 * g.initial.psi;
  g.lower.theta = {-0.25, -0.5, -0.75};
  g.upper.theta = {0.25, 0.5, 0.75};
  g.upper.H = 1.5 * g.initial.H;
  AdaptiveController c(g);
  for (int i = 0; i < 20000; ++i) {
    c.step(constantError());
    const auto& e = c.estimates();
    ASSERT_GE(e.psi, g.lower.psi);
    ASSERT_LE(e.psi, g.upper.psi);
    ASSERT_LE(e.H, g.upper.H);
    for (std::size_t k = 0; k < 3; ++k) {
      ASSERT_GE(e.theta[k], g.lower.theta[k]);
      ASSERT_LE(e.theta[k], g.upper.theta[k]);
    }
  }
  EXPECT_EQ(c.estimates().psi, g.upper.psi);
  EXPECT_EQ(c.estimates().theta[0], g.lower.theta[0]);
  const auto at = estimatesAtBound(c.estimates(), g);
  EXPECT_TRUE(at[0]);
  EXPECT_TRUE(at[3]);
  EXPECT_GT(c.atBoundFraction(0), 0.9);
  EXPECT_GT(c.psiAtUpperBoundFraction(), 0.9);
}

TEST(AdaptationVariant, EstimatesAtBoundIsExactAtTheBoundAndFalseInside) {
  AdaptiveGains g = robustAdaptiveFromPaper();
  AdaptiveEstimates e = g.initial;
  e.b = 10.0;  // initial b and theta sit on the legacy lower bounds, not on the default ones
  auto at = estimatesAtBound(e, g);
  for (std::size_t i = 0; i < kEstimateCount; ++i) EXPECT_FALSE(at[i]) << estimateName(i);
  e.psi = g.upper.psi;
  e.H = g.lower.H;
  e.theta[2] = g.upper.theta[2] * 2.0;  // beyond counts as at
  at = estimatesAtBound(e, g);
  EXPECT_TRUE(at[0]);
  EXPECT_FALSE(at[1]);
  EXPECT_TRUE(at[2]);
  EXPECT_TRUE(at[5]);
  // The legacy law's theta starts on its lower bound 0 (the other variant's b does too).
  const AdaptiveGains legacy = legacyAdaptiveFromPaper();
  EXPECT_TRUE(estimatesAtBound(legacy.initial, legacy)[3]);
}

TEST(AdaptationVariant, PresetsKeepTheOldLawAvailable) {
  const AdaptiveGains d = robustAdaptiveFromPaper();
  EXPECT_EQ(d.variant, AdaptationVariant::DesiredCompensation);
  EXPECT_EQ(d.lower.theta[1], -d.upper.theta[1]);
  EXPECT_EQ(d.dead_zone_rad_s, kDefaultAdaptationDeadZoneRadS);
  EXPECT_EQ(d.sigma_theta_per_s[0], kDefaultThetaLeakagePerS);
  const AdaptiveGains old = legacyAdaptiveFromPaper();
  EXPECT_EQ(old.variant, AdaptationVariant::Projection);
  EXPECT_EQ(old.dead_zone_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(old.lower.psi, old.initial.psi / 2.0);
  EXPECT_DOUBLE_EQ(old.upper.psi, old.initial.psi * 1.2);
  EXPECT_EQ(old.lower.theta[0], 0.0);
  EXPECT_EQ(old.sigma_theta_per_s[2], old.sigma_psi_per_s);
  EXPECT_EQ(literalAdaptiveFromPaper().variant, AdaptationVariant::Literal);
  for (const AdaptiveGains& g : {d, old, literalAdaptiveFromPaper()}) EXPECT_FALSE(validate(g, 1000.0));
}

TEST(AdaptationVariant, ValidationOfTheNewFields) {
  AdaptiveGains g = adaptiveFromPaper();
  g.dead_zone_rad_s = -1.0;
  EXPECT_TRUE(validate(g, 1000.0));
  g = adaptiveFromPaper();
  g.variant = static_cast<AdaptationVariant>(7);
  ASSERT_TRUE(validate(g, 1000.0));
  EXPECT_NE(validate(g, 1000.0)->find("variant"), std::string::npos);
  // The literal law ignores its bounds, so bounds that exclude the initial value do not matter to it.
  g = literalAdaptiveFromPaper();
  g.upper.psi = g.initial.psi / 4.0;
  EXPECT_FALSE(validate(g, 1000.0));
  g.variant = AdaptationVariant::Projection;
  EXPECT_TRUE(validate(g, 1000.0));
}

// A non-finite estimate (delta so large that one step overflows) must not reach the drive.
TEST(AdaptationVariant, ADivergedLawCommandsZeroUntilReset) {
  AdaptiveGains g = literalAdaptiveFromPaper();
  g.delta = 1e308;
  AdaptiveController c(g);
  ControlInput in = constantError();
  in.joint_angle_rad = 1.0;  // z2 = 3.5 rad/s: the first psi^ step overflows
  in.proximal_angle_rad = 0.0;
  bool seen = false;
  for (int i = 0; i < 100; ++i) {
    const bool was_diverged = c.diverged();  // the step that overflows still commands from finite estimates
    const ControlOutput out = c.step(in);
    ASSERT_TRUE(std::isfinite(out.torque_cmd_Nm));
    if (was_diverged) {
      seen = true;
      EXPECT_EQ(out.torque_cmd_Nm, 0.0);
      EXPECT_EQ(out.speed_limit_motor_rad_s, 0.0);
    }
    const auto& e = c.estimates();
    ASSERT_TRUE(std::isfinite(e.psi) && std::isfinite(e.b) && std::isfinite(e.H));
  }
  EXPECT_TRUE(seen);
  c.reset();
  EXPECT_FALSE(c.diverged());
  EXPECT_NE(c.step(in).torque_cmd_Nm, 0.0);
}

// Through the engine on the twin: the literal law's divergence ends the trial with a trip and its reason,
// and the drive never gets a non-finite command.
TEST(AdaptationVariantOnTwin, LiteralLawTripsTheSupervisor) {
  for (double delta_scale : {1.0, 1e300}) {
    EngineConfig c = test::sineAnkleConfig(PositionLaw::Adaptive);
    c.axes[0].adaptive = literalAdaptiveFromPaper();
    c.axes[0].adaptive.delta *= delta_scale;
    auto te = test::makeTwinEngine(c, 1);
    test::armAndStart(*te.engine);
    bool tripped = false;
    for (int k = 0; k < 300 && !tripped; ++k) {
      te.engine->runCycles(100);
      for (const EngineSample& s : test::drainSamples(*te.engine)) ASSERT_TRUE(std::isfinite(s.axes[0].torque_cmd_Nm));
      tripped = te.engine->status().state != EngineState::Running;
    }
    ASSERT_TRUE(tripped) << "delta x " << delta_scale << ": the literal law ran 30 s without a trip";
    ASSERT_TRUE(te.engine->status().last_trip.has_value());
    EXPECT_NE(te.engine->status().last_trip->cause, TripCause::None);
  }
}

// The recommended law keeps every estimate off its bounds on the paper's sine (docs/adaptive-law.md).
TEST(AdaptationVariantOnTwin, RobustLawKeepsTheEstimatesOffTheirBoundsOnThePaperSine) {
  EngineConfig c = test::sineAnkleConfig(PositionLaw::Adaptive);
  c.ramp_in_s = 0.0;
  c.axes[0].adaptive = robustAdaptiveFromPaper();
  auto te = test::makeTwinEngine(c, 1);
  test::armAndStart(*te.engine);
  std::array<std::size_t, kEstimateCount> at{};
  std::size_t n = 0;
  double se = 0.0;
  for (int k = 0; k < 200; ++k) {
    te.engine->runCycles(100);
    for (const EngineSample& s : test::drainSamples(*te.engine)) {
      if (s.state != EngineState::Running || s.t_s < 5.0) continue;
      const auto b = estimatesAtBound(s.axes[0].estimates, te.engine->acceptedConfig().axes[0].adaptive);
      for (std::size_t i = 0; i < kEstimateCount; ++i) at[i] += b[i] ? 1u : 0u;
      se += s.axes[0].error_rad * s.axes[0].error_rad;
      ++n;
    }
    ASSERT_EQ(te.engine->status().state, EngineState::Running);
  }
  ASSERT_GT(n, 10000u);
  for (std::size_t i = 0; i < kEstimateCount; ++i)
    EXPECT_LT(static_cast<double>(at[i]) / static_cast<double>(n), 0.10) << estimateName(i);
  EXPECT_LT(radToDeg(std::sqrt(se / static_cast<double>(n))), 1.1);
}

// The counter-case of the test above: the former law holds psi^ on its ceiling most of the time.
TEST(AdaptationVariantOnTwin, LegacyProjectionPinsPsiAtItsUpperBound) {
  EngineConfig c = test::sineAnkleConfig(PositionLaw::Adaptive);
  c.ramp_in_s = 0.0;
  c.axes[0].adaptive = legacyAdaptiveFromPaper();
  auto te = test::makeTwinEngine(c, 1);
  test::armAndStart(*te.engine);
  std::size_t at = 0, n = 0;
  for (int k = 0; k < 200; ++k) {
    te.engine->runCycles(100);
    for (const EngineSample& s : test::drainSamples(*te.engine)) {
      if (s.state != EngineState::Running || s.t_s < 5.0) continue;
      at += estimatesAtBound(s.axes[0].estimates, c.axes[0].adaptive)[0] ? 1u : 0u;
      ++n;
    }
  }
  ASSERT_GT(n, 10000u);
  EXPECT_GT(static_cast<double>(at) / static_cast<double>(n), 0.5);
}

}  // namespace
}  // namespace rrf
