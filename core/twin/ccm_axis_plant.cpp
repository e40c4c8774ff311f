#include "twin/ccm_axis_plant.hpp"

#include "common/bouc_wen.hpp"

#include <algorithm>
#include <cmath>

namespace rrf {
namespace {

enum : std::size_t { kPhiP, kWP, kPhi, kW, kEta, kTau };

}  // namespace

double CcmAxisPlant::cableStretchM(const PlantState& x) const noexcept {
  return p_.ccm.proximal_radius_m * x.proximal_angle_rad -
         p_.ccm.distal_radius_m * p_.joint.belt_ratio * x.joint_angle_rad;
}

std::array<double, 2> CcmAxisPlant::cableTensionsN(const PlantState& x) const noexcept {
  const auto& c = p_.ccm;
  const double d = cableStretchM(x);
  const double dd = c.proximal_radius_m * x.proximal_velocity_rad_s -
                    c.distal_radius_m * p_.joint.belt_ratio * x.joint_velocity_rad_s;
  const double f = c.cable_stiffness_N_per_m * d + c.cable_damping_N_s_per_m * dd;
  return {std::max(0.0, c.pretension_N + f), std::max(0.0, c.pretension_N - f)};
}

double CcmAxisPlant::frictionTorqueNm(const PlantState& x, const PlantInput& u) const noexcept {
  const auto& c = p_.ccm;
  return u.friction_scale * (c.kappa_phi_Nm_per_rad * x.proximal_angle_rad + c.kappa_eta_Nm * x.bw_eta +
                             c.nu_c_Nm_s_per_rad * x.proximal_velocity_rad_s) +
         u.offset_T0_Nm;
}

double CcmAxisPlant::torqueTargetNm(const PlantState& x, const PlantInput& u) const noexcept {
  bool cut = false;
  return torqueTargetNm(x, u, cut);
}

bool CcmAxisPlant::speedLimiterCuts(const PlantState& x, const PlantInput& u) const noexcept {
  bool cut = false;
  torqueTargetNm(x, u, cut);
  return cut;
}

double CcmAxisPlant::torqueTargetNm(const PlantState& x, const PlantInput& u, bool& limiter_cut) const noexcept {
  const auto& d = p_.drive;
  double tau = u.torque_cmd_Nm;
  // Speed limit in torque mode: a proportional speed regulator with the limit as its set-point caps the
  // torque from above (and below, for negative speed). It only bites near the limit, and the speed
  // settles just under it, where the torque left over balances the friction.
  const double limit_rad_s = std::max(0.0, u.speed_limit_motor_rad_s) / d.gear_ratio;
  const double w = x.proximal_velocity_rad_s;
  tau = std::min(tau, d.speed_limiter_gain_Nm_s_per_rad * (limit_rad_s - w));
  tau = std::max(tau, d.speed_limiter_gain_Nm_s_per_rad * (-limit_rad_s - w));
  const double target = std::clamp(tau, -d.peak_torque_Nm, d.peak_torque_Nm);
  // A cut the peak clamp would have made anyway is the torque limit's, not the speed limiter's.
  limiter_cut = limiter_cut || target != std::clamp(u.torque_cmd_Nm, -d.peak_torque_Nm, d.peak_torque_Nm);
  return target;
}

CcmAxisPlant::Vec CcmAxisPlant::derivative(const Vec& s, const PlantInput& u, bool& limiter_cut) const noexcept {
  const PlantState x{s[kPhiP], s[kWP], s[kPhi], s[kW], s[kEta], s[kTau]};
  const auto& c = p_.ccm;
  const auto t = cableTensionsN(x);
  const double dT = t[0] - t[1];
  const double friction = frictionTorqueNm(x, u);

  const double wp = x.proximal_velocity_rad_s;
  const double deta = boucWenRate(wp, x.bw_eta, c.bw_rho_per_rad, c.bw_sigma, c.bw_n);  // Eq. 5

  Vec d{};
  d[kPhiP] = wp;
  d[kWP] = (x.actuator_torque_Nm - p_.actuator.viscous_Nm_s_per_rad * wp - friction - c.proximal_radius_m * dT) /
           p_.actuator.inertia_kgm2;
  d[kPhi] = x.joint_velocity_rad_s;
  d[kW] = (p_.joint.belt_ratio * c.distal_radius_m * dT - p_.joint.viscous_Nm_s_per_rad * x.joint_velocity_rad_s -
           u.load_torque_Nm) /
          p_.joint.inertia_kgm2;
  d[kEta] = deta;
  d[kTau] = (torqueTargetNm(x, u, limiter_cut) - x.actuator_torque_Nm) / p_.drive.torque_lag_s;
  return d;
}

bool CcmAxisPlant::step(PlantState& x, const PlantInput& u, double h) const noexcept {
  const Vec s0{x.proximal_angle_rad, x.proximal_velocity_rad_s, x.joint_angle_rad, x.joint_velocity_rad_s, x.bw_eta,
               x.actuator_torque_Nm};
  auto axpy = [](const Vec& a, const Vec& b, double k) {
    Vec r{};
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = a[i] + k * b[i];
    return r;
  };
  bool cut = false;
  const Vec k1 = derivative(s0, u, cut);
  const Vec k2 = derivative(axpy(s0, k1, 0.5 * h), u, cut);
  const Vec k3 = derivative(axpy(s0, k2, 0.5 * h), u, cut);
  const Vec k4 = derivative(axpy(s0, k3, h), u, cut);
  Vec s1{};
  for (std::size_t i = 0; i < s1.size(); ++i) s1[i] = s0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  x = PlantState{s1[kPhiP], s1[kWP], s1[kPhi], s1[kW], s1[kEta], s1[kTau]};
  return cut;
}

double CcmAxisPlant::mechanicalEnergyJ(const PlantState& x) const noexcept {
  const auto t = cableTensionsN(x);
  const double k = p_.ccm.cable_stiffness_N_per_m;
  return 0.5 * p_.actuator.inertia_kgm2 * x.proximal_velocity_rad_s * x.proximal_velocity_rad_s +
         0.5 * p_.joint.inertia_kgm2 * x.joint_velocity_rad_s * x.joint_velocity_rad_s +
         (t[0] * t[0] + t[1] * t[1]) / (2.0 * k);
}

}  // namespace rrf
