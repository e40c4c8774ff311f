// The twin's drive reports its speed limiter (what a CiA 402 drive shows as statusword bit 11): set
// exactly when the drive model's speed regulator decides the torque target.
#include <gtest/gtest.h>

#include <algorithm>

#include "twin/axis_twin.hpp"

namespace rrf {
namespace {

TEST(SpeedLimiterFlag, ThePlantFlagsACutExactlyWhenTheLimiterChangesTheTorqueTarget) {
  const CcmAxisPlant plant(defaultAnkleTwin());
  const double peak = plant.params().drive.peak_torque_Nm;
  int cuts = 0, free = 0;
  for (double w_p : {-40.0, -12.0, -3.0, 0.0, 2.0, 11.9, 12.5, 30.0})
    for (double cmd : {-60.0, -20.0, -1.0, 0.0, 0.5, 5.0, 39.0, 80.0})
      for (double limit : {0.0, 50.0, 100.0, 314.0, 1e9}) {
        PlantState x;
        x.proximal_velocity_rad_s = w_p;
        PlantInput u;
        u.torque_cmd_Nm = cmd;
        u.speed_limit_motor_rad_s = limit;
        const bool cut = plant.torqueTargetNm(x, u) != std::clamp(cmd, -peak, peak);
        EXPECT_EQ(plant.speedLimiterCuts(x, u), cut) << w_p << " " << cmd << " " << limit;
        (cut ? cuts : free)++;
      }
  EXPECT_GT(cuts, 20);  // the grid covers both sides
  EXPECT_GT(free, 20);
}

TEST(SpeedLimiterFlag, TheAxisTwinReportsTheCutsOfItsLastPeriod) {
  // Without drift or delay the twin's substeps can be replayed on a bare plant.
  AxisTwinParams p = defaultAnkleTwin();
  p.drift = DriftParams{0.0, 2.0, 0.0, 2.0, 0.0};
  p.drive.command_delay_s = 0.0;
  AxisTwin twin(p, 7);
  const CcmAxisPlant replay(p);
  PlantState x = twin.truth();
  const int n = p.substeps_per_cycle;
  int limited = 0;
  for (int k = 0; k < 3000; ++k) {
    // Free axis, 8 N m for 1.5 s, then -8 N m: it runs into the 100 rad/s limit both ways.
    const AxisCommand cmd{k < 1500 ? 8.0 : -8.0, 100.0, 0.0};
    twin.advance(cmd, 1e-3);
    PlantInput u;
    u.torque_cmd_Nm = cmd.torque_cmd_Nm;
    u.speed_limit_motor_rad_s = cmd.speed_limit_motor_rad_s;
    u.offset_T0_Nm = p.ccm.offset_T0_Nm;
    bool cut = false;
    for (int i = 0; i < n; ++i) cut = replay.step(x, u, 1e-3 / n) || cut;
    ASSERT_EQ(x.proximal_velocity_rad_s, twin.truth().proximal_velocity_rad_s) << k;  // the replay is exact
    EXPECT_EQ(twin.speedLimited(), cut) << k;
    EXPECT_EQ(twin.read().speed_limited, cut) << k;
    limited += cut ? 1 : 0;
  }
  EXPECT_GT(limited, 1000);  // it held the limit most of the time ...
  EXPECT_LT(limited, 2990);  // ... but not while accelerating from rest

  // With no speed limit to speak of, never.
  AxisTwin unlimited(p, 7);
  for (int k = 0; k < 500; ++k) {
    unlimited.advance(AxisCommand{8.0, 1e9, 0.0}, 1e-3);
    ASSERT_FALSE(unlimited.read().speed_limited) << k;
  }
}

}  // namespace
}  // namespace rrf
