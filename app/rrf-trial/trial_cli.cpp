#include "trial_cli.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "can/candump_log.hpp"
#include "canopen/frame_text.hpp"
#include "common/units.hpp"
#include "common/version.hpp"
#include "control/paper_presets.hpp"
#include "engine/io_fault.hpp"
#include "engine_trial.hpp"
#include "reference/contact_torque.hpp"
#include "reference/profile_csv.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"
#include "trial/trial_export.hpp"
#include "trial/trial_metadata.hpp"
#include "trial_report.hpp"
#include "twin/twin_params_file.hpp"
#include "workspace_commands.hpp"

namespace rrf::cli {
namespace {

constexpr const char* kUsage = R"(usage: rrf-trial <command> [options]

Runs closed-loop trials of the paper's controllers against the digital twin of the robotic running
foot, faster than real time, and reports RMSE in the paper's Table 3 layout.

Every trial runs through the real-time engine's control cycle (the same as the workbench's), on a
simulated clock unless the rig is real (--bus socketcan).

commands:
  paper                  reproduce Table 3: PID and robust adaptive, 9 trials each, paper's sine and gains
  paper --ablation       the adaptive law taken apart: PID, the default law, literal (Eqs. 12-16 as printed),
                         projection at the former bounds, no adaptation, delta = 0 (also with run and --format json)
  run                    run N trials of one controller on a reference or profile
  twin-params            print the twin parameters in use (JSON, the format --twin reads)

workspace commands (FILE: the SQLite workspace the GUI uses; ID: a trial id as `list` shows it):
  run ... --workspace FILE    also save every trial: run on the real-time engine (simulated clock) and
                              recorded with every sample, event and the full configuration
      [--operator NAME] [--footwear ID] [--notes TEXT] [--tag T]...   what to store with each trial
  list --workspace FILE [--format text|json|csv]
  show --workspace FILE ID [--format text|json]
  compare --workspace FILE ID... [--group-by controller|footwear|tag|none] [--baseline ID]
          [--steady-start SECONDS] [--format text|json|csv] [--units deg|rad]
                              Table 3 per group (mean, sample SD, % of range, contact/swing RMSE) and each
                              trial's deviation from the baseline (default: the golden trial, if any)
  export --workspace FILE ID --csv OUT [--units si|deg]        every channel of every sample
  export --workspace FILE ID... --report OUT.html [--group-by ...] [--baseline ID]
                              comparison table, RMSE bar charts and gait-cycle mean +- SD (inline SVG)
  golden --workspace FILE ID  mark the golden baseline (one per workspace); golden --workspace FILE --clear

the CAN path:
  run ... --bus twin|virtual|socketcan   the rig: the in-process twin (default), the twin as two simulated
                              CiA 402 drives on an in-process virtual CAN bus, or drives on a SocketCAN
                              interface (real drives, or rrf-simdrive on vcan; the engine then runs in real time)
      [--iface NAME]          the SocketCAN interface (default can0)
      [--can-log FILE]        record the bus traffic in candump -L format (one trial)
      [--sdo-timeout-ms MS]   the master's SDO timeout per try (default 300; slow drives answer in 20-200 ms)
      [--sdo-retries N]       SDO retries at bring-up (default 2)
      [--boot-timeout-ms MS]  wait for a drive's boot-up after NMT reset communication, per try (default 500)
      [--nmt-retries N]       reset communication sent again when no boot-up came (default 2)
      [--bring-up-log FILE]   write every drive's bring-up, a step per line with its duration ("-": stderr)
  can-replay FILE [--format text|summary]   decode a candump -L log frame by frame (NMT, SDO, PDO, EMCY...)

options (run; paper takes --trials, --duration, --twin, --format, --seed, --steady-start and the adaptive options):
  --controller pid|adaptive   controller (default pid; gains: the paper's Table 2 / Table 1)
  --mode position|torque|hybrid   position (default); torque: the joint torque follows the profile's synthetic
                              contact torque; hybrid: position in swing, torque in contact (as the workbench)
  --contact-torque NM         torque and hybrid modes: peak of the synthetic half-sine contact torque (default 5)
  --reentry SECONDS           hybrid: after each toe-off the angle reference is blended in again from the
                              measured angle over this time (default 0.15; 0: none)
  --adaptation literal|projection|desired-compensation   the adaptive law's update (default: desired-compensation,
                              docs/adaptive-law.md; projection: the former law at its former bounds)
  --psi-bounds MIN,MAX        adaptive: psi^'s projection bounds in multiples of psi_0 (e.g. 0.5,1.2)
  --dead-zone DEG_S           adaptive: dead zone on z2 of the update laws (0: none)
  --delta-scale X             adaptive: delta (psi adaptation gain) times X (0: no psi adaptation)
  --command-unit NM           how the paper's gains are read: 1 command unit = NM at the proximal pulley
                              (default 0.1, docs/paper-units.md)
  --angle-unit deg|rad        ... its output-side angles (default deg)
  --xi-unit deg|rad           ... its proximal signals xi (default rad)
  --trials N                  number of trials, one seed each (default 9)
  --seed S                    seed of the first trial (default 1; trial i uses S + i)
  --duration SECONDS          trial length (default 30)
  --steady-start SECONDS      start of the steady-state window for RMSE (default min(5, duration/2))
  --rate HZ                   control rate, 100-5000 (default 1000); a CAN rig (--bus virtual|socketcan) needs
                              200-5000 at a period the drives' 0x60C2 holds (200, 250, 400, 500, 1000, 2000,
                              2500, 4000, 5000); the adaptive law tracks like the paper from about 1000 up
                              (docs/rig-setup.md, "Control rate", has the measured table)
  --profile FILE              gait profile CSV (default: the paper's sine, 25 deg at 1.157 Hz)
  --map SPEC                  column mapping, e.g. time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg
  --stride SECONDS            stride period for a %-of-cycle profile (same as stride= in --map)
  --mtp-profile FILE          a second profile for the MTP (e.g. the shipped synthetic one beside the real ankle)
  --mtp-map SPEC              its column mapping (its stride defaults to --stride)
  --joint ankle|mtp|both      joints to run (default: every joint the reference has; the sine drives the ankle)
  --ramp SECONDS              the engine's ramp-in from the measured angle (default 0 for the sine, as in the
                              paper; 1 for profiles)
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
  std::vector<std::string> positional;  // trial ids
  std::vector<std::string> tags;        // --tag, repeatable
  bool has(const std::string& k) const { return values.count(k) != 0; }
  const std::string& get(const std::string& k) const { return values.at(k); }
};

