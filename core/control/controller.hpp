#pragma once
// The one interface every position controller implements (PID, robust adaptive; torque and hybrid come
// with the engine). Inputs are what the rig measures plus the reference; outputs are the two signals
// the paper's drive takes in torque mode: the torque command u_c and the motor speed limit u_V.
#include <string_view>

#include "reference/reference.hpp"

namespace rrf {

struct ControlInput {
  double joint_angle_rad = 0.0;     // phi, joint encoder
  double proximal_angle_rad = 0.0;  // phi_p, proximal pulley encoder
  double dt_s = 1e-3;               // time since the previous step
  ReferenceSample ref;              // phi_r, phi_r', phi_r'' (and gait phase) at this step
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
  // Forget history (integrators, filters, estimates back to their initial values).
  virtual void reset() noexcept = 0;
  virtual std::string_view name() const noexcept = 0;
};

}  // namespace rrf
