#pragma once
// One axis's control in the engine: the three laws (PID, robust adaptive, joint torque), which of them
// drives the joint this cycle (from the mode, the chosen position law and the gait phase), and the
// bumpless handover between them.
//
// Handover: every law that is not driving tracks the torque actually applied (PID and torque laws
// back-calculate their integrators; the adaptive law keeps its estimators warm with its estimates
// frozen), so a law that takes over starts close to the applied torque. The PID, when it takes over,
// sets its integrator once more from its first step's own error (alignNextStep): in hybrid mode the
// engine moves the angle reference onto the joint at a toe-off (the re-entry), and an integrator
// back-calculated against the contact phase's error of several degrees would sit at its clamp and
// take the whole swing phase to unwind. What remains (the adaptive
// law has no integrator to align) is blended: for blend_cycles after a switch the command is
//   u = w u_new + (1 - w) u_switch,   w = k / blend_cycles,
// u_switch the torque applied just before the switch. The command step between two cycles at a switch
// is therefore at most |u_new - u_switch| / blend_cycles plus the new law's own change per cycle.
#include "control/adaptive_controller.hpp"
#include "control/pid_controller.hpp"
#include "control/torque_controller.hpp"
#include "engine/engine_types.hpp"
#include "reference/reference.hpp"
#include "reference/torque_reference.hpp"

namespace rrf {

struct AxisStepResult {
  ControlOutput out;
  ActiveLaw active = ActiveLaw::None;
  bool switched = false;  // the driving law changed this cycle
};

class AxisController {
 public:
  AxisController(const PidGains& pid, const AdaptiveGains& adaptive, const TorqueGains& torque);

  // Which law drives in this mode and gait phase.
  static ActiveLaw lawFor(ControlMode mode, PositionLaw law, bool in_contact) noexcept;

  // Real-time safe. `in` carries the measurements, the angle reference sample and the torque reference.
  AxisStepResult step(const ControlInput& in, ControlMode mode, PositionLaw law) noexcept;
  // Real-time safe: a new trial starts from the laws' initial state.
  void reset() noexcept;

  // Real-time safe; take effect at the next step (PID: bumpless by its integrator).
  void setPidGains(const PidGains& g) noexcept { pid_.setGains(g); }
  void setAdaptiveGains(const AdaptiveGains& g) noexcept { adaptive_.setGains(g); }
  void setTorqueGains(const TorqueGains& g) noexcept { torque_.setGains(g); }
  void setBlendCycles(int n) noexcept { blend_cycles_ = n < 1 ? 1 : n; }

  const AdaptiveEstimates& estimates() const noexcept { return adaptive_.estimates(); }
  ActiveLaw active() const noexcept { return active_; }
  double lastTorqueNm() const noexcept { return last_u_; }

 private:
  Controller& law(ActiveLaw a) noexcept;

  PidController pid_;
  AdaptiveController adaptive_;
  TorqueController torque_;
  ActiveLaw active_ = ActiveLaw::None;
  double last_u_ = 0.0;
  double blend_from_u_ = 0.0;
  int blend_cycles_ = 20;
  int blend_done_ = 0;
};

}  // namespace rrf
