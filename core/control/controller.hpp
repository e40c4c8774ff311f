#pragma once
// The one interface every joint controller implements (PID, robust adaptive, joint torque). Inputs are
// what the rig measures plus the references; outputs are the two signals the paper's drive takes in
// torque mode: the torque command u_c and the motor speed limit u_V.
#include <string_view>

#include "reference/reference.hpp"

namespace rrf {

struct ControlInput {
  double joint_angle_rad = 0.0;     // phi, joint encoder
  double proximal_angle_rad = 0.0;  // phi_p, proximal pulley encoder
  double dt_s = 1e-3;               // time since the previous step
  ReferenceSample ref;              // phi_r, phi_r', phi_r'' (and gait phase) at this step
  double joint_torque_Nm = 0.0;     // joint torque estimated from the actuator's torque sensor
  double torque_ref_Nm = 0.0;       // joint torque reference (torque mode, contact phase)
};

struct ControlOutput {
  double torque_cmd_Nm = 0.0;            // u_c: actuator torque demand at the proximal pulley
  double speed_limit_motor_rad_s = 0.0;  // u_V: the drive keeps |motor speed| below this
};

class Controller {
 public:
  virtual ~Controller() = default;
  // Real-time: no allocation, no locks, no I/O, no exceptions.
  virtual ControlOutput step(const ControlInput& in) noexcept = 0;
  // While another controller drives the joint: keep filters warm and make the internal state (the
  // integrator) agree with the torque actually applied, so that taking over later is bumpless.
  // Adaptive estimates are frozen meanwhile. Real-time: as step().
  virtual void track(const ControlInput& in, double applied_torque_Nm) noexcept = 0;
  // Forget history (integrators, filters, estimates back to their initial values).
  virtual void reset() noexcept = 0;
  virtual std::string_view name() const noexcept = 0;
};

}  // namespace rrf