Options parseOptions(const std::vector<std::string>& args) {
  static const std::map<std::string, std::vector<std::string>> allowed = {
      {"paper",
       {"--trials", "--duration", "--twin", "--format", "--seed", "--steady-start", "--ablation", "--adaptation",
        "--psi-bounds", "--dead-zone", "--delta-scale", "--boundary-layer", "--command-unit", "--xi-unit",
        "--angle-unit"}},
      {"run",
       {"--controller",
        "--trials",
        "--seed",
        "--duration",
        "--steady-start",
        "--rate",
        "--profile",
        "--map",
        "--stride",
        "--mtp-profile",
        "--mtp-map",
        "--joint",
        "--ramp",
        "--mode",
        "--contact-torque",
        "--reentry",
        "--boundary-layer",
        "--adaptation",
        "--psi-bounds",
        "--dead-zone",
        "--delta-scale",
        "--ablation",
        "--command-unit",
        "--xi-unit",
        "--angle-unit",
        "--twin",
        "--format",
        "--workspace",
        "--operator",
        "--footwear",
        "--notes",
        "--tag",
        "--bus",
        "--iface",
        "--can-log",
        "--sdo-timeout-ms",
        "--sdo-retries",
        "--boot-timeout-ms",
        "--nmt-retries",
        "--bring-up-log"}},
      {"can-replay", {"--format"}},
      {"twin-params", {"--twin"}},
      {"list", {"--workspace", "--format"}},
      {"show", {"--workspace", "--format"}},
      {"compare", {"--workspace", "--group-by", "--baseline", "--steady-start", "--format", "--units"}},
      {"export", {"--workspace", "--csv", "--report", "--units", "--group-by", "--baseline", "--steady-start"}},
      {"golden", {"--workspace", "--clear"}},
  };
  static const std::vector<std::string> takes_ids = {"show", "compare", "export", "golden", "can-replay"};
  Options o;
  if (args.empty()) throw UsageError("no command given");
  o.command = args[0];
  const auto it = allowed.find(o.command);
  if (it == allowed.end())
    throw UsageError("unknown command '" + o.command +
                     "' (expected paper, run, twin-params, list, show, compare, export, golden or can-replay)");
  const bool ids = std::find(takes_ids.begin(), takes_ids.end(), o.command) != takes_ids.end();
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (ids && !a.empty() && a[0] != '-') {
      o.positional.push_back(a);
      continue;
    }
    if (a == "--clear" && o.command == "golden") {
      o.values[a] = "1";
      continue;
    }
    bool known = false;
    for (const auto& k : it->second) known = known || k == a;
    if (!known) throw UsageError("'" + a + "' is not an option of '" + o.command + "'");
    if (a == "--ablation") {  // a flag
      o.values[a] = "1";
      continue;
    }
    if (i + 1 >= args.size()) throw UsageError(a + ": missing its value");
    if (a == "--tag")
      o.tags.push_back(args[++i]);
    else
      o.values[a] = args[++i];
  }
  if (o.command != "run" && o.command != "paper" && o.command != "twin-params" && o.command != "can-replay" &&
      !o.has("--workspace"))
    throw UsageError("'" + o.command + "' needs --workspace FILE");
  if (o.command == "run" && !o.has("--workspace"))
    for (const char* k : {"--operator", "--footwear", "--notes"})
      if (o.has(k)) throw UsageError(std::string(k) + " needs --workspace (it is stored with the saved trial)");
  if (o.command == "run" && !o.has("--workspace") && !o.tags.empty())
    throw UsageError("--tag needs --workspace (it is stored with the saved trial)");
  return o;
}

// One column of a report: a controller with its gains. `paper` runs PID and the adaptive law; the
// ablation adds the adaptive law's variants, each a change to the adaptive gains of every joint.
struct Arm {
  std::string label;        // the column title
  std::string description;  // what differs, in words
  ControllerKind kind = ControllerKind::Pid;
  std::function<void(AdaptiveGains&)> adapt;  // empty: the plan's adaptive gains as they are
};

