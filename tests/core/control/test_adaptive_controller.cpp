#include <gtest/gtest.h>

#include "adaptive_test_gains.hpp"

#include <cmath>

#include "common/units.hpp"
#include "control/adaptive_controller.hpp"
#include "control/paper_presets.hpp"
#include "support/allocation_counter.hpp"
#include "twin/rng.hpp"

namespace rrf {
namespace {

using test::handGains;

TEST(AdaptiveController, FirstStepMatchesEq15And16ByHand) {
  AdaptiveController c(handGains());
  ControlInput in;
  in.joint_angle_rad = 0.02;
  in.proximal_angle_rad = 0.06;
  in.dt_s = 1e-3;
  in.ref = ReferenceSample{0.01, 0.1, 2.0, false};
  const ControlOutput out = c.step(in);
  // Estimators start at rest: x2 = 0, xi = (0.06, 0, 0).
  // z1 = 0.01, z2 = (0 - 0.1) + 3.5 * 0.01 = -0.065, sgn(z2) = -1.
  EXPECT_NEAR(c.z1(), 0.01, 1e-15);
  EXPECT_NEAR(c.z2(), -0.065, 1e-15);
  // u_bar = -(303.5)(-0.065) + (12.25 - 1)(0.01) + 2.0 + 0.5 * 0 + 0.1 * 0.06 - 1.0 * (-1) = 22.846
  const double u_bar = 19.7275 + 0.1125 + 2.0 + 0.006 + 1.0;
  EXPECT_NEAR(out.torque_cmd_Nm, 0.05 * u_bar, 1e-12);
  // Eq. 16, one Euler step of 1 ms from the initial estimates.
  const auto& e = c.estimates();
  EXPECT_NEAR(e.psi, 0.05 + 1e-3 * (-0.2 * -0.065 * u_bar - 0.01 * 0.05), 1e-15);
  EXPECT_NEAR(e.b, 0.5 + 1e-3 * (-0.05 * -0.065 * 0.0 - 0.01 * 0.5), 1e-15);
  EXPECT_NEAR(e.H, 1.0 + 1e-3 * (0.4 * 0.065 - 0.01 * 1.0), 1e-15);
  EXPECT_NEAR(e.theta[0], 0.1 + 1e-3 * (-0.1 * -0.065 * 0.06 - 0.01 * 0.1), 1e-15);
  EXPECT_NEAR(e.theta[1], 0.2 + 1e-3 * (-0.01 * 0.2), 1e-15);
  EXPECT_NEAR(e.theta[2], 0.3 + 1e-3 * (-0.01 * 0.3), 1e-15);
}

TEST(AdaptiveController, BoundaryLayerReplacesSignInsideTheLayer) {
  AdaptiveGains g = handGains();
  g.delta = g.mu = g.rho = 0.0;
  g.gamma = {0, 0, 0};
  g.initial = AdaptiveEstimates{1.0, 0.0, 2.0, {0, 0, 0}};
  g.boundary_layer_rad_s = 0.1;
  AdaptiveController c(g);
  ControlInput in;
  in.joint_angle_rad = 0.0;
  in.ref = ReferenceSample{0.0, -0.05, 0.0, false};  // z1 = 0, z2 = 0.05 = half the layer
  const double u = c.step(in).torque_cmd_Nm;
  // u = psi (-(k + lambda) z2 - H * 0.5) = -(303.5 * 0.05) - 1.0
  EXPECT_NEAR(u, -(303.5 * 0.05) - 2.0 * 0.5, 1e-12);
}

// With z2 = 0 and xi = 0 every update law is pure leakage, x' = -sigma x: after n Euler steps each
// estimate is x0 (1 - sigma dt)^n. Catches a missing or sign-flipped leakage term in any law.
TEST(AdaptiveController, LeakageAloneDecaysEveryEstimateGeometrically) {
  AdaptiveGains g = handGains();
  g.sigma_psi_per_s = 0.5;
  g.sigma_b_per_s = 0.7;
  g.sigma_H_per_s = 0.9;
  g.sigma_theta_per_s = {0.3, 0.4, 0.6};
  AdaptiveController c(g);
  ControlInput in;  // joint at the reference (0), at rest, proximal angle 0: z1 = z2 = 0, xi = 0
  in.dt_s = 1e-3;
  const int n = 2000;
  for (int i = 0; i < n; ++i) c.step(in);
  ASSERT_EQ(c.z2(), 0.0);
  auto decayed = [&](double x0, double sigma) { return x0 * std::pow(1.0 - sigma * 1e-3, n); };
  const auto& e = c.estimates();
  EXPECT_NEAR(e.psi, decayed(0.05, 0.5), 1e-12);
  EXPECT_NEAR(e.b, decayed(0.5, 0.7), 1e-12);
  EXPECT_NEAR(e.H, decayed(1.0, 0.9), 1e-12);
  EXPECT_NEAR(e.theta[0], decayed(0.1, 0.3), 1e-12);
  EXPECT_NEAR(e.theta[1], decayed(0.2, 0.4), 1e-12);
  EXPECT_NEAR(e.theta[2], decayed(0.3, 0.6), 1e-12);
}

// With leakage, each law x' = -sigma x + f with |f| <= F keeps |x| <= max(|x0|, F / sigma) (forward Euler
// with sigma dt < 1 preserves it). F is taken from the controller's signals (z2, u_bar, x2, xi), not
// from the estimates, so a wrong update law breaks the bound.
TEST(AdaptiveController, LeakageKeepsEstimatesWithinTheirTheoreticalBound) {
  AdaptiveGains g = handGains();
  const double sigma = 0.5;
  g.sigma_psi_per_s = g.sigma_b_per_s = g.sigma_H_per_s = sigma;
  g.sigma_theta_per_s = {sigma, sigma, sigma};
  AdaptiveController c(g);
  TwinRng rng(7);
  const double dt = 1e-3;
  double F_psi = 0, F_b = 0, F_H = 0;
  std::array<double, 3> F_theta{};
  double peak_psi = 0, peak_b = 0, peak_H = 0;
  std::array<double, 3> peak_theta{};
  for (int i = 0; i < 200000; ++i) {
    const double t = i * dt;
    ControlInput in;
    in.dt_s = dt;
    in.joint_angle_rad = 0.3 * std::sin(7.0 * t) + 0.01 * (rng.uniform() - 0.5);
    in.proximal_angle_rad = 3.0 * in.joint_angle_rad + 0.01 * (rng.uniform() - 0.5);
    in.ref = ReferenceSample{0.3 * std::sin(7.0 * t + 0.1), 2.1 * std::cos(7.0 * t + 0.1),
                             -14.7 * std::sin(7.0 * t + 0.1), false};
    c.step(in);
    const double z2 = c.z2();
    F_psi = std::max(F_psi, g.delta * std::abs(z2 * c.uBar()));
    F_b = std::max(F_b, g.rho * std::abs(z2 * c.jointVelocity()));
    F_H = std::max(F_H, g.mu * std::abs(z2));
    const std::array<double, 3> xi{in.proximal_angle_rad, c.proximalVelocity(), c.proximalAcceleration()};
    for (std::size_t k = 0; k < 3; ++k) F_theta[k] = std::max(F_theta[k], g.gamma[k] * std::abs(z2 * xi[k]));
    const auto& e = c.estimates();
    peak_psi = std::max(peak_psi, std::abs(e.psi));
    peak_b = std::max(peak_b, std::abs(e.b));
    peak_H = std::max(peak_H, std::abs(e.H));
    for (std::size_t k = 0; k < 3; ++k) peak_theta[k] = std::max(peak_theta[k], std::abs(e.theta[k]));
    ASSERT_TRUE(std::isfinite(e.psi) && std::isfinite(e.H) && std::isfinite(e.b));
  }
  // The bound uses the running maximum of F, which can only be larger than F at the time it acted.
  EXPECT_LE(peak_psi, std::max(0.05, F_psi / sigma) * (1 + 1e-9));
  EXPECT_LE(peak_b, std::max(0.5, F_b / sigma) * (1 + 1e-9));
  EXPECT_LE(peak_H, std::max(1.0, F_H / sigma) * (1 + 1e-9));
  const std::array<double, 3> theta0{0.1, 0.2, 0.3};
  for (std::size_t k = 0; k < 3; ++k) EXPECT_LE(peak_theta[k], std::max(theta0[k], F_theta[k] / sigma) * (1 + 1e-9));
  // And the estimates did move (the bound was exercised, not met trivially by standing still).
  EXPECT_GT(peak_H, 1.0);
}

TEST(AdaptiveController, WithoutLeakageHatHGrowsWithoutBound) {
  // The counter-case: H^' = mu |z2| >= 0 with sigma_H = 0 only grows while any error remains.
  AdaptiveGains g = handGains();
  g.sigma_H_per_s = 0.0;
  AdaptiveController c(g);
  ControlInput in;
  in.dt_s = 1e-3;
  in.joint_angle_rad = 0.01;  // constant error: |z2| = 0.035 rad/s
  for (int i = 0; i < 100000; ++i) c.step(in);
  EXPECT_NEAR(c.estimates().H, 1.0 + 100.0 * 0.4 * 0.035, 1e-3);  // linear growth, no bound
}

TEST(AdaptiveController, ProjectionKeepsEstimatesInsideTheirBounds) {
  AdaptiveGains g = adaptiveFromPaper();
  AdaptiveController c(g);
  ControlInput in;
  in.dt_s = 1e-3;
  for (int i = 0; i < 20000; ++i) {
    in.joint_angle_rad = 0.2 * std::sin(0.01 * i);
    in.proximal_angle_rad = 100.0 * std::cos(0.013 * i);  // absurd proximal signal: xi terms push theta hard
    c.step(in);
    const auto& e = c.estimates();
    ASSERT_GE(e.psi, g.lower.psi);
    ASSERT_LE(e.psi, g.upper.psi);
    for (std::size_t k = 0; k < 3; ++k) {
      ASSERT_GE(e.theta[k], g.lower.theta[k]);
      ASSERT_LE(e.theta[k], g.upper.theta[k]);
    }
  }
}

TEST(AdaptiveController, ValidationRejectsBadGainsWithAReason) {
  AdaptiveGains g = adaptiveFromPaper();
  EXPECT_FALSE(validate(g, 1000.0).has_value());
  g.k_per_s = 0.0;
  EXPECT_TRUE(validate(g, 1000.0).has_value());
  g = adaptiveFromPaper();
  g.initial.psi = g.upper.psi * 2.0;
  ASSERT_TRUE(validate(g, 1000.0).has_value());
  EXPECT_NE(validate(g, 1000.0)->find("psi"), std::string::npos);
  g = adaptiveFromPaper();
  g.mu = std::nan("");
  EXPECT_TRUE(validate(g, 1000.0).has_value());
}

TEST(AdaptiveController, OutputIsClampedAtTheTorqueLimit) {
  AdaptiveController c(adaptiveFromPaper());
  ControlInput in;
  in.joint_angle_rad = 0.5;  // huge error: -(k + lambda) z2 psi alone is far beyond 20 N m
  for (int i = 0; i < 100; ++i) EXPECT_LE(std::abs(c.step(in).torque_cmd_Nm), adaptiveFromPaper().output_limit_Nm);
}

TEST(AdaptiveController, StepNeverAllocates) {
  AdaptiveController c(adaptiveFromPaper());
  ControlInput in;
  test::CountAllocations allocs;
  for (int i = 0; i < 1000; ++i) {
    in.joint_angle_rad = 1e-3 * i;
    c.step(in);
  }
  EXPECT_EQ(allocs.count(), 0u);
}

TEST(PaperPresets, Table1InSiGivesThePaperCommand) {
  // A state in the paper's units: z1 = 1 deg, z2 = 2 deg/s, phi_r'' = 100 deg/s^2, xi in rad. With
  // Table 1's initial estimates u = psi_0 * u_bar in command units; the SI controller must give the
  // same command times 0.1 N m. The update laws as printed (Eq. 16, projection not reached): the former
  // law, whose updates are the paper's; the default law's regressors differ (docs/adaptive-law.md).
  const AdaptiveGains g = legacyAdaptiveFromPaper();
  AdaptiveGains frozen = g;
  frozen.delta = frozen.mu = frozen.rho = 0.0;
  frozen.gamma = {0, 0, 0};
  AdaptiveController c(frozen);
  ControlInput in;
  in.joint_angle_rad = degToRad(1.0);
  in.ref = ReferenceSample{0.0, degToRad(3.5 * 1.0 - 2.0), degToRad(100.0), false};  // z2 = -(ref') + 3.5 z1 = 2 deg/s
  const double u_bar_paper = -(303.5) * 2.0 + (3.5 * 3.5 - 1.0) * 1.0 + 100.0 - 200.0 * 1.0;
  EXPECT_NEAR(c.step(in).torque_cmd_Nm, 0.01 * u_bar_paper * 0.1, 1e-9);
  // One step's adaptation, converted back to the paper's units, against Table 1's laws by hand
  // (dt = 1 ms, xi_1 = -0.5 rad, x2 = 0 at the first step):
  //   dpsi_p   = dt (-delta z2 u_bar - sigma psi_0) = 1e-3 (-1e-4 * 2 * -695.75 - 0.01 * 0.01)
  //   dH_p     = dt (mu |z2| - sigma H_0)           = 1e-3 (0.4 * 2 - 0.01 * 200)        [deg/s^2]
  //   dtheta_1 = dt (-gamma_1 z2 xi_1)              = 1e-3 (-0.1 * 2 * -0.5)             [deg/s^2 per rad]
  AdaptiveController live(g);
  in.proximal_angle_rad = -0.5;
  live.step(in);
  const auto& e = live.estimates();
  EXPECT_NEAR((e.psi - g.initial.psi) / (0.1 * kDegPerRad), 1e-3 * (-1e-4 * 2.0 * u_bar_paper - 0.01 * 0.01), 1e-12);
  EXPECT_NEAR((e.H - g.initial.H) * kDegPerRad, 1e-3 * (0.4 * 2.0 - 0.01 * 200.0), 1e-9);
  EXPECT_NEAR(e.theta[0] * kDegPerRad, 1e-3 * (-0.1 * 2.0 * -0.5), 1e-12);
}

}  // namespace
}  // namespace rrf
