#include "panels/gain_set_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "common/units.hpp"
#include "common/version.hpp"

namespace rrf::gui {
namespace {

using nlohmann::json;

constexpr std::uintmax_t kMaxGainSetBytes = 1024u * 1024u;

// The image of a unit paper gain: the conversions are linear, so this is the whole conversion factor.
PidGains unitPid(const PaperUnitConvention& c) { return pidFromPaper(PaperPidTable{1.0, 1.0, 1.0}, c); }

AdaptiveGains unitAdaptive(const PaperUnitConvention& c) {
  PaperAdaptiveTable t;
  t.delta = 1.0;
  t.mu = 1.0;
  t.rho = 1.0;
  t.gamma = {1.0, 1.0, 1.0};
  t.psi0 = 1.0;  // initial: the scale of psi (C D), H (1/D) and theta (1/D with xi in rad)
  t.H0 = 1.0;
  t.theta0 = {1.0, 1.0, 1.0};
  return adaptiveFromPaper(t, c);
}

double ratio(double si, double unit) { return unit != 0.0 ? si / unit : 0.0; }

// Key names, with their units (the file's vocabulary).
namespace key {
constexpr const char* K = "K_cmd_per_deg";
constexpr const char* K_I = "K_I_cmd_per_deg_s";
constexpr const char* K_D = "K_D_cmd_s_per_deg";
constexpr const char* cutoff = "derivative_cutoff_Hz";
constexpr const char* output_limit = "output_limit_Nm";
constexpr const char* k = "k_per_s";
constexpr const char* lambda = "lambda_per_s";
constexpr const char* delta = "delta_cmd_s4_per_deg3";
constexpr const char* mu = "mu_per_s2";
constexpr const char* rho = "rho_per_deg2";
constexpr const char* gamma1 = "gamma_1_per_rad2_s2";
constexpr const char* gamma2 = "gamma_2_per_rad2";
constexpr const char* gamma3 = "gamma_3_s2_per_rad2";
constexpr const char* sigma = "sigma_per_s";
constexpr const char* psi_upper = "psi_upper_bound_x_psi0";
constexpr const char* boundary_layer = "boundary_layer_deg_s";
// Since version 2.
constexpr const char* variant = "adaptation_variant";
constexpr const char* dead_zone = "dead_zone_deg_s";
constexpr const char* sigma_theta = "sigma_theta_per_s";
constexpr const char* psi_lower = "psi_lower_bound_x_psi0";
constexpr const char* b_lower = "b_lower_per_s";
constexpr const char* b_upper = "b_upper_per_s";
constexpr const char* H_lower = "H_lower_deg_s2";
constexpr const char* H_upper = "H_upper_deg_s2";
constexpr const char* theta_lower[3] = {"theta_1_lower_deg_s2_per_rad", "theta_2_lower_deg_s_per_rad",
                                        "theta_3_lower_deg_per_rad"};
constexpr const char* theta_upper[3] = {"theta_1_upper_deg_s2_per_rad", "theta_2_upper_deg_s_per_rad",
                                        "theta_3_upper_deg_per_rad"};
}  // namespace key

json toJson(const JointGainFields& f) {
  json pid = json::object();
  pid[key::K] = f.pid.K_cmd_per_deg;
  pid[key::K_I] = f.pid.K_I_cmd_per_deg_s;
  pid[key::K_D] = f.pid.K_D_cmd_s_per_deg;
  pid[key::cutoff] = f.pid.derivative_cutoff_hz;
  pid[key::output_limit] = f.pid.output_limit_Nm;
  json ad = json::object();
  ad[key::k] = f.adaptive.k_per_s;
  ad[key::lambda] = f.adaptive.lambda_per_s;
  ad[key::delta] = f.adaptive.delta;
  ad[key::mu] = f.adaptive.mu;
  ad[key::rho] = f.adaptive.rho;
  ad[key::gamma1] = f.adaptive.gamma[0];
  ad[key::gamma2] = f.adaptive.gamma[1];
  ad[key::gamma3] = f.adaptive.gamma[2];
  ad[key::sigma] = f.adaptive.sigma_per_s;
  ad[key::psi_upper] = f.adaptive.psi_upper_factor;
  ad[key::boundary_layer] = f.adaptive.boundary_layer_deg_s;
  ad[key::variant] = adaptationVariantName(f.adaptive.variant);
  ad[key::dead_zone] = f.adaptive.dead_zone_deg_s;
  ad[key::sigma_theta] = f.adaptive.sigma_theta_per_s;
  ad[key::psi_lower] = f.adaptive.psi_lower_factor;
  ad[key::b_lower] = f.adaptive.b_lower_per_s;
  ad[key::b_upper] = f.adaptive.b_upper_per_s;
  ad[key::H_lower] = f.adaptive.H_lower_deg_s2;
  ad[key::H_upper] = f.adaptive.H_upper_deg_s2;
  for (std::size_t i = 0; i < 3; ++i) {
    ad[key::theta_lower[i]] = f.adaptive.theta_lower[i];
    ad[key::theta_upper[i]] = f.adaptive.theta_upper[i];
  }
  return json{{"pid", pid}, {"adaptive", ad}};
}

// Reads one file's JSON with messages that name the file and the key path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error("gain set " + file_ + ": " + what); }
  [[noreturn]] void failKey(const std::string& path, const std::string& what) const {
    fail("key '" + path + "' " + what);
  }

