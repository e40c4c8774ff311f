#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "common/units.hpp"
#include "reference/ramp_in.hpp"
#include "reference/sine_reference.hpp"

namespace rrf {
namespace {

// Central differences of the angle and velocity, to check the analytic derivatives.
void expectConsistentDerivatives(const Reference& r, double t, double tol_vel, double tol_acc) {
  const double h = 1e-6;
  const auto a = r.at(t - h), b = r.at(t + h), c = r.at(t);
  EXPECT_NEAR(c.velocity_rad_s, (b.angle_rad - a.angle_rad) / (2 * h), tol_vel) << "t = " << t;
  EXPECT_NEAR(c.accel_rad_s2, (b.velocity_rad_s - a.velocity_rad_s) / (2 * h), tol_acc) << "t = " << t;
}

TEST(SineReference, IsThePapersReference) {
  const SineReference s(paperSine());
  const double quarter = 1.0 / (4.0 * 1.157);
  EXPECT_NEAR(s.at(quarter).angle_rad, degToRad(25.0), 1e-12);
  EXPECT_NEAR(s.at(0.0).velocity_rad_s, degToRad(25.0) * 2 * M_PI * 1.157, 1e-12);
  EXPECT_NEAR(s.at(quarter).accel_rad_s2, -degToRad(25.0) * std::pow(2 * M_PI * 1.157, 2), 1e-9);
  EXPECT_NEAR(s.maxAngleRad() - s.minAngleRad(), degToRad(50.0), 1e-12);
  for (double t : {0.0, 0.1, 0.37, 2.0}) expectConsistentDerivatives(s, t, 1e-6, 1e-4);
}

TEST(SineReference, RejectsBadParameters) {
  EXPECT_THROW(SineReference(SineParams{-1.0, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(SineReference(SineParams{0.1, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(SineReference(SineParams{0.1, 1.0, std::nan("")}), std::invalid_argument);
}

TEST(RampIn, StartsAtRestOnTheHoldAngleAndJoinsTheReferenceC2) {
  auto sine = std::make_shared<SineReference>(SineParams{0.4, 1.157, 0.1});
  const RampIn r(sine, 1.5, -0.2);
  const auto start = r.at(0.0);
  EXPECT_DOUBLE_EQ(start.angle_rad, -0.2);
  EXPECT_DOUBLE_EQ(start.velocity_rad_s, 0.0);
  EXPECT_DOUBLE_EQ(start.accel_rad_s2, 0.0);
  // At the end of the ramp value, velocity and acceleration meet the reference's (C2 join).
  const double eps = 1e-7;
  const auto before = r.at(1.5 - eps), after = sine->at(1.5 + eps);
  EXPECT_NEAR(before.angle_rad, after.angle_rad, 1e-6);
  EXPECT_NEAR(before.velocity_rad_s, after.velocity_rad_s, 1e-5);
  EXPECT_NEAR(before.accel_rad_s2, after.accel_rad_s2, 1e-4);
  for (double t : {0.2, 0.75, 1.3}) expectConsistentDerivatives(r, t, 1e-6, 1e-4);
  EXPECT_DOUBLE_EQ(r.minAngleRad(), -0.3);
  EXPECT_THROW(RampIn(nullptr, 1.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace rrf
