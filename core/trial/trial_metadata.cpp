#include "trial/trial_metadata.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "common/units.hpp"
#include "common/version.hpp"
#include "reference/gait_profile.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf {

namespace {

using nlohmann::json;

// The floor with the inputs it was derived from (speed_limit_law.hpp): floor = min(max(floor_margin x
// reference_peak_velocity_rad_s x motor_turns_per_joint_turn, the standstill floor), max_motor_rad_s).
json speedJson(const SpeedLimitGains& g) {
  return {{"kv_per_s", g.kv_per_s},
          {"kvi_per_s2", g.kvi_per_s2},
          {"min_motor_rad_s", g.min_motor_rad_s},
          {"max_motor_rad_s", g.max_motor_rad_s},
          {"integral_limit_rad_s", g.integral_limit_rad_s},
          {"floor_margin", g.floor_margin},
          {"reference_peak_velocity_rad_s", g.reference_peak_velocity_rad_s},
          {"motor_turns_per_joint_turn", g.motor_turns_per_joint_turn},
          {"standstill_floor_motor_rad_s", kStandstillSpeedFloorMotorRadS}};
}

json estimatesJson(const AdaptiveEstimates& e) {
  return {{"psi_Nm_s2_per_rad", e.psi}, {"b_per_s", e.b}, {"H_rad_s2", e.H}, {"theta", e.theta}};
}

json pidJson(const PidGains& g) {
  return {{"kp_Nm_per_rad", g.kp_Nm_per_rad},     {"ki_Nm_per_rad_s", g.ki_Nm_per_rad_s},
          {"kd_Nm_s_per_rad", g.kd_Nm_s_per_rad}, {"derivative_cutoff_hz", g.derivative_cutoff_hz},
          {"output_limit_Nm", g.output_limit_Nm}, {"integral_limit_Nm", g.integral_limit_Nm},
          {"speed", speedJson(g.speed)}};
}

json adaptiveJson(const AdaptiveGains& g) {
  return {{"k_per_s", g.k_per_s},
          {"lambda_per_s", g.lambda_per_s},
          {"delta", g.delta},
          {"mu", g.mu},
          {"rho", g.rho},
          {"gamma", g.gamma},
          {"sigma_psi_per_s", g.sigma_psi_per_s},
          {"sigma_b_per_s", g.sigma_b_per_s},
          {"sigma_H_per_s", g.sigma_H_per_s},
          {"sigma_theta_per_s", g.sigma_theta_per_s},
          {"initial", estimatesJson(g.initial)},
          {"lower", estimatesJson(g.lower)},
          {"upper", estimatesJson(g.upper)},
          // Since the variants: a record without them ran the former law (legacyAdaptiveFromPaper()).
          {"variant", adaptationVariantName(g.variant)},
          {"dead_zone_rad_s", g.dead_zone_rad_s},
          {"boundary_layer_rad_s", g.boundary_layer_rad_s},
          {"joint_velocity_cutoff_hz", g.joint_velocity_cutoff_hz},
          {"proximal_cutoff_hz", g.proximal_cutoff_hz},
          {"output_limit_Nm", g.output_limit_Nm},
          {"speed", speedJson(g.speed)}};
}

json torqueJson(const TorqueGains& g) {
  return {{"transmission_ratio", g.transmission_ratio},
          {"kp", g.kp},
          {"ki_per_s", g.ki_per_s},
          {"integral_limit_Nm", g.integral_limit_Nm},
          {"output_limit_Nm", g.output_limit_Nm},
          {"speed", speedJson(g.speed)}};
}

json frictionModelJson(const FrictionModel& m) {
  // The twin file's ccm.* keys (twin_params_file.hpp).
  return {{"kappa_phi_Nm_per_rad", m.kappa_phi_Nm_per_rad},
          {"kappa_eta_Nm", m.kappa_eta_Nm},
          {"nu_c_Nm_s_per_rad", m.nu_c_Nm_s_per_rad},
          {"offset_T0_Nm", m.offset_T0_Nm},
          {"bw_rho_per_rad", m.bw_rho_per_rad},
          {"bw_sigma", m.bw_sigma},
          {"bw_n", m.bw_n}};
}

json frictionJson(const FrictionCompensation& c, const std::string& source) {
  return {{"enabled", c.enabled},   {"gain", c.gain},
          {"blend_s", c.blend_s},   {"proximal_cutoff_hz", c.proximal_cutoff_hz},
          {"model_source", source}, {"model", frictionModelJson(c.model)}};
}

json limitsJson(const AxisSafetyLimits& l) {
  return {{"min_angle_rad", l.min_angle_rad},
          {"max_angle_rad", l.max_angle_rad},
          {"max_motor_speed_rad_s", l.max_motor_speed_rad_s},
          {"max_torque_cmd_Nm", l.max_torque_cmd_Nm},
          {"tracking_error_rad", l.tracking_error_rad},
          {"tracking_error_time_s", l.tracking_error_time_s},
          {"max_angle_step_rad", l.max_angle_step_rad},
          {"stuck_time_s", l.stuck_time_s},
          {"stuck_min_ref_speed_rad_s", l.stuck_min_ref_speed_rad_s}};
}

json paperPidJson(const PaperPidTable& t) { return {{"K", t.K}, {"K_I", t.K_I}, {"K_D", t.K_D}}; }

json paperAdaptiveJson(const PaperAdaptiveTable& t) {
  return {{"k", t.k},     {"lambda", t.lambda}, {"delta", t.delta}, {"mu", t.mu},
          {"rho", t.rho}, {"gamma", t.gamma},   {"psi0", t.psi0},   {"H0", t.H0},
          {"b0", t.b0},   {"theta0", t.theta0}, {"sigma", t.sigma}};
}

std::string controllerOf(const EngineConfig& c) {
  std::string out;
  for (const AxisConfig& a : c.axes) {
    if (!a.enabled) continue;
    const std::string law = lawName(a.law);
    if (out.empty())
      out = law;
    else if (out != law)
      out += "+" + law;
  }
  return out;
}

std::optional<double> number(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  const double v = it->get<double>();
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

// j[key] when j is an object holding it, else null (never throws, never inserts).
const json& child(const json& j, const char* key) {
  static const json null_json;
  if (!j.is_object()) return null_json;
  const auto it = j.find(key);
  return it == j.end() ? null_json : *it;
}

}  // namespace

std::string profileHashOfBytes(std::string_view bytes) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return std::string("fnv1a64:") + hex;
}