  const json& member(const json& obj, const std::string& parent, const char* name) const {
    const std::string path = join(parent, name);
    const auto it = obj.find(name);
    if (it == obj.end()) failKey(path, "is missing");
    return *it;
  }
  const json& object(const json& obj, const std::string& parent, const char* name) const {
    const json& v = member(obj, parent, name);
    if (!v.is_object()) failKey(join(parent, name), "must be an object, not " + std::string(v.type_name()));
    return v;
  }
  double number(const json& obj, const std::string& parent, const char* name) const {
    const json& v = member(obj, parent, name);
    if (!v.is_number()) failKey(join(parent, name), "must be a number, not " + describe(v));
    const double d = v.get<double>();
    if (!std::isfinite(d)) failKey(join(parent, name), "must be a finite number");
    return d;
  }
  std::string string(const json& obj, const std::string& parent, const char* name) const {
    const json& v = member(obj, parent, name);
    if (!v.is_string()) failKey(join(parent, name), "must be a string, not " + describe(v));
    return v.get<std::string>();
  }
  // Refuses keys it does not know: a misspelt key, or one with another unit in its name, must not be
  // silently ignored while the field keeps an old value.
  void onlyKeys(const json& obj, const std::string& parent, std::initializer_list<const char*> known) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (!ok) failKey(join(parent, it.key().c_str()), "is not a gain set key (misspelt, or in other units?)");
    }
  }

  static std::string join(const std::string& parent, const char* name) {
    return parent.empty() ? std::string(name) : parent + "." + name;
  }
  static std::string describe(const json& v) {
    std::string s = v.dump();
    if (s.size() > 40) s = s.substr(0, 37) + "...";
    return std::string(v.type_name()) + " " + s;
  }

 private:
  std::string file_;
};

// What a version 1 file's adaptive law was: the former law (gain_set_file.hpp).
PaperAdaptiveFields legacyAdaptiveFields() { return paperAdaptiveFields(legacyAdaptiveFromPaper()); }

