#include "trial_cli.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "common/units.hpp"
#include "common/version.hpp"
#include "control/paper_presets.hpp"
#include "reference/profile_csv.hpp"
#include "reference/ramp_in.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"
#include "trial_report.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::cli {
namespace {

constexpr const char* kUsage = R"(usage: rrf-trial <command> [options]

Runs closed-loop trials of the paper's controllers against the digital twin of the robotic running
foot, faster than real time, and reports RMSE in the paper's Table 3 layout.

commands:
  paper                  reproduce Table 3: PID and robust adaptive, 9 trials each, paper's sine and gains
  run                    run N trials of one controller on a reference or profile
  twin-params            print the twin parameters in use (JSON, the format --twin reads)

options (run; paper takes --trials, --duration, --twin, --format, --seed):
  --controller pid|adaptive   controller (default pid; gains: the paper's Table 2 / Table 1)
  --trials N                  number of trials, one seed each (default 9)
  --seed S                    seed of the first trial (default 1; trial i uses S + i)
  --duration SECONDS          trial length (default 30)
  --steady-start SECONDS      start of the steady-state window for RMSE (default min(5, duration/2))
  --rate HZ                   control rate, 100-5000 (default 1000)
  --profile FILE              gait profile CSV (default: the paper's sine, 25 deg at 1.157 Hz)
  --map SPEC                  column mapping, e.g. time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg
  --stride SECONDS            stride period for a %-of-cycle profile (same as stride= in --map)
  --mtp-profile FILE          a second profile for the MTP (e.g. the shipped synthetic one beside the real ankle)
  --mtp-map SPEC              its column mapping (its stride defaults to --stride)
  --joint ankle|mtp|both      joints to run (default: every joint the reference has; the sine drives the ankle)
  --ramp SECONDS              smooth ramp-in from rest (default 0 for the sine, as in the paper; 1 for profiles)
  --boundary-layer DEG_S      adaptive: replace sign(z2) by a boundary layer of this width (default 0 = sign)
  --twin FILE                 twin parameter file (default: the calibrated twin, resources/twin/default-twin.json)
  --format text|json          output format (default text)
  --help, --version
)";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double parseNumber(const std::string& opt, const std::string& v, double lo, double hi) {
  double x = 0.0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(x))
    throw UsageError(opt + ": expected a number, got '" + v + "'");
  if (x < lo || x > hi) {
    std::ostringstream s;
    s << opt << ": " << v << " is outside the accepted range " << lo << " to " << hi;
    throw UsageError(s.str());
  }
  return x;
}

std::uint64_t parseWhole(const std::string& opt, const std::string& v, std::uint64_t lo, std::uint64_t hi) {
  std::uint64_t x = 0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size())
    throw UsageError(opt + ": expected a whole number, got '" + v + "'");
  if (x < lo || x > hi)
    throw UsageError(opt + ": " + v + " is outside the accepted range " + std::to_string(lo) + " to " +
                     std::to_string(hi));
  return x;
}

struct Options {
  std::string command;
  std::map<std::string, std::string> values;
  bool has(const std::string& k) const { return values.count(k) != 0; }
  const std::string& get(const std::string& k) const { return values.at(k); }
};

Options parseOptions(const std::vector<std::string>& args) {
  static const std::map<std::string, std::vector<std::string>> allowed = {
      {"paper", {"--trials", "--duration", "--twin", "--format", "--seed", "--steady-start"}},
      {"run",
       {"--controller", "--trials", "--seed", "--duration", "--steady-start", "--rate", "--profile", "--map",
        "--stride", "--mtp-profile", "--mtp-map", "--joint", "--ramp", "--boundary-layer", "--twin", "--format"}},
      {"twin-params", {"--twin"}},
  };
  Options o;
  if (args.empty()) throw UsageError("no command given");
  o.command = args[0];
  const auto it = allowed.find(o.command);
  if (it == allowed.end()) throw UsageError("unknown command '" + o.command + "' (expected paper, run or twin-params)");
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    bool known = false;
    for (const auto& k : it->second) known = known || k == a;
    if (!known) throw UsageError("'" + a + "' is not an option of '" + o.command + "'");
    if (i + 1 >= args.size()) throw UsageError(a + ": missing its value");
    o.values[a] = args[++i];
  }
  return o;
}

struct Plan {
  ReportHeader header;
  std::vector<ControllerKind> controllers;
  std::array<std::shared_ptr<const Reference>, kJointCount> references{};
  RigTwinParams twin;
  double boundary_layer_rad_s = 0.0;
  std::uint64_t trials = 9;
  std::uint64_t first_seed = 1;
  bool json = false;
};