struct Plan {
  ReportHeader header;
  std::vector<Arm> arms;
  bool ablation = false;
  PidGains pid;            // Table 2 in SI (in the --command-unit / --angle-unit reading)
  AdaptiveGains adaptive;  // Table 1 with the chosen variant and bounds (the rate's filters applied per trial)
  std::array<std::shared_ptr<const Reference>, kJointCount> references{};
  RigTwinParams twin;
  ControlMode mode = ControlMode::Position;
  std::optional<double> hybrid_reentry_s;  // --reentry
  double ramp_in_s = 0.0;  // the engine's ramp-in from the measured angle (0: none, as the paper's sine)
  // Torque and hybrid modes: each joint's torque reference (a profile's contact phases).
  std::array<std::shared_ptr<const TorqueReference>, kJointCount> torque_references{};
  std::uint64_t trials = 9;
  std::uint64_t first_seed = 1;
  bool json = false;
  // For trials saved into a workspace.
  std::string workspace;
  // --bus / --iface / --can-log: the rig (default: the in-process twin).
  hw::RigKind bus = hw::RigKind::Twin;
  std::string iface = "can0";
  std::string can_log;
  hw::MasterTimeouts master_timeouts;
  std::string bring_up_log;  // --bring-up-log: a file, or "-" for stderr
  TrialContext context;      // operator, footwear, notes, tags, profile name and hash, reference period
};

// The adaptive law of a run: the recommended law (robustAdaptiveFromPaper) or the variant --adaptation
// names, with the bounds and dead zone the options give.
// --command-unit, --xi-unit, --angle-unit: how the paper's gains are read (paper_presets.hpp).
PaperUnitConvention unitsFrom(const Options& o) {
  PaperUnitConvention c;
  if (o.has("--command-unit")) c.command_unit_Nm = parseNumber("--command-unit", o.get("--command-unit"), 1e-4, 100.0);
  const auto unit = [&](const char* opt, bool& degrees) {
    if (!o.has(opt)) return;
    const std::string& v = o.get(opt);
    if (v != "deg" && v != "rad") throw UsageError(std::string(opt) + ": expected deg or rad, got '" + v + "'");
    degrees = v == "deg";
  };
  unit("--xi-unit", c.xi_in_degrees);
  unit("--angle-unit", c.angles_in_degrees);
  return c;
}

AdaptiveGains adaptiveGainsFrom(const Options& o) {
  const PaperUnitConvention units = unitsFrom(o);
  AdaptiveGains g = robustAdaptiveFromPaper(PaperAdaptiveTable{}, units);
  if (o.has("--adaptation")) {
    const auto v = parseAdaptationVariant(o.get("--adaptation"));
    if (!v)
      throw UsageError("--adaptation: expected literal, projection or desired-compensation, got '" +
                       o.get("--adaptation") + "'");
    if (*v == AdaptationVariant::Literal)
      g = literalAdaptiveFromPaper(PaperAdaptiveTable{}, units);
    else if (*v == AdaptationVariant::Projection)
      g = legacyAdaptiveFromPaper(PaperAdaptiveTable{}, units);
    g.variant = *v;
  }
  if (o.has("--psi-bounds")) {
    const std::string& v = o.get("--psi-bounds");
    const auto comma = v.find(',');
    if (comma == std::string::npos)
      throw UsageError("--psi-bounds: expected MIN,MAX (multiples of psi_0), got '" + v + "'");
    const double lo = parseNumber("--psi-bounds", v.substr(0, comma), 0.01, 1000.0);
    const double hi = parseNumber("--psi-bounds", v.substr(comma + 1), 0.01, 1000.0);
    if (!(lo <= 1.0 && 1.0 <= hi)) throw UsageError("--psi-bounds: MIN <= 1 <= MAX (psi_0 must lie within them)");
    g.lower.psi = lo * g.initial.psi;
    g.upper.psi = hi * g.initial.psi;
  }
  if (o.has("--dead-zone")) g.dead_zone_rad_s = degToRad(parseNumber("--dead-zone", o.get("--dead-zone"), 0.0, 1000.0));
  if (o.has("--delta-scale")) g.delta *= parseNumber("--delta-scale", o.get("--delta-scale"), 0.0, 1000.0);
  if (o.has("--boundary-layer"))
    g.boundary_layer_rad_s = degToRad(parseNumber("--boundary-layer", o.get("--boundary-layer"), 0.0, 1000.0));
  if (auto why = validate(g, 1000.0)) throw UsageError(*why);
  return g;
}

