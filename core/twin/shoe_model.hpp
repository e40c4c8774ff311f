#pragma once
// The shoe under one joint during the contact phase, for torque mode on the twin (SYNTHETIC: no measured
// shoe data; docs/digital-twin.md, "Shoe model and CCM wear"). While the upper-leg mechanism holds the
// foot on the ground, the joint meets a visco-elastic constraint around the angle it touched down at:
//   d     = phi - phi_touchdown
//   tau_l = s(N) (k d + k3 d^3 + c phi')          in contact, 0 in swing
//   s(N)  = 1 - loss (1 - exp(-N / softening_cycles))
// with N = initial_cycles + the touchdowns (contact onsets) seen so far, the current one included: the
// shoe softens from touchdown to touchdown, never within a contact. tau_l is the load torque of Eq. 2 and
// the joint torque the foot exerts. The defaults (k3 = 0, loss = 0) are the former linear ground contact
// bit for bit: s = 1 exactly, and the cubic term is skipped when k3 = 0.
//
// One model for both ways the twin runs: TwinRigIo (in process) and the simulated CiA 402 drives
// (hw/simdrive) each build theirs from the axis's AxisTwinParams::shoe.
#include <cmath>
#include <cstdint>

#include "twin/twin_params.hpp"

namespace rrf {

// s(N) of the law above. Exactly 1 for loss 0 (the default) whatever N.
inline double shoeSofteningFactor(const ShoeParams& p, double cycles) noexcept {
  if (p.softening_loss_fraction == 0.0) return 1.0;
  return 1.0 - p.softening_loss_fraction * (1.0 - std::exp(-cycles / p.softening_cycles));
}

// The static part of the law, s (k d + k3 d^3): the torque-deflection curve at rest.
inline double shoeElasticTorqueNm(const ShoeParams& p, double factor, double deflection_rad) noexcept {
  double tau = factor * p.stiffness_Nm_per_rad * deflection_rad;
  if (p.cubic_stiffness_Nm_per_rad3 != 0.0)
    tau += factor * p.cubic_stiffness_Nm_per_rad3 * deflection_rad * deflection_rad * deflection_rad;
  return tau;
}

class ShoeModel {
 public:
  explicit ShoeModel(const ShoeParams& p = {}) noexcept
      : p_(p), cycles_(p.initial_cycles), factor_(shoeSofteningFactor(p, static_cast<double>(p.initial_cycles))) {}

  // Real-time safe (no allocation; one exp per touchdown when the shoe softens). Call once per control
  // period with the leg mechanism's state.
  double loadTorqueNm(bool in_contact, double joint_angle_rad, double joint_velocity_rad_s) noexcept {
    if (in_contact && !in_contact_) {
      touchdown_rad_ = joint_angle_rad;
      ++cycles_;
      factor_ = shoeSofteningFactor(p_, static_cast<double>(cycles_));
    }
    in_contact_ = in_contact;
    if (!in_contact) return 0.0;
    return shoeElasticTorqueNm(p_, factor_, joint_angle_rad - touchdown_rad_) +
           factor_ * p_.damping_Nm_s_per_rad * joint_velocity_rad_s;
  }

  // initial_cycles + the touchdowns since construction: what a resumed run passes as initial_cycles.
  std::uint64_t cycles() const noexcept { return cycles_; }
  std::uint64_t touchdownsThisRun() const noexcept { return cycles_ - p_.initial_cycles; }
  // s(cycles()): the factor of the current contact (in swing: of the last one; before the first
  // touchdown: s(initial_cycles)).
  double stiffnessFactor() const noexcept { return factor_; }
  // The small-deflection stiffness s k the current contact has (d tau_l / d d at d = 0, at rest).
  double stiffnessNmPerRad() const noexcept { return factor_ * p_.stiffness_Nm_per_rad; }
  bool inContact() const noexcept { return in_contact_; }
  double touchdownAngleRad() const noexcept { return touchdown_rad_; }
  const ShoeParams& params() const noexcept { return p_; }

 private:
  ShoeParams p_;
  std::uint64_t cycles_;
  double factor_;
  bool in_contact_ = false;
  double touchdown_rad_ = 0.0;
};

}  // namespace rrf
