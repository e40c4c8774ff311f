#pragma once
// The ground and shoe under the foot during the contact phase, for torque mode on the twin. While the
// upper-leg mechanism holds the foot on the ground, the joint meets a visco-elastic constraint around
// the angle it touched down at (the shoe's sole and the foot tissue):
//   tau_l = k (phi - phi_touchdown) + c phi'
// and nothing in swing. tau_l is the load torque of Eq. 2 and the joint torque the foot exerts.
namespace rrf {

struct GroundContactParams {
  double stiffness_Nm_per_rad = 150.0;  // 10 N m of plantarflexion moment deflects the joint 3.8 deg
  double damping_Nm_s_per_rad = 1.5;
};

class GroundContact {
 public:
  explicit GroundContact(const GroundContactParams& p = {}) noexcept : p_(p) {}

  // Real-time safe. Call once per control period with the leg mechanism's state.
  double loadTorqueNm(bool in_contact, double joint_angle_rad, double joint_velocity_rad_s) noexcept {
    if (in_contact && !was_in_contact_) touchdown_rad_ = joint_angle_rad;
    was_in_contact_ = in_contact;
    if (!in_contact) return 0.0;
    return p_.stiffness_Nm_per_rad * (joint_angle_rad - touchdown_rad_) +
           p_.damping_Nm_s_per_rad * joint_velocity_rad_s;
  }

 private:
  GroundContactParams p_;
  bool was_in_contact_ = false;
  double touchdown_rad_ = 0.0;
};

}  // namespace rrf
