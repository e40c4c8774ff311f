// The floor of Eq. 10's speed limit, derived from what the reference needs (speed_limit_law.hpp).
#include <gtest/gtest.h>

#include "control/speed_limit_law.hpp"

namespace rrf {
namespace {

TEST(SpeedLimitFloorLaw, FloorIsTheMarginTimesTheMotorSpeedTheReferenceNeeds) {
  EXPECT_DOUBLE_EQ(speedFloorMotorRadS(1.25, 3.172, 24.0), 1.25 * 3.172 * 24.0);
  EXPECT_DOUBLE_EQ(speedFloorMotorRadS(1.25, -3.172, 24.0), 1.25 * 3.172 * 24.0);  // |velocity|
  EXPECT_DOUBLE_EQ(speedFloorMotorRadS(1.25, 0.0, 24.0), kStandstillSpeedFloorMotorRadS);
  EXPECT_DOUBLE_EQ(speedFloorMotorRadS(1.0, 0.01, 24.0), kStandstillSpeedFloorMotorRadS);

  SpeedLimitGains g;
  g.floor_margin = 1.25;
  g.min_motor_rad_s = 150.0;  // whatever the gains carried is replaced
  const SpeedFloorResult r = withDerivedFloor(g, 3.172, 24.0);
  EXPECT_FALSE(r.infeasible.has_value());
  EXPECT_DOUBLE_EQ(r.gains.min_motor_rad_s, 1.25 * 3.172 * 24.0);
  EXPECT_DOUBLE_EQ(r.gains.reference_peak_velocity_rad_s, 3.172);
  EXPECT_DOUBLE_EQ(r.gains.motor_turns_per_joint_turn, 24.0);
  EXPECT_FALSE(validate(r.gains).has_value());

  // The limit a feasible reference sees is never below what it needs.
  SpeedLimitLaw law(r.gains);
  EXPECT_GE(law.step(0.0, 1e-3), 3.172 * 24.0);
  EXPECT_DOUBLE_EQ(law.step(0.1, 1e-3), 200.0);  // |k_V e| above the floor: Eq. 10 itself
}

TEST(SpeedLimitFloorLaw, AFloorAboveTheCeilingIsAnInfeasibleReference) {
  SpeedLimitGains g;
  g.floor_margin = 1.25;
  const SpeedFloorResult r = withDerivedFloor(g, 13.7, 24.0);  // 329 motor rad/s > 314
  ASSERT_TRUE(r.infeasible.has_value());
  EXPECT_NE(r.infeasible->find("13.70 rad/s"), std::string::npos) << *r.infeasible;
  EXPECT_NE(r.infeasible->find("needs 329 motor rad/s"), std::string::npos) << *r.infeasible;
  EXPECT_NE(r.infeasible->find("rated 314 rad/s"), std::string::npos) << *r.infeasible;
  // A need within the ceiling runs, the margin giving way: the floor is the ceiling.
  const SpeedFloorResult tight = withDerivedFloor(g, 300.0 / 24.0, 24.0);
  EXPECT_FALSE(tight.infeasible.has_value());
  EXPECT_DOUBLE_EQ(tight.gains.min_motor_rad_s, 314.0);
  EXPECT_FALSE(validate(tight.gains).has_value());
}

TEST(SpeedLimitFloorLaw, AMarginBelowOneIsRefused) {
  SpeedLimitGains g;
  g.floor_margin = 0.9;
  ASSERT_TRUE(validate(g).has_value());
  EXPECT_NE(validate(g)->find("margin"), std::string::npos);
}

}  // namespace
}  // namespace rrf
