#pragma once
// Eq. 9: u_c = -K e - K_I integral(e) - K_D de/dt, e = phi - phi_r, with the speed limit of Eq. 10,
// plus what a PID on a real rig needs:
// - de/dt = (filtered joint velocity) - phi_r': the reference derivative is known exactly, only the
//   measured angle is differentiated, through the SVF of derivative_estimator.hpp;
// - anti-windup: conditional integration (the integrator stops while the output is clamped and the
//   error would drive it further) and a bound on the integral term;
// - output clamp at the drive's torque limit;
// - bumpless gain changes: a new K or K_D would step the output by (dK) e; the integral term absorbs
//   that step, so the output is continuous and the new gains act from the next error on.
#include <optional>
#include <string>

#include "control/controller.hpp"
#include "control/derivative_estimator.hpp"
#include "control/speed_limit_law.hpp"

namespace rrf {

struct PidGains {
  double kp_Nm_per_rad = 0.0;
  double ki_Nm_per_rad_s = 0.0;
  double kd_Nm_s_per_rad = 0.0;
  double derivative_cutoff_hz = 100.0;  // SVF bandwidth for the joint velocity
  double output_limit_Nm = 20.0;        // |u_c| never exceeds this
  double integral_limit_Nm = 5.0;       // |K_I integral(e)| never exceeds this
  SpeedLimitGains speed;
};

// Why the gains are unusable, or nothing (non-real-time side; rejected gains never reach the loop).
std::optional<std::string> validate(const PidGains& g, double control_rate_hz);
// g with its derivative filter's cutoff lowered where the control rate needs it
// (DerivativeEstimator::cutoffForRate); the gains are unchanged.
PidGains withFiltersForRate(PidGains g, double control_rate_hz) noexcept;

class PidController final : public Controller {
 public:
  explicit PidController(const PidGains& g);

  ControlOutput step(const ControlInput& in) noexcept override;
  // Back-calculation: I = (P + D terms) - applied, so the next step starts from the applied torque.
  void track(const ControlInput& in, double applied_torque_Nm) noexcept override;
  void reset() noexcept override;
  std::string_view name() const noexcept override { return "pid"; }

  // Bumpless: call between steps (at a cycle boundary). Real-time safe.
  void setGains(const PidGains& g) noexcept;
  // A handover: the next step() starts from the torque applied so far, its integrator set from that
  // step's own error (u = applied), not from the error track() saw against the reference before the
  // switch (a hybrid re-entry moves the reference at the switch). Real-time safe.
  void alignNextStep(double applied_torque_Nm) noexcept {
    align_pending_ = true;
    align_torque_Nm_ = applied_torque_Nm;
  }
  const PidGains& gains() const noexcept { return g_; }

  // Last step's terms, for plots and tests.
  double integralTermNm() const noexcept { return integral_Nm_; }
  double lastErrorRad() const noexcept { return e_; }
  double lastErrorRateRadS() const noexcept { return de_; }

 private:
  PidGains g_;
  DerivativeEstimator velocity_;
  SpeedLimitLaw speed_;
  double integral_Nm_ = 0.0;
  double e_ = 0.0;
  double de_ = 0.0;
  bool align_pending_ = false;
  double align_torque_Nm_ = 0.0;
};

}  // namespace rrf