// The ablation of the adaptive law: what each part contributes, against the PID.
std::vector<Arm> ablationArms(const AdaptiveGains& recommended, const PaperUnitConvention& units) {
  std::vector<Arm> arms;
  arms.push_back(Arm{"pid", "PID, Table 2", ControllerKind::Pid, {}});
  arms.push_back(
      Arm{"adaptive",
          std::string("robust adaptive, the default law (") + adaptationVariantName(recommended.variant) + ")",
          ControllerKind::Adaptive,
          {}});
  arms.push_back(Arm{"literal", "Eqs. 12-16 as printed: no projection, no dead zone", ControllerKind::Adaptive,
                     [units](AdaptiveGains& g) {
                       const AdaptiveGains l = literalAdaptiveFromPaper(PaperAdaptiveTable{}, units);
                       g.variant = l.variant;
                       g.lower = l.lower;
                       g.upper = l.upper;
                       g.dead_zone_rad_s = 0.0;
                       g.sigma_theta_per_s = l.sigma_theta_per_s;
                     }});
  arms.push_back(Arm{"projection-old", "projection at the former bounds (psi^ in [psi_0/2, 1.2 psi_0])",
                     ControllerKind::Adaptive, [units](AdaptiveGains& g) {
                       const AdaptiveGains l = legacyAdaptiveFromPaper(PaperAdaptiveTable{}, units);
                       g.variant = l.variant;
                       g.lower = l.lower;
                       g.upper = l.upper;
                       g.dead_zone_rad_s = l.dead_zone_rad_s;
                       g.sigma_theta_per_s = l.sigma_theta_per_s;
                     }});
  arms.push_back(Arm{"no-adaptation", "estimates fixed at psi_0, H_0, b_0, theta_0 (no update, no leakage)",
                     ControllerKind::Adaptive, [](AdaptiveGains& g) {
                       g.delta = g.mu = g.rho = 0.0;
                       g.gamma = {0.0, 0.0, 0.0};
                       g.sigma_psi_per_s = g.sigma_b_per_s = g.sigma_H_per_s = 0.0;
                       g.sigma_theta_per_s = {0.0, 0.0, 0.0};
                     }});
  arms.push_back(Arm{"delta=0", "the default law without psi adaptation (delta = 0)", ControllerKind::Adaptive,
                     [](AdaptiveGains& g) { g.delta = 0.0; }});
  return arms;
}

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
  if (o.has("--workspace")) {
    p.workspace = o.get("--workspace");
    if (o.has("--operator")) p.context.operator_name = o.get("--operator");
    if (o.has("--footwear")) p.context.footwear_id = o.get("--footwear");
    if (o.has("--notes")) p.context.notes = o.get("--notes");
    p.context.tags = o.tags;
    p.header.workspace = p.workspace;
  }
  for (std::uint64_t i = 0; i < p.trials; ++i) p.header.seeds.push_back(p.first_seed + i);
  if (o.has("--bus")) {
    const auto k = hw::parseRigKind(o.get("--bus"));
    if (!k) throw UsageError("--bus: expected twin, virtual or socketcan, got '" + o.get("--bus") + "'");
    p.bus = *k;
  }
  if (o.has("--iface")) {
    if (p.bus != hw::RigKind::SocketCan) throw UsageError("--iface needs --bus socketcan");
    p.iface = o.get("--iface");
  }
  if (o.has("--can-log")) {
    if (p.bus == hw::RigKind::Twin) throw UsageError("--can-log needs a CAN rig: --bus virtual or --bus socketcan");
    if (p.trials != 1) throw UsageError("--can-log records one trial: give --trials 1");
    p.can_log = o.get("--can-log");
  }
  const auto canOnly = [&](const char* opt) {
    if (p.bus == hw::RigKind::Twin)
      throw UsageError(std::string(opt) + " needs a CAN rig: --bus virtual or --bus socketcan");
  };
  // The master's bring-up timing: option, range, and where it goes.
  const auto whole = [&](const char* opt, std::uint64_t lo, std::uint64_t hi) -> std::optional<std::uint64_t> {
    if (!o.has(opt)) return std::nullopt;
    canOnly(opt);
    return parseWhole(opt, o.get(opt), lo, hi);
  };
  if (const auto v = whole("--sdo-timeout-ms", 1, 10000))
    p.master_timeouts.sdo_timeout_ms = static_cast<std::uint16_t>(*v);
  if (const auto v = whole("--sdo-retries", 0, 10)) p.master_timeouts.sdo_retries = static_cast<std::uint8_t>(*v);
  if (const auto v = whole("--boot-timeout-ms", 1, 60000))
    p.master_timeouts.boot_timeout_ms = static_cast<std::uint16_t>(*v);
  if (const auto v = whole("--nmt-retries", 0, 10)) p.master_timeouts.nmt_reset_retries = static_cast<std::uint8_t>(*v);
  if (o.has("--bring-up-log")) {
    canOnly("--bring-up-log");
    p.bring_up_log = o.get("--bring-up-log");
  }
  if (p.bus != hw::RigKind::Twin) p.header.twin += std::string(" (rig: --bus ") + hw::rigKindName(p.bus) + ")";

  p.adaptive = adaptiveGainsFrom(o);
  p.pid = pidFromPaper(PaperPidTable{}, unitsFrom(o));
  if (o.has("--command-unit") || o.has("--xi-unit") || o.has("--angle-unit")) {
    const PaperUnitConvention u = unitsFrom(o);
    std::ostringstream units;
    units << "; paper units read as: command unit " << u.command_unit_Nm << " N m, angles in "
          << (u.angles_in_degrees ? "deg" : "rad") << ", xi in " << (u.xi_in_degrees ? "deg" : "rad");
    p.header.twin += units.str();
  }
  p.ablation = o.has("--ablation");
  if (p.ablation) {
    if (o.has("--controller")) throw UsageError("--ablation runs every controller: leave out --controller");
    p.arms = ablationArms(p.adaptive, unitsFrom(o));
  } else if (o.command == "paper") {
    p.arms = {Arm{"pid", "Table 2", ControllerKind::Pid, {}}, Arm{"adaptive", "Table 1", ControllerKind::Adaptive, {}}};
  } else {
    const std::string c = o.has("--controller") ? o.get("--controller") : "pid";
    const auto kind = parseControllerKind(c);
    if (!kind) throw UsageError("--controller: expected pid or adaptive, got '" + c + "'");
    p.arms = {Arm{c, c == "pid" ? "Table 2" : "Table 1", *kind, {}}};
  }
  if (o.has("--mode")) {
    const auto m = parseControlMode(o.get("--mode"));
    if (!m) throw UsageError("--mode: expected position, torque or hybrid, got '" + o.get("--mode") + "'");
    p.mode = *m;
  }
  p.header.mode = p.mode;
  if (o.has("--reentry")) {
    if (p.mode != ControlMode::Hybrid) throw UsageError("--reentry needs --mode hybrid");
    p.hybrid_reentry_s = parseNumber("--reentry", o.get("--reentry"), 0.0, 1.0);
  }
  if (o.has("--contact-torque") && p.mode == ControlMode::Position)
    throw UsageError("--contact-torque needs --mode torque or --mode hybrid");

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
    if (p.mode != ControlMode::Position)
      throw UsageError(std::string("--mode ") + modeName(p.mode) +
                       " needs a profile with contact phases (--profile): the paper's sine has none");
    const double ramp_s = o.has("--ramp") ? parseNumber("--ramp", o.get("--ramp"), 0.0, 60.0) : 0.0;
    p.ramp_in_s = ramp_s;
    p.references[0] = std::make_shared<SineReference>(paperSine());
    p.header.is_paper_sine = ramp_s == 0.0;
    p.header.reference = "paper sine, 25 deg sin(2 pi 1.157 Hz t)" +
                         (ramp_s > 0.0 ? ", ramp-in " + std::to_string(ramp_s) + " s" : std::string());
    const SineParams sp = paperSine();
    std::ostringstream def;
    def << std::setprecision(17) << "sine amplitude_rad=" << sp.amplitude_rad << " frequency_hz=" << sp.frequency_hz
        << " offset_rad=" << sp.offset_rad << " ramp_s=" << ramp_s;
    p.context.profile_name = "paper sine (built-in)";
    p.context.profile_hash = profileHashOfDefinition(def.str());
    p.context.reference_period_s = 1.0 / sp.frequency_hz;
    return p;
  }
  ColumnMapping map = o.has("--map") ? parseColumnMapping(o.get("--map")) : ColumnMapping{};
  if (o.has("--stride")) {
    const double stride_s = parseNumber("--stride", o.get("--stride"), 0.05, 60.0);
    // As the workbench's Stride box: a mapping that carries its own stride is not overridden silently.
    if (map.stride_period_s > 0.0 && map.stride_period_s != stride_s)
      throw UsageError("--stride " + o.get("--stride") + " contradicts the stride= in --map; give one of them");
    map.stride_period_s = stride_s;
  }
  const GaitProfile profile = loadGaitProfileCsv(o.get("--profile"), map);
  // The joint starts at rest at the profile's first angle (the operator homes it there before a
  // trial); the engine ramps the reference in from the measured angle over --ramp.
  p.ramp_in_s = o.has("--ramp") ? parseNumber("--ramp", o.get("--ramp"), 0.0, 60.0) : 1.0;
  const double contact_torque_Nm =
      o.has("--contact-torque") ? parseNumber("--contact-torque", o.get("--contact-torque"), 0.0, 100.0) : 5.0;
  // Torque and hybrid modes: the workbench's torque reference, a SYNTHETIC half-sine plantarflexion
  // moment over each contact phase of the joint's own profile.
  const auto torqueFor = [&](Joint j, const ProfileJointReference& r, const std::string& file) {
    if (p.mode == ControlMode::Position) return;
    auto tq = syntheticContactTorque(r, contact_torque_Nm);
    if (!tq)
      throw UsageError(std::string("--mode ") + modeName(p.mode) + ": " + file + " has no contact phases for the " +
                       std::string(jointName(j)) + " (map a contact= column)");
    p.torque_references[jointIndex(j)] = tq;
  };
  for (Joint j : kAllJoints) {
    if (!wanted[jointIndex(j)] || !profile.hasJoint(j)) continue;
    p.references[jointIndex(j)] = profile.joint(j);
    torqueFor(j, *profile.joint(j), o.get("--profile"));
  }
  if (o.has("--mtp-map") && !o.has("--mtp-profile")) throw UsageError("--mtp-map needs --mtp-profile");
  std::string mtp_note;
  if (o.has("--mtp-profile") && wanted[jointIndex(Joint::Mtp)]) {
    ColumnMapping mm = o.has("--mtp-map") ? parseColumnMapping(o.get("--mtp-map")) : ColumnMapping{};
    if (mm.stride_period_s == 0.0) mm.stride_period_s = map.stride_period_s;
    const GaitProfile mtp = loadGaitProfileCsv(o.get("--mtp-profile"), mm);
    if (!mtp.hasJoint(Joint::Mtp))
      throw UsageError("--mtp-profile " + o.get("--mtp-profile") + ": no MTP column mapped");
    p.references[jointIndex(Joint::Mtp)] = mtp.joint(Joint::Mtp);
    torqueFor(Joint::Mtp, *mtp.joint(Joint::Mtp), o.get("--mtp-profile"));
    std::ostringstream d;
    d << "; MTP: " << o.get("--mtp-profile") << " (cycle " << mtp.periodS() << " s)";
    if (std::abs(mtp.periodS() - profile.periodS()) > 1e-9) d << " - its cycle differs from the ankle's";
    mtp_note = d.str();
  }
  if (!p.references[0] && !p.references[1])
    throw UsageError("--joint " + (o.has("--joint") ? o.get("--joint") : std::string("both")) +
                     ": the profile has no such joint column");
  p.context.profile_name = o.get("--profile");
  p.context.profile_hash = profileHashOfFile(o.get("--profile"));
  p.context.reference_period_s = profile.periodS();
  if (o.has("--mtp-profile") && wanted[jointIndex(Joint::Mtp)]) {
    p.context.profile_name += " + MTP " + o.get("--mtp-profile");
    p.context.profile_hash += " + " + profileHashOfFile(o.get("--mtp-profile"));
    // Two profiles of different cycles have no one gait cycle: leave the segmentation to the contact flags.
    ColumnMapping mm = o.has("--mtp-map") ? parseColumnMapping(o.get("--mtp-map")) : ColumnMapping{};
    if (mm.stride_period_s == 0.0) mm.stride_period_s = map.stride_period_s;
    if (std::abs(loadGaitProfileCsv(o.get("--mtp-profile"), mm).periodS() - profile.periodS()) > 1e-9)
      p.context.reference_period_s.reset();
  }
  std::ostringstream d;
  d << o.get("--profile") << " (" << profile.pointCount() << " points, cycle " << profile.periodS() << " s"
    << (profile.hasContact() ? ", with contact phases" : "") << (o.has("--map") ? ", map " + o.get("--map") : "")
    << ")";
  p.header.reference = d.str() + mtp_note;
  return p;
}

