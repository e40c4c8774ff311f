#include <gtest/gtest.h>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "control/pid_controller.hpp"
#include "support/allocation_counter.hpp"

namespace rrf {
namespace {

PidGains handGains() {
  PidGains g;
  g.kp_Nm_per_rad = 100.0;
  g.ki_Nm_per_rad_s = 10.0;
  g.kd_Nm_s_per_rad = 2.0;
  g.derivative_cutoff_hz = 100.0;
  g.output_limit_Nm = 20.0;
  g.integral_limit_Nm = 5.0;
  return g;
}

ControlInput input(double angle, double ref_angle, double ref_velocity = 0.0) {
  ControlInput in;
  in.joint_angle_rad = angle;
  in.dt_s = 1e-3;
  in.ref.angle_rad = ref_angle;
  in.ref.velocity_rad_s = ref_velocity;
  return in;
}

TEST(PidController, FirstStepsMatchEq9ByHand) {
  PidController pid(handGains());
  // Step 1: e = 0.01 rad, estimator starts at rest (velocity 0), reference velocity 0:
  // I = K_I e dt = 1e-4 N m, u = -K e - I - K_D * 0 = -1.0001 N m.
  EXPECT_NEAR(pid.step(input(0.01, 0.0)).torque_cmd_Nm, -1.0001, 1e-12);
  // Step 2: same angle (measured velocity 0), reference velocity 0.5 rad/s: de/dt = -0.5 rad/s,
  // I = 2e-4, u = -1 - 2e-4 + 2 * 0.5 = -0.0002 N m.
  EXPECT_NEAR(pid.step(input(0.01, 0.0, 0.5)).torque_cmd_Nm, -0.0002, 1e-12);
}

TEST(PidController, OutputIsClampedAndIntegratorDoesNotWindUp) {
  PidController pid(handGains());
  for (int i = 0; i < 5000; ++i) {
    const auto out = pid.step(input(0.0, 1.0));  // e = -1 rad: -K e = 100 N m, far beyond the 20 N m clamp
    ASSERT_LE(out.torque_cmd_Nm, 20.0);
  }
  // Saturated in the integration direction: the integral term stayed at its start value.
  EXPECT_NEAR(pid.integralTermNm(), -10.0 * -1.0 * 1e-3 * 0.0, 1e-12);
  // As soon as the error reverses, the output leaves the clamp at once (no wound-up integrator to unwind).
  const auto out = pid.step(input(0.0, -0.05));
  EXPECT_NEAR(out.torque_cmd_Nm, -5.0 - 10.0 * 0.05 * 1e-3, 1e-9);
}

TEST(PidController, IntegralTermIsBounded) {
  PidGains g = handGains();
  g.kp_Nm_per_rad = 0.0;
  g.kd_Nm_s_per_rad = 0.0;
  g.ki_Nm_per_rad_s = 1000.0;
  PidController pid(g);
  for (int i = 0; i < 20000; ++i) pid.step(input(0.0, 0.1));
  EXPECT_NEAR(pid.integralTermNm(), -g.integral_limit_Nm, 1e-12);
}

TEST(PidController, GainChangeIsBumpless) {
  PidController pid(handGains());
  double last = 0.0;
  for (int i = 0; i < 300; ++i) last = pid.step(input(0.02 + 1e-5 * i, 0.0, 0.1)).torque_cmd_Nm;
  PidGains g2 = handGains();
  g2.kp_Nm_per_rad = 300.0;  // 3x K: a naive switch steps u by 200 * 0.023 = 4.6 N m
  g2.kd_Nm_s_per_rad = 5.0;
  pid.setGains(g2);
  const double next = pid.step(input(0.02 + 1e-5 * 300, 0.0, 0.1)).torque_cmd_Nm;
  // Only one cycle's worth of change remains: the new K on the error increment (1e-5 rad) and the
  // new K_D on one step of the filtered velocity, well under 0.05 N m.
  EXPECT_LT(std::abs(next - last), 0.05);
  EXPECT_EQ(pid.gains().kp_Nm_per_rad, 300.0);
}

TEST(PidController, SpeedLimitFollowsEq10WithinFloorAndCeiling) {
  PidGains g = handGains();
  g.speed.kv_per_s = 2000.0;
  g.speed.kvi_per_s2 = 0.0;
  g.speed.min_motor_rad_s = 150.0;
  g.speed.max_motor_rad_s = 314.0;
  PidController pid(g);
  EXPECT_DOUBLE_EQ(pid.step(input(0.1, 0.0)).speed_limit_motor_rad_s, 200.0);   // |2000 * 0.1|
  EXPECT_DOUBLE_EQ(pid.step(input(0.0, 0.0)).speed_limit_motor_rad_s, 150.0);   // floor
  EXPECT_DOUBLE_EQ(pid.step(input(-0.5, 0.0)).speed_limit_motor_rad_s, 314.0);  // |-1000| -> ceiling
}

TEST(PidController, ValidationRejectsBadGainsWithAReason) {
  PidGains g = handGains();
  g.kp_Nm_per_rad = -1.0;
  ASSERT_TRUE(validate(g, 1000.0).has_value());
  EXPECT_NE(validate(g, 1000.0)->find("K must be"), std::string::npos);
  g = handGains();
  g.derivative_cutoff_hz = 900.0;  // above Nyquist at 1 kHz
  EXPECT_TRUE(validate(g, 1000.0).has_value());
  g = handGains();
  g.speed.min_motor_rad_s = 0.0;
  EXPECT_TRUE(validate(g, 1000.0).has_value());
  EXPECT_FALSE(validate(handGains(), 1000.0).has_value());
  EXPECT_FALSE(validate(pidFromPaper(), 1000.0).has_value());
}

TEST(PidController, StepNeverAllocates) {
  PidController pid(pidFromPaper());
  test::CountAllocations allocs;
  for (int i = 0; i < 1000; ++i) pid.step(input(0.001 * i, 0.0));
  pid.setGains(handGains());
  EXPECT_EQ(allocs.count(), 0u);
}

TEST(PaperPresets, Table2InSiGivesTheSameCommandAsThePaperUnits) {
  // e = 1 deg in the paper's units gives u = -18 command units = -1.8 N m at 0.1 N m per unit.
  const PidGains g = pidFromPaper();
  EXPECT_NEAR(g.kp_Nm_per_rad * degToRad(1.0), 18.0 * 0.1, 1e-12);
  EXPECT_NEAR(g.ki_Nm_per_rad_s * degToRad(1.0), 3.0 * 0.1, 1e-12);
  EXPECT_NEAR(g.kd_Nm_s_per_rad * degToRad(1.0), 0.432 * 0.1, 1e-12);
}

}  // namespace
}  // namespace rrf
