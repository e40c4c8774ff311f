#pragma once
// The rig's two powered joints and the limits a reference must respect before it may be run.
#include <array>
#include <string_view>

#include "common/units.hpp"

namespace rrf {

enum class Joint { Ankle = 0, Mtp = 1 };
inline constexpr std::array<Joint, 2> kAllJoints{Joint::Ankle, Joint::Mtp};
inline constexpr std::size_t kJointCount = kAllJoints.size();

constexpr std::size_t jointIndex(Joint j) noexcept { return static_cast<std::size_t>(j); }
constexpr std::string_view jointName(Joint j) noexcept { return j == Joint::Ankle ? "ankle" : "mtp"; }

// Angle range is the mechanical range of the foot with margin; speed and acceleration are what the
// drives and CCMs are trusted with. Positive ankle angle = dorsiflexion, positive MTP = toe extension.
struct JointLimits {
  double min_angle_rad;
  double max_angle_rad;
  double max_velocity_rad_s;
  double max_accel_rad_s2;
};

constexpr JointLimits defaultJointLimits(Joint j) noexcept {
  return j == Joint::Ankle ? JointLimits{degToRad(-40.0), degToRad(35.0), 20.0, 2000.0}
                           : JointLimits{degToRad(-20.0), degToRad(50.0), 20.0, 2000.0};
}

}  // namespace rrf