// The trial of one seed as the plan describes it.
SimTrialConfig trialConfig(const Plan& p, const Arm& arm, std::uint64_t seed) {
  SimTrialConfig cfg;
  cfg.controller = arm.kind;
  cfg.mode = p.mode;
  cfg.twin = p.twin;
  cfg.duration_s = p.header.duration_s;
  cfg.steady_start_s = p.header.steady_start_s;
  cfg.control_rate_hz = p.header.control_rate_hz;
  cfg.ramp_in_s = p.ramp_in_s;
  if (p.hybrid_reentry_s) cfg.hybrid_reentry_s = *p.hybrid_reentry_s;
  cfg.seed = seed;
  for (Joint j : kAllJoints) {
    if (!p.references[jointIndex(j)]) continue;
    JointTrialSetup s{p.references[jointIndex(j)], withFiltersForRate(p.pid, cfg.control_rate_hz),
                      withFiltersForRate(p.adaptive, cfg.control_rate_hz)};
    if (arm.adapt) arm.adapt(s.adaptive);
    s.torque_reference = p.torque_references[jointIndex(j)];
    cfg.joints[jointIndex(j)] = s;
  }
  return cfg;
}

// One trial on the engine over the plan's rig, recorded into the workspace when there is one.
SimTrialResult runOneTrial(const Plan& p, const SimTrialConfig& cfg, TrialStore* store, ReportHeader& header,
                           std::ostream& err) {
  EngineTrialSpec spec;
  spec.trial = cfg;
  spec.context = p.context;
  spec.rig = p.bus;
  spec.iface = p.iface;
  spec.can_log = p.can_log;
  spec.master_timeouts = p.master_timeouts;
  const EngineTrialOutcome o = runEngineTrial(spec, store);
  if (!p.bring_up_log.empty()) {
    const std::string text = "bring-up (seed " + std::to_string(cfg.seed) + "):\n" + o.bring_up_log;
    if (p.bring_up_log == "-") {
      err << text;
    } else {
      std::ofstream f(p.bring_up_log, std::ios::app);
      if (!(f << text)) throw std::runtime_error("--bring-up-log " + p.bring_up_log + ": cannot write the file");
    }
  }
  if (p.bus != hw::RigKind::Twin)
    err << "rrf-trial: seed " << cfg.seed << " on " << o.rig_description << " (drives ready after " << o.bring_up_s
        << " s)\n";
  if (!p.can_log.empty())
    err << "rrf-trial: CAN traffic: " << o.can_frames_logged << " frames written to " << p.can_log << " ("
        << o.can_frames_dropped << " dropped)\n";
  if (o.recorder.state == RecorderState::Failed)
    throw std::runtime_error("saving trial #" + std::to_string(o.id.value) + " failed, the trial was stopped: " +
                             o.recorder.error + " (" + std::to_string(o.recorder.committed) + " samples kept)");
  if (o.recorder.dropped != 0)
    err << "rrf-trial: trial #" << o.id.value << ": " << o.recorder.dropped << " samples were not recorded\n";
  if (store)
    header.saved.push_back({o.id.value, std::string(controllerName(cfg.controller)), cfg.seed, o.samples, o.events});
  const auto& trip = o.result.trip;
  if (trip) {
    err << "rrf-trial: " << (store ? "trial #" + std::to_string(o.id.value) + " " : std::string("trial ")) << "(seed "
        << cfg.seed << ", " << controllerName(cfg.controller)
        << ") was stopped by the supervisor: " << tripName(trip->cause) << " on the " << jointName(trip->joint)
        << " at t = " << trip->t_s << " s";
    if (trip->cause == TripCause::IoFault) err << ": " << describeIoFault(trip->detail);
    if (trip->cause == TripCause::Overrun)
      err << ": the control cycle ran " << trip->value * 1e3 << " ms late (limit " << trip->limit * 1e3
          << " ms, the drives' command deadline)";
    if (trip->cause == TripCause::TrackingError)
      err << ": |error| " << radToDeg(trip->value) << " deg beyond " << radToDeg(trip->limit) << " deg";
    if (o.result.metrics.running_samples == 0)
      err << "; it tripped before its first running sample, so it has no result";
    err << "\n";
  } else if (o.result.metrics.running_samples == 0) {
    err << "rrf-trial: trial (seed " << cfg.seed << ") recorded no running sample, so it has no result\n";
  }
  return o.result;
}

