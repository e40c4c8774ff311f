#include "reference/gait_profile.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace rrf {

ProfileJointReference::ProfileJointReference(PeriodicSpline angle_rad, std::vector<bool> contact)
    : spline_(std::move(angle_rad)),
      contact_(std::move(contact)),
      min_angle_rad_(spline_.minValue().value),
      max_angle_rad_(spline_.maxValue().value) {
  if (!contact_.empty() && contact_.size() != spline_.size())
    throw std::invalid_argument("profile joint reference: " + std::to_string(contact_.size()) + " contact flags for " +
                                std::to_string(spline_.size()) + " samples");
}

ReferenceSample ProfileJointReference::at(double t_s) const noexcept {
  const PeriodicSpline::Point p = spline_.eval(t_s);
  ReferenceSample r;
  r.angle_rad = p.value;
  r.velocity_rad_s = p.d1;
  r.accel_rad_s2 = p.d2;
  // p.interval is the sample at or before t within the cycle: exactly the zero-order hold.
  r.in_contact = !contact_.empty() && contact_[p.interval];
  return r;
}

GaitProfile::GaitProfile(GaitSamples samples, double period_s, std::string source_name, std::uint64_t content_hash)
    : samples_(std::move(samples)),
      period_s_(period_s),
      source_name_(std::move(source_name)),
      content_hash_(content_hash) {
  const std::size_t n = samples_.time_s.size();
  if (!samples_.contact.empty() && samples_.contact.size() != n)
    throw std::invalid_argument("gait profile: contact column has " + std::to_string(samples_.contact.size()) +
                                " samples, time has " + std::to_string(n));
  bool any = false;
  for (const Joint j : kAllJoints) {
    const std::vector<double>& angle = samples_.angle_rad[jointIndex(j)];
    if (angle.empty()) continue;
    any = true;
    if (angle.size() != n)
      throw std::invalid_argument("gait profile: " + std::string(jointName(j)) + " column has " +
                                  std::to_string(angle.size()) + " samples, time has " + std::to_string(n));
    // PeriodicSpline checks the knots and the period (and throws std::invalid_argument).
    joints_[jointIndex(j)] = std::make_shared<const ProfileJointReference>(
        PeriodicSpline(samples_.time_s, angle, period_s_), samples_.contact);
  }
  if (!any) throw std::invalid_argument("gait profile: no joint column (needs ankle, mtp or both)");
}

std::shared_ptr<const ProfileJointReference> GaitProfile::joint(Joint j) const {
  if (!hasJoint(j))
    throw std::out_of_range("gait profile '" + source_name_ + "' has no " + std::string(jointName(j)) + " column");
  return joints_[jointIndex(j)];
}

std::uint64_t fnv1a64(std::string_view bytes) noexcept {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // offset basis
  for (const char ch : bytes) {
    h ^= static_cast<unsigned char>(ch);
    h *= 0x100000001b3ULL;  // FNV prime
  }
  return h;
}

}  // namespace rrf
