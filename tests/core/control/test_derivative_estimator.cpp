#include <gtest/gtest.h>

#include <cmath>

#include "control/derivative_estimator.hpp"

namespace rrf {
namespace {

TEST(DerivativeEstimator, TracksARampsVelocityWithoutSteadyStateError) {
  DerivativeEstimator d(100.0);
  for (int i = 0; i <= 1000; ++i) d.update(0.5 * i * 1e-3, 1e-3);  // 0.5 rad/s for 1 s
  EXPECT_NEAR(d.velocity(), 0.5, 1e-9);
  EXPECT_NEAR(d.acceleration(), 0.0, 1e-6);
  // The filtered angle lags the ramp by 2 / w (critically damped second order): 3.2 ms at 100 Hz.
  EXPECT_NEAR(0.5 - d.angle(), 0.5 * 2.0 / (2 * M_PI * 100.0), 1e-4);
}

TEST(DerivativeEstimator, RecoversTheAccelerationOfAParabola) {
  DerivativeEstimator d(50.0);
  for (int i = 0; i <= 2000; ++i) {
    const double t = i * 1e-3;
    d.update(1.5 * t * t, 1e-3);  // accel 3 rad/s^2
  }
  EXPECT_NEAR(d.acceleration(), 3.0, 1e-3);
  EXPECT_NEAR(d.velocity(), 3.0 * 2.0 - 3.0 * 2.0 / (2 * M_PI * 50.0), 1e-2);  // lags by 2/w
}

TEST(DerivativeEstimator, StaysStableAtAnyCutoff) {
  // A-stable discretisation: no blow-up even with the cutoff at Nyquist (explicit Euler diverges at 132 Hz).
  DerivativeEstimator d(500.0);
  for (int i = 0; i < 10000; ++i) d.update((i % 2) ? 1e-3 : -1e-3, 1e-3);  // worst case: alternating counts
  EXPECT_TRUE(std::isfinite(d.velocity()));
  EXPECT_LT(std::abs(d.angle()), 1e-3);
}

TEST(DerivativeEstimator, StartsAtRestOnTheFirstSample) {
  DerivativeEstimator d(100.0);
  d.update(0.7, 1e-3);
  EXPECT_DOUBLE_EQ(d.angle(), 0.7);
  EXPECT_DOUBLE_EQ(d.velocity(), 0.0);
}

}  // namespace
}  // namespace rrf