int execute(const Plan& p, std::ostream& out, std::ostream& err) {
  std::vector<ReportRow> rows;
  std::optional<TrialStore> store;
  ReportHeader header = p.header;
  if (!p.workspace.empty()) store.emplace(TrialStore::open(p.workspace));
  for (std::size_t a = 0; a < p.arms.size(); ++a) {
    const Arm& arm = p.arms[a];
    for (Joint j : kAllJoints) {
      if (!p.references[jointIndex(j)]) continue;
      ReportRow row;
      row.controller = arm.kind;
      row.label = arm.label;
      row.description = arm.description;
      row.arm = a;
      AdaptiveGains g = p.adaptive;
      if (arm.adapt) arm.adapt(g);
      row.has_bounds = g.variant != AdaptationVariant::Literal;
      row.joint = j;
      rows.push_back(row);
    }
    for (std::uint64_t seed : p.header.seeds) {
      const SimTrialConfig cfg = trialConfig(p, arm, seed);
      const SimTrialResult r = runOneTrial(p, cfg, store ? &*store : nullptr, header, err);
      for (const auto& jr : r.joints) {
        for (auto& row : rows) {
          if (row.arm != a || row.joint != jr.joint) continue;
          row.trials.push_back(jr.metrics);
          row.unstable.push_back(jr.unstable);
          row.trip_causes.push_back(r.trip ? tripName(r.trip->cause) : "");
          row.figures.push_back(jr.figures);
          if (std::isfinite(jr.metrics.range_rad)) row.reference_range_rad = jr.metrics.range_rad;
          if (store) row.trial_ids.push_back(header.saved.back().id);
        }
      }
    }
  }
  if (p.json) {
    writeJson(out, header, rows);
  } else if (p.ablation) {
    writeAblationText(out, header, rows);
    writeSavedNote(out, header);
  } else {
    writeTable3Text(out, header, rows);
    writeFiguresNote(out, header, rows);
    writeSavedNote(out, header);
  }
  for (const auto& row : rows)
    for (bool u : row.unstable)
      if (u) return 1;
  return 0;
}

