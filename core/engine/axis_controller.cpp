#include "engine/axis_controller.hpp"

#include <algorithm>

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

double AxisController::outputLimitNm(ActiveLaw a) const noexcept {
  return a == ActiveLaw::Adaptive ? adaptive_.gains().output_limit_Nm : pid_.gains().output_limit_Nm;
}

void AxisController::setFrictionCompensation(const FrictionCompensation& c) noexcept {
  friction_cfg_ = c;
  friction_.setModel(c.model);
  friction_.setCutoffHz(c.proximal_cutoff_hz);
}

void AxisController::reset() noexcept {
  pid_.reset();
  adaptive_.reset();
  torque_.reset();
  active_ = ActiveLaw::None;
  last_u_ = 0.0;
  blend_done_ = blend_cycles_;
  friction_.reset();
  // A trial starts with the compensation as configured (nothing is applied yet, so nothing to ramp).
  friction_gain_ = friction_cfg_.enabled ? friction_cfg_.gain : 0.0;
  friction_ff_Nm_ = 0.0;
}

AxisStepResult AxisController::step(const ControlInput& in, ControlMode mode, PositionLaw position_law) noexcept {
  AxisStepResult r;
  // The friction feed-forward a position law adds this cycle, its gain ramped toward the set one.
  const double t_fric_Nm = friction_.update(in.proximal_angle_rad, in.dt_s);
  const double target = friction_cfg_.enabled ? friction_cfg_.gain : 0.0;
  const double max_change = friction_cfg_.blend_s > 0.0 ? in.dt_s / friction_cfg_.blend_s : 1.0;
  friction_gain_ += std::clamp(target - friction_gain_, -max_change, max_change);
  const double position_ff_Nm = friction_gain_ * t_fric_Nm;
  const auto isPosition = [](ActiveLaw a) { return a == ActiveLaw::Pid || a == ActiveLaw::Adaptive; };

  const ActiveLaw want = lawFor(mode, position_law, in.ref.in_contact);
  if (want != active_) {
    // The first law of a trial starts from rest (nothing applied yet): no blend needed.
    r.switched = active_ != ActiveLaw::None;
    blend_from_u_ = last_u_;
    blend_done_ = r.switched ? 0 : blend_cycles_;
    active_ = want;
    if (r.switched && active_ == ActiveLaw::Pid) pid_.alignNextStep(last_u_ - position_ff_Nm);
  }
  ControlOutput out = law(active_).step(in);
  // A diverged adaptive law commands 0 so that the drive brakes: nothing is added to that.
  const bool add_ff = isPosition(active_) && !(active_ == ActiveLaw::Adaptive && adaptive_.diverged());
  friction_ff_Nm_ = add_ff ? position_ff_Nm : 0.0;
  if (add_ff && friction_ff_Nm_ != 0.0) {
    const double lim = outputLimitNm(active_);
    out.torque_cmd_Nm = std::clamp(out.torque_cmd_Nm + friction_ff_Nm_, -lim, lim);
  }
  if (blend_done_ < blend_cycles_) {
    ++blend_done_;
    const double w = static_cast<double>(blend_done_) / static_cast<double>(blend_cycles_);
    out.torque_cmd_Nm = w * out.torque_cmd_Nm + (1.0 - w) * blend_from_u_;
  }
  // A position law would add the feed-forward to its own output: it tracks the rest.
  for (ActiveLaw other : {ActiveLaw::Pid, ActiveLaw::Adaptive, ActiveLaw::Torque})
    if (other != active_)
      law(other).track(in, isPosition(other) ? out.torque_cmd_Nm - position_ff_Nm : out.torque_cmd_Nm);
  last_u_ = out.torque_cmd_Nm;
  r.out = out;
  r.active = active_;
  return r;
}

}  // namespace rrf
