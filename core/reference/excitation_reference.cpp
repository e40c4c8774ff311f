#include "reference/excitation_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>

#include "common/units.hpp"

namespace rrf {

namespace {

constexpr double kPi = std::numbers::pi;

// A number as people write it in a message (0.2, not 0.200000).
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

void checkAmplitude(const char* what, double amplitude_rad, double offset_rad) {
  if (!std::isfinite(amplitude_rad) || amplitude_rad <= 0.0 || amplitude_rad > kPi / 2.0)
    throw std::invalid_argument(std::string(what) + ": amplitude must be in (0, 90] deg, got " +
                                num(radToDeg(amplitude_rad)) + " deg");
  if (!std::isfinite(offset_rad)) throw std::invalid_argument(std::string(what) + ": offset must be finite");
}

void checkBand(const char* what, double lo_hz, double hi_hz) {
  if (!std::isfinite(lo_hz) || !std::isfinite(hi_hz) || lo_hz <= 0.0 || hi_hz <= lo_hz || hi_hz > kMaxExcitationHz)
    throw std::invalid_argument(std::string(what) + ": the band must satisfy 0 < low < high <= " +
                                num(kMaxExcitationHz) + " Hz, got " + num(lo_hz) + " to " + num(hi_hz) + " Hz");
}

// The quintic smoothstep and its first two derivatives in x.
struct Fade {
  double w, dw, ddw;
};
Fade smoothstep(double x) noexcept {
  if (x <= 0.0) return {0.0, 0.0, 0.0};
  if (x >= 1.0) return {1.0, 0.0, 0.0};
  const double x2 = x * x, x3 = x2 * x;
  return {x3 * (10.0 - 15.0 * x + 6.0 * x2), 30.0 * x2 * (1.0 - x) * (1.0 - x), 60.0 * x * (1.0 - x) * (1.0 - 2.0 * x)};
}

}  // namespace

ChirpReference::ChirpReference(const ChirpParams& p) : p_(p) {
  checkAmplitude("chirp", p.amplitude_rad, p.offset_rad);
  checkBand("chirp", p.f_start_hz, p.f_end_hz);
  if (!std::isfinite(p.sweep_s) || p.sweep_s < 1.0 || p.sweep_s > 3600.0)
    throw std::invalid_argument("chirp: the sweep must last 1 to 3600 s, got " + num(p.sweep_s) + " s");
  if (!std::isfinite(p.fade_s) || p.fade_s <= 0.0 || 2.0 * p.fade_s > p.sweep_s)
    throw std::invalid_argument("chirp: the fade must be > 0 s and at most half the sweep, got " + num(p.fade_s) +
                                " s");
}

ReferenceSample ChirpReference::at(double t_s) const noexcept {
  const double T = p_.sweep_s;
  const double t = t_s >= 0.0 ? std::fmod(t_s, T) : 0.0;
  const double rate = (p_.f_end_hz - p_.f_start_hz) / T;  // Hz per second
  const double phase = 2.0 * kPi * (p_.f_start_hz * t + 0.5 * rate * t * t);
  const double dphase = 2.0 * kPi * (p_.f_start_hz + rate * t);
  const double ddphase = 2.0 * kPi * rate;
  // The fade: in over [0, fade], out over [T - fade, T]; the product of the two smoothsteps.
  const Fade in = smoothstep(t / p_.fade_s);
  const Fade out = smoothstep((T - t) / p_.fade_s);
  const double k = 1.0 / p_.fade_s;
  const double w = in.w * out.w;
  const double dw = k * (in.dw * out.w - in.w * out.dw);
  const double ddw = k * k * (in.ddw * out.w - 2.0 * in.dw * out.dw + in.w * out.ddw);
  const double s = std::sin(phase), c = std::cos(phase);
  const double A = p_.amplitude_rad;
  ReferenceSample r;
  r.angle_rad = p_.offset_rad + A * w * s;
  r.velocity_rad_s = A * (dw * s + w * dphase * c);
  r.accel_rad_s2 = A * (ddw * s + 2.0 * dw * dphase * c + w * (ddphase * c - dphase * dphase * s));
  return r;
}

MultisineReference::MultisineReference(const MultisineParams& p) : p_(p) {
  checkAmplitude("multisine", p.amplitude_rad, p.offset_rad);
  checkBand("multisine", p.f_low_hz, p.f_high_hz);
  if (!std::isfinite(p.period_s) || p.period_s < 1.0 || p.period_s > 600.0)
    throw std::invalid_argument("multisine: the period must be 1 to 600 s, got " + num(p.period_s) + " s");
  const auto k_lo = static_cast<long>(std::ceil(p.f_low_hz * p.period_s - 1e-9));
  const auto k_hi = static_cast<long>(std::floor(p.f_high_hz * p.period_s + 1e-9));
  const long n = k_hi - k_lo + 1;
  if (n < 2)
    throw std::invalid_argument("multisine: the band " + num(p.f_low_hz) + " to " + num(p.f_high_hz) +
                                " Hz holds fewer than 2 harmonics of 1/" + num(p.period_s) +
                                " s: widen the band or lengthen the period");
  if (static_cast<std::size_t>(n) > kMaxMultisineHarmonics)
    throw std::invalid_argument("multisine: " + std::to_string(n) + " harmonics in the band, more than " +
                                std::to_string(kMaxMultisineHarmonics) + ": narrow the band or shorten the period");
  for (long k = k_lo; k <= k_hi; ++k) {
    const double f = static_cast<double>(k) / p.period_s;
    const auto idx = static_cast<double>(k - k_lo + 1);
    freq_hz_.push_back(f);
    omega_rad_s_.push_back(2.0 * kPi * f);
    phase_rad_.push_back(-kPi * idx * (idx - 1.0) / static_cast<double>(n));
  }
  // The unit-amplitude sum's extremes over one period, on a grid fine against the highest harmonic.
  const auto points = static_cast<std::size_t>(std::ceil(64.0 * freq_hz_.back() * p.period_s));
  double lo = 0.0, hi = 0.0;
  for (std::size_t i = 0; i < points; ++i) {
    const double t = p.period_s * static_cast<double>(i) / static_cast<double>(points);
    double y = 0.0;
    for (std::size_t k = 0; k < freq_hz_.size(); ++k) y += std::sin(omega_rad_s_[k] * t + phase_rad_[k]);
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  gain_rad_ = p.amplitude_rad / std::max(hi, -lo);
  min_rel_rad_ = gain_rad_ * lo;
  max_rel_rad_ = gain_rad_ * hi;
}

ReferenceSample MultisineReference::at(double t_s) const noexcept {
  const double t = t_s >= 0.0 ? std::fmod(t_s, p_.period_s) : 0.0;
  double y = 0.0, dy = 0.0, ddy = 0.0;
  for (std::size_t k = 0; k < omega_rad_s_.size(); ++k) {
    const double w = omega_rad_s_[k];
    const double s = std::sin(w * t + phase_rad_[k]), c = std::cos(w * t + phase_rad_[k]);
    y += s;
    dy += w * c;
    ddy -= w * w * s;
  }
  ReferenceSample r;
  r.angle_rad = p_.offset_rad + gain_rad_ * y;
  r.velocity_rad_s = gain_rad_ * dy;
  r.accel_rad_s2 = gain_rad_ * ddy;
  return r;
}

}  // namespace rrf
