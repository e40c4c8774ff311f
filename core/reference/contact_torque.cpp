#include "reference/contact_torque.hpp"

#include <vector>

namespace rrf {

std::shared_ptr<const TorqueReference> syntheticContactTorque(const ProfileJointReference& profile, double peak_Nm) {
  if (!profile.hasContactPhases()) return nullptr;
  const double period_s = profile.periodS();
  constexpr int kSamples = 4000;
  std::vector<double> t(kSamples);
  std::vector<bool> contact(kSamples);
  for (int i = 0; i < kSamples; ++i) {
    t[static_cast<std::size_t>(i)] = period_s * i / kSamples;
    contact[static_cast<std::size_t>(i)] = profile.at(t[static_cast<std::size_t>(i)]).in_contact;
  }
  return std::make_shared<HalfSineContactTorque>(period_s, contactPhases(t, contact, period_s), peak_Nm);
}

}  // namespace rrf
