// Physical invariants of the twin's plant (Drake-style): each test states its tolerance and why.
#include <gtest/gtest.h>

#include <cmath>

#include "twin/ccm_axis_plant.hpp"

namespace rrf {
namespace {

AxisTwinParams frictionless() {
  AxisTwinParams p = defaultAnkleTwin();
  p.actuator.viscous_Nm_s_per_rad = 0.0;
  p.joint.viscous_Nm_s_per_rad = 0.0;
  p.ccm.cable_damping_N_s_per_m = 0.0;
  p.ccm.kappa_phi_Nm_per_rad = 0.0;
  p.ccm.kappa_eta_Nm = 0.0;
  p.ccm.nu_c_Nm_s_per_rad = 0.0;
  p.ccm.offset_T0_Nm = 0.0;
  return p;
}

// Worst relative energy error over 10 s of free motion with step h.
double worstEnergyError(double h, double* joint_travel = nullptr) {
  const CcmAxisPlant plant(frictionless());
  PlantState x;
  x.proximal_velocity_rad_s = 3.0;  // the proximal side starts moving: the cable mode rings, the joint follows
  PlantInput u;
  u.offset_T0_Nm = 0.0;
  const double e0 = plant.mechanicalEnergyJ(x);
  double worst = 0.0;
  const auto steps = static_cast<int>(10.0 / h);
  for (int i = 0; i < steps; ++i) {
    plant.step(x, u, h);
    worst = std::max(worst, std::abs(plant.mechanicalEnergyJ(x) - e0) / e0);
  }
  if (joint_travel) *joint_travel = std::abs(x.joint_angle_rad);
  return worst;
}

TEST(CcmAxisPlant, EnergyIsConservedWithoutInputOrFriction) {
  double travel = 0.0;
  const double coarse = worstEnergyError(250e-6, &travel);  // the twin's step at 1 kHz
  const double fine = worstEnergyError(125e-6);
  // RK4 is not symplectic: it damps the cable mode (w = 990 rad/s at the default 1.5e6 N/m, w h = 0.25)
  // by about (w h)^6 / 144 = 1.7e-6 of its energy per step, 4e-5 per cable period: 100x less than the
  // cable's own damping (zeta = 0.0066, 4 % per period) that this test switches off. Over 10 s
  // (40000 steps) that bounds the loss at 7 % of the cable mode's energy; most energy sits in the slow
  // joint motion, so 3 % of the total is the stated tolerance, and a wrong sign in any coupling term
  // misses it by orders of magnitude. Halving h must cut the error by the method's order (2^5 = 32;
  // 16 allowed).
  EXPECT_LT(coarse, 3e-2);
  EXPECT_GT(coarse / fine, 16.0);
  EXPECT_GT(travel, 1.0);  // the energy went somewhere: the joint moved
}

TEST(CcmAxisPlant, SlackCableCarriesNoTension) {
  AxisTwinParams p = frictionless();
  p.ccm.pretension_N = 10.0;
  const CcmAxisPlant plant(p);
  PlantState x;
  x.proximal_angle_rad = 0.01;  // stretch r_p * 0.01 = 0.3 mm: k d = 450 N > 10 N pretension
  const auto t = plant.cableTensionsN(x);
  EXPECT_NEAR(t[0], 10.0 + p.ccm.cable_stiffness_N_per_m * 0.0003, 1e-9);
  EXPECT_EQ(t[1], 0.0);
}

TEST(CcmAxisPlant, BoucWenLoopDissipatesAndItsStateStaysBounded) {
  AxisTwinParams p = defaultAnkleTwin();
  p.ccm.kappa_phi_Nm_per_rad = 0.0;
  p.ccm.nu_c_Nm_s_per_rad = 0.0;
  p.ccm.offset_T0_Nm = 0.0;
  const CcmAxisPlant plant(p);
  PlantState x;
  PlantInput u;
  u.offset_T0_Nm = 0.0;
  const double h = 250e-6;
  double loop_work_J = 0.0;  // closed integral of T_fric d(phi_p) over whole cycles
  double max_eta = 0.0;
  double prev_phi = x.proximal_angle_rad;
  const int cycle_steps = static_cast<int>(1.0 / 1.157 / h);
  for (int i = 0; i < 5 * cycle_steps; ++i) {
    u.torque_cmd_Nm = 3.0 * std::sin(2.0 * 3.141592653589793 * 1.157 * i * h);
    plant.step(x, u, h);
    if (i >= cycle_steps) {  // skip the first cycle (start-up transient)
      loop_work_J += plant.frictionTorqueNm(x, u) * (x.proximal_angle_rad - prev_phi);
    }
    prev_phi = x.proximal_angle_rad;
    max_eta = std::max(max_eta, std::abs(x.bw_eta));
  }
  // With beta = sigma, gamma = 1 - sigma the Bouc-Wen state is bounded by (1/(beta+gamma))^(1/n) = 1;
  // the integration may overshoot it by its local error only.
  EXPECT_LE(max_eta, 1.0 + 1e-6);
  EXPECT_GT(max_eta, 0.9);  // the loop was driven into sliding, so the test exercised the bound
  // Positive loop area: hysteresis takes energy out. Its size is about 4 kappa_eta * amplitude per cycle.
  EXPECT_GT(loop_work_J, 0.0);
}

TEST(CcmAxisPlant, SettlesAtTheStaticEquilibriumUnderConstantTorque) {
  AxisTwinParams p = defaultAnkleTwin();
  p.ccm.kappa_phi_Nm_per_rad = 2.0;  // a stiff position term gives a unique equilibrium
  const CcmAxisPlant plant(p);
  PlantState x;
  PlantInput u;
  u.torque_cmd_Nm = 1.5;
  u.load_torque_Nm = 0.6;
  u.offset_T0_Nm = p.ccm.offset_T0_Nm;
  for (int i = 0; i < 40000; ++i) plant.step(x, u, 250e-6);
  ASSERT_LT(std::abs(x.proximal_velocity_rad_s), 1e-6);
  ASSERT_LT(std::abs(x.joint_velocity_rad_s), 1e-6);
  // Joint: n_b r_d (T1 - T2) = tau_l. Proximal: tau = kappa_phi phi_p + kappa_eta eta + T0 + r_p (T1 - T2).
  const auto t = plant.cableTensionsN(x);
  const double dT = t[0] - t[1];
  EXPECT_NEAR(p.joint.belt_ratio * p.ccm.distal_radius_m * dT, u.load_torque_Nm, 1e-6);
  const double phi_p =
      (u.torque_cmd_Nm - p.ccm.kappa_eta_Nm * x.bw_eta - p.ccm.offset_T0_Nm - p.ccm.proximal_radius_m * dT) /
      p.ccm.kappa_phi_Nm_per_rad;
  EXPECT_NEAR(x.proximal_angle_rad, phi_p, 1e-6);
  EXPECT_NEAR(x.actuator_torque_Nm, u.torque_cmd_Nm, 1e-9);  // the drive lag has settled
  // Both cables taut: stretch = dT / (2k).
  EXPECT_NEAR(plant.cableStretchM(x), dT / (2.0 * p.ccm.cable_stiffness_N_per_m), 1e-12);
}

TEST(CcmAxisPlant, DriveSpeedLimitHoldsMotorSpeed) {
  const AxisTwinParams p = defaultAnkleTwin();
  const CcmAxisPlant plant(p);
  PlantState x;
  PlantInput u;
  u.torque_cmd_Nm = 10.0;             // would accelerate the unloaded axis without bound
  u.speed_limit_motor_rad_s = 100.0;  // motor rad/s
  double worst = 0.0;
  for (int i = 0; i < 8000; ++i) {
    plant.step(x, u, 250e-6);
    if (i > 2000) worst = std::max(worst, x.proximal_velocity_rad_s * p.drive.gear_ratio);
  }
  // The drive's speed regulator is proportional: the speed settles just under the limit, where the
  // torque it leaves balances friction (about 3 % under on this axis); it never runs above it by more
  // than the integration's overshoot.
  EXPECT_LT(worst, 100.0 * 1.005);
  EXPECT_GT(worst, 100.0 * 0.95);
}

TEST(CcmAxisPlant, TorqueCommandSaturatesAtPeakTorque) {
  const AxisTwinParams p = defaultAnkleTwin();
  const CcmAxisPlant plant(p);
  PlantState x;
  PlantInput u;
  u.torque_cmd_Nm = 1000.0;
  EXPECT_DOUBLE_EQ(plant.torqueTargetNm(x, u), p.drive.peak_torque_Nm);
}

}  // namespace
}  // namespace rrf
