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

// Re-entry onto a reference from a state off it: the offset the joint had from r at the start, angle
// e0_rad and rate de0_rad_s, carried on as a straight line e0 + de0 t and faded out with the same
// quintic smoothstep over fade_s:
//   phi = phi_r + (1 - s(t / fade_s)) (e0 + de0 t)
// so at t = 0 the blended reference is where the joint is and moves as it moves (no error step, no
// derivative kick), and from fade_s on it is r (C2 at that end). t_s: time since the start. Real-time safe.
ReferenceSample offsetFade(const ReferenceSample& r, double t_s, double fade_s, double e0_rad,
                           double de0_rad_s) noexcept;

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