JointGainFields readJoint(const Reader& r, const json& joint, const std::string& parent, long long version) {
  r.onlyKeys(joint, parent, {"pid", "adaptive"});
  JointGainFields f;
  const std::string pp = Reader::join(parent, "pid");
  const json& pid = r.object(joint, parent, "pid");
  r.onlyKeys(pid, pp, {key::K, key::K_I, key::K_D, key::cutoff, key::output_limit});
  f.pid.K_cmd_per_deg = r.number(pid, pp, key::K);
  f.pid.K_I_cmd_per_deg_s = r.number(pid, pp, key::K_I);
  f.pid.K_D_cmd_s_per_deg = r.number(pid, pp, key::K_D);
  f.pid.derivative_cutoff_hz = r.number(pid, pp, key::cutoff);
  f.pid.output_limit_Nm = r.number(pid, pp, key::output_limit);

  const std::string ap = Reader::join(parent, "adaptive");
  const json& ad = r.object(joint, parent, "adaptive");
  if (version < 2)
    r.onlyKeys(ad, ap,
               {key::k, key::lambda, key::delta, key::mu, key::rho, key::gamma1, key::gamma2, key::gamma3, key::sigma,
                key::psi_upper, key::boundary_layer});
  else
    r.onlyKeys(ad, ap,
               {key::k,
                key::lambda,
                key::delta,
                key::mu,
                key::rho,
                key::gamma1,
                key::gamma2,
                key::gamma3,
                key::sigma,
                key::psi_upper,
                key::boundary_layer,
                key::variant,
                key::dead_zone,
                key::sigma_theta,
                key::psi_lower,
                key::b_lower,
                key::b_upper,
                key::H_lower,
                key::H_upper,
                key::theta_lower[0],
                key::theta_lower[1],
                key::theta_lower[2],
                key::theta_upper[0],
                key::theta_upper[1],
                key::theta_upper[2]});
  f.adaptive.k_per_s = r.number(ad, ap, key::k);
  f.adaptive.lambda_per_s = r.number(ad, ap, key::lambda);
  f.adaptive.delta = r.number(ad, ap, key::delta);
  f.adaptive.mu = r.number(ad, ap, key::mu);
  f.adaptive.rho = r.number(ad, ap, key::rho);
  f.adaptive.gamma[0] = r.number(ad, ap, key::gamma1);
  f.adaptive.gamma[1] = r.number(ad, ap, key::gamma2);
  f.adaptive.gamma[2] = r.number(ad, ap, key::gamma3);
  f.adaptive.sigma_per_s = r.number(ad, ap, key::sigma);
  f.adaptive.psi_upper_factor = r.number(ad, ap, key::psi_upper);
  f.adaptive.boundary_layer_deg_s = r.number(ad, ap, key::boundary_layer);
  if (version < 2) {
    const PaperAdaptiveFields old = legacyAdaptiveFields();
    f.adaptive.variant = old.variant;
    f.adaptive.dead_zone_deg_s = old.dead_zone_deg_s;
    f.adaptive.sigma_theta_per_s = f.adaptive.sigma_per_s;  // one leakage for every estimate, as then
    f.adaptive.psi_lower_factor = old.psi_lower_factor;
    f.adaptive.b_lower_per_s = old.b_lower_per_s;
    f.adaptive.b_upper_per_s = old.b_upper_per_s;
    f.adaptive.H_lower_deg_s2 = old.H_lower_deg_s2;
    f.adaptive.H_upper_deg_s2 = old.H_upper_deg_s2;
    f.adaptive.theta_lower = old.theta_lower;
    f.adaptive.theta_upper = old.theta_upper;
    return f;
  }
  const std::string variant = r.string(ad, ap, key::variant);
  const auto v = parseAdaptationVariant(variant);
  if (!v)
    r.failKey(Reader::join(ap, key::variant),
              "must be \"literal\", \"projection\" or \"desired-compensation\", not \"" + variant + "\"");
  f.adaptive.variant = *v;
  f.adaptive.dead_zone_deg_s = r.number(ad, ap, key::dead_zone);
  f.adaptive.sigma_theta_per_s = r.number(ad, ap, key::sigma_theta);
  f.adaptive.psi_lower_factor = r.number(ad, ap, key::psi_lower);
  f.adaptive.b_lower_per_s = r.number(ad, ap, key::b_lower);
  f.adaptive.b_upper_per_s = r.number(ad, ap, key::b_upper);
  f.adaptive.H_lower_deg_s2 = r.number(ad, ap, key::H_lower);
  f.adaptive.H_upper_deg_s2 = r.number(ad, ap, key::H_upper);
  for (std::size_t i = 0; i < 3; ++i) {
    f.adaptive.theta_lower[i] = r.number(ad, ap, key::theta_lower[i]);
    f.adaptive.theta_upper[i] = r.number(ad, ap, key::theta_upper[i]);
  }
  return f;
}

// nlohmann's messages start with "[json.exception.parse_error.101] ": the id means nothing to an operator.
std::string plainJsonError(const char* what) {
  std::string s(what);
  if (!s.empty() && s.front() == '[') {
    const auto end = s.find("] ");
    if (end != std::string::npos) s.erase(0, end + 2);
  }
  return s;
}

}  // namespace

PaperPidFields paperTable2Fields() {
  const PaperPidTable t;
  const PidGains g = pidFromPaper(t);
  return PaperPidFields{t.K, t.K_I, t.K_D, g.derivative_cutoff_hz, g.output_limit_Nm};
}

PaperAdaptiveFields paperTable1Fields() {
  const PaperAdaptiveTable t;
  PaperAdaptiveFields f = paperAdaptiveFields(adaptiveFromPaper(t));
  // Table 1's own numbers, not their round trip through SI.
  f.k_per_s = t.k;
  f.lambda_per_s = t.lambda;
  f.delta = t.delta;
  f.mu = t.mu;
  f.rho = t.rho;
  f.gamma = t.gamma;
  f.sigma_per_s = t.sigma;
  return f;
}

PaperPidFields paperPidFields(const PidGains& g, const PaperUnitConvention& c) {
  const PidGains u = unitPid(c);
  return PaperPidFields{ratio(g.kp_Nm_per_rad, u.kp_Nm_per_rad), ratio(g.ki_Nm_per_rad_s, u.ki_Nm_per_rad_s),
                        ratio(g.kd_Nm_s_per_rad, u.kd_Nm_s_per_rad), g.derivative_cutoff_hz, g.output_limit_Nm};
}

