#pragma once
// Feed-forward of the CCM friction torque: a Bouc-Wen observer driven by the measured proximal
// (motor-side) pulley angle, the same model the twin integrates (twin/ccm_axis_plant.hpp, Eqs. 4-5 in
// the standard Bouc-Wen form):
//   T_fric^ = kappa_phi phi_p + kappa_eta eta^ + nu_c w_p^ + T_0                                   (4)
//   eta^'   = rho (w_p^ - sigma |w_p^| |eta^|^(n-1) eta^ + (sigma - 1) w_p^ |eta^|^n),  |eta^| <= 1 (5)
// with w_p^ the proximal velocity from the measured proximal angle through the project's state-variable
// filter (derivative_estimator.hpp, trapezoidal: the filtered angle moves by h (v_prev + v) / 2 per
// period). The position laws add it to their command: u = u_law + g T_fric^, g in [0, 1].
//
// Departures from the paper: the paper compensates nothing (its PID, Eqs. 9-10, and its robust adaptive
// law, Eqs. 12-16, see the CCM friction only as a disturbance, the adaptive law bounding it by H^). This
// observer is the project's addition, off unless asked for. Further choices of ours:
// - the model is the nominal one (from a twin parameter file): the slow drift of the CCM configuration
//   (the twin's friction scale s(t) and offset T_0(t)) is not observed; what it leaves is the laws'
//   to reject, as without compensation;
// - phi_p is the proximal encoder's reading, zeroed where the rig was homed: the stiffness term
//   kappa_phi phi_p is about that zero, not the model's, a constant offset of kappa_phi phi_p0 (on the
//   twin 0.05 N m/rad x the start angle's proximal turn) left to the laws' integral action;
// - eta^ starts at 0 (the CCM's pre-sliding state is not measured) and is clipped to [-1, 1] after each
//   sub-step, which the continuous law keeps for sigma >= 1/2 but a discrete step need not.
//
// Integration: the period is divided into sub-steps so that rho |w| h_sub <= kMaxEtaStep (0.1: eta^
// moves at most a tenth of its range per sub-step), at most kMaxSubsteps of them, each one classical
// RK4 in eta^ alone with w_p^ linear between the previous and this sample's velocity. At 1 kHz a
// proximal speed of 50 rad/s with rho = 200 1/rad needs 100; kMaxSubsteps = 128 bounds the time of a
// step (beyond it the sub-step grows, still within RK4's stability for this first-order law).
//
// Real time: update() and reset() allocate nothing, take no lock, do no I/O and do not throw.
#include <optional>
#include <string>

#include "control/derivative_estimator.hpp"

namespace rrf {

// The CCM friction model of one axis (Eq. 4-5), at the proximal pulley; the same keys, units and
// meaning as the twin's ccm.* parameters (twin_params.hpp CcmParams). The defaults are placeholders
// (no friction); trials take it from a twin parameter file (trial/sim_trial.hpp frictionModelFromTwin).
struct FrictionModel {
  double kappa_phi_Nm_per_rad = 0.0;
  double kappa_eta_Nm = 0.0;
  double nu_c_Nm_s_per_rad = 0.0;
  double offset_T0_Nm = 0.0;
  double bw_rho_per_rad = 50.0;
  double bw_sigma = 0.75;
  double bw_n = 1.0;
};

// The friction feed-forward of one axis: whether it is on, how much of it, and its model.
struct FrictionCompensation {
  bool enabled = false;
  double gain = 1.0;                 // g in [0, 1]: the share of T_fric^ added to the command
  double blend_s = 0.2;              // switching on or off (or changing g) ramps g over this time
  double proximal_cutoff_hz = 50.0;  // the SVF of w_p^ (the adaptive law's proximal cutoff)
  FrictionModel model;
};

// Why the model or the settings are unusable, or nothing (non-real-time side). Every message names
// the parameter with its value and its range.
std::optional<std::string> validate(const FrictionModel& m);
std::optional<std::string> validate(const FrictionCompensation& c, double control_rate_hz);
// c with the velocity filter's cutoff lowered where the rate needs it (DerivativeEstimator::cutoffForRate).
FrictionCompensation withFiltersForRate(FrictionCompensation c, double control_rate_hz) noexcept;

class CcmFrictionObserver {
 public:
  static constexpr double kMaxEtaStep = 0.1;
  static constexpr int kMaxSubsteps = 128;

  explicit CcmFrictionObserver(const FrictionModel& m = {}, double proximal_cutoff_hz = 50.0) noexcept;

  // Takes effect at the next update; eta^ and the filter carry over. Real-time safe.
  void setModel(const FrictionModel& m) noexcept { m_ = m; }
  void setCutoffHz(double proximal_cutoff_hz) noexcept { velocity_.setCutoffHz(proximal_cutoff_hz); }
  const FrictionModel& model() const noexcept { return m_; }

  // One control period: the measured proximal angle, dt_s > 0. Returns T_fric^. Real-time safe.
  double update(double proximal_angle_rad, double dt_s) noexcept;
  // eta^ = 0, the filter at rest on the next sample. Real-time safe.
  void reset() noexcept;

  double frictionTorqueNm() const noexcept { return torque_Nm_; }
  double eta() const noexcept { return eta_; }
  double proximalVelocityRadS() const noexcept { return velocity_.velocity(); }
  int lastSubsteps() const noexcept { return last_substeps_; }

 private:
  double etaRate(double eta, double w) const noexcept;

  FrictionModel m_;
  DerivativeEstimator velocity_;
  bool started_ = false;
  double eta_ = 0.0;
  double torque_Nm_ = 0.0;
  int last_substeps_ = 0;
};

}  // namespace rrf