std::string profileHashOfFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the profile " + file.string() + " to hash it");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw std::runtime_error("reading the profile " + file.string() + " failed");
  return profileHashOfBytes(bytes.str());
}

std::string profileHashOfDefinition(std::string_view definition) { return profileHashOfBytes(definition); }

PaperPidTable paperPidFromSi(const PidGains& g, const PaperUnitConvention& c) {
  const double cd = c.command_unit_Nm * (c.angles_in_degrees ? kDegPerRad : 1.0);
  PaperPidTable t;
  t.K = g.kp_Nm_per_rad / cd;
  t.K_I = g.ki_Nm_per_rad_s / cd;
  t.K_D = g.kd_Nm_s_per_rad / cd;
  return t;
}

PaperAdaptiveTable paperAdaptiveFromSi(const AdaptiveGains& g, const PaperUnitConvention& c) {
  const double D = c.angles_in_degrees ? kDegPerRad : 1.0;
  const double C = c.command_unit_Nm;
  PaperAdaptiveTable t;
  t.k = g.k_per_s;
  t.lambda = g.lambda_per_s;
  t.delta = g.delta / (C * D * D * D);
  t.rho = g.rho / (D * D);
  t.mu = g.mu;
  const double theta_scale = c.xi_in_degrees ? 1.0 : 1.0 / D;
  const double gamma_scale = c.xi_in_degrees ? D * D : 1.0;
  for (std::size_t i = 0; i < 3; ++i) {
    t.gamma[i] = g.gamma[i] / gamma_scale;
    t.theta0[i] = g.initial.theta[i] / theta_scale;
  }
  t.sigma = g.sigma_psi_per_s;
  t.psi0 = g.initial.psi / (C * D);
  t.H0 = g.initial.H * D;
  t.b0 = g.initial.b;
  return t;
}