Plan makePlan(const Options& o) {
  Plan p;
  p.header.software = std::string("RRF Workbench ") + kVersion;
  p.header.twin = "calibrated default";
  if (o.has("--twin")) {
    p.twin = loadTwinParamsFile(o.get("--twin"));
    p.header.twin = o.get("--twin");
  }
  if (o.has("--format")) {
    const auto& f = o.get("--format");
    if (f != "text" && f != "json") throw UsageError("--format: expected text or json, got '" + f + "'");
    p.json = f == "json";
  }
  p.trials = o.has("--trials") ? parseWhole("--trials", o.get("--trials"), 1, 1000) : 9;
  p.first_seed = o.has("--seed") ? parseWhole("--seed", o.get("--seed"), 0, 1ull << 62) : 1;
  p.header.duration_s = o.has("--duration") ? parseNumber("--duration", o.get("--duration"), 0.01, 86400.0) : 30.0;
  p.header.steady_start_s = o.has("--steady-start")
                                ? parseNumber("--steady-start", o.get("--steady-start"), 0.0, p.header.duration_s)
                                : std::min(5.0, p.header.duration_s / 2.0);
  if (p.header.steady_start_s >= p.header.duration_s)
    throw UsageError("--steady-start must be before the end of the trial (" + std::to_string(p.header.duration_s) +
                     " s)");
  p.header.control_rate_hz = o.has("--rate") ? parseNumber("--rate", o.get("--rate"), 100.0, 5000.0) : 1000.0;
  for (std::uint64_t i = 0; i < p.trials; ++i) p.header.seeds.push_back(p.first_seed + i);

  if (o.command == "paper") {
    p.controllers = {ControllerKind::Pid, ControllerKind::Adaptive};
  } else {
    const std::string c = o.has("--controller") ? o.get("--controller") : "pid";
    const auto kind = parseControllerKind(c);
    if (!kind) throw UsageError("--controller: expected pid or adaptive, got '" + c + "'");
    p.controllers = {*kind};
  }
  if (o.has("--boundary-layer"))
    p.boundary_layer_rad_s = degToRad(parseNumber("--boundary-layer", o.get("--boundary-layer"), 0.0, 1000.0));

  std::array<bool, kJointCount> wanted{true, true};
  if (o.has("--joint")) {
    const auto& j = o.get("--joint");
    if (j == "ankle")
      wanted = {true, false};
    else if (j == "mtp")
      wanted = {false, true};
    else if (j != "both")
      throw UsageError("--joint: expected ankle, mtp or both, got '" + j + "'");
  }

  if (!o.has("--profile")) {
    if (o.has("--map") || o.has("--stride") || o.has("--mtp-profile") || o.has("--mtp-map"))
      throw UsageError("--map, --stride, --mtp-profile and --mtp-map need --profile");
    if (!wanted[0]) throw UsageError("the paper's sine drives the ankle; give --profile to run the MTP");
    const double ramp_s = o.has("--ramp") ? parseNumber("--ramp", o.get("--ramp"), 0.0, 60.0) : 0.0;
    std::shared_ptr<const Reference> sine = std::make_shared<SineReference>(paperSine());
    if (ramp_s > 0.0) sine = std::make_shared<RampIn>(sine, ramp_s, 0.0);
    p.references[0] = sine;
    p.header.is_paper_sine = ramp_s == 0.0;
    p.header.reference = "paper sine, 25 deg sin(2 pi 1.157 Hz t)" +
                         (ramp_s > 0.0 ? ", ramp-in " + std::to_string(ramp_s) + " s" : std::string());
    return p;
  }
  ColumnMapping map = o.has("--map") ? parseColumnMapping(o.get("--map")) : ColumnMapping{};
  if (o.has("--stride")) map.stride_period_s = parseNumber("--stride", o.get("--stride"), 0.05, 60.0);
  const GaitProfile profile = loadGaitProfileCsv(o.get("--profile"), map);
  const double ramp_s = o.has("--ramp") ? parseNumber("--ramp", o.get("--ramp"), 0.0, 60.0) : 1.0;
  for (Joint j : kAllJoints) {
    if (!wanted[jointIndex(j)] || !profile.hasJoint(j)) continue;
    std::shared_ptr<const Reference> r = profile.joint(j);
    // Start at rest at the profile's first angle: the operator homes the joint there before a trial.
    if (ramp_s > 0.0) r = std::make_shared<RampIn>(r, ramp_s, r->at(0.0).angle_rad);
    p.references[jointIndex(j)] = r;
  }
  if (o.has("--mtp-map") && !o.has("--mtp-profile")) throw UsageError("--mtp-map needs --mtp-profile");
  std::string mtp_note;
  if (o.has("--mtp-profile") && wanted[jointIndex(Joint::Mtp)]) {
    ColumnMapping mm = o.has("--mtp-map") ? parseColumnMapping(o.get("--mtp-map")) : ColumnMapping{};
    if (mm.stride_period_s == 0.0) mm.stride_period_s = map.stride_period_s;
    const GaitProfile mtp = loadGaitProfileCsv(o.get("--mtp-profile"), mm);
    if (!mtp.hasJoint(Joint::Mtp)) throw UsageError("--mtp-profile " + o.get("--mtp-profile") + ": no MTP column mapped");
    std::shared_ptr<const Reference> r = mtp.joint(Joint::Mtp);
    if (ramp_s > 0.0) r = std::make_shared<RampIn>(r, ramp_s, r->at(0.0).angle_rad);
    p.references[jointIndex(Joint::Mtp)] = r;
    std::ostringstream d;
    d << "; MTP: " << o.get("--mtp-profile") << " (cycle " << mtp.periodS() << " s)";
    if (std::abs(mtp.periodS() - profile.periodS()) > 1e-9) d << " - its cycle differs from the ankle's";
    mtp_note = d.str();
  }
  if (!p.references[0] && !p.references[1])
    throw UsageError("--joint " + (o.has("--joint") ? o.get("--joint") : std::string("both")) +
                     ": the profile has no such joint column");
  std::ostringstream d;
  d << o.get("--profile") << " (" << profile.pointCount() << " points, cycle " << profile.periodS() << " s"
    << (profile.hasContact() ? ", with contact phases" : "") << (o.has("--map") ? ", map " + o.get("--map") : "")
    << ")";
  p.header.reference = d.str() + mtp_note;
  return p;
}

