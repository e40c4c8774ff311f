#include "twin/twin_params_file.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

namespace rrf {
namespace {

using nlohmann::json;

// One table of (group, key, field) binds the file to the struct in both directions.
struct Field {
  const char* group;
  const char* key;
  std::function<double&(AxisTwinParams&)> ref;
};

const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      {"drive", "torque_lag_s", [](AxisTwinParams& p) -> double& { return p.drive.torque_lag_s; }},
      {"drive", "peak_torque_Nm", [](AxisTwinParams& p) -> double& { return p.drive.peak_torque_Nm; }},
      {"drive", "gear_ratio", [](AxisTwinParams& p) -> double& { return p.drive.gear_ratio; }},
      {"drive", "command_delay_s", [](AxisTwinParams& p) -> double& { return p.drive.command_delay_s; }},
      {"drive", "speed_limiter_gain_Nm_s_per_rad",
       [](AxisTwinParams& p) -> double& { return p.drive.speed_limiter_gain_Nm_s_per_rad; }},
      {"actuator", "inertia_kgm2", [](AxisTwinParams& p) -> double& { return p.actuator.inertia_kgm2; }},
      {"actuator", "viscous_Nm_s_per_rad",
       [](AxisTwinParams& p) -> double& { return p.actuator.viscous_Nm_s_per_rad; }},
      {"ccm", "proximal_radius_m", [](AxisTwinParams& p) -> double& { return p.ccm.proximal_radius_m; }},
      {"ccm", "distal_radius_m", [](AxisTwinParams& p) -> double& { return p.ccm.distal_radius_m; }},
      {"ccm", "cable_stiffness_N_per_m", [](AxisTwinParams& p) -> double& { return p.ccm.cable_stiffness_N_per_m; }},
      {"ccm", "cable_damping_N_s_per_m", [](AxisTwinParams& p) -> double& { return p.ccm.cable_damping_N_s_per_m; }},
      {"ccm", "pretension_N", [](AxisTwinParams& p) -> double& { return p.ccm.pretension_N; }},
      {"ccm", "kappa_phi_Nm_per_rad", [](AxisTwinParams& p) -> double& { return p.ccm.kappa_phi_Nm_per_rad; }},
      {"ccm", "kappa_eta_Nm", [](AxisTwinParams& p) -> double& { return p.ccm.kappa_eta_Nm; }},
      {"ccm", "nu_c_Nm_s_per_rad", [](AxisTwinParams& p) -> double& { return p.ccm.nu_c_Nm_s_per_rad; }},
      {"ccm", "offset_T0_Nm", [](AxisTwinParams& p) -> double& { return p.ccm.offset_T0_Nm; }},
      {"ccm", "bw_rho_per_rad", [](AxisTwinParams& p) -> double& { return p.ccm.bw_rho_per_rad; }},
      {"ccm", "bw_sigma", [](AxisTwinParams& p) -> double& { return p.ccm.bw_sigma; }},
      {"ccm", "bw_n", [](AxisTwinParams& p) -> double& { return p.ccm.bw_n; }},
      {"joint", "belt_ratio", [](AxisTwinParams& p) -> double& { return p.joint.belt_ratio; }},
      {"joint", "inertia_kgm2", [](AxisTwinParams& p) -> double& { return p.joint.inertia_kgm2; }},
      {"joint", "viscous_Nm_s_per_rad", [](AxisTwinParams& p) -> double& { return p.joint.viscous_Nm_s_per_rad; }},
      {"encoder", "joint_counts_per_rev", [](AxisTwinParams& p) -> double& { return p.encoder.joint_counts_per_rev; }},
      {"encoder", "proximal_counts_per_rev",
       [](AxisTwinParams& p) -> double& { return p.encoder.proximal_counts_per_rev; }},
      {"encoder", "joint_noise_rad", [](AxisTwinParams& p) -> double& { return p.encoder.joint_noise_rad; }},
      {"encoder", "vibration_tau_s", [](AxisTwinParams& p) -> double& { return p.encoder.vibration_tau_s; }},
      {"encoder", "proximal_noise_rad", [](AxisTwinParams& p) -> double& { return p.encoder.proximal_noise_rad; }},
      {"drift", "friction_scale_sd", [](AxisTwinParams& p) -> double& { return p.drift.friction_scale_sd; }},
      {"drift", "friction_tau_s", [](AxisTwinParams& p) -> double& { return p.drift.friction_tau_s; }},
      {"drift", "offset_sd_Nm", [](AxisTwinParams& p) -> double& { return p.drift.offset_sd_Nm; }},
      {"drift", "offset_tau_s", [](AxisTwinParams& p) -> double& { return p.drift.offset_tau_s; }},
      {"drift", "initial_scale_sd", [](AxisTwinParams& p) -> double& { return p.drift.initial_scale_sd; }},
      {"shoe", "stiffness_Nm_per_rad", [](AxisTwinParams& p) -> double& { return p.shoe.stiffness_Nm_per_rad; }},
      {"shoe", "cubic_stiffness_Nm_per_rad3",
       [](AxisTwinParams& p) -> double& { return p.shoe.cubic_stiffness_Nm_per_rad3; }},
      {"shoe", "damping_Nm_s_per_rad", [](AxisTwinParams& p) -> double& { return p.shoe.damping_Nm_s_per_rad; }},
      {"shoe", "softening_loss_fraction", [](AxisTwinParams& p) -> double& { return p.shoe.softening_loss_fraction; }},
      {"shoe", "softening_cycles", [](AxisTwinParams& p) -> double& { return p.shoe.softening_cycles; }},
      {"wear", "friction_rise_per_krad", [](AxisTwinParams& p) -> double& { return p.wear.friction_rise_per_krad; }},
      {"wear", "initial_travel_rad", [](AxisTwinParams& p) -> double& { return p.wear.initial_travel_rad; }},
  };
  return f;
}