TableFormat parseFormat(const Options& o, bool csv_ok) {
  if (!o.has("--format")) return TableFormat::Text;
  const std::string& f = o.get("--format");
  if (f == "text") return TableFormat::Text;
  if (f == "json") return TableFormat::Json;
  if (f == "csv" && csv_ok) return TableFormat::Csv;
  throw UsageError("--format: expected text, json" + std::string(csv_ok ? " or csv" : "") + ", got '" + f + "'");
}

TrialId parseId(const std::string& v) {
  std::int64_t x = 0;
  const auto [ptr, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || ptr != v.data() + v.size() || x <= 0)
    throw UsageError("'" + v + "' is not a trial id (a positive whole number, as `rrf-trial list` shows)");
  return TrialId{x};
}

ComparisonOptions comparisonOptions(const Options& o) {
  ComparisonOptions c;
  if (o.has("--group-by")) {
    const auto g = parseGroupBy(o.get("--group-by"));
    if (!g)
      throw UsageError("--group-by: expected controller, footwear, tag or none, got '" + o.get("--group-by") + "'");
    c.group_by = *g;
  }
  if (o.has("--baseline")) c.baseline = parseId(o.get("--baseline"));
  if (o.has("--steady-start")) c.steady_start_s = parseNumber("--steady-start", o.get("--steady-start"), 0.0, 86400.0);
  return c;
}

