#pragma once
// How a drive's integer process data map to the engine's SI quantities on this rig, on the master's
// side: built from the rig configuration plus the rated torque it reads from the drive (0x6076). The
// simulated drive converts with its own tables (simdrive/cia402_profile.hpp, SimDriveScaling), built
// from the same twin parameters, so that a mistake here is not mirrored in the test oracle.
//   torque: target/actual torque in per mille of the motor's rated torque; the engine's torque is at
//           the proximal pulley, i.e. motor torque x gear ratio.
//   position actual (0x6064): increments of the drive's feedback encoder, which on this rig sits on
//           the proximal pulley (counts per proximal turn).
//   joint position (0x60E4:1): increments of the joint encoder (counts per joint turn).
//   max motor speed (0x6080): rpm of the motor.
#include <cmath>
#include <cstdint>
#include <numbers>

namespace rrf::hw::cia402 {

struct DriveScaling {
  double rated_torque_mNm = 2500.0;  // motor side; 1000 per mille
  double gear_ratio = 8.0;           // motor turns per proximal pulley turn
  double position_counts_per_rev = 10000.0;
  double joint_counts_per_rev = 30000.0;

  double proximalTorqueNmPerPermille() const noexcept { return rated_torque_mNm * 1e-6 * gear_ratio; }
  double torqueNmFromPermille(double permille) const noexcept { return permille * proximalTorqueNmPerPermille(); }
  // Rounded and saturated to the I16 range.
  std::int16_t permilleFromTorqueNm(double torque_Nm) const noexcept {
    const double p = std::round(torque_Nm / proximalTorqueNmPerPermille());
    return static_cast<std::int16_t>(std::fmax(-32768.0, std::fmin(32767.0, p)));
  }
  double proximalAngleRad(std::int32_t counts) const noexcept {
    return static_cast<double>(counts) * 2.0 * std::numbers::pi / position_counts_per_rev;
  }
  double jointAngleRad(std::int32_t counts) const noexcept {
    return static_cast<double>(counts) * 2.0 * std::numbers::pi / joint_counts_per_rev;
  }
  static double rpmFromRadS(double w_rad_s) noexcept { return w_rad_s * 60.0 / (2.0 * std::numbers::pi); }
  static double radSFromRpm(double rpm) noexcept { return rpm * 2.0 * std::numbers::pi / 60.0; }
  // Rounded up so the drive never limits harder than the law asked; non-negative.
  static std::uint32_t rpmLimitFromRadS(double w_rad_s) noexcept {
    const double r = std::ceil(rpmFromRadS(std::fabs(w_rad_s)));
    return static_cast<std::uint32_t>(std::fmin(r, 4.0e9));
  }
};

}  // namespace rrf::hw::cia402