// Integer-valued settings are kept out of the double table.
constexpr const char* kSubstepsKey = "substeps_per_cycle";
constexpr const char* kShoeCyclesKey = "initial_cycles";  // in "shoe": a count of touchdowns

json axisToJson(AxisTwinParams p) {
  json j = json::object();
  for (const auto& f : fields()) j[f.group][f.key] = f.ref(p);
  j["integration"][kSubstepsKey] = p.substeps_per_cycle;
  j["shoe"][kShoeCyclesKey] = p.shoe.initial_cycles;
  return j;
}

void axisFromJson(const json& j, AxisTwinParams& p, const std::string& where) {
  if (!j.is_object()) throw TwinParamsError(where + ": expected an object");
  for (auto g = j.begin(); g != j.end(); ++g) {
    const std::string gwhere = where + "." + g.key();
    if (!g->is_object()) throw TwinParamsError(gwhere + ": expected an object of parameters");
    for (auto k = g->begin(); k != g->end(); ++k) {
      const std::string kwhere = gwhere + "." + k.key();
      if (!k->is_number()) throw TwinParamsError(kwhere + ": expected a number");
      if (g.key() == "integration" && k.key() == kSubstepsKey) {
        if (!k->is_number_integer()) throw TwinParamsError(kwhere + ": expected a whole number");
        p.substeps_per_cycle = k->get<int>();
        continue;
      }
      if (g.key() == "shoe" && k.key() == kShoeCyclesKey) {
        if (!k->is_number_unsigned())  // JSON's non-negative whole numbers only
          throw TwinParamsError(kwhere + ": expected a whole number of touchdowns >= 0");
        p.shoe.initial_cycles = k->get<std::uint64_t>();
        continue;
      }
      bool found = false;
      for (const auto& f : fields())
        if (g.key() == f.group && k.key() == f.key) {
          const double v = k->get<double>();
          if (!std::isfinite(v)) throw TwinParamsError(kwhere + ": not a finite number");
          f.ref(p) = v;
          found = true;
        }
      if (!found) throw TwinParamsError(kwhere + ": unknown parameter (misspelt, or missing its unit suffix?)");
    }
  }
  if (auto why = validate(p)) throw TwinParamsError(where + ": " + *why);
}

}  // namespace

double* twinParamField(AxisTwinParams& p, std::string_view key) noexcept {
  for (const auto& f : fields()) {
    const std::string_view g = f.group;
    if (key.size() == g.size() + 1 + std::char_traits<char>::length(f.key) && key.starts_with(g) &&
        key[g.size()] == '.' && key.substr(g.size() + 1) == f.key)
      return &f.ref(p);
  }
  return nullptr;
}

std::vector<std::string> twinParamKeys() {
  std::vector<std::string> keys;
  for (const auto& f : fields()) keys.push_back(std::string(f.group) + "." + f.key);
  return keys;
}

