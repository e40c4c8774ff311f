#include "identify/trial_identification.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/version.hpp"
#include "trial/trial_metadata.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf {
namespace {

std::string utcNow() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::ostringstream ss;
  ss << std::put_time(&tm, "%Y-%m-%dT%H:%M:%SZ");
  return ss.str();
}

std::string label(TrialId id) { return "trial " + std::to_string(id.value); }

// The bytes a fit read of one joint: its four or five channels, in order, as doubles.
std::string channelHash(const AxisRecord& r) {
  std::string bytes;
  auto add = [&bytes](const std::vector<double>& v) {
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
  };
  add(r.torque_cmd_Nm);
  add(r.speed_limit_motor_rad_s);
  add(r.joint_angle_rad);
  add(r.proximal_angle_rad);
  add(r.actuator_torque_Nm);
  return profileHashOfBytes(bytes);
}

// The twin a trial recorded, if it ran on one; else the prior given.
AxisTwinParams priorFor(const TrialMeta& meta, const RigTwinParams& given, Joint j, bool given_explicitly) {
  if (given_explicitly || meta.twin_params_json.empty()) return given.axis(j);
  try {
    return parseTwinParams(meta.twin_params_json, "the trial's twin").axis(j);
  } catch (const TwinParamsError&) {
    return given.axis(j);
  }
}

}  // namespace

AxisRecord axisRecordOf(const std::vector<EngineSample>& samples, Joint joint, double rate_hz,
                        const AxisTwinParams& params, const std::string& name) {
  if (!(rate_hz > 0.0)) throw IdentificationError(name + ": control rate " + std::to_string(rate_hz) + " Hz");
  AxisRecord r;
  r.label = name;
  r.period_s = 1.0 / rate_hz;
  const double n = transmissionRatio(params);
  const auto j = jointIndex(joint);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const EngineSample& s = samples[k];
    const AxisSample& a = s.axes[j];
    const std::string where = name + ", " + std::string(jointName(joint)) + ", sample " + std::to_string(k) +
                              " (t = " + std::to_string(s.t_s) + " s)";
    if (k > 0 && s.cycle != samples[k - 1].cycle + 1)
      throw IdentificationError(where + ": cycles " + std::to_string(samples[k - 1].cycle) + " to " +
                                std::to_string(s.cycle) + " are missing; a fit needs every control period");
    if (!a.enabled) throw IdentificationError(where + ": the joint is not enabled; identify from trials that run it");
    if (!a.io_ok) throw IdentificationError(where + ": the drive's I/O failed in this cycle");
    if (a.in_contact)
      throw IdentificationError(where +
                                ": the foot is in contact; the fit models the unloaded joint (run the "
                                "excitation in position mode, foot off the ground)");
    r.torque_cmd_Nm.push_back(a.torque_cmd_Nm);
    r.speed_limit_motor_rad_s.push_back(a.speed_limit_motor_rad_s);
    r.joint_angle_rad.push_back(a.joint_angle_rad);
    r.proximal_angle_rad.push_back(a.proximal_angle_rad);
    r.actuator_torque_Nm.push_back(a.joint_torque_est_Nm / n);
  }
  return r;
}

IdentificationResult identifyTrials(const TrialStore& store, const IdentificationRequest& req) {
  if (req.fit_trials.empty()) throw IdentificationError("no trial to fit");
  if (req.joints.empty()) throw IdentificationError("no joint to fit");
  for (const TrialId id : req.fit_trials)
    if (req.held_out && *req.held_out == id)
      throw IdentificationError(label(id) + " is both fitted and held out: a held-out trial must be another one");
  IdentificationResult result;
  result.identified = req.prior;
  result.software_version = kVersion;
  const bool explicit_prior = req.prior_given;

  struct Loaded {
    TrialMeta meta;
    std::vector<EngineSample> samples;
  };
  auto load = [&store](TrialId id) {
    Loaded l;
    l.meta = store.meta(id);
    if (l.meta.mode != "position")
      throw IdentificationError(label(id) + " ran in " + l.meta.mode +
                                " mode: identify from position-mode trials (the foot off the ground)");
    l.samples = store.loadSamples(id);
    return l;
  };
  std::vector<Loaded> fitted;
  for (const TrialId id : req.fit_trials) fitted.push_back(load(id));
  std::optional<Loaded> held;
  if (req.held_out) held = load(*req.held_out);

  for (const Joint j : req.joints) {
    const AxisTwinParams prior = priorFor(fitted.front().meta, req.prior, j, explicit_prior);
    std::vector<AxisRecord> records;
    for (std::size_t i = 0; i < fitted.size(); ++i)
      records.push_back(axisRecordOf(fitted[i].samples, j, fitted[i].meta.rate_hz, prior, label(req.fit_trials[i])));
    JointIdentification ji;
    ji.fit = fitJoint(j, records, prior, req.options);
    result.identified.axis(j) = ji.fit.identified;
    if (held && !ji.fit.cancelled) {
      const AxisRecord h = axisRecordOf(held->samples, j, held->meta.rate_hz, prior, label(*req.held_out));
      ji.held_out_identified = predictRecord(h, ji.fit.identified, req.options);
      ji.held_out_prior = predictRecord(h, prior, req.options);
    }
    if (result.fitted.empty()) {
      for (std::size_t i = 0; i < fitted.size(); ++i)
        result.fitted.push_back({req.fit_trials[i].value, fitted[i].meta.started_utc, channelHash(records[i])});
      if (held) {
        const AxisRecord h = axisRecordOf(held->samples, j, held->meta.rate_hz, prior, label(*req.held_out));
        result.held_out = TrialProvenance{req.held_out->value, held->meta.started_utc, channelHash(h)};
      }
    }
    result.cancelled = result.cancelled || ji.fit.cancelled;
    result.joints.push_back(std::move(ji));
    if (result.cancelled) break;
  }
  result.finished_utc = utcNow();
  return result;
}

