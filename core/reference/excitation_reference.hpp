#pragma once
// Excitation references for identifying the rig (the paper identifies nothing; these are ours): a
// swept sine (chirp) and a multisine, each with a chosen band, amplitude and length, repeating for as
// long as the trial runs. Both keep the joint inside offset +- amplitude and have analytic first and
// second derivatives, as every Reference must (the adaptive law uses the reference acceleration).
//
// Chirp: phi_r(t) = offset + A w(t) sin(2 pi (f0 t + (f1 - f0) t^2 / (2 T))) for t in [0, T), then
//   again from t - T. w(t) is a quintic smoothstep fade (10 x^3 - 15 x^4 + 6 x^5) over fade_s at both
//   ends of each sweep, so angle, velocity and acceleration are zero at every sweep boundary and the
//   repetition is C2; the instantaneous frequency runs linearly from f0 to f1.
// Multisine: phi_r(t) = offset + g sum_k sin(2 pi k t / T + theta_k) over every harmonic k / T of the
//   period T inside [f_low, f_high], with Schroeder's phases theta_k = -pi k'(k' - 1) / N (k' = 1..N),
//   which keep the crest factor low for a flat spectrum (Schroeder 1970, IEEE Trans. Inf. Theory 16).
//   g is set so the largest |sum| over one period, found on a grid of 64 points per period of the
//   highest harmonic, is A: the true peak can exceed A by at most 1 - cos(pi / 64), 0.12 %. Periodic
//   in T, so a record of whole periods has no leakage; it starts with a nonzero velocity, which the
//   engine's ramp-in blends in.
#include <cstddef>
#include <vector>

#include "reference/reference.hpp"

namespace rrf {

struct ChirpParams {
  double amplitude_rad = 0.0;
  double f_start_hz = 0.2;
  double f_end_hz = 5.0;
  double sweep_s = 20.0;  // one sweep f_start -> f_end; then it repeats
  double offset_rad = 0.0;
  double fade_s = 0.5;  // fade-in and fade-out of each sweep
};

struct MultisineParams {
  double amplitude_rad = 0.0;
  double f_low_hz = 0.2;
  double f_high_hz = 5.0;
  double period_s = 10.0;  // the harmonics are k / period_s
  double offset_rad = 0.0;
};

// The highest frequency an excitation may ask of the rig: beyond it the CCMs' compliance and the
// drives' torque lag leave nothing of the motion to identify from (the paper's gait is below 5 Hz).
inline constexpr double kMaxExcitationHz = 20.0;
inline constexpr std::size_t kMaxMultisineHarmonics = 400;

class ChirpReference final : public Reference {
 public:
  explicit ChirpReference(const ChirpParams& p);  // throws std::invalid_argument naming the bad parameter
  ReferenceSample at(double t_s) const noexcept override;
  double minAngleRad() const noexcept override { return p_.offset_rad - p_.amplitude_rad; }
  double maxAngleRad() const noexcept override { return p_.offset_rad + p_.amplitude_rad; }
  const ChirpParams& params() const noexcept { return p_; }

 private:
  ChirpParams p_;
};

class MultisineReference final : public Reference {
 public:
  explicit MultisineReference(const MultisineParams& p);  // throws std::invalid_argument
  ReferenceSample at(double t_s) const noexcept override;
  double minAngleRad() const noexcept override { return p_.offset_rad + min_rel_rad_; }
  double maxAngleRad() const noexcept override { return p_.offset_rad + max_rel_rad_; }
  const MultisineParams& params() const noexcept { return p_; }
  // The harmonics it sums, in Hz, and the common amplitude of each (rad).
  const std::vector<double>& frequenciesHz() const noexcept { return freq_hz_; }
  double componentAmplitudeRad() const noexcept { return gain_rad_; }

 private:
  MultisineParams p_;
  std::vector<double> freq_hz_;
  std::vector<double> omega_rad_s_;
  std::vector<double> phase_rad_;
  double gain_rad_ = 0.0;
  double min_rel_rad_ = 0.0, max_rel_rad_ = 0.0;
};

}  // namespace rrf
