#include "footwear/durability_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace rrf {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "rrf-durability-protocol";

[[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& what) {
  throw DurabilityProtocolError(where + ": " + (key.empty() ? "" : key + ": ") + what);
}

// Rejects keys the protocol does not know: a misspelt "pauses" must not silently run without pauses.
void onlyKeys(const json& j, const std::set<std::string>& known, const std::string& where, const std::string& path) {
  if (!j.is_object()) fail(where, path, "must be an object");
  for (const auto& [k, v] : j.items())
    if (!known.contains(k)) fail(where, path.empty() ? k : path + "." + k, "unknown key");
}

double number(const json& j, const char* key, double lo, double hi, const std::string& where, const std::string& path,
              double fallback) {
  if (!j.contains(key)) return fallback;
  const std::string name = path.empty() ? key : path + "." + key;
  const json& v = j.at(key);
  if (!v.is_number()) fail(where, name, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x) || x < lo || x > hi) {
    std::ostringstream os;
    os << "must be between " << lo << " and " << hi << " (is " << x << ")";
    fail(where, name, os.str());
  }
  return x;
}

std::uint64_t whole(const json& j, const char* key, std::uint64_t lo, std::uint64_t hi, const std::string& where,
                    const std::string& path, std::uint64_t fallback) {
  if (!j.contains(key)) return fallback;
  const std::string name = path.empty() ? key : path + "." + key;
  const json& v = j.at(key);
  if (!v.is_number_integer() || v.get<long long>() < 0) fail(where, name, "must be a whole number >= 0");
  const auto x = v.get<std::uint64_t>();
  if (x < lo || x > hi)
    fail(where, name,
         "must be between " + std::to_string(lo) + " and " + std::to_string(hi) + " (is " + std::to_string(x) + ")");
  return x;
}

std::string text(const json& j, const char* key, const std::string& where, const std::string& path) {
  if (!j.contains(key)) return {};
  if (!j.at(key).is_string()) fail(where, path.empty() ? key : path + "." + key, "must be text");
  return j.at(key).get<std::string>();
}

bool flag(const json& j, const char* key, bool fallback, const std::string& where, const std::string& path) {
  if (!j.contains(key)) return fallback;
  if (!j.at(key).is_boolean()) fail(where, path + "." + key, "must be true or false");
  return j.at(key).get<bool>();
}

std::optional<CycleQuantity> quantityNamed(const std::string& name) {
  for (std::size_t i = 0; i < kCycleQuantityCount; ++i) {
    const auto q = static_cast<CycleQuantity>(i);
    if (name == cycleQuantityName(q)) return q;
  }
  return std::nullopt;
}

std::string resolved(const std::string& file, const std::filesystem::path& base) {
  if (file.empty() || base.empty()) return file;
  const std::filesystem::path p(file);
  return p.is_absolute() ? file : (base / p).lexically_normal().string();
}

constexpr std::uint64_t kMaxCycles = 100'000'000;  // 2.7 years at a 0.864 s stride

}  // namespace

std::vector<TrendRule> defaultTrendRules() {
  std::vector<TrendRule> r;
  for (Joint j : {Joint::Mtp, Joint::Ankle}) {
    TrendRule s;
    s.joint = j;
    s.quantity = CycleQuantity::BendingStiffness;
    s.limit_fraction = 0.10;
    r.push_back(s);
    TrendRule e = s;
    e.quantity = CycleQuantity::EnergyLoop;
    e.limit_fraction = 0.15;
    r.push_back(e);
  }
  return r;
}

std::uint64_t DurabilityProtocol::plannedCycles(double stride) const {
  if (cycles > 0) return cycles;
  if (!(stride > 0.0)) return 0;
  return static_cast<std::uint64_t>(std::floor(duration_s / stride + 1e-9));
}

std::optional<std::pair<std::uint64_t, std::string>> DurabilityProtocol::nextPause(std::uint64_t done,
                                                                                   std::uint64_t end) const {
  std::optional<std::pair<std::uint64_t, std::string>> best;
  for (const PlannedPause& p : pauses) {
    std::uint64_t at = 0;
    if (p.every_cycles > 0)
      at = (done / p.every_cycles + 1) * p.every_cycles;
    else if (p.at_cycle > done)
      at = p.at_cycle;
    else
      continue;
    if (at >= end) continue;  // the end of the run is not a pause
    if (!best || at < best->first)
      best.emplace(at, p.prompt);
    else if (at == best->first && !p.prompt.empty())
      best->second += best->second.empty() ? p.prompt : "; " + p.prompt;
  }
  return best;
}

