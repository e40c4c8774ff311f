#pragma once
// An incremental encoder: counts whole quantisation steps of the angle it sees (vibration noise added
// before counting), zeroed where the axis stood at power-up, as the rig's quadrature encoders are.
#include <cmath>
#include <numbers>

namespace rrf {

class IncrementalEncoder {
 public:
  IncrementalEncoder(double counts_per_rev, double zero_angle_rad) noexcept
      : step_rad_(2.0 * std::numbers::pi / counts_per_rev), zero_rad_(zero_angle_rad) {}

  // Real-time safe. Returns the angle the counter reports, in rad, relative to the power-up zero plus
  // zero_angle_rad (so it reads in the joint's absolute frame after homing); vibration_rad is the
  // encoder's vibration relative to the joint at this instant.
  double read(double true_angle_rad, double vibration_rad) noexcept {
    const double seen = true_angle_rad - zero_rad_ + vibration_rad;
    count_ = std::floor(seen / step_rad_);
    return count_ * step_rad_ + zero_rad_;
  }
  double stepRad() const noexcept { return step_rad_; }
  double lastCount() const noexcept { return count_; }

 private:
  double step_rad_;
  double zero_rad_;
  double count_ = 0.0;
};

}  // namespace rrf
