#pragma once
// One gait cycle taken from a file and looped: per joint a Reference the engine can run, the raw samples
// for previews, and the file's identity (name and content hash) so a trial record says exactly which
// profile it ran. Loading and validation against the rig's limits live in profile_csv.hpp.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/joint.hpp"
#include "reference/periodic_spline.hpp"
#include "reference/reference.hpp"

namespace rrf {

// A joint's angle over the cycle as a periodic C2 spline, evaluated at t mod period. The contact flag is
// held from each sample to the next (zero-order hold): stance begins and ends at a sample, as recorded.
class ProfileJointReference final : public Reference {
 public:
  // contact is empty (no phases) or one flag per knot of angle_rad. Throws std::invalid_argument otherwise.
  ProfileJointReference(PeriodicSpline angle_rad, std::vector<bool> contact);

  ReferenceSample at(double t_s) const noexcept override;
  bool hasContactPhases() const noexcept override { return !contact_.empty(); }
  // Of the spline, so they include any overshoot between samples.
  double minAngleRad() const noexcept override { return min_angle_rad_; }
  double maxAngleRad() const noexcept override { return max_angle_rad_; }

  double periodS() const noexcept { return spline_.period(); }
  const PeriodicSpline& spline() const noexcept { return spline_; }

 private:
  PeriodicSpline spline_;
  std::vector<bool> contact_;
  double min_angle_rad_;
  double max_angle_rad_;
};

// The cycle as it was read (after unit conversion, the time shift and dropping a closing row).
struct GaitSamples {
  std::vector<double> time_s;                              // strictly increasing, within [t_0, t_0 + period)
  std::array<std::vector<double>, kJointCount> angle_rad;  // by jointIndex(); empty = joint absent
  std::vector<bool> contact;                               // empty = no contact column
};

class GaitProfile {
 public:
  // At least one joint, every present column as long as time_s (>= 3 points), period_s longer than the
  // span of time_s. Throws std::invalid_argument otherwise. content_hash: fnv1a64 of the source bytes.
  GaitProfile(GaitSamples samples, double period_s, std::string source_name, std::uint64_t content_hash);

  bool hasJoint(Joint j) const noexcept { return joints_[jointIndex(j)] != nullptr; }
  // The looping reference of a joint; throws std::out_of_range when the profile has no such joint.
  std::shared_ptr<const ProfileJointReference> joint(Joint j) const;

  double periodS() const noexcept { return period_s_; }
  bool hasContact() const noexcept { return !samples_.contact.empty(); }
  std::size_t pointCount() const noexcept { return samples_.time_s.size(); }
  const std::string& sourceName() const noexcept { return source_name_; }
  std::uint64_t contentHash() const noexcept { return content_hash_; }
  const GaitSamples& samples() const noexcept { return samples_; }

 private:
  GaitSamples samples_;
  double period_s_;
  std::string source_name_;
  std::uint64_t content_hash_;
  std::array<std::shared_ptr<const ProfileJointReference>, kJointCount> joints_;
};

// FNV-1a, 64 bit: a cheap, stable fingerprint of a profile file's exact bytes for trial records (not a
// security hash).
std::uint64_t fnv1a64(std::string_view bytes) noexcept;

}  // namespace rrf