std::uint64_t DurabilityProtocol::segmentEnd(std::uint64_t done, std::uint64_t end, bool with_pauses) const {
  std::uint64_t e = end;
  if (with_pauses)
    if (const auto p = nextPause(done, end)) e = std::min(e, p->first);
  if (reidentify_every_cycles > 0) e = std::min(e, (done / reidentify_every_cycles + 1) * reidentify_every_cycles);
  return e;
}

bool DurabilityProtocol::keepsRaw(std::uint64_t cycle) const noexcept {
  if (raw.full) return true;
  if (cycle < raw.first_cycles) return true;
  return raw.every_cycles > 0 && (cycle + 1) % raw.every_cycles == 0;
}

DurabilityProtocol parseDurabilityProtocol(const std::string& json_text, const std::string& where,
                                           const std::filesystem::path& base_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    fail(where, "", std::string("not valid JSON: ") + e.what());
  }
  onlyKeys(j,
           {"format", "version", "name", "profile", "controller", "contact_torque_Nm", "cycles", "duration_s",
            "ramp_in_cycles", "pauses", "raw_samples", "trends", "maintenance", "reidentify_every_cycles",
            "reidentify_excitation_s", "reidentify_max_iterations", "note"},
           where, "");
  if (text(j, "format", where, "") != kFormat) fail(where, "format", std::string("must be \"") + kFormat + "\"");
  if (whole(j, "version", 1, 1000, where, "", 0) != DurabilityProtocol::kFormatVersion)
    fail(where, "version", "this build reads version " + std::to_string(DurabilityProtocol::kFormatVersion));
  DurabilityProtocol p;
  p.name = text(j, "name", where, "");
  if (p.name.empty()) fail(where, "name", "missing: a protocol needs a name");
  if (j.contains("profile")) {
    const json& pr = j.at("profile");
    onlyKeys(pr, {"file", "map", "mtp_file", "mtp_map", "stride_s"}, where, "profile");
    p.profile_file = resolved(text(pr, "file", where, "profile"), base_dir);
    p.profile_map = text(pr, "map", where, "profile");
    p.mtp_profile_file = resolved(text(pr, "mtp_file", where, "profile"), base_dir);
    p.mtp_profile_map = text(pr, "mtp_map", where, "profile");
    if (pr.contains("stride_s")) p.stride_s = number(pr, "stride_s", 0.05, 60.0, where, "profile", 0.0);
    if (p.profile_file.empty()) fail(where, "profile.file", "missing");
  }
  p.controller = text(j, "controller", where, "");
  if (!p.controller.empty() && p.controller != "pid" && p.controller != "adaptive")
    fail(where, "controller", "must be \"pid\" or \"adaptive\" (is \"" + p.controller + "\")");
  if (j.contains("contact_torque_Nm")) p.contact_torque_Nm = number(j, "contact_torque_Nm", 0.0, 100.0, where, "", 0);
  p.cycles = whole(j, "cycles", 1, kMaxCycles, where, "", 0);
  p.duration_s = number(j, "duration_s", 1.0, 366.0 * 86400.0, where, "", 0.0);
  if ((p.cycles > 0) == (p.duration_s > 0.0))
    fail(where, "", "give exactly one of \"cycles\" and \"duration_s\" (how long the run lasts)");
  p.ramp_in_cycles = whole(j, "ramp_in_cycles", 1, 100, where, "", p.ramp_in_cycles);
  if (j.contains("pauses")) {
    const json& ps = j.at("pauses");
    if (!ps.is_array()) fail(where, "pauses", "must be a list");
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const std::string path = "pauses[" + std::to_string(i) + "]";
      onlyKeys(ps[i], {"every_cycles", "at_cycle", "prompt"}, where, path);
      PlannedPause pp;
      pp.every_cycles = whole(ps[i], "every_cycles", 1, kMaxCycles, where, path, 0);
      pp.at_cycle = whole(ps[i], "at_cycle", 1, kMaxCycles, where, path, 0);
      if ((pp.every_cycles > 0) == (pp.at_cycle > 0))
        fail(where, path, "give exactly one of every_cycles and at_cycle");
      pp.prompt = text(ps[i], "prompt", where, path);
      p.pauses.push_back(pp);
    }
  }
  if (j.contains("raw_samples")) {
    const json& r = j.at("raw_samples");
    onlyKeys(r, {"full", "first_cycles", "every_cycles", "last_cycles", "flagged"}, where, "raw_samples");
    p.raw.full = flag(r, "full", false, where, "raw_samples");
    p.raw.first_cycles = whole(r, "first_cycles", 0, kMaxCycles, where, "raw_samples", p.raw.first_cycles);
    p.raw.every_cycles = whole(r, "every_cycles", 0, kMaxCycles, where, "raw_samples", p.raw.every_cycles);
    p.raw.last_cycles = whole(r, "last_cycles", 0, 1000, where, "raw_samples", p.raw.last_cycles);
    p.raw.flagged = flag(r, "flagged", true, where, "raw_samples");
  }
  if (j.contains("trends")) {
    const json& ts = j.at("trends");
    if (!ts.is_array()) fail(where, "trends", "must be a list");
    for (std::size_t i = 0; i < ts.size(); ++i) {
      const std::string path = "trends[" + std::to_string(i) + "]";
      const json& t = ts[i];
      onlyKeys(
          t, {"quantity", "joint", "limit_fraction", "baseline_cycles", "window_cycles", "confirm_cycles", "direction"},
          where, path);
      TrendRule rule;
      const std::string q = text(t, "quantity", where, path);
      const auto qq = quantityNamed(q);
      if (!qq) fail(where, path + ".quantity", "unknown quantity \"" + q + "\"");
      rule.quantity = *qq;
      const std::string jn = text(t, "joint", where, path);
      if (jn == "ankle")
        rule.joint = Joint::Ankle;
      else if (jn == "mtp")
        rule.joint = Joint::Mtp;
      else
        fail(where, path + ".joint", "must be \"ankle\" or \"mtp\"");
      rule.limit_fraction = number(t, "limit_fraction", 1e-4, 10.0, where, path, rule.limit_fraction);
      rule.baseline_cycles = whole(t, "baseline_cycles", 1, 1'000'000, where, path, rule.baseline_cycles);
      rule.window_cycles = whole(t, "window_cycles", 1, 100'000, where, path, rule.window_cycles);
      rule.confirm_cycles = whole(t, "confirm_cycles", 1, 100'000, where, path, rule.confirm_cycles);
      if (t.contains("direction")) {
        const std::string d = text(t, "direction", where, path);
        if (d == "rise")
          rule.direction = 1;
        else if (d == "fall")
          rule.direction = -1;
        else if (d == "either")
          rule.direction = 0;
        else
          fail(where, path + ".direction", "must be \"rise\", \"fall\" or \"either\"");
      }
      p.trends.push_back(rule);
    }
  } else {
    p.trends = defaultTrendRules();
  }
  if (j.contains("maintenance")) {
    const json& m = j.at("maintenance");
    onlyKeys(m, {"command_effort_rise", "tracking_error_rise", "friction_rise", "baseline_cycles"}, where,
             "maintenance");
    p.maintenance.command_effort_rise =
        number(m, "command_effort_rise", 0.01, 10.0, where, "maintenance", p.maintenance.command_effort_rise);
    p.maintenance.tracking_error_rise =
        number(m, "tracking_error_rise", 0.01, 10.0, where, "maintenance", p.maintenance.tracking_error_rise);
    p.maintenance.friction_rise =
        number(m, "friction_rise", 0.01, 10.0, where, "maintenance", p.maintenance.friction_rise);
    p.maintenance_baseline_cycles =
        whole(m, "baseline_cycles", 1, 1'000'000, where, "maintenance", p.maintenance_baseline_cycles);
  }
  p.reidentify_every_cycles = whole(j, "reidentify_every_cycles", 0, kMaxCycles, where, "", 0);
  p.reidentify_excitation_s = number(j, "reidentify_excitation_s", 2.0, 600.0, where, "", p.reidentify_excitation_s);
  p.reidentify_max_iterations = static_cast<int>(whole(j, "reidentify_max_iterations", 1, 1000, where, "",
                                                       static_cast<std::uint64_t>(p.reidentify_max_iterations)));
  return p;
}

DurabilityProtocol loadDurabilityProtocol(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DurabilityProtocolError(file.string() + ": cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseDurabilityProtocol(ss.str(), file.string(), file.parent_path());
}

std::string durabilityProtocolJson(const DurabilityProtocol& p) {
  json j;
  j["format"] = kFormat;
  j["version"] = DurabilityProtocol::kFormatVersion;
  j["name"] = p.name;
  if (!p.profile_file.empty()) {
    json pr;
    pr["file"] = p.profile_file;
    if (!p.profile_map.empty()) pr["map"] = p.profile_map;
    if (!p.mtp_profile_file.empty()) pr["mtp_file"] = p.mtp_profile_file;
    if (!p.mtp_profile_map.empty()) pr["mtp_map"] = p.mtp_profile_map;
    if (p.stride_s) pr["stride_s"] = *p.stride_s;
    j["profile"] = pr;
  }
  if (!p.controller.empty()) j["controller"] = p.controller;
  if (p.contact_torque_Nm) j["contact_torque_Nm"] = *p.contact_torque_Nm;
  if (p.cycles > 0)
    j["cycles"] = p.cycles;
  else
    j["duration_s"] = p.duration_s;
  j["ramp_in_cycles"] = p.ramp_in_cycles;
  json ps = json::array();
  for (const PlannedPause& pp : p.pauses) {
    json o;
    if (pp.every_cycles > 0)
      o["every_cycles"] = pp.every_cycles;
    else
      o["at_cycle"] = pp.at_cycle;
    o["prompt"] = pp.prompt;
    ps.push_back(o);
  }
  j["pauses"] = ps;
  j["raw_samples"] = {{"full", p.raw.full},
                      {"first_cycles", p.raw.first_cycles},
                      {"every_cycles", p.raw.every_cycles},
                      {"last_cycles", p.raw.last_cycles},
                      {"flagged", p.raw.flagged}};
  json ts = json::array();
  for (const TrendRule& r : p.trends)
    ts.push_back({{"quantity", cycleQuantityName(r.quantity)},
                  {"joint", r.joint == Joint::Ankle ? "ankle" : "mtp"},
                  {"limit_fraction", r.limit_fraction},
                  {"baseline_cycles", r.baseline_cycles},
                  {"window_cycles", r.window_cycles},
                  {"confirm_cycles", r.confirm_cycles},
                  {"direction", r.direction > 0   ? "rise"
                                : r.direction < 0 ? "fall"
                                                  : "either"}});
  j["trends"] = ts;
  j["maintenance"] = {{"command_effort_rise", p.maintenance.command_effort_rise},
                      {"tracking_error_rise", p.maintenance.tracking_error_rise},
                      {"friction_rise", p.maintenance.friction_rise},
                      {"baseline_cycles", p.maintenance_baseline_cycles}};
  j["reidentify_every_cycles"] = p.reidentify_every_cycles;
  j["reidentify_excitation_s"] = p.reidentify_excitation_s;
  j["reidentify_max_iterations"] = p.reidentify_max_iterations;
  return j.dump(2);
}

namespace {

// One sample of both joints as a batch stores it (core/trial/store/sample_batch_codec.hpp: 41 words).
constexpr double kBytesPerSample = 328.0;
// One cycle's figures: two joint rows and the cycle row, with SQLite's overhead (measured on a
// 10,000-cycle run: docs/footwear.md).
constexpr double kBytesPerCycleFigures = 400.0;
// Flagged cycles cannot be known in advance: the estimate allows for 3 % of the cycles (the simulated
// 8-hour run of rrf-bench-durability, whose shoe softens by 20 %, flags 2.5 %).
constexpr double kFlaggedShare = 0.03;

}  // namespace

DurabilityDiskEstimate durabilityDiskEstimate(const DurabilityProtocol& p, std::uint64_t from, std::uint64_t to,
                                              double stride_s, double rate_hz) {
  DurabilityDiskEstimate e;
  const std::uint64_t n = to > from ? to - from : 0;
  if (p.raw.full) {
    e.raw_cycles = n;
  } else {
    for (std::uint64_t k = from; k < std::min(to, p.raw.first_cycles); ++k) ++e.raw_cycles;
    if (p.raw.every_cycles > 0) e.raw_cycles += n / p.raw.every_cycles;
    e.raw_cycles += std::min<std::uint64_t>(n, p.raw.last_cycles);
    if (p.raw.flagged) e.raw_cycles += static_cast<std::uint64_t>(std::ceil(kFlaggedShare * static_cast<double>(n)));
    e.raw_cycles = std::min(e.raw_cycles, n);
  }
  const double ramp = static_cast<double>(p.ramp_in_cycles) * stride_s * rate_hz;  // per segment, at least one
  e.bytes = (static_cast<double>(e.raw_cycles) * stride_s * rate_hz + ramp) * kBytesPerSample +
            static_cast<double>(n) * kBytesPerCycleFigures;
  return e;
}

}  // namespace rrf
