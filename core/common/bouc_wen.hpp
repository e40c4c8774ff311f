#pragma once
// The Bouc-Wen hysteresis of the CCM friction (paper Eq. 5, in the standard form of Do et al.; the
// printed equation lost the eta factor of its second term), shared by the twin's plant and the
// controllers' friction observer so that both integrate the same law:
//   eta' = rho (w - sigma |w| |eta|^(n-1) eta + (sigma - 1) w |eta|^n)
// with w the proximal velocity (rad/s), rho in 1/rad. Real-time safe.
#include <cmath>

namespace rrf {

inline double boucWenRate(double w_rad_s, double eta, double rho_per_rad, double sigma, double n) noexcept {
  const double ae = std::abs(eta);
  // n = 1 is the common case and avoids pow().
  const double an1 = n == 1.0 ? 1.0 : std::pow(ae, n - 1.0);
  const double an = n == 1.0 ? ae : an1 * ae;
  return rho_per_rad * (w_rad_s - sigma * std::abs(w_rad_s) * an1 * eta + (sigma - 1.0) * w_rad_s * an);
}

}  // namespace rrf
