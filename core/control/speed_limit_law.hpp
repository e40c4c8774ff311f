#pragma once
// Eq. 10: u_V = | k_V e + k_VI integral(e) |, the motor speed limit both controllers send with their
// torque command. Taken alone it would choke the motor to zero speed whenever the error crosses zero,
// which a drive in torque mode cannot track through, so the result is kept within
// [min_motor_rad_s, max_motor_rad_s]. The paper publishes neither the gains nor these bounds; what it
// leaves open is derived from the task instead of fixed:
// - the floor is the motor speed the reference itself needs, with a margin: floor_margin x peak |joint
//   velocity of the reference| x motor turns per joint turn (gear ratio x transmission ratio), so a
//   feasible reference is never clipped while it is tracked (speedFloorMotorRadS). The engine's front
//   end derives it whenever a reference or gains are set (engine.hpp) and stores the inputs here, so a
//   trial's configuration shows where its floor came from;
// - the ceiling is the motor's rated speed: a reference whose need alone exceeds it is infeasible and
//   refused; where only the margin would take the floor above it, the floor is the ceiling.
// The limit then bites when the load suddenly drops and the motor runs away, which is what the paper
// uses it for, and no longer while a reference is tracked.
#include <optional>
#include <string>

namespace rrf {

struct SpeedLimitGains {
  double kv_per_s = 2000.0;  // motor rad/s per rad of tracking error (not published: an assumption)
  double kvi_per_s2 = 0.0;   // motor rad/s per rad s of integrated error (not published: an assumption)
  // The floor in use. An engine replaces it with speedFloorMotorRadS() of the axis's reference; the
  // default only serves a controller used without one (a bench test of the law).
  double min_motor_rad_s = 150.0;
  double max_motor_rad_s = 314.0;  // ceiling: 3000 rpm, the servomotor's rated speed
  double integral_limit_rad_s = 1.0;
  // How far above the reference's own need the floor sits: the drive's speed regulator starts cutting
  // torque a little below its limit, and the law's command noise and tracking error add motor speed of
  // their own. 2 (the factor the former fixed 150 rad/s floor had over the paper sine's need): at 1.6
  // the default adaptive law still met the floor in the sine's first seconds and its steady RMSE moved
  // by 1.2 %; at 2 nothing on the sine changes. A profile whose 2 x need exceeds the rated speed runs at
  // the ceiling (the Fukuchi ankle: need 211 rad/s, floor 314). docs/digital-twin.md has the figures.
  double floor_margin = 2.0;
  // The floor's inputs as the engine derived them (0 until then): the reference's peak |velocity| and
  // the rig's motor turns per joint turn.
  double reference_peak_velocity_rad_s = 0.0;
  double motor_turns_per_joint_turn = 0.0;
};

// The floor a reference needs when it stands still (peak velocity 0): the drive still has to let the
// motor correct an error, and a zero limit would brake it to standstill. 10 rad/s is 95 rpm, 0.4 rad/s
// at the ankle; it applies only when margin x need is lower.
inline constexpr double kStandstillSpeedFloorMotorRadS = 10.0;

// max(floor_margin x peak velocity x motor turns per joint turn, kStandstillSpeedFloorMotorRadS).
double speedFloorMotorRadS(double floor_margin, double reference_peak_velocity_rad_s,
                           double motor_turns_per_joint_turn) noexcept;

// g with its floor derived from the reference's peak velocity and the rig's ratio (inputs stored too),
// at most the ceiling; and, when the reference's need (peak velocity x ratio) exceeds the ceiling, why
// the reference is infeasible (non-real-time side).
struct SpeedFloorResult {
  SpeedLimitGains gains;
  std::optional<std::string> infeasible;
};
SpeedFloorResult withDerivedFloor(const SpeedLimitGains& g, double reference_peak_velocity_rad_s,
                                  double motor_turns_per_joint_turn);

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