std::optional<std::string> validate(const AxisTwinParams& p) {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!pos(p.drive.torque_lag_s)) return "drive.torque_lag_s must be > 0";
  if (!pos(p.drive.peak_torque_Nm)) return "drive.peak_torque_Nm must be > 0";
  if (!pos(p.drive.gear_ratio)) return "drive.gear_ratio must be > 0";
  if (!nonneg(p.drive.speed_limiter_gain_Nm_s_per_rad)) return "drive.speed_limiter_gain_Nm_s_per_rad must be >= 0";
  if (!(std::isfinite(p.drive.command_delay_s) && p.drive.command_delay_s >= 0.0 &&
        p.drive.command_delay_s <= DriveParams::kMaxDelayS))
    return "drive.command_delay_s must be within 0 to 0.02 s";
  if (!pos(p.actuator.inertia_kgm2) || !pos(p.joint.inertia_kgm2)) return "inertias must be > 0";
  if (!nonneg(p.actuator.viscous_Nm_s_per_rad) || !nonneg(p.joint.viscous_Nm_s_per_rad) ||
      !nonneg(p.ccm.nu_c_Nm_s_per_rad))
    return "viscous coefficients must be >= 0";
  if (!pos(p.ccm.proximal_radius_m) || !pos(p.ccm.distal_radius_m)) return "pulley radii must be > 0";
  if (!pos(p.ccm.cable_stiffness_N_per_m)) return "ccm.cable_stiffness_N_per_m must be > 0";
  if (!nonneg(p.ccm.cable_damping_N_s_per_m) || !nonneg(p.ccm.pretension_N))
    return "cable damping and pretension must be >= 0";
  if (!nonneg(p.ccm.kappa_eta_Nm) || !nonneg(p.ccm.bw_rho_per_rad)) return "Bouc-Wen kappa_eta and rho must be >= 0";
  if (!(std::isfinite(p.ccm.bw_sigma) && p.ccm.bw_sigma >= 0.5 && p.ccm.bw_sigma <= 1.0))
    return "ccm.bw_sigma must be within [0.5, 1] (beta + gamma = 1, beta >= gamma keeps the loop dissipative)";
  if (!(std::isfinite(p.ccm.bw_n) && p.ccm.bw_n >= 1.0)) return "ccm.bw_n must be >= 1";
  if (!pos(p.joint.belt_ratio)) return "joint.belt_ratio must be > 0";
  if (!pos(p.encoder.joint_counts_per_rev) || !pos(p.encoder.proximal_counts_per_rev))
    return "encoder counts per rev must be > 0";
  if (!nonneg(p.encoder.joint_noise_rad) || !nonneg(p.encoder.proximal_noise_rad) || !nonneg(p.encoder.vibration_tau_s))
    return "encoder noise and vibration time must be >= 0";
  if (!nonneg(p.drift.friction_scale_sd) || !nonneg(p.drift.offset_sd_Nm) || !nonneg(p.drift.initial_scale_sd) ||
      !pos(p.drift.friction_tau_s) || !pos(p.drift.offset_tau_s))
    return "drift SDs must be >= 0 and time constants > 0";
  // The shoe and the CCM wear are synthetic; the bounds keep them physical (a spring that never pulls
  // the wrong way, a loss that leaves some stiffness) and name the key that breaks them.
  if (!nonneg(p.shoe.stiffness_Nm_per_rad)) return "shoe.stiffness_Nm_per_rad must be >= 0";
  if (!nonneg(p.shoe.cubic_stiffness_Nm_per_rad3))
    return "shoe.cubic_stiffness_Nm_per_rad3 must be >= 0 (a stiffening sole)";
  if (!nonneg(p.shoe.damping_Nm_s_per_rad)) return "shoe.damping_Nm_s_per_rad must be >= 0";
  if (!(std::isfinite(p.shoe.softening_loss_fraction) && p.shoe.softening_loss_fraction >= 0.0 &&
        p.shoe.softening_loss_fraction < 1.0))
    return "shoe.softening_loss_fraction must be within [0, 1)";
  if (!pos(p.shoe.softening_cycles)) return "shoe.softening_cycles must be > 0";
  if (!nonneg(p.wear.friction_rise_per_krad)) return "wear.friction_rise_per_krad must be >= 0";
  if (!nonneg(p.wear.initial_travel_rad)) return "wear.initial_travel_rad must be >= 0";
  if (p.substeps_per_cycle < 1 || p.substeps_per_cycle > 100)
    return "integration.substeps_per_cycle must be within 1..100";
  return std::nullopt;
}

std::string twinParamsToJson(const RigTwinParams& p) {
  json j;
  j["format"] = "rrf-twin-params";
  j["version"] = 1;
  j["ankle"] = axisToJson(p.ankle);
  j["mtp"] = axisToJson(p.mtp);
  return j.dump(2) + "\n";
}

RigTwinParams parseTwinParams(std::string_view text, const std::string& source) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw TwinParamsError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != "rrf-twin-params")
    throw TwinParamsError(source + ": not a twin parameter file (\"format\": \"rrf-twin-params\" missing)");
  if (j.value("version", 0) != 1) throw TwinParamsError(source + ": unsupported version (this build reads version 1)");
  RigTwinParams p;
  for (auto it = j.begin(); it != j.end(); ++it) {
    // "provenance": where an identified twin came from (identify/trial_identification.hpp); kept by
    // the file for its reader, not a parameter.
    if (it.key() == "format" || it.key() == "version" || it.key() == "comment" || it.key() == "provenance") continue;
    if (it.key() == "ankle")
      axisFromJson(*it, p.ankle, source + ": ankle");
    else if (it.key() == "mtp")
      axisFromJson(*it, p.mtp, source + ": mtp");
    else
      throw TwinParamsError(source + ": unknown section '" + it.key() + "' (expected ankle, mtp)");
  }
  return p;
}

RigTwinParams loadTwinParamsFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TwinParamsError(path.string() + ": cannot open twin parameter file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseTwinParams(ss.str(), path.string());
}

}  // namespace rrf