std::string trialConfigJson(const EngineConfig& config, const TrialContext& context) {
  json j;
  j["schema"] = 1;
  j["rate_hz"] = config.rate_hz;
  j["mode"] = modeName(config.mode);
  j["ramp_in_s"] = config.ramp_in_s;
  j["hybrid_reentry_s"] = config.hybrid_reentry_s;
  j["blend_s"] = config.blend_s;
  j["steady_start_s"] = context.steady_start_s;
  j["reference_period_s"] = context.reference_period_s ? json(*context.reference_period_s) : json(nullptr);
  j["seed"] = context.seed ? json(*context.seed) : json(nullptr);
  j["profile"] = {{"name", context.profile_name}, {"hash", context.profile_hash}};
  json axes = json::object();
  for (Joint jt : kAllJoints) {
    const AxisConfig& a = config.axes[jointIndex(jt)];
    json ax;
    ax["enabled"] = a.enabled;
    ax["law"] = lawName(a.law);
    if (a.reference)
      ax["reference"] = {{"min_rad", a.reference->minAngleRad()},
                         {"max_rad", a.reference->maxAngleRad()},
                         {"has_contact_phases", a.reference->hasContactPhases()}};
    else
      ax["reference"] = nullptr;
    ax["has_torque_reference"] = a.torque_reference != nullptr;
    ax["gains_si"] = {
        {"pid", pidJson(a.pid)}, {"adaptive", adaptiveJson(a.adaptive)}, {"torque", torqueJson(a.torque)}};
    ax["gains_paper"] = {{"pid", paperPidJson(paperPidFromSi(a.pid, context.paper_units))},
                         {"adaptive", paperAdaptiveJson(paperAdaptiveFromSi(a.adaptive, context.paper_units))}};
    ax["friction_compensation"] = frictionJson(a.friction, context.friction_model_source);
    ax["limits_si"] = limitsJson(a.limits);
    axes[jointName(jt)] = ax;
  }
  j["axes"] = axes;
  j["paper_units"] = {{"command_unit_Nm", context.paper_units.command_unit_Nm},
                      {"xi_in_degrees", context.paper_units.xi_in_degrees},
                      {"angles_in_degrees", context.paper_units.angles_in_degrees}};
  j["supervisor"] = {{"max_stall_s", config.supervisor.max_stall_s},
                     {"standstill_rad_s", config.supervisor.standstill_rad_s},
                     {"stop_timeout_s", config.supervisor.stop_timeout_s}};
  if (!context.extra_json.empty()) {
    json extra = json::parse(context.extra_json, nullptr, false);
    if (extra.is_discarded() || !extra.is_object())
      throw std::invalid_argument("trial metadata: extra_json must be a JSON object");
    j["extra"] = extra;
  }
  return j.dump();
}

TrialMeta buildTrialMeta(const EngineConfig& config, const TrialContext& context) {
  TrialMeta m;
  m.status = TrialStatus::Recording;
  m.controller = context.controller.empty() ? controllerOf(config) : context.controller;
  m.mode = modeName(config.mode);
  m.rate_hz = config.rate_hz;
  m.profile_name = context.profile_name;
  m.profile_hash = context.profile_hash;
  if (context.twin) m.twin_params_json = twinParamsToJson(*context.twin);
  m.drive_identity = context.drive_identity;
  m.software_version = kVersion;
  m.operator_name = context.operator_name;
  m.footwear_id = context.footwear_id;
  m.notes = context.notes;
  m.tags = context.tags;
  m.config_json = trialConfigJson(config, context);
  return m;
}

