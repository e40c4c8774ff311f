#pragma once
// Synthetic recorded trials with known answers: a sine reference on the ankle (and optionally the MTP),
// the measured angle = reference + an error the test chooses, contact flags over a chosen part of each
// cycle. Every sample is in the running state.
#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

#include "engine/engine_types.hpp"

namespace rrf::test {

struct SyntheticTrialSpec {
  double rate_hz = 1000.0;
  double duration_s = 10.0;
  double amplitude_rad = 0.4;
  double frequency_hz = 1.25;
  double contact_from = 0.6;  // contact over this fraction of each cycle onwards (to its end); 1: never
  bool mtp = false;
  // error_rad(t, in_contact): measured - reference
  std::function<double(double, bool)> error = [](double, bool) { return 0.0; };
};

inline std::vector<EngineSample> syntheticTrial(const SyntheticTrialSpec& sp) {
  const auto n = static_cast<std::size_t>(std::llround(sp.duration_s * sp.rate_hz));
  std::vector<EngineSample> v(n);
  for (std::size_t i = 0; i < n; ++i) {
    EngineSample& s = v[i];
    s.cycle = 100 + i;  // a trial starts some cycles after the engine
    s.t_s = static_cast<double>(i) / sp.rate_hz;
    s.state = EngineState::Running;
    // The phase from the sample index (the period is a whole number of samples in these tests), so the
    // contact onsets fall exactly on samples.
    const auto period_samples = static_cast<std::size_t>(std::llround(sp.rate_hz / sp.frequency_hz));
    const double phase = static_cast<double>(i % period_samples) / static_cast<double>(period_samples);
    for (std::size_t j = 0; j < (sp.mtp ? 2u : 1u); ++j) {
      AxisSample& a = s.axes[j];
      a.enabled = 1;
      a.in_contact = static_cast<std::uint8_t>(phase >= sp.contact_from);
      a.ref_angle_rad =
          sp.amplitude_rad * std::sin(2.0 * std::numbers::pi * sp.frequency_hz * s.t_s) * (j == 0 ? 1.0 : 0.5);
      a.error_rad = sp.error(s.t_s, a.in_contact != 0);
      a.joint_angle_rad = a.ref_angle_rad + a.error_rad;
    }
  }
  return v;
}

}  // namespace rrf::test
