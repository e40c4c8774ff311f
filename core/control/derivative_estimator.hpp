#pragma once
// Velocity and acceleration of an encoder angle, for the controllers.
//
// Encoders give quantised angles (0.012 deg per count on the ankle); differencing them twice gives
// spikes the size of one count / dt^2. This estimator is a critically damped second-order
// state-variable filter (SVF) tracking the measured angle y:
//     p' = v,   v' = a,   a = w^2 (y - p) - 2 w v,        w = 2 pi f_c
// discretised exactly for a sample-and-hold input (zero-order hold): with x = wh,
//   Phi = e^{-x} [[1 + x, h], [-w^2 h, 1 - x]],  p+ = Phi11 p + Phi12 v + (1 - Phi11) y,
//   v+ = Phi21 (p - y) + Phi22 v,
// which is stable for every cutoff and step (explicit Euler is not: it diverges above w h = 0.83) and
// needs no allocation; Phi is recomputed only when dt changes. Its outputs are the filtered angle p,
// velocity v and acceleration a = w^2 (y - p) - 2 w v at the new state. Transfer from y to v is s w^2 / (s + w)^2: the
// phase lag at frequency f is about 2 f / f_c rad, i.e. 1.3 deg at the paper's 1.157 Hz for f_c = 100 Hz.
namespace rrf {

class DerivativeEstimator {
 public:
  explicit DerivativeEstimator(double cutoff_hz = 100.0) noexcept;

  void setCutoffHz(double cutoff_hz) noexcept;
  double cutoffHz() const noexcept { return cutoff_hz_; }
  // Starts at rest on angle y (no transient from 0 when the joint starts elsewhere).
  void reset(double y) noexcept;
  // Real-time safe. dt_s > 0.
  void update(double y, double dt_s) noexcept;

  double angle() const noexcept { return p_; }
  double velocity() const noexcept { return v_; }
  double acceleration() const noexcept { return a_; }

 private:
  double cutoff_hz_;
  double w_;
  double p_ = 0.0;
  double v_ = 0.0;
  double a_ = 0.0;
  bool started_ = false;
  double h_ = 0.0;  // step Phi was computed for
  double phi11_ = 1.0, phi12_ = 0.0, phi21_ = 0.0, phi22_ = 1.0;
};

}  // namespace rrf
