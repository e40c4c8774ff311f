#include "engine/twin_rig_io.hpp"

#include <stdexcept>
#include <string>

namespace rrf {

TwinRigIo::TwinRigIo(const RigTwinParams& params, std::uint64_t seed, double period_s) : period_s_(period_s) {
  for (Joint j : kAllJoints) {
    if (auto why = validateForRate(params.axis(j), 1.0 / period_s))
      throw std::invalid_argument(std::string(jointName(j)) + ": " + *why);
    axes_[jointIndex(j)] = std::make_unique<AxisTwin>(params.axis(j), axisSeed(seed, j));
    shoe_[jointIndex(j)] = ShoeModel(params.axis(j).shoe);
    ratio_[jointIndex(j)] = rrf::transmissionRatio(params.axis(j));
    motor_per_joint_[jointIndex(j)] = params.axis(j).drive.gear_ratio * ratio_[jointIndex(j)];
  }
}

double TwinRigIo::transmissionRatio(Joint j) const noexcept { return ratio_[jointIndex(j)]; }

double TwinRigIo::motorTurnsPerJointTurn(Joint j) const noexcept { return motor_per_joint_[jointIndex(j)]; }

void TwinRigIo::read(RigReading& out) noexcept {
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    const AxisMeasurement m = axes_[i]->read();
    AxisReading& r = out.axes[i];
    r.joint_angle_rad = m.joint_angle_rad;
    r.proximal_angle_rad = m.proximal_angle_rad;
    r.motor_velocity_rad_s = m.motor_velocity_rad_s;
    r.actuator_torque_Nm = m.actuator_torque_Nm;
    r.speed_limited = m.speed_limited;
    r.ok = true;
    switch (static_cast<InjectedFault>(fault_[i].load(std::memory_order_relaxed))) {
      case InjectedFault::None:
        stuck_angle_rad_[i] = r.joint_angle_rad;
        break;
      case InjectedFault::EncoderJump:
        r.joint_angle_rad += 0.5;
        fault_[i].store(0, std::memory_order_relaxed);  // one glitch
        break;
      case InjectedFault::StuckSensor:
        r.joint_angle_rad = stuck_angle_rad_[i];
        break;
      case InjectedFault::IoFailure:
        r.ok = false;
        break;
    }
  }
}

void TwinRigIo::write(const RigCommand& cmd) noexcept {
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    const PlantState& x = axes_[i]->truth();
    last_load_Nm_[i] = shoe_[i].loadTorqueNm(cmd.ground_contact, x.joint_angle_rad, x.joint_velocity_rad_s);
    axes_[i]->advance(AxisCommand{cmd.axes[i].torque_cmd_Nm, cmd.axes[i].speed_limit_motor_rad_s, last_load_Nm_[i]},
                      period_s_);
  }
}

}  // namespace rrf
