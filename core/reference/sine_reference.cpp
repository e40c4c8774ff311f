#include "reference/sine_reference.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "common/units.hpp"

namespace rrf {

SineParams paperSine() noexcept { return SineParams{degToRad(25.0), 1.157, 0.0}; }

SineReference::SineReference(const SineParams& p) : p_(p), omega_rad_s_(2.0 * std::numbers::pi * p.frequency_hz) {
  if (!std::isfinite(p.amplitude_rad) || p.amplitude_rad < 0.0)
    throw std::invalid_argument("sine reference: amplitude must be a finite angle >= 0, got " +
                                std::to_string(radToDeg(p.amplitude_rad)) + " deg");
  if (!std::isfinite(p.frequency_hz) || p.frequency_hz <= 0.0)
    throw std::invalid_argument("sine reference: frequency must be > 0 Hz, got " + std::to_string(p.frequency_hz));
  if (!std::isfinite(p.offset_rad)) throw std::invalid_argument("sine reference: offset must be finite");
}

ReferenceSample SineReference::at(double t_s) const noexcept {
  const double ph = omega_rad_s_ * t_s;
  const double s = std::sin(ph);
  const double c = std::cos(ph);
  ReferenceSample r;
  r.angle_rad = p_.amplitude_rad * s + p_.offset_rad;
  r.velocity_rad_s = p_.amplitude_rad * omega_rad_s_ * c;
  r.accel_rad_s2 = -p_.amplitude_rad * omega_rad_s_ * omega_rad_s_ * s;
  return r;
}

double SineReference::minAngleRad() const noexcept { return p_.offset_rad - p_.amplitude_rad; }
double SineReference::maxAngleRad() const noexcept { return p_.offset_rad + p_.amplitude_rad; }

}  // namespace rrf
