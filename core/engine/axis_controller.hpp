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
//
// Friction compensation (optional, control/ccm_friction_observer.hpp): while a position law (PID or
// adaptive) drives, the command is u = clamp(u_law + g_eff T_fric^, +-the law's output limit), T_fric^
// the observer's CCM friction torque from the measured proximal angle (updated every cycle, whichever
// law drives, so it is warm at a handover). g_eff follows the set gain g (0 when off) at a rate of
// 1 / blend_s per second, so switching it on or off mid-trial ramps the feed-forward in or out: the
// command's extra change per cycle is at most |T_fric^| dt / blend_s (blend_s = 0: at once). The laws
// that do not drive track the applied torque less the feed-forward (what their own output must have
// been), and a PID taking over aligns to it likewise, so the law handovers stay bumpless with it on.
#include "control/adaptive_controller.hpp"
#include "control/ccm_friction_observer.hpp"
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
  // Takes effect at the next step: the model at once, the gain ramped (see above). Real-time safe.
  void setFrictionCompensation(const FrictionCompensation& c) noexcept;
  const FrictionCompensation& frictionCompensation() const noexcept { return friction_cfg_; }

  const AdaptiveEstimates& estimates() const noexcept { return adaptive_.estimates(); }
  ActiveLaw active() const noexcept { return active_; }
  double lastTorqueNm() const noexcept { return last_u_; }
  // The friction feed-forward of the last step: T_fric^, the ramped gain, and what it added to u
  // (0 while the torque law drives).
  double frictionEstimateNm() const noexcept { return friction_.frictionTorqueNm(); }
  double frictionGain() const noexcept { return friction_gain_; }
  double frictionFeedForwardNm() const noexcept { return friction_ff_Nm_; }

 private:
  Controller& law(ActiveLaw a) noexcept;
  double outputLimitNm(ActiveLaw a) const noexcept;

  PidController pid_;
  AdaptiveController adaptive_;
  TorqueController torque_;
  ActiveLaw active_ = ActiveLaw::None;
  double last_u_ = 0.0;
  double blend_from_u_ = 0.0;
  int blend_cycles_ = 20;
  int blend_done_ = 0;
  CcmFrictionObserver friction_;
  FrictionCompensation friction_cfg_;
  double friction_gain_ = 0.0;  // g_eff: ramps toward the set gain (0 when off)
  double friction_ff_Nm_ = 0.0;
};

}  // namespace rrf
