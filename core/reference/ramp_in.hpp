#pragma once
// Smooth start for any reference: blends from a hold angle to the reference over ramp_s with the
// quintic smoothstep s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, whose first and second derivatives vanish
// at both ends, so the blended reference stays C2 (no velocity or acceleration step at t = 0 or ramp_s).
#include <memory>

#include "reference/reference.hpp"

namespace rrf {

// The blend itself, for a reference sample r taken at t_s: what RampIn::at returns, as a pure function
// so the engine can ramp in from wherever the joint stands at the start of a trial without allocating.
// Real-time safe.
ReferenceSample rampBlend(const ReferenceSample& r, double t_s, double ramp_s, double hold_angle_rad) noexcept;

class RampIn final : public Reference {
 public:
  // hold_angle_rad is where the joint rests before the trial (usually 0 or the measured start angle).
  RampIn(std::shared_ptr<const Reference> inner, double ramp_s, double hold_angle_rad);

  ReferenceSample at(double t_s) const noexcept override;
  bool hasContactPhases() const noexcept override { return inner_->hasContactPhases(); }
  double minAngleRad() const noexcept override;
  double maxAngleRad() const noexcept override;

  double rampS() const noexcept { return ramp_s_; }

 private:
  std::shared_ptr<const Reference> inner_;
  double ramp_s_;
  double hold_angle_rad_;
};

}  // namespace rrf