// Decodes a candump -L log (ours, or any candump -L of this rig's bus) frame by frame for offline
// diagnosis: one line per frame (time, interface, raw frame, meaning), then counts per kind, and the
// malformed lines with file:line:column. Exit 1 when the file cannot be read or has malformed lines.
int canReplay(const std::string& file, const std::string& format, std::ostream& out, std::ostream& err) {
  if (format != "text" && format != "summary")
    throw UsageError("--format: expected text or summary, got '" + format + "'");
  std::map<std::string, std::size_t> counts;
  const auto r = hw::replayCandumpFile(file, [&](const hw::CandumpEntry& e) {
    const hw::canopen::FrameText t = hw::canopen::describeFrame(e.frame);
    ++counts[hw::canopen::frameClassName(t.cls)];
    if (format == "text") {
      std::string line = hw::formatCandumpLine(e.frame, e.ifaceName(), e.t_ns);
      while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
      out << line << "  " << t.text << "\n";
    }
  });
  if (!r.opened) {
    err << "rrf-trial: can-replay: " << r.open_error << "\n";
    return 1;
  }
  out << file << ": " << r.frames << " frames";
  for (const auto& [k, n] : counts) out << ", " << k << " " << n;
  out << "\n";
  for (const auto& e : r.errors) err << "rrf-trial: can-replay: " << e << "\n";
  if (r.bad_lines > r.errors.size()) err << "rrf-trial: can-replay: ... " << r.bad_lines << " malformed lines in all\n";
  return r.bad_lines == 0 ? 0 : 1;
}

int workspaceCommand(const Options& o, std::ostream& out) {
  std::vector<TrialId> ids;
  for (const auto& v : o.positional) ids.push_back(parseId(v));
  const auto need_ids = [&](std::size_t min, std::size_t max, const char* what) {
    if (ids.size() < min || ids.size() > max) throw UsageError("'" + o.command + "' needs " + what);
  };
  if (o.command == "list") {
    need_ids(0, 0, "no trial id");
    TrialStore store = openExistingWorkspace(o.get("--workspace"));
    listTrials(store, parseFormat(o, true), out);
    return 0;
  }
  if (o.command == "show") {
    need_ids(1, 1, "one trial id");
    const TableFormat f = parseFormat(o, false);
    TrialStore store = openExistingWorkspace(o.get("--workspace"));
    showTrial(store, ids[0], f, out);
    return 0;
  }
  if (o.command == "golden") {
    if (o.has("--clear")) {
      need_ids(0, 0, "no trial id with --clear");
      TrialStore store = openExistingWorkspace(o.get("--workspace"));
      clearGoldenTrial(store);
      out << "no golden trial in " << o.get("--workspace") << "\n";
      return 0;
    }
    need_ids(1, 1, "one trial id (or --clear)");
    TrialStore store = openExistingWorkspace(o.get("--workspace"));
    setGoldenTrial(store, ids[0]);
    out << "trial #" << ids[0].value << " is the golden baseline of " << o.get("--workspace") << "\n";
    return 0;
  }
  if (o.command == "compare") {
    need_ids(1, 100000, "at least one trial id");
    const TableFormat f = parseFormat(o, true);
    const ComparisonOptions c = comparisonOptions(o);
    ExportUnit unit = ExportUnit::Degrees;
    if (o.has("--units")) {
      const auto& u = o.get("--units");
      if (u == "rad" || u == "si")
        unit = ExportUnit::Si;
      else if (u != "deg")
        throw UsageError("--units: expected deg or rad, got '" + u + "'");
    }
    TrialStore store = openExistingWorkspace(o.get("--workspace"));
    const TrialComparison cmp = compareTrials(store, ids, c);
    if (f == TableFormat::Json)
      writeComparisonJson(out, cmp);
    else if (f == TableFormat::Csv)
      writeComparisonCsv(out, cmp, unit);
    else
      writeComparisonText(cmp, out);
    return 0;
  }
  // export
  if (o.has("--csv") == o.has("--report")) throw UsageError("'export' needs either --csv OUT or --report OUT.html");
  if (o.has("--csv")) {
    need_ids(1, 1, "one trial id with --csv");
    ExportUnit unit = ExportUnit::Si;
    if (o.has("--units")) {
      const auto& u = o.get("--units");
      if (u == "deg")
        unit = ExportUnit::Degrees;
      else if (u != "si" && u != "rad")
        throw UsageError("--units: expected si or deg, got '" + u + "'");
    }
    TrialStore store = openExistingWorkspace(o.get("--workspace"));
    exportTrialCsv(store, ids[0], o.get("--csv"), unit);
    out << "wrote " << o.get("--csv") << " (trial #" << ids[0].value << ", " << store.loadSamples(ids[0]).size()
        << " samples)\n";
    return 0;
  }
  need_ids(1, 100000, "at least one trial id with --report");
  const ComparisonOptions c = comparisonOptions(o);
  TrialStore store = openExistingWorkspace(o.get("--workspace"));
  const TrialComparison cmp = compareTrials(store, ids, c);
  HtmlReportOptions h;
  h.workspace = o.get("--workspace");
  h.gait_cycles = reportCycles(store, cmp);
  writeHtmlReportFile(o.get("--report"), cmp, h);
  out << "wrote " << o.get("--report") << " (" << ids.size() << " trial(s))\n";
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
    if (o.command == "list" || o.command == "show" || o.command == "compare" || o.command == "export" ||
        o.command == "golden")
      return workspaceCommand(o, out);
    if (o.command == "can-replay") {
      if (o.positional.size() != 1) throw UsageError("'can-replay' needs one candump -L log file");
      return canReplay(o.positional[0], o.has("--format") ? o.get("--format") : "text", out, err);
    }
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
  } catch (const TrialStoreError& e) {
    err << "rrf-trial: workspace: " << e.what() << "\n";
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