StoredTrialConfig parseStoredTrialConfig(std::string_view config_json) noexcept {
  StoredTrialConfig c;
  try {
    const json j = json::parse(config_json.begin(), config_json.end(), nullptr, false);
    if (j.is_discarded() || !j.is_object()) return c;
    c.steady_start_s = number(j, "steady_start_s");
    c.reference_period_s = number(j, "reference_period_s");
    if (c.reference_period_s && !(*c.reference_period_s > 0.0)) c.reference_period_s.reset();
    c.rate_hz = number(j, "rate_hz");
    const auto it = j.find("seed");
    if (it != j.end() && it->is_number_unsigned()) c.seed = it->get<std::uint64_t>();
    const auto axes = j.find("axes");
    if (axes != j.end() && axes->is_object())
      for (Joint jt : kAllJoints) {
        const auto ax = axes->find(std::string(jointName(jt)));
        if (ax == axes->end() || !ax->is_object()) continue;
        const json& fc = child(*ax, "friction_compensation");
        if (fc.is_object()) {
          FrictionCompensation f;
          const json& on = child(fc, "enabled");
          f.enabled = on.is_boolean() && on.get<bool>();
          if (const auto v = number(fc, "gain")) f.gain = *v;
          if (const auto v = number(fc, "blend_s")) f.blend_s = *v;
          if (const auto v = number(fc, "proximal_cutoff_hz")) f.proximal_cutoff_hz = *v;
          const json& m = child(fc, "model");
          const std::pair<const char*, double*> keys[] = {{"kappa_phi_Nm_per_rad", &f.model.kappa_phi_Nm_per_rad},
                                                          {"kappa_eta_Nm", &f.model.kappa_eta_Nm},
                                                          {"nu_c_Nm_s_per_rad", &f.model.nu_c_Nm_s_per_rad},
                                                          {"offset_T0_Nm", &f.model.offset_T0_Nm},
                                                          {"bw_rho_per_rad", &f.model.bw_rho_per_rad},
                                                          {"bw_sigma", &f.model.bw_sigma},
                                                          {"bw_n", &f.model.bw_n}};
          for (const auto& [key, field] : keys)
            if (const auto v = number(m, key)) *field = *v;
          c.friction[jointIndex(jt)] = f;
          const json& src = child(fc, "model_source");
          if (src.is_string()) c.friction_model_source[jointIndex(jt)] = src.get<std::string>();
        }
        const json& law = child(*ax, "law");
        const bool adaptive = law.is_string() && law.get<std::string>() == lawName(PositionLaw::Adaptive);
        const json& gains = child(child(*ax, "gains_si"), adaptive ? "adaptive" : "pid");
        if (const auto lim = number(gains, "output_limit_Nm")) c.clamp_Nm[jointIndex(jt)] = *lim;
        if (!adaptive) continue;
        AdaptiveGains g;
        const auto estimates = [&](const char* key, AdaptiveEstimates& e) {
          const json& x = child(gains, key);
          if (const auto v = number(x, "psi_Nm_s2_per_rad")) e.psi = *v;
          if (const auto v = number(x, "b_per_s")) e.b = *v;
          if (const auto v = number(x, "H_rad_s2")) e.H = *v;
          const auto th = x.find("theta");
          if (th != x.end() && th->is_array() && th->size() == 3)
            for (std::size_t i = 0; i < 3; ++i)
              if ((*th)[i].is_number()) e.theta[i] = (*th)[i].get<double>();
        };
        estimates("lower", g.lower);
        estimates("upper", g.upper);
        // A record from before the variants ran the former law: projection.
        const json& variant = child(gains, "variant");
        g.variant = parseAdaptationVariant(variant.is_string() ? variant.get<std::string>() : "projection")
                        .value_or(AdaptationVariant::Projection);
        c.adaptive_bounds[jointIndex(jt)] = g;
      }
  } catch (...) {  // malformed: what could be read stays
  }
  return c;
}

}  // namespace rrf
