#include "control/ccm_friction_observer.hpp"

#include "common/bouc_wen.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace rrf {
namespace {

// "friction model: ccm.kappa_eta_Nm = 30 is outside [0, 10] N m"
std::optional<std::string> outside(const char* what, const char* key, double v, double lo, double hi,
                                   const char* unit) {
  if (std::isfinite(v) && v >= lo && v <= hi) return std::nullopt;
  std::ostringstream s;
  s << what << ": " << key << " = " << v << " is outside [" << lo << ", " << hi << "]" << (*unit ? " " : "") << unit;
  return s.str();
}

}  // namespace

std::optional<std::string> validate(const FrictionModel& m) {
  // Plausibility bounds of a feed-forward into the drive command (a wrong file must not command a
  // large torque): generous around the twin's values (kappa_eta 0.5-0.6 N m, rho 50 1/rad), and the
  // Bouc-Wen shape as the twin's file accepts it (twin_params_file.cpp).
  const char* w = "friction model";
  if (auto e = outside(w, "ccm.kappa_phi_Nm_per_rad", m.kappa_phi_Nm_per_rad, -5.0, 5.0, "N m/rad")) return e;
  if (auto e = outside(w, "ccm.kappa_eta_Nm", m.kappa_eta_Nm, 0.0, 10.0, "N m")) return e;
  if (auto e = outside(w, "ccm.nu_c_Nm_s_per_rad", m.nu_c_Nm_s_per_rad, 0.0, 1.0, "N m s/rad")) return e;
  if (auto e = outside(w, "ccm.offset_T0_Nm", m.offset_T0_Nm, -5.0, 5.0, "N m")) return e;
  if (auto e = outside(w, "ccm.bw_rho_per_rad", m.bw_rho_per_rad, 0.0, 1000.0, "1/rad")) return e;
  if (auto e = outside(w, "ccm.bw_sigma", m.bw_sigma, 0.5, 1.0, "")) return e;
  if (auto e = outside(w, "ccm.bw_n", m.bw_n, 1.0, 10.0, "")) return e;
  return std::nullopt;
}

std::optional<std::string> validate(const FrictionCompensation& c, double control_rate_hz) {
  const char* w = "friction compensation";
  if (auto e = outside(w, "gain", c.gain, 0.0, 1.0, "")) return e;
  if (auto e = outside(w, "blend_s", c.blend_s, 0.0, 5.0, "s")) return e;
  if (auto e = DerivativeEstimator::checkCutoff(c.proximal_cutoff_hz, control_rate_hz))
    return std::string(w) + ": proximal velocity cutoff " + *e;
  return validate(c.model);
}

FrictionCompensation withFiltersForRate(FrictionCompensation c, double control_rate_hz) noexcept {
  c.proximal_cutoff_hz = DerivativeEstimator::cutoffForRate(c.proximal_cutoff_hz, control_rate_hz);
  return c;
}

CcmFrictionObserver::CcmFrictionObserver(const FrictionModel& m, double proximal_cutoff_hz) noexcept
    : m_(m), velocity_(proximal_cutoff_hz) {}

void CcmFrictionObserver::reset() noexcept {
  started_ = false;
  eta_ = 0.0;
  torque_Nm_ = 0.0;
  last_substeps_ = 0;
}

double CcmFrictionObserver::etaRate(double eta, double w) const noexcept {
  return boucWenRate(w, eta, m_.bw_rho_per_rad, m_.bw_sigma, m_.bw_n);  // the twin's law (common/bouc_wen.hpp)
}

double CcmFrictionObserver::update(double proximal_angle_rad, double dt_s) noexcept {
  if (!started_) {
    velocity_.reset(proximal_angle_rad);
    started_ = true;
  } else {
    const double w0 = velocity_.velocity();
    velocity_.update(proximal_angle_rad, dt_s);
    const double w1 = velocity_.velocity();
    // Sub-steps: eta^ moves at most kMaxEtaStep per sub-step, at most kMaxSubsteps of them.
    const double reach = m_.bw_rho_per_rad * std::max(std::abs(w0), std::abs(w1)) * dt_s;
    int n = 1;
    if (std::isfinite(reach) && reach > kMaxEtaStep)
      n = static_cast<int>(std::min<double>(kMaxSubsteps, std::ceil(reach / kMaxEtaStep)));
    last_substeps_ = n;
    const double h = dt_s / n;
    const double dw = (w1 - w0) / n;  // w linear over the period, as the filter's trapezoidal rule has it
    double eta = eta_;
    for (int k = 0; k < n; ++k) {
      const double wa = w0 + dw * k, wm = wa + 0.5 * dw, wb = wa + dw;
      const double k1 = etaRate(eta, wa);
      const double k2 = etaRate(eta + 0.5 * h * k1, wm);
      const double k3 = etaRate(eta + 0.5 * h * k2, wm);
      const double k4 = etaRate(eta + h * k3, wb);
      eta = std::clamp(eta + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), -1.0, 1.0);
    }
    // A non-finite input (a broken reading) must not poison the state: keep the last finite eta^.
    if (std::isfinite(eta)) eta_ = eta;
  }
  const double w = velocity_.velocity();
  const double t = m_.kappa_phi_Nm_per_rad * proximal_angle_rad + m_.kappa_eta_Nm * eta_ + m_.nu_c_Nm_s_per_rad * w +
                   m_.offset_T0_Nm;
  torque_Nm_ = std::isfinite(t) ? t : 0.0;
  return torque_Nm_;
}

}  // namespace rrf
