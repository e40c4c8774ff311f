#include "engine/axis_controller.hpp"

namespace rrf {

AxisController::AxisController(const PidGains& pid, const AdaptiveGains& adaptive, const TorqueGains& torque)
    : pid_(pid), adaptive_(adaptive), torque_(torque) {}

ActiveLaw AxisController::lawFor(ControlMode mode, PositionLaw law, bool in_contact) noexcept {
  const ActiveLaw position = law == PositionLaw::Pid ? ActiveLaw::Pid : ActiveLaw::Adaptive;
  switch (mode) {
    case ControlMode::Position:
      return position;
    case ControlMode::Torque:
      return ActiveLaw::Torque;
    case ControlMode::Hybrid:
      return in_contact ? ActiveLaw::Torque : position;
  }
  return position;
}

Controller& AxisController::law(ActiveLaw a) noexcept {
  switch (a) {
    case ActiveLaw::Adaptive:
      return adaptive_;
    case ActiveLaw::Torque:
      return torque_;
    case ActiveLaw::Pid:
    case ActiveLaw::None:
      break;
  }
  return pid_;
}

void AxisController::reset() noexcept {
  pid_.reset();
  adaptive_.reset();
  torque_.reset();
  active_ = ActiveLaw::None;
  last_u_ = 0.0;
  blend_done_ = blend_cycles_;
}

AxisStepResult AxisController::step(const ControlInput& in, ControlMode mode, PositionLaw position_law) noexcept {
  AxisStepResult r;
  const ActiveLaw want = lawFor(mode, position_law, in.ref.in_contact);
  if (want != active_) {
    // The first law of a trial starts from rest (nothing applied yet): no blend needed.
    r.switched = active_ != ActiveLaw::None;
    blend_from_u_ = last_u_;
    blend_done_ = r.switched ? 0 : blend_cycles_;
    active_ = want;
    if (r.switched && active_ == ActiveLaw::Pid) pid_.alignNextStep(last_u_);
  }
  ControlOutput out = law(active_).step(in);
  if (blend_done_ < blend_cycles_) {
    ++blend_done_;
    const double w = static_cast<double>(blend_done_) / static_cast<double>(blend_cycles_);
    out.torque_cmd_Nm = w * out.torque_cmd_Nm + (1.0 - w) * blend_from_u_;
  }
  for (ActiveLaw other : {ActiveLaw::Pid, ActiveLaw::Adaptive, ActiveLaw::Torque})
    if (other != active_) law(other).track(in, out.torque_cmd_Nm);
  last_u_ = out.torque_cmd_Nm;
  r.out = out;
  r.active = active_;
  return r;
}

}  // namespace rrf
