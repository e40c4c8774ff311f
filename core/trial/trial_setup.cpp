#include "trial/trial_setup.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "trial/trial_metadata.hpp"

namespace rrf {
namespace {

using nlohmann::json;

std::string shortHash(const std::string& hash) {
  const std::size_t colon = hash.find(':');
  const std::string digits = colon == std::string::npos ? hash : hash.substr(colon + 1);
  return digits.substr(0, 8);
}

std::string sig4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// "K=18 K_I=0.5 K_D=0.02": the named members of a JSON object that are numbers.
std::string numbers(const json& o, std::initializer_list<const char*> names) {
  std::string s;
  if (!o.is_object()) return s;
  for (const char* n : names) {
    const auto it = o.find(n);
    if (it == o.end() || !it->is_number()) continue;
    s += (s.empty() ? "" : " ") + std::string(n) + "=" + sig4(it->get<double>());
  }
  return s;
}

const json& member(const json& j, const char* key) {
  static const json kNull;
  if (!j.is_object()) return kNull;
  const auto it = j.find(key);
  return it == j.end() ? kNull : *it;
}

}  // namespace

const char* setupAspectName(SetupAspect a) noexcept {
  switch (a) {
    case SetupAspect::Profile:
      return "profile";
    case SetupAspect::Gains:
      return "gains";
    case SetupAspect::Rig:
      return "rig";
    case SetupAspect::Controller:
      return "controller";
  }
  return "?";
}

TrialSetup trialSetup(const TrialMeta& m) {
  TrialSetup s;
  const json config = json::parse(m.config_json.empty() ? std::string("null") : m.config_json, nullptr, false);

  SetupValue& profile = s[SetupAspect::Profile];
  profile.key = m.profile_hash.empty() ? "name:" + m.profile_name : m.profile_hash;
  profile.text = m.profile_name.empty() ? std::string("-") : m.profile_name;
  if (!m.profile_hash.empty()) profile.text += " [" + shortHash(m.profile_hash) + "]";

  const std::string mode = !m.mode.empty()                      ? m.mode
                           : member(config, "mode").is_string() ? member(config, "mode").get<std::string>()
                                                                : "";
  const bool torque_law = mode == "torque" || mode == "hybrid";
  std::string gains_key, gains_text, laws;
  const json& axes = member(config, "axes");
  if (axes.is_object()) {
    for (Joint j : kAllJoints) {
      const std::string name(jointName(j));
      const json& ax = member(axes, name.c_str());
      if (!member(ax, "enabled").is_boolean() || !member(ax, "enabled").get<bool>()) continue;
      const std::string law = member(ax, "law").is_string() ? member(ax, "law").get<std::string>() : "";
      const json& si = member(ax, "gains_si");
      const json& paper = member(ax, "gains_paper");
      json law_si = member(si, law.c_str());
      // A record from before the adaptation variants ran the former law: projection, no dead zone. So it
      // compares equal to a newer record of the same law, and differs from one of another variant.
      if (law == "adaptive" && law_si.is_object() && !law_si.contains("variant")) {
        law_si["variant"] = "projection";
        law_si["dead_zone_rad_s"] = 0.0;
      }
      gains_key += name + ":" + law + "=" + law_si.dump();
      if (torque_law) gains_key += ",torque=" + member(si, "torque").dump();
      // The friction feed-forward's gain and model, when it ran (a record without it ran none).
      const json& fc = member(ax, "friction_compensation");
      const bool fc_on = member(fc, "enabled").is_boolean() && member(fc, "enabled").get<bool>();
      if (fc_on) gains_key += ",friction=" + member(fc, "gain").dump() + member(fc, "model").dump();
      gains_key += ";";
      std::string text = law == "pid"        ? numbers(member(paper, "pid"), {"K", "K_I", "K_D"})
                         : law == "adaptive" ? numbers(member(paper, "adaptive"), {"k", "lambda", "delta", "mu", "rho"})
                                             : std::string();
      if (law == "adaptive" && law_si.is_object())
        text += std::string(text.empty() ? "" : " ") +
                (member(law_si, "variant").is_string() ? member(law_si, "variant").get<std::string>() : "?");
      if (torque_law) {
        const std::string t = numbers(member(si, "torque"), {"kp", "ki_per_s"});
        if (!t.empty()) text += (text.empty() ? "" : ", ") + std::string("torque ") + t;
      }
      if (fc_on)
        text += (text.empty() ? "" : ", ") + std::string("friction comp. g=") +
                sig4(member(fc, "gain").is_number() ? member(fc, "gain").get<double>() : 0.0);
      gains_text += (gains_text.empty() ? "" : "; ") + name + " " + law + (text.empty() ? "" : " " + text);
      laws += (laws.empty() ? "" : ", ") + name + " " + law + (fc_on ? " + friction compensation" : "");
    }
  }
  SetupValue& gains = s[SetupAspect::Gains];
  gains.key = gains_key;
  const json& gain_set = member(member(config, "extra"), "gain_set");
  gains.text = gain_set.is_string() && !gain_set.get<std::string>().empty() ? gain_set.get<std::string>()
               : gains_text.empty()                                         ? std::string("-")
                                                                            : gains_text;

  SetupValue& rig = s[SetupAspect::Rig];
  if (!m.drive_identity.empty()) {
    // Simulated drives (the virtual CAN rig) carry the twin they run: its parameters are part of the rig.
    rig.key = "drive:" + m.drive_identity + (m.twin_params_json.empty() ? "" : "|twin:" + m.twin_params_json);
    rig.text = m.drive_identity;
    if (!m.twin_params_json.empty()) rig.text += " [" + shortHash(profileHashOfBytes(m.twin_params_json)) + "]";
  } else if (!m.twin_params_json.empty()) {
    rig.key = "twin:" + m.twin_params_json;
    rig.text = "digital twin [" + shortHash(profileHashOfBytes(m.twin_params_json)) + "]";
  } else {
    rig.text = "-";
  }

  SetupValue& controller = s[SetupAspect::Controller];
  controller.key = m.controller + "|" + mode + "|" + laws;
  controller.text = (m.controller.empty() ? std::string("-") : m.controller) + (mode.empty() ? "" : " (" + mode + ")");
  return s;
}

std::vector<SetupAspect> setupDifferences(const std::vector<const TrialSetup*>& setups) {
  std::vector<SetupAspect> out;
  for (SetupAspect a : kAllSetupAspects) {
    for (const TrialSetup* s : setups) {
      if (s->operator[](a).key != setups.front()->operator[](a).key) {
        out.push_back(a);
        break;
      }
    }
  }
  return out;
}

std::string setupAspectList(const std::vector<SetupAspect>& aspects) {
  std::string s;
  for (SetupAspect a : aspects) s += (s.empty() ? "" : ", ") + std::string(setupAspectName(a));
  return s;
}

}  // namespace rrf
