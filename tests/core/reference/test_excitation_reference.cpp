// The identification excitations: the analytic derivatives agree with central differences, the angle
// stays inside offset +- amplitude, the chirp repeats C2 at every sweep boundary and sweeps the band
// it was given, the multisine is periodic with its energy inside its band and a low crest factor, and
// each bad parameter is refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <string>

#include "common/units.hpp"
#include "reference/excitation_reference.hpp"

namespace rrf {
namespace {

constexpr double kPi = std::numbers::pi;

// Central differences of angle and velocity against the analytic velocity and acceleration, relative
// to the peak of each (h = 1e-5 s: truncation ~ h^2 f^2, round-off ~ 1e-16 / h, both << 1e-5).
template <class R>
void expectDerivativesMatch(const R& r, double t_end_s, double peak_v, double peak_a) {
  const double h = 1e-5;
  for (double t = 0.01; t < t_end_s; t += 0.0137) {
    const ReferenceSample a = r.at(t - h), b = r.at(t), c = r.at(t + h);
    EXPECT_NEAR((c.angle_rad - a.angle_rad) / (2 * h), b.velocity_rad_s, 1e-5 * peak_v) << "t = " << t;
    EXPECT_NEAR((c.velocity_rad_s - a.velocity_rad_s) / (2 * h), b.accel_rad_s2, 1e-5 * peak_a) << "t = " << t;
  }
}

TEST(ChirpReference, DerivativesAreTheAngles) {
  const ChirpReference r({degToRad(15.0), 0.2, 5.0, 20.0, degToRad(-5.0), 0.5});
  const double A = degToRad(15.0), w = 2 * kPi * 5.0;
  expectDerivativesMatch(r, 40.0, A * w * 1.5, A * w * w * 2.0);
}

TEST(ChirpReference, StaysInItsRangeAndRepeatsSmoothlyAtEverySweep) {
  const ChirpParams p{degToRad(20.0), 0.5, 4.0, 10.0, degToRad(3.0), 0.5};
  const ChirpReference r(p);
  double lo = 1e9, hi = -1e9;
  for (double t = 0.0; t < 30.0; t += 1e-3) {
    const double y = r.at(t).angle_rad;
    lo = std::min(lo, y);
    hi = std::max(hi, y);
  }
  EXPECT_GE(lo, r.minAngleRad() - 1e-12);
  EXPECT_LE(hi, r.maxAngleRad() + 1e-12);
  EXPECT_GT(hi - p.offset_rad, 0.99 * p.amplitude_rad);  // it does use the amplitude it was given
  for (double boundary : {0.0, 10.0, 20.0}) {
    for (double t : {boundary, boundary + 1e-9, boundary - 1e-9}) {
      if (t < 0.0) continue;
      const ReferenceSample s = r.at(t);
      EXPECT_NEAR(s.angle_rad, p.offset_rad, 1e-9) << t;
      EXPECT_NEAR(s.velocity_rad_s, 0.0, 1e-6) << t;
      EXPECT_NEAR(s.accel_rad_s2, 0.0, 1e-3) << t;
    }
  }
}

TEST(ChirpReference, SweepsFromTheStartToTheEndFrequency) {
  // Zero crossings of the (offset-free) chirp: their local spacing is half the instantaneous period.
  const ChirpReference r({degToRad(10.0), 1.0, 3.0, 20.0, 0.0, 0.5});
  auto localHz = [&](double t0) {
    int crossings = 0;
    double prev = r.at(t0).angle_rad;
    for (double t = t0 + 1e-4; t < t0 + 1.0; t += 1e-4) {
      const double y = r.at(t).angle_rad;
      if ((y > 0.0) != (prev > 0.0)) ++crossings;
      prev = y;
    }
    return crossings / 2.0;
  };
  EXPECT_NEAR(localHz(1.0), 1.0 + 2.0 * 1.5 / 20.0, 0.5);    // ~1.15 Hz over [1, 2] s
  EXPECT_NEAR(localHz(18.0), 1.0 + 2.0 * 18.5 / 20.0, 0.5);  // ~2.85 Hz over [18, 19] s
}

TEST(MultisineReference, DerivativesAreTheAnglesAndItIsPeriodic) {
  const MultisineReference r({degToRad(10.0), 0.2, 4.0, 10.0, 0.0});
  const double A = degToRad(10.0), w = 2 * kPi * 4.0;
  expectDerivativesMatch(r, 20.0, A * w * 4.0, A * w * w * 4.0);
  for (double t : {0.3, 2.7, 6.1}) {
    EXPECT_NEAR(r.at(t).angle_rad, r.at(t + 10.0).angle_rad, 1e-12);
    EXPECT_NEAR(r.at(t).velocity_rad_s, r.at(t + 20.0).velocity_rad_s, 1e-9);
  }
}

TEST(MultisineReference, HasItsEnergyInItsBandAPeakAtTheAmplitudeAndALowCrestFactor) {
  const MultisineParams p{degToRad(12.0), 0.5, 3.0, 8.0, degToRad(2.0)};
  const MultisineReference r(p);
  // The harmonics of 1/8 s from 0.5 to 3 Hz: k = 4..24.
  ASSERT_EQ(r.frequenciesHz().size(), 21u);
  EXPECT_NEAR(r.frequenciesHz().front(), 0.5, 1e-12);
  EXPECT_NEAR(r.frequenciesHz().back(), 3.0, 1e-12);
  // DFT of one period at 1 kHz: every bin outside the band is empty.
  const int n = 8000;
  double in_band = 0.0, outside = 0.0, peak = 0.0, sq = 0.0;
  for (int k = 1; k < 200; ++k) {
    std::complex<double> acc{0.0, 0.0};
    for (int i = 0; i < n; ++i) {
      const double y = r.at(i * 1e-3).angle_rad - p.offset_rad;
      acc += y * std::polar(1.0, -2.0 * kPi * k * i / n);
    }
    const double e = std::norm(acc);
    (k >= 4 && k <= 24 ? in_band : outside) += e;
  }
  for (int i = 0; i < n; ++i) {
    const double y = r.at(i * 1e-3).angle_rad - p.offset_rad;
    peak = std::max(peak, std::abs(y));
    sq += y * y;
  }
  EXPECT_LT(outside, 1e-18 * in_band);
  // The peak is the amplitude (found on a grid of 64 points per period of 3 Hz; 1 kHz samples finer).
  EXPECT_LE(peak, p.amplitude_rad * (1.0 + 1.3e-3));
  EXPECT_GE(peak, p.amplitude_rad * (1.0 - 1.3e-3));
  EXPECT_GE(r.minAngleRad(), p.offset_rad - p.amplitude_rad * (1.0 + 1e-12));
  EXPECT_LE(r.maxAngleRad(), p.offset_rad + p.amplitude_rad * (1.0 + 1e-12));
  // Schroeder's phases: crest factor (peak / rms) well below the sqrt(2 N) of equal phases (6.5 here).
  const double crest = peak / std::sqrt(sq / n);
  std::printf("multisine 0.5-3 Hz, 21 harmonics: crest factor %.3f\n", crest);
  EXPECT_LT(crest, 2.0);
}

TEST(ExcitationReference, BadParametersAreRefusedByName) {
  auto refused = [](auto make, const std::string& word) {
    try {
      make();
      ADD_FAILURE() << "accepted: expected a refusal naming '" << word << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  };
  refused([] { ChirpReference({0.0, 0.2, 5.0, 20.0, 0.0, 0.5}); }, "amplitude");
  refused([] { ChirpReference({0.2, 5.0, 0.2, 20.0, 0.0, 0.5}); }, "band");
  refused([] { ChirpReference({0.2, 0.2, 50.0, 20.0, 0.0, 0.5}); }, "band");
  refused([] { ChirpReference({0.2, 0.2, 5.0, 0.5, 0.0, 0.2}); }, "sweep");
  refused([] { ChirpReference({0.2, 0.2, 5.0, 2.0, 0.0, 1.5}); }, "fade");
  refused([] { MultisineReference({0.2, 1.0, 1.05, 5.0, 0.0}); }, "fewer than 2 harmonics");
  refused([] { MultisineReference({0.2, 0.1, 19.0, 600.0, 0.0}); }, "harmonics in the band");
  refused([] { MultisineReference({0.2, 0.2, 5.0, 0.5, 0.0}); }, "period");
}

}  // namespace
}  // namespace rrf
