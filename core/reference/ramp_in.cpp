#include "reference/ramp_in.hpp"

#include <algorithm>
#include <stdexcept>

namespace rrf {

RampIn::RampIn(std::shared_ptr<const Reference> inner, double ramp_s, double hold_angle_rad)
    : inner_(std::move(inner)), ramp_s_(ramp_s), hold_angle_rad_(hold_angle_rad) {
  if (!inner_) throw std::invalid_argument("RampIn: no reference to ramp into");
  if (!(ramp_s_ >= 0.0)) throw std::invalid_argument("RampIn: ramp duration must be >= 0 s");
}

ReferenceSample rampBlend(const ReferenceSample& r, double t_s, double ramp_s, double hold_angle_rad) noexcept {
  if (ramp_s <= 0.0 || t_s >= ramp_s) return r;
  const double tau = std::max(0.0, t_s) / ramp_s;
  const double s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / ramp_s;
  const double dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (ramp_s * ramp_s);
  // phi = hold + s (inner - hold): product rule for the derivatives.
  const double d = r.angle_rad - hold_angle_rad;
  ReferenceSample out = r;
  out.angle_rad = hold_angle_rad + s * d;
  out.velocity_rad_s = ds * d + s * r.velocity_rad_s;
  out.accel_rad_s2 = dds * d + 2.0 * ds * r.velocity_rad_s + s * r.accel_rad_s2;
  return out;
}

ReferenceSample offsetFade(const ReferenceSample& r, double t_s, double fade_s, double e0_rad,
                           double de0_rad_s) noexcept {
  if (fade_s <= 0.0 || t_s >= fade_s) return r;
  const double t = std::max(0.0, t_s);
  const double tau = t / fade_s;
  const double w = 1.0 - tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double dw = -30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / fade_s;
  const double ddw = -60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (fade_s * fade_s);
  const double g = e0_rad + de0_rad_s * t;  // the offset carried on; g' = de0, g'' = 0
  ReferenceSample out = r;
  out.angle_rad = r.angle_rad + w * g;
  out.velocity_rad_s = r.velocity_rad_s + dw * g + w * de0_rad_s;
  out.accel_rad_s2 = r.accel_rad_s2 + ddw * g + 2.0 * dw * de0_rad_s;
  return out;
}

ReferenceSample RampIn::at(double t_s) const noexcept {
  return rampBlend(inner_->at(t_s), t_s, ramp_s_, hold_angle_rad_);
}

double RampIn::minAngleRad() const noexcept { return std::min(inner_->minAngleRad(), hold_angle_rad_); }
double RampIn::maxAngleRad() const noexcept { return std::max(inner_->maxAngleRad(), hold_angle_rad_); }

}  // namespace rrf
