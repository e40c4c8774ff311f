#include "twin/twin_params.hpp"

namespace rrf {

AxisTwinParams defaultAnkleTwin() noexcept { return AxisTwinParams{}; }

AxisTwinParams defaultMtpTwin() noexcept {
  AxisTwinParams p;
  p.drive.gear_ratio = 12.0;
  p.drive.peak_torque_Nm = 60.0;
  p.actuator.inertia_kgm2 = 0.035;  // 2.4e-4 kg m^2 rotor x 12^2 + pulley
  p.ccm.proximal_radius_m = 0.02;
  p.ccm.distal_radius_m = 0.03;
  p.joint.belt_ratio = 1.0;      // distal pulley sits on the joint
  p.joint.inertia_kgm2 = 0.004;  // toe segment, shoe forefoot, distal pulley
  p.joint.viscous_Nm_s_per_rad = 0.05;
  p.encoder.joint_counts_per_rev = 20000.0;  // Scancon SCH-16F-5000, x4 quadrature
  p.ccm.kappa_eta_Nm = 0.5;
  return p;
}

}  // namespace rrf
