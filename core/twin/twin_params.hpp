#pragma once
// Parameters of the digital twin, one set per axis, every field in SI with its unit in its name.
// The calibrated defaults live in resources/twin/default-twin.json (loaded by twin_params_file.hpp);
// docs/digital-twin.md explains each value and how it was calibrated.
#include <cstdint>

#include "common/joint.hpp"

namespace rrf {

// Servo drive in torque mode: the torque loop is a first-order lag with saturation; in torque mode the
// drive enforces the speed limit u_V by cutting the torque when the motor exceeds it.
struct DriveParams {
  double torque_lag_s = 0.5e-3;
  double peak_torque_Nm = 40.0;                  // at the proximal pulley (motor peak x gear ratio)
  double gear_ratio = 8.0;                       // motor turns per proximal pulley turn
  double speed_limiter_gain_Nm_s_per_rad = 6.0;  // torque cut per proximal rad/s above the limit
  // Transport delay between the controller's output and the drive acting on it (the controller's
  // compute time, the DAC update, the drive's analogue input sampling). Resolved to whole integration
  // substeps (250 us at 1 kHz with 4 substeps); at most kMaxDelayS.
  double command_delay_s = 0.5e-3;
  static constexpr double kMaxDelayS = 0.02;
};

// Motor rotor (reflected through the gearbox), gearbox, torque sensor, couplings and proximal pulley.
struct ActuatorParams {
  double inertia_kgm2 = 0.0158;        // J_p
  double viscous_Nm_s_per_rad = 0.06;  // nu_p
};

// The pair of cable-conduit mechanisms between proximal and distal pulley.
struct CcmParams {
  double proximal_radius_m = 0.03;
  double distal_radius_m = 0.03;
  double cable_stiffness_N_per_m = 1.5e6;  // each cable, proximal to distal pulley
  double cable_damping_N_s_per_m = 20.0;
  double pretension_N = 150.0;  // a cable goes slack when its tension would fall below 0
  // Friction of the pair at the proximal pulley, Eq. 4: T = kappa_phi phi_p + kappa_eta eta + nu_c phi_p' + T_0
  double kappa_phi_Nm_per_rad = 0.05;
  double kappa_eta_Nm = 0.6;
  double nu_c_Nm_s_per_rad = 0.02;
  double offset_T0_Nm = 0.02;
  // Bouc-Wen, Eq. 5: eta' = rho (phi_p' - sigma |phi_p'| |eta|^(n-1) eta + (sigma - 1) phi_p' |eta|^n)
  double bw_rho_per_rad = 50.0;
  double bw_sigma = 0.75;
  double bw_n = 1.0;
};

// Distal side: distal pulley, timing belt (ankle only) and the foot-shoe block, referred to the joint.
struct JointSideParams {
  double belt_ratio = 3.0;            // distal pulley turns per joint turn (1 = no belt, the MTP)
  double inertia_kgm2 = 0.03;         // J
  double viscous_Nm_s_per_rad = 0.3;  // nu
};

struct EncoderParams {
  double joint_counts_per_rev = 30000.0;     // 7500 pulses/rev x4 quadrature (ankle); MTP 5000 x4
  double proximal_counts_per_rev = 10000.0;  // 2500 pulses/rev x4 quadrature
  // Vibration of the encoders against their joints (the paper blames it for the spikes in the
  // differentiated signals): a Gaussian Ornstein-Uhlenbeck process per encoder with this stationary SD
  // and correlation time, added before quantisation. 0 s = white noise, one draw per sample.
  double joint_noise_rad = 8.7266e-4;     // 0.05 deg (calibrated)
  double proximal_noise_rad = 2.6180e-3;  // 0.15 deg
  double vibration_tau_s = 0.0;
};

// Slow random change of the CCM configuration while the foot moves (Section 3.4): an Ornstein-
// Uhlenbeck process scales the friction (kappa_eta, nu_c), another shifts T_0. Each trial also starts
// from its own configuration (initial scale drawn with initial_scale_sd).
struct DriftParams {
  double friction_scale_sd = 0.05;
  double friction_tau_s = 2.0;
  double offset_sd_Nm = 0.005;
  double offset_tau_s = 2.0;
  double initial_scale_sd = 0.05;
};

// The shoe (and foot tissue) under this joint in the contact phase (shoe_model.hpp has the law): ankle =
// sole and heel under the foot, MTP = the sole bending at the toe joint. With deflection
// d = phi - phi_touchdown and softening factor s(N) after N touchdowns,
//   tau_l = s(N) (k d + k3 d^3 + c phi'),   s(N) = 1 - loss (1 - exp(-N / softening_cycles)).
// SYNTHETIC: no measured shoe data behind any value; the defaults (linear 150 N m/rad, 1.5 N m s/rad, no
// cubic term, no softening) are the former ground contact exactly (docs/digital-twin.md, "Shoe model and
// CCM wear").
struct ShoeParams {
  double stiffness_Nm_per_rad = 150.0;       // k: 10 N m of plantarflexion moment deflects the joint 3.8 deg
  double cubic_stiffness_Nm_per_rad3 = 0.0;  // k3 >= 0: the sole stiffens as it is bent further
  double damping_Nm_s_per_rad = 1.5;         // c
  double softening_loss_fraction = 0.0;      // share of k, k3, c lost after infinitely many cycles, [0, 1)
  double softening_cycles = 1000.0;          // touchdowns over which 63 % of that loss happens
  std::uint64_t initial_cycles = 0;          // touchdowns the shoe has already had (a resumed run's shoe)
};

// Slow wear of the CCM pair (SYNTHETIC, off by default): the friction scale the drift multiplies
// (kappa_phi, kappa_eta, nu_c terms of Eq. 4) grows in proportion to the proximal pulley's accumulated
// travel, integral of |phi_p'| dt, a proxy for how much the cables have rubbed in their conduits:
//   w = 1 + friction_rise_per_krad * (initial_travel_rad + travel) / 1000 rad.
struct CcmWearParams {
  double friction_rise_per_krad = 0.0;  // fraction of the friction added per 1000 rad of proximal travel
  double initial_travel_rad = 0.0;      // travel the cables have already seen (a resumed run's CCM)
};

struct AxisTwinParams {
  DriveParams drive;
  ActuatorParams actuator;
  CcmParams ccm;
  JointSideParams joint;
  EncoderParams encoder;
  DriftParams drift;
  ShoeParams shoe;
  CcmWearParams wear;
  int substeps_per_cycle = 4;  // RK4 substeps per control period, at least; steps never exceed 1 ms / this
  double initial_angle_rad = 0.0;
};

// The calibrated twin of the rig (docs/digital-twin.md): the ankle is the struct defaults above; the
// MTP has no timing belt, a 1.5:1 pulley pair, a lighter toe and a 12:1 gearbox.
AxisTwinParams defaultAnkleTwin() noexcept;
AxisTwinParams defaultMtpTwin() noexcept;

struct RigTwinParams {
  AxisTwinParams ankle = defaultAnkleTwin();
  AxisTwinParams mtp = defaultMtpTwin();
  AxisTwinParams& axis(Joint j) noexcept { return j == Joint::Ankle ? ankle : mtp; }
  const AxisTwinParams& axis(Joint j) const noexcept { return j == Joint::Ankle ? ankle : mtp; }
};

// Proximal pulley turns per joint turn when the cables are rigid: n = belt_ratio * r_d / r_p.
inline double transmissionRatio(const AxisTwinParams& p) noexcept {
  return p.joint.belt_ratio * p.ccm.distal_radius_m / p.ccm.proximal_radius_m;
}

}  // namespace rrf
