#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "twin/axis_twin.hpp"
#include "twin/drift.hpp"

namespace rrf {
namespace {

TEST(TwinDrift, OrnsteinUhlenbeckHasItsStationarySpreadAndCorrelationTime) {
  TwinRng rng(11);
  const double sd = 0.05, tau = 2.0, dt = 0.01;
  double x = 0.0;
  std::vector<double> v;
  for (int i = 0; i < 400000; ++i) {  // 4000 s = 2000 time constants
    x = ouStep(x, sd, tau, 0.0, dt, rng);
    v.push_back(x);
  }
  double m = 0, ss = 0;
  for (double e : v) m += e;
  m /= static_cast<double>(v.size());
  for (double e : v) ss += (e - m) * (e - m);
  const double var = ss / static_cast<double>(v.size());
  // 2000 correlation times: the SD estimate is good to a few %.
  EXPECT_NEAR(std::sqrt(var), sd, 0.1 * sd);
  // Autocorrelation at one time constant is e^-1.
  const auto lag = static_cast<std::size_t>(tau / dt);
  double c = 0;
  for (std::size_t i = 0; i + lag < v.size(); ++i) c += (v[i] - m) * (v[i + lag] - m);
  c /= static_cast<double>(v.size() - lag) * var;
  EXPECT_NEAR(c, std::exp(-1.0), 0.05);
}

TEST(TwinDrift, FrictionConfigurationChangesDuringATrialAndDiffersBetweenTrials) {
  AxisTwin a(defaultAnkleTwin(), 1), b(defaultAnkleTwin(), 2);
  const double a0 = a.frictionScale();
  EXPECT_NE(a0, b.frictionScale());  // each trial starts from its own configuration
  for (int i = 0; i < 5000; ++i) a.advance(AxisCommand{0.0, 0.0, 0.0}, 1e-3);
  EXPECT_NE(a.frictionScale(), a0);
  EXPECT_NEAR(a.frictionScale(), 1.0, 0.3);  // 5 % SD: within 6 SD
}

TEST(TwinEncoders, VibrationSpreadsTheReadingAsConfigured) {
  AxisTwinParams p = defaultAnkleTwin();
  AxisTwin twin(p, 5);
  std::vector<double> r;
  for (int i = 0; i < 20000; ++i) r.push_back(twin.read().joint_angle_rad);  // the axis stands still at 0
  double m = 0, ss = 0;
  for (double e : r) m += e;
  m /= static_cast<double>(r.size());
  for (double e : r) ss += (e - m) * (e - m);
  const double q = 2.0 * 3.141592653589793 / 30000.0;
  const double expected = std::sqrt(p.encoder.joint_noise_rad * p.encoder.joint_noise_rad + q * q / 12.0);
  EXPECT_NEAR(std::sqrt(ss / static_cast<double>(r.size())), expected, 0.05 * expected);
}

TEST(TwinEncoders, MtpEncoderHas5000PulsesQuadrature) {
  AxisTwinParams p = defaultMtpTwin();
  p.encoder.joint_noise_rad = 0.0;
  AxisTwin twin(p, 1);
  for (int i = 0; i < 300; ++i) twin.advance(AxisCommand{0.2, 300.0, 0.0}, 1e-3);
  const double counts = twin.read().joint_angle_rad / (2.0 * 3.141592653589793 / 20000.0);
  EXPECT_NEAR(counts, std::round(counts), 1e-6);
  EXPECT_GT(std::abs(counts), 5.0);  // it moved, so the count is not trivially 0
}

}  // namespace
}  // namespace rrf
