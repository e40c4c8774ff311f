#pragma once
// A joint reference: what angle the joint should have at time t, with the analytic first and second
// derivatives the controllers need (the adaptive law uses the reference acceleration directly).

namespace rrf {

struct ReferenceSample {
  double angle_rad = 0.0;
  double velocity_rad_s = 0.0;
  double accel_rad_s2 = 0.0;
  bool in_contact = false;  // gait phase: true in stance/contact; always false for a reference without phases
};

class Reference {
 public:
  virtual ~Reference() = default;
  // Real-time safe: no allocation, no locks, no I/O. Defined for every t >= 0.
  virtual ReferenceSample at(double t_s) const noexcept = 0;
  // Whether in_contact carries information (a gait profile with a contact column).
  virtual bool hasContactPhases() const noexcept { return false; }
  // Smallest and largest angle the reference reaches (for % of range and previews).
  virtual double minAngleRad() const noexcept = 0;
  virtual double maxAngleRad() const noexcept = 0;
};

}  // namespace rrf
