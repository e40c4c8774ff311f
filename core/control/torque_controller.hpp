#pragma once
// Joint torque control for the contact phase (the paper's future work): the joint torque follows a
// torque reference through the CCMs. The rig measures torque at the actuator (a sensor between
// gearbox and proximal pulley); the joint torque it can estimate is n * tau_sensor, n the
// transmission ratio, blind to the CCM friction between the two. So the law is
//   u_c = tau_ref / n  +  K_P (tau_ref - tau_est) / n  +  I,   I' = K_I (tau_ref - tau_est) / n,
// feedforward through the ideal transmission plus a PI on the estimate, with the integrator clamped
// and a torque limit. Its error against the *true* joint torque is what the CCM friction costs.
#include <optional>
#include <string>

#include "control/controller.hpp"
#include "control/speed_limit_law.hpp"

namespace rrf {

struct TorqueGains {
  double transmission_ratio = 3.0;  // n, proximal turns per joint turn (the axis sets it)
  double kp = 0.5;                  // per unit torque error (dimensionless)
  double ki_per_s = 20.0;
  double integral_limit_Nm = 2.0;  // at the proximal pulley
  double output_limit_Nm = 20.0;
  // In torque mode the speed limit guards against the load vanishing (the foot leaving the ground).
  SpeedLimitGains speed{0.0, 0.0, 150.0, 314.0, 1.0};
};

std::optional<std::string> validate(const TorqueGains& g);

class TorqueController final : public Controller {
 public:
  explicit TorqueController(const TorqueGains& g);

  ControlOutput step(const ControlInput& in) noexcept override;
  void track(const ControlInput& in, double applied_torque_Nm) noexcept override;
  void reset() noexcept override;
  std::string_view name() const noexcept override { return "torque"; }

  void setGains(const TorqueGains& g) noexcept;
  const TorqueGains& gains() const noexcept { return g_; }
  double integralTermNm() const noexcept { return integral_Nm_; }

 private:
  TorqueGains g_;
  SpeedLimitLaw speed_;
  double integral_Nm_ = 0.0;
};

}  // namespace rrf
