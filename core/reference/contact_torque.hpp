#pragma once
// The synthetic torque reference that goes with a gait profile: a half-sine plantarflexion moment of
// peak_Nm over each of its contact phases, zero in swing (see torque_reference.hpp for why synthetic).
#include <memory>

#include "reference/gait_profile.hpp"
#include "reference/torque_reference.hpp"

namespace rrf {

// Contact phases are read off the profile's own contact flags (sampled at 1/4000 of its cycle).
// Returns nullptr when the profile has no contact phases.
std::shared_ptr<const TorqueReference> syntheticContactTorque(const ProfileJointReference& profile, double peak_Nm);

}  // namespace rrf
