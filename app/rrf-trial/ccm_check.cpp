#include "ccm_check.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

#include "identify/trial_identification.hpp"
#include "trial_options.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::cli {
namespace {

// The options that describe the gait profile and its phases: replaced by the excitation.
const std::vector<std::string> kProfileOptions{"--profile", "--map",  "--mtp-profile",    "--mtp-map",
                                               "--stride",  "--mode", "--contact-torque", "--reentry",
                                               "--joint",   "--ramp"};

double paramValue(const JointFit& fit, const std::string& key, bool se) {
  for (const IdentifiedParameter& p : fit.params)
    if (p.key == key) return se ? p.std_error : p.value;
  return 0.0;
}

}  // namespace

std::vector<std::string> excitationArgs(const std::vector<std::string>& setup_args, Joint joint, double duration_s) {
  std::vector<std::string> out = withoutOptions(setup_args, kProfileOptions);
  std::ostringstream d;
  d << duration_s;
  for (const std::string& s : {std::string("--reference"), std::string("chirp"), std::string("--band"),
                               std::string("0.2,3"), std::string("--amplitude"), std::string("15"),
                               std::string("--joint"), std::string(joint == Joint::Ankle ? "ankle" : "mtp"),
                               std::string("--duration"), d.str(), std::string("--steady-start"), std::string("1")})
    out.push_back(s);
  return out;
}

std::vector<CcmCheckJoint> runCcmCheck(const DurabilityProtocol& protocol, const std::vector<std::string>& setup_args,
                                       const std::string& workspace, const SegmentSpecFor& spec_for,
                                       const std::function<void(EngineTrialSpec&)>& adjust, TrialStore& store,
                                       const std::string& note) {
  std::vector<CcmCheckJoint> out;
  const EngineTrialSpec gait = spec_for([&] {
    auto a = setup_args;
    a.insert(a.end(), {"--workspace", workspace});
    return a;
  }());
  for (Joint j : kAllJoints) {
    if (!gait.trial.joints[jointIndex(j)]) continue;
    auto args = excitationArgs(setup_args, j, protocol.reidentify_excitation_s);
    args.insert(args.end(), {"--workspace", workspace});
    EngineTrialSpec spec = spec_for(args);
    spec.trial.seed = gait.trial.seed;
    adjust(spec);
    spec.context.tags.push_back("durability");
    spec.context.tags.push_back("ccm-check");
    spec.context.notes = note;
    const EngineTrialOutcome o = runEngineTrial(spec, &store);
    if (o.result.trip)
      throw std::runtime_error(std::string("the CCM check's excitation of the ") + std::string(jointName(j)) +
                               " tripped: " + tripName(o.result.trip->cause) + " (trial #" +
                               std::to_string(o.id.value) + ")");
    IdentificationRequest req;
    req.fit_trials = {o.id};
    req.joints = {j};
    req.options.max_iterations = protocol.reidentify_max_iterations;
    const IdentificationResult r = identifyTrials(store, req);
    CcmCheckJoint c;
    c.joint = j;
    c.trial = o.id;
    const JointFit& fit = r.joints.front().fit;
    c.kappa_eta_Nm = paramValue(fit, "ccm.kappa_eta_Nm", false);
    c.kappa_eta_se_Nm = paramValue(fit, "ccm.kappa_eta_Nm", true);
    c.nu_c_Nm_s_per_rad = paramValue(fit, "ccm.nu_c_Nm_s_per_rad", false);
    c.nu_c_se_Nm_s_per_rad = paramValue(fit, "ccm.nu_c_Nm_s_per_rad", true);
    out.push_back(c);
  }
  return out;
}

std::string ccmCheckJson(const std::vector<CcmCheckJoint>& checks) {
  nlohmann::json j = nlohmann::json::array();
  for (const CcmCheckJoint& c : checks)
    j.push_back({{"joint", c.joint == Joint::Ankle ? "ankle" : "mtp"},
                 {"trial", c.trial.value},
                 {"kappa_eta_Nm", c.kappa_eta_Nm},
                 {"kappa_eta_se_Nm", c.kappa_eta_se_Nm},
                 {"nu_c_Nm_s_per_rad", c.nu_c_Nm_s_per_rad},
                 {"nu_c_se_Nm_s_per_rad", c.nu_c_se_Nm_s_per_rad}});
  return nlohmann::json{{"joints", j}}.dump();
}

std::vector<CcmCheckJoint> ccmCheckFromJson(const std::string& text) {
  std::vector<CcmCheckJoint> out;
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.contains("joints")) return out;
  for (const auto& e : j.at("joints")) {
    CcmCheckJoint c;
    c.joint = e.value("joint", "ankle") == "ankle" ? Joint::Ankle : Joint::Mtp;
    c.trial = TrialId{e.value("trial", std::int64_t{0})};
    c.kappa_eta_Nm = e.value("kappa_eta_Nm", 0.0);
    c.kappa_eta_se_Nm = e.value("kappa_eta_se_Nm", 0.0);
    c.nu_c_Nm_s_per_rad = e.value("nu_c_Nm_s_per_rad", 0.0);
    c.nu_c_se_Nm_s_per_rad = e.value("nu_c_se_Nm_s_per_rad", 0.0);
    out.push_back(c);
  }
  return out;
}

}  // namespace rrf::cli