std::string identifiedTwinJson(const IdentificationResult& r) {
  using nlohmann::json;
  json j = json::parse(twinParamsToJson(r.identified));
  json prov;
  prov["what"] = "twin parameters identified from recorded trials by rrf-trial identify (output-error fit)";
  prov["finished_utc"] = r.finished_utc;
  prov["software_version"] = r.software_version;
  prov["cancelled"] = r.cancelled;
  auto trial = [](const TrialProvenance& t) {
    return json{{"trial_id", t.trial_id}, {"started_utc", t.started_utc}, {"content_hash", t.content_hash}};
  };
  prov["fitted_trials"] = json::array();
  for (const auto& t : r.fitted) prov["fitted_trials"].push_back(trial(t));
  if (r.held_out) prov["held_out_trial"] = trial(*r.held_out);
  for (const auto& ji : r.joints) {
    json jj;
    jj["iterations"] = ji.fit.iterations;
    jj["initial_cost"] = ji.fit.initial_cost;
    jj["final_cost"] = ji.fit.final_cost;
    jj["seconds"] = ji.fit.seconds;
    json params = json::object();
    for (const auto& p : ji.fit.params) {
      json e{{"value", p.value},
             {"prior", p.prior},
             {"unit", p.unit},
             {"status", std::string(parameterStatusName(p.status))}};
      if (p.status != ParameterStatus::Fixed && std::isfinite(p.std_error)) e["std_error"] = p.std_error;
      if (!p.note.empty()) e["note"] = p.note;
      params[p.key] = e;
    }
    jj["parameters"] = params;
    json fits = json::array();
    for (const auto& rf : ji.fit.records)
      fits.push_back({{"record", rf.label},
                      {"nrmse_joint_angle", rf.joint_angle.nrmse},
                      {"nrmse_proximal_angle", rf.proximal_angle.nrmse}});
    jj["fit"] = fits;
    if (ji.held_out_identified && ji.held_out_prior) {
      jj["held_out"] = {{"nrmse_joint_angle_identified", ji.held_out_identified->joint_angle.nrmse},
                        {"nrmse_joint_angle_prior", ji.held_out_prior->joint_angle.nrmse}};
    }
    prov["joints"][std::string(jointName(ji.fit.joint))] = jj;
  }
  j["provenance"] = prov;
  return j.dump(2) + "\n";
}

std::string identificationReportText(const IdentificationResult& r) {
  std::ostringstream o;
  auto pct = [](double x) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << 100.0 * x << " %";
    return s.str();
  };
  o << "fitted: ";
  for (std::size_t i = 0; i < r.fitted.size(); ++i) o << (i ? ", " : "") << "trial " << r.fitted[i].trial_id;
  if (r.held_out) o << "; held out: trial " << r.held_out->trial_id;
  o << (r.cancelled ? "  (CANCELLED: the estimates are where the solver stopped)" : "") << "\n";
  for (const auto& ji : r.joints) {
    const JointFit& f = ji.fit;
    o << "\n"
      << jointName(f.joint) << ": " << f.iterations << " iterations, " << std::fixed << std::setprecision(1)
      << f.seconds << " s, cost " << std::setprecision(6) << std::defaultfloat << f.initial_cost << " -> "
      << f.final_cost << "\n";
    o << "  " << std::left << std::setw(34) << "parameter" << std::setw(13) << "prior" << std::setw(13) << "estimate"
      << std::setw(13) << "std error" << std::setw(10) << "rel"
      << "status\n";
    for (const auto& p : f.params) {
      o << "  " << std::left << std::setw(34) << p.key << std::setw(13) << std::setprecision(5) << p.prior
        << std::setw(13) << p.value;
      if (p.status == ParameterStatus::Fixed) {
        o << std::setw(13) << "-" << std::setw(10) << "-";
      } else {
        std::ostringstream rel;
        rel << std::setprecision(2) << 100.0 * p.std_error / std::abs(p.value) << " %";
        o << std::setw(13) << p.std_error << std::setw(10) << rel.str();
      }
      o << parameterStatusName(p.status);
      if (!p.note.empty() && p.status != ParameterStatus::Fixed) o << " (" << p.note << ")";
      o << "\n";
    }
    for (const auto& rf : f.records)
      o << "  fit NRMSE, " << rf.label << ": joint angle " << pct(rf.joint_angle.nrmse) << ", proximal angle "
        << pct(rf.proximal_angle.nrmse)
        << (rf.actuator_torque ? ", actuator torque " + pct(rf.actuator_torque->nrmse) : std::string()) << "\n";
    if (ji.held_out_identified && ji.held_out_prior)
      o << "  held-out " << ji.held_out_identified->label << ", joint angle NRMSE: identified twin "
        << pct(ji.held_out_identified->joint_angle.nrmse) << ", prior twin "
        << pct(ji.held_out_prior->joint_angle.nrmse) << "\n";
  }
  o << "\nfixed parameters and why: docs/identification.md; standard errors assume white residuals.\n";
  return o.str();
}

}  // namespace rrf
