#pragma once
// Eq. 10: u_V = | k_V e + k_VI integral(e) |, the motor speed limit both controllers send with their
// torque command. Taken alone it would choke the motor to zero speed whenever the error crosses zero,
// which a drive in torque mode cannot track through, so the result is kept within
// [min_motor_rad_s, max_motor_rad_s]: the floor is set above the speed the reference needs, the ceiling
// is the motor's safe speed. The limit then bites when the load suddenly drops and the motor runs away,
// which is what the paper uses it for.
#include <optional>
#include <string>

namespace rrf {

struct SpeedLimitGains {
  double kv_per_s = 2000.0;        // motor rad/s per rad of tracking error
  double kvi_per_s2 = 0.0;         // motor rad/s per rad s of integrated error
  double min_motor_rad_s = 150.0;  // floor: 1430 rpm, twice what the paper's sine needs on the twin
  double max_motor_rad_s = 314.0;  // ceiling: 3000 rpm, the servomotor's rated speed
  double integral_limit_rad_s = 1.0;
};

// Returns why the gains are unusable, or nothing when they are fine (non-real-time side).
std::optional<std::string> validate(const SpeedLimitGains& g);

class SpeedLimitLaw {
 public:
  explicit SpeedLimitLaw(const SpeedLimitGains& g = {}) noexcept : g_(g) {}
  void setGains(const SpeedLimitGains& g) noexcept { g_ = g; }
  const SpeedLimitGains& gains() const noexcept { return g_; }
  void reset() noexcept { integral_rad_s_ = 0.0; }
  // Real-time safe.
  double step(double error_rad, double dt_s) noexcept;

 private:
  SpeedLimitGains g_;
  double integral_rad_s_ = 0.0;
};

}  // namespace rrf