PaperAdaptiveFields paperAdaptiveFields(const AdaptiveGains& g, const PaperUnitConvention& c) {
  const AdaptiveGains u = unitAdaptive(c);
  PaperAdaptiveFields f;
  f.k_per_s = g.k_per_s;
  f.lambda_per_s = g.lambda_per_s;
  f.delta = ratio(g.delta, u.delta);
  f.mu = ratio(g.mu, u.mu);
  f.rho = ratio(g.rho, u.rho);
  for (std::size_t i = 0; i < 3; ++i) f.gamma[i] = ratio(g.gamma[i], u.gamma[i]);
  f.sigma_per_s = g.sigma_psi_per_s;
  f.psi_upper_factor = ratio(g.upper.psi, g.initial.psi);
  f.boundary_layer_deg_s = radToDeg(g.boundary_layer_rad_s);
  f.variant = g.variant;
  f.dead_zone_deg_s = radToDeg(g.dead_zone_rad_s);
  f.sigma_theta_per_s = g.sigma_theta_per_s[0];
  f.psi_lower_factor = ratio(g.lower.psi, g.initial.psi);
  f.b_lower_per_s = g.lower.b;
  f.b_upper_per_s = g.upper.b;
  f.H_lower_deg_s2 = ratio(g.lower.H, u.initial.H);
  f.H_upper_deg_s2 = ratio(g.upper.H, u.initial.H);
  for (std::size_t i = 0; i < 3; ++i) {
    f.theta_lower[i] = ratio(g.lower.theta[i], u.initial.theta[i]);
    f.theta_upper[i] = ratio(g.upper.theta[i], u.initial.theta[i]);
  }
  return f;
}

PidGains pidGainsFromFields(const PaperPidFields& f, const PidGains& base, const PaperUnitConvention& c) {
  const PidGains si = pidFromPaper(PaperPidTable{f.K_cmd_per_deg, f.K_I_cmd_per_deg_s, f.K_D_cmd_s_per_deg}, c);
  PidGains g = base;
  g.kp_Nm_per_rad = si.kp_Nm_per_rad;
  g.ki_Nm_per_rad_s = si.ki_Nm_per_rad_s;
  g.kd_Nm_s_per_rad = si.kd_Nm_s_per_rad;
  g.derivative_cutoff_hz = f.derivative_cutoff_hz;
  g.output_limit_Nm = f.output_limit_Nm;
  return g;
}

AdaptiveGains adaptiveGainsFromFields(const PaperAdaptiveFields& f, const AdaptiveGains& base,
                                      const PaperUnitConvention& c) {
  PaperAdaptiveTable t;
  t.k = f.k_per_s;
  t.lambda = f.lambda_per_s;
  t.delta = f.delta;
  t.mu = f.mu;
  t.rho = f.rho;
  t.gamma = f.gamma;
  t.sigma = f.sigma_per_s;
  const AdaptiveGains si = adaptiveFromPaper(t, c);
  AdaptiveGains g = base;
  g.k_per_s = si.k_per_s;
  g.lambda_per_s = si.lambda_per_s;
  g.delta = si.delta;
  g.mu = si.mu;
  g.rho = si.rho;
  g.gamma = si.gamma;
  g.sigma_psi_per_s = si.sigma_psi_per_s;
  g.sigma_b_per_s = si.sigma_b_per_s;
  g.sigma_H_per_s = si.sigma_H_per_s;
  g.sigma_theta_per_s = si.sigma_theta_per_s;
  g.upper.psi = f.psi_upper_factor * base.initial.psi;
  g.boundary_layer_rad_s = degToRad(f.boundary_layer_deg_s);
  g.variant = f.variant;
  g.dead_zone_rad_s = degToRad(f.dead_zone_deg_s);
  g.sigma_theta_per_s = {f.sigma_theta_per_s, f.sigma_theta_per_s, f.sigma_theta_per_s};
  const AdaptiveGains u = unitAdaptive(c);
  g.lower.psi = f.psi_lower_factor * base.initial.psi;
  g.lower.b = f.b_lower_per_s;
  g.upper.b = f.b_upper_per_s;
  g.lower.H = f.H_lower_deg_s2 * u.initial.H;
  g.upper.H = f.H_upper_deg_s2 * u.initial.H;
  for (std::size_t i = 0; i < 3; ++i) {
    g.lower.theta[i] = f.theta_lower[i] * u.initial.theta[i];
    g.upper.theta[i] = f.theta_upper[i] * u.initial.theta[i];
  }
  return g;
}

