#include "control/derivative_estimator.hpp"

#include <cmath>
#include <numbers>

namespace rrf {

DerivativeEstimator::DerivativeEstimator(double cutoff_hz) noexcept : cutoff_hz_(cutoff_hz), w_(0.0) {
  setCutoffHz(cutoff_hz);
}

void DerivativeEstimator::setCutoffHz(double cutoff_hz) noexcept {
  cutoff_hz_ = cutoff_hz;
  w_ = 2.0 * std::numbers::pi * cutoff_hz;
  h_ = 0.0;  // forces Phi to be recomputed
}

void DerivativeEstimator::reset(double y) noexcept {
  p_ = y;
  v_ = 0.0;
  a_ = 0.0;
  started_ = true;
}

void DerivativeEstimator::update(double y, double dt_s) noexcept {
  if (!started_) {
    reset(y);
    return;
  }
  if (dt_s != h_) {
    h_ = dt_s;
    const double x = w_ * dt_s;
    const double e = std::exp(-x);
    phi11_ = e * (1.0 + x);
    phi12_ = e * dt_s;
    phi21_ = -e * w_ * w_ * dt_s;
    phi22_ = e * (1.0 - x);
  }
  const double p = phi11_ * p_ + phi12_ * v_ + (1.0 - phi11_) * y;
  const double v = phi21_ * (p_ - y) + phi22_ * v_;
  p_ = p;
  v_ = v;
  a_ = w_ * w_ * (y - p_) - 2.0 * w_ * v_;
}

}  // namespace rrf
