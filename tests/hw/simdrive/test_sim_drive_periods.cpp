// The simulated drive at every period a master can set: built for 1 ms, driven at 10 ms (0x60C2 =
// {1, -2}) it stays physical (finite positions in range, torque within the drive's peak) instead of
// overflowing its objects, and a plant that leaves its range is a fault with an emergency.
#include <gtest/gtest.h>

#include <cmath>

#include "canopen/interpolation_period.hpp"
#include "sim_drive_fixture.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::DriveCommandPdo;
using test::SimDriveFixture;

// A drive at 0x60C2 = period_ms, enabled in CST, given +-torque_permille alternating every 0.3 s.
struct PeriodRun {
  explicit PeriodRun(int period_ms) : period_ns(period_ms * 1'000'000LL) {
    f.boot();
    EXPECT_EQ(f.write(canopen::od::kInterpolationPeriodValue, static_cast<std::uint32_t>(period_ms), 1), 0u);
    EXPECT_EQ(f.write(canopen::od::kInterpolationPeriodExponent, static_cast<std::uint8_t>(-3), 1), 0u);
    f.configureRigPdos();
    f.start();
    f.enable();
  }
  void step(std::int16_t torque_permille) {
    f.advance(period_ns);
    f.cycle(DriveCommandPdo{0x000F, torque_permille, 3000});
  }
  double jointRad() const { return f.drive->twin().truth().joint_angle_rad; }
  SimDriveFixture f;
  std::int64_t period_ns;
};

TEST(SimDrivePeriods, TenMillisecondPeriodMovesLikeOneMillisecond) {
  PeriodRun slow(10), fast(1);
  ASSERT_DOUBLE_EQ(slow.f.drive->periodS(), 0.010);
  double max_diff = 0.0, max_angle = 0.0;
  for (int i = 0; i < 300; ++i) {  // 3 s of drive time
    const std::int16_t t = (i / 30) % 2 ? 60 : -60;
    slow.step(t);
    for (int k = 0; k < 10; ++k) fast.step(t);
    const auto pos = static_cast<std::int32_t>(slow.f.read(canopen::od::kPositionActual).value_or(0x80000000u));
    ASSERT_NE(pos, INT32_MIN) << "cycle " << i;
    ASSERT_TRUE(std::isfinite(slow.jointRad())) << "cycle " << i;
    const auto torque = static_cast<std::int16_t>(slow.f.read(canopen::od::kTorqueActual).value_or(0x7FFFu));
    ASSERT_LE(std::abs(torque), 3000) << "torque beyond the drive's peak at cycle " << i;
    max_diff = std::max(max_diff, std::abs(slow.jointRad() - fast.jointRad()));
    max_angle = std::max(max_angle, std::abs(fast.jointRad()));
  }
  EXPECT_EQ(slow.f.drive->state(), DriveState::OperationEnabled);
  EXPECT_GT(max_angle, 0.05) << "the torque must move the joint";
  // The 10 ms drive applies each command up to 9 ms later than the 1 ms one: the paths differ by
  // that lag, not by a diverging integration.
  EXPECT_LT(max_diff, 0.2 * max_angle) << "max difference " << max_diff << " rad of " << max_angle << " rad";
}

TEST(InterpolationPeriod, HoldsExactPeriodsOnlyAndNamesTheirEncoding) {
  const auto one_ms = canopen::interpolationPeriodFor(1e-3);
  ASSERT_TRUE(one_ms);
  EXPECT_EQ(one_ms->value, 1);
  EXPECT_EQ(one_ms->exponent, -3);
  const auto ten_ms = canopen::interpolationPeriodFor(10e-3);
  ASSERT_TRUE(ten_ms);
  EXPECT_EQ(ten_ms->value, 1);
  EXPECT_EQ(ten_ms->exponent, -2);
  const auto four_ms = canopen::interpolationPeriodFor(4e-3);
  ASSERT_TRUE(four_ms);
  EXPECT_DOUBLE_EQ(four_ms->seconds(), 4e-3);
  EXPECT_TRUE(canopen::interpolationPeriodFor(1.0 / 2500.0));  // 400 us = {4, -4}
  EXPECT_FALSE(canopen::interpolationPeriodFor(1.0 / 300.0)) << "3.333 ms cannot be held";
  EXPECT_FALSE(canopen::interpolationPeriodFor(1.0 / 150.0));
  EXPECT_FALSE(canopen::interpolationPeriodFor(0.0));
}

}  // namespace
}  // namespace rrf::hw::simdrive