JointGainFields fieldsOf(const PidGains& pid, const AdaptiveGains& adaptive, const PaperUnitConvention& c) {
  return JointGainFields{paperPidFields(pid, c), paperAdaptiveFields(adaptive, c)};
}

JointGainFields convertFields(const JointGainFields& f, const PaperUnitConvention& from,
                              const PaperUnitConvention& to) {
  const AdaptiveGains base = adaptiveFromPaper();  // psi_0 > 0, so the psi bound factor survives the trip
  return fieldsOf(pidGainsFromFields(f.pid, PidGains{}, from), adaptiveGainsFromFields(f.adaptive, base, from), to);
}

void saveGainSet(const std::filesystem::path& path, const std::string& name, const GainFieldsByJoint& joints,
                 const PaperUnitConvention& units) {
  json doc = json::object();
  doc["format"] = kGainSetFormat;
  doc["version"] = kGainSetVersion;
  doc["name"] = name;
  doc["saved_by"] = std::string("RRF Workbench ") + kVersion;
  doc["command_unit_Nm"] = units.command_unit_Nm;
  doc["xi_unit"] = units.xi_in_degrees ? "deg" : "rad";
  json js = json::object();
  for (Joint j : kAllJoints) js[std::string(jointName(j))] = toJson(joints[jointIndex(j)]);
  doc["joints"] = js;
  std::string text;
  try {
    text = doc.dump(2) + "\n";
  } catch (const json::exception& e) {  // a name that is not valid UTF-8
    throw std::runtime_error("gain set " + path.string() + ": cannot write: " + plainJsonError(e.what()));
  }

  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw std::runtime_error("gain set " + path.string() + ": cannot write " + tmp.string() + ": " +
                               std::strerror(errno));
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(tmp, ignored);
      throw std::runtime_error("gain set " + path.string() + ": writing failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw std::runtime_error("gain set " + path.string() + ": cannot replace the file: " + ec.message());
  }
}

GainSet loadGainSet(const std::filesystem::path& path) {
  const Reader r(path.string());
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) r.fail("cannot open: " + ec.message());
  if (size > kMaxGainSetBytes)
    r.fail("file too large for a gain set: " + std::to_string(size) + " bytes (at most " +
           std::to_string(kMaxGainSetBytes) + ")");
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail(std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream buf;
  buf << in.rdbuf();
  json doc;
  try {
    doc = json::parse(buf.str());
  } catch (const json::parse_error& e) {
    r.fail("not a JSON file: " + plainJsonError(e.what()));
  }
  if (!doc.is_object())
    r.fail("not a gain set: the file holds a JSON " + std::string(doc.type_name()) + ", not an object");

  const auto fmt = doc.find("format");
  if (fmt == doc.end())
    r.failKey("format", "is missing: not a gain set file (expected \"" + std::string(kGainSetFormat) + "\")");
  if (!fmt->is_string() || fmt->get<std::string>() != kGainSetFormat)
    r.failKey("format", "is " + fmt->dump() + ", not \"" + std::string(kGainSetFormat) + "\": not a gain set file");
  const json& ver = r.member(doc, "", "version");
  if (!ver.is_number_integer()) r.failKey("version", "must be an integer, not " + Reader::describe(ver));
  const auto version = ver.get<long long>();
  if (version < 1 || version > kGainSetVersion)
    r.failKey("version", "is " + std::to_string(version) + "; this program reads version " +
                             std::to_string(kGainSetVersion) +
                             (version > kGainSetVersion ? " (the file is newer)" : ""));
  r.onlyKeys(doc, "", {"format", "version", "name", "saved_by", "comment", "command_unit_Nm", "xi_unit", "joints"});

  GainSet set;
  set.name = r.string(doc, "", "name");
  set.units.command_unit_Nm = r.number(doc, "", "command_unit_Nm");
  if (!(set.units.command_unit_Nm > 0.0)) r.failKey("command_unit_Nm", "must be > 0 N m");
  const std::string xi = r.string(doc, "", "xi_unit");
  if (xi != "rad" && xi != "deg") r.failKey("xi_unit", "must be \"rad\" or \"deg\", not \"" + xi + "\"");
  set.units.xi_in_degrees = xi == "deg";

  const json& joints = r.object(doc, "", "joints");
  r.onlyKeys(joints, "joints", {"ankle", "mtp"});
  for (Joint j : kAllJoints) {
    const std::string name(jointName(j));
    const json& one = r.object(joints, "joints", name.c_str());
    set.joints[jointIndex(j)] = readJoint(r, one, "joints." + name, version);
  }
  return set;
}

}  // namespace rrf::gui
