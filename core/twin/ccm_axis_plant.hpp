#pragma once
// The continuous dynamics of one axis (actuator, CCM pair, joint side) and their fixed-step integration.
//
// State: proximal pulley angle/velocity (phi_p, w_p), joint angle/velocity (phi, w), Bouc-Wen state eta,
// actuator torque tau_a (the drive's torque loop output). With stretch d = r_p phi_p - r_d n_b phi and
// tensions T_1 = max(0, T_pre + k d + c d'), T_2 = max(0, T_pre - k d - c d') (a slack cable pushes no
// rope), the equations are
//   tau_a'     = (tau_target - tau_a) / T_lag                       drive torque loop (lag + saturation)
//   J_p w_p'   = tau_a - nu_p w_p - T_fric - r_p (T_1 - T_2)       Eq. 6 with tau_p = cable torque
//   J w'       = n_b r_d (T_1 - T_2) - nu w - tau_l                Eq. 2 through the timing belt n_b
//   T_fric     = s (kappa_phi phi_p + kappa_eta eta + nu_c w_p) + T_0     Eq. 4 (s, T_0 drift)
//   eta'       = Bouc-Wen, Eq. 5
// In the rigid-cable limit these add up to the paper's Eq. 7. tau_target is the command clamped to the
// peak torque, cut by the speed limiter when |motor speed| exceeds u_V.
//
// Integration: classical 4th-order Runge-Kutta with a fixed step (the control period divided into
// substeps_per_cycle, 4 by default: 250 us at 1 kHz, where the stiffest mode, the cable mode at about
// 158 Hz with the default 1.5e6 N/m cables, has w h = 0.25; below 1 kHz the period is divided into as
// many steps as keep h at most 1 ms / substeps_per_cycle). The command is held constant across a
// substep (zero-order hold).
#include <array>

#include "twin/twin_params.hpp"

namespace rrf {

struct PlantState {
  double proximal_angle_rad = 0.0;
  double proximal_velocity_rad_s = 0.0;
  double joint_angle_rad = 0.0;
  double joint_velocity_rad_s = 0.0;
  double bw_eta = 0.0;
  double actuator_torque_Nm = 0.0;
};

struct PlantInput {
  double torque_cmd_Nm = 0.0;
  double speed_limit_motor_rad_s = 1e9;
  double load_torque_Nm = 0.0;  // tau_l at the joint (ground/shoe load in contact)
  double friction_scale = 1.0;  // drift of the CCM configuration
  double offset_T0_Nm = 0.0;    // drifted T_0 (replaces the parameter's value)
};

class CcmAxisPlant {
 public:
  explicit CcmAxisPlant(const AxisTwinParams& p) noexcept : p_(p) {}

  // One RK4 step of length h_s. Returns whether the speed limiter cut the torque target in any of the
  // step's four evaluations (speedLimiterCuts). Real-time safe.
  bool step(PlantState& x, const PlantInput& u, double h_s) const noexcept;

  // Quantities derived from a state (for plots, tests and the drive's actual values).
  double cableStretchM(const PlantState& x) const noexcept;
  std::array<double, 2> cableTensionsN(const PlantState& x) const noexcept;
  double frictionTorqueNm(const PlantState& x, const PlantInput& u) const noexcept;
  double torqueTargetNm(const PlantState& x, const PlantInput& u) const noexcept;
  // The speed limiter decides the torque target: torqueTargetNm differs from the command clamped to the
  // peak torque (what a CiA 402 drive reports as statusword bit 11, "internal limit active").
  bool speedLimiterCuts(const PlantState& x, const PlantInput& u) const noexcept;
  // Kinetic energy plus the cables' elastic energy sum T_i^2 / (2k) (the potential of a one-sided spring
  // with pretension, up to a constant). Conserved when there is no input, friction or damping.
  double mechanicalEnergyJ(const PlantState& x) const noexcept;

  const AxisTwinParams& params() const noexcept { return p_; }

 private:
  using Vec = std::array<double, 6>;
  Vec derivative(const Vec& s, const PlantInput& u, bool& limiter_cut) const noexcept;
  double torqueTargetNm(const PlantState& x, const PlantInput& u, bool& limiter_cut) const noexcept;

  AxisTwinParams p_;
};

}  // namespace rrf