int execute(const Plan& p, std::ostream& out, std::ostream& err) {
  std::vector<ReportRow> rows;
  for (ControllerKind kind : p.controllers) {
    for (Joint j : kAllJoints) {
      if (!p.references[jointIndex(j)]) continue;
      ReportRow row;
      row.controller = kind;
      row.joint = j;
      rows.push_back(row);
    }
    for (std::uint64_t seed : p.header.seeds) {
      SimTrialConfig cfg;
      cfg.controller = kind;
      cfg.twin = p.twin;
      cfg.duration_s = p.header.duration_s;
      cfg.steady_start_s = p.header.steady_start_s;
      cfg.control_rate_hz = p.header.control_rate_hz;
      cfg.seed = seed;
      for (Joint j : kAllJoints) {
        if (!p.references[jointIndex(j)]) continue;
        JointTrialSetup s{p.references[jointIndex(j)], pidFromPaper(), adaptiveFromPaper()};
        s.adaptive.boundary_layer_rad_s = p.boundary_layer_rad_s;
        cfg.joints[jointIndex(j)] = s;
      }
      const SimTrialResult r = runSimTrial(cfg);
      for (const auto& jr : r.joints) {
        for (auto& row : rows) {
          if (row.controller != kind || row.joint != jr.joint) continue;
          row.trials.push_back(jr.metrics);
          row.unstable.push_back(jr.unstable);
          if (kind == ControllerKind::Adaptive) {
            row.final_estimates.push_back(jr.final_estimates);
            row.psi_at_upper_bound_fraction.push_back(jr.psi_at_upper_bound_fraction);
          }
          row.reference_range_rad = jr.metrics.range_rad;
          if (jr.unstable)
            err << "rrf-trial: " << controllerName(kind) << " trial seed " << seed << " on the " << jointName(jr.joint)
                << " became unstable at t = " << jr.unstable_at_s << " s (tracking error beyond 45 deg); stopped\n";
        }
      }
    }
  }
  if (p.json) {
    writeJson(out, p.header, rows);
  } else {
    writeTable3Text(out, p.header, rows);
    writeAdaptiveNote(out, rows);
  }
  for (const auto& row : rows)
    for (bool u : row.unstable)
      if (u) return 1;
  return 0;
}

}  // namespace

int runTrialCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (!args.empty() && (args[0] == "--help" || args[0] == "-h" || args[0] == "help")) {
    out << kUsage;
    return 0;
  }
  if (!args.empty() && args[0] == "--version") {
    out << "rrf-trial (RRF Workbench) " << kVersion << "\n";
    return 0;
  }
  try {
    const Options o = parseOptions(args);
    if (o.command == "twin-params") {
      const RigTwinParams t = o.has("--twin") ? loadTwinParamsFile(o.get("--twin")) : RigTwinParams{};
      out << twinParamsToJson(t);
      return 0;
    }
    return execute(makePlan(o), out, err);
  } catch (const UsageError& e) {
    err << "rrf-trial: " << e.what() << "\n(rrf-trial --help lists the commands and options)\n";
    return 2;
  } catch (const ProfileError& e) {
    err << "rrf-trial: profile: " << e.what() << "\n";
    return 1;
  } catch (const TwinParamsError& e) {
    err << "rrf-trial: twin parameters: " << e.what() << "\n";
    return 1;
  } catch (const std::invalid_argument& e) {
    err << "rrf-trial: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    err << "rrf-trial: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace rrf::cli
