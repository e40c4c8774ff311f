#pragma once
// phi_r(t) = A sin(2 pi f t) + offset: the paper's test reference (A = 25 deg, f = 1.157 Hz).
#include "reference/reference.hpp"

namespace rrf {

struct SineParams {
  double amplitude_rad;
  double frequency_hz;
  double offset_rad = 0.0;
};

// The paper's reference, Section 3: 25 deg sin(1.157 * 2 pi t).
SineParams paperSine() noexcept;

class SineReference final : public Reference {
 public:
  explicit SineReference(const SineParams& p);  // throws std::invalid_argument on a bad parameter

  ReferenceSample at(double t_s) const noexcept override;
  double minAngleRad() const noexcept override;
  double maxAngleRad() const noexcept override;
  const SineParams& params() const noexcept { return p_; }

 private:
  SineParams p_;
  double omega_rad_s_;
};

}  // namespace rrf
