#include <gtest/gtest.h>

#include <cmath>

#include "control/torque_controller.hpp"
#include "twin/axis_twin.hpp"

namespace rrf {
namespace {

TEST(TorqueController, FeedforwardPlusPiOnTheEstimateByHand) {
  TorqueGains g;
  g.transmission_ratio = 3.0;
  g.kp = 0.5;
  g.ki_per_s = 20.0;
  TorqueController c(g);
  ControlInput in;
  in.dt_s = 1e-3;
  in.torque_ref_Nm = -6.0;
  in.joint_torque_Nm = -3.0;
  // error at the pulley (-6 - -3) / 3 = -1; u = -6/3 + 0.5 * -1 + 20 * -1 * 1e-3 = -2.52 N m
  EXPECT_NEAR(c.step(in).torque_cmd_Nm, -2.52, 1e-12);
}

TEST(TorqueController, TrackingAlignsTheIntegratorWithTheAppliedTorque) {
  TorqueController c(TorqueGains{});
  ControlInput in;
  in.torque_ref_Nm = -3.0;
  in.joint_torque_Nm = -3.0;
  c.track(in, 0.7);
  // With zero error the next output is feedforward + integrator = the applied torque (bumpless).
  EXPECT_NEAR(c.step(in).torque_cmd_Nm, 0.7, 1e-12);
}

// The paper's reason for u_V: when the load suddenly drops (the foot leaves the ground in torque
// mode), the torque law keeps pushing and the motor would run away; the drive's speed limit holds it.
TEST(TorqueController, SpeedLimitHoldsTheMotorWhenTheLoadVanishes) {
  TorqueGains g;
  g.transmission_ratio = transmissionRatio(defaultAnkleTwin());
  TorqueController c(g);
  AxisTwinParams p = defaultAnkleTwin();
  AxisTwin twin(p, 1);
  double worst = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const auto m = twin.read();
    ControlInput in;
    in.dt_s = 1e-3;
    in.torque_ref_Nm = -10.0;  // plantarflex hard ...
    in.joint_torque_Nm = g.transmission_ratio * m.actuator_torque_Nm;
    const ControlOutput out = c.step(in);
    twin.advance(AxisCommand{out.torque_cmd_Nm, out.speed_limit_motor_rad_s, 0.0}, 1e-3);  // ... against no load
    if (i > 500) worst = std::max(worst, std::abs(m.motor_velocity_rad_s));
    EXPECT_EQ(out.speed_limit_motor_rad_s, g.speed.min_motor_rad_s);
  }
  EXPECT_GT(worst, 0.9 * g.speed.min_motor_rad_s);   // it did run up to the limit ...
  EXPECT_LT(worst, 1.01 * g.speed.min_motor_rad_s);  // ... and no further
}

}  // namespace
}  // namespace rrf
