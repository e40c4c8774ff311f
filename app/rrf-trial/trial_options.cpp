#include "trial_options.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <regex>
#include <sstream>
#include <string_view>

#include "common/version.hpp"

namespace rrf::cli {
namespace {

constexpr int kUsageExit = 2;

// Values are checked by our own validators rather than CLI11's Range and IsMember, so a refusal
// says what was given and what is accepted in the operator's words ("expected pid or adaptive, got
// 'fuzzy'"), and numbers are read strictly (no hex, no trailing text, finite).
std::optional<double> toNumber(const std::string& v) {
  double x = 0.0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::optional<std::uint64_t> toWhole(const std::string& v) {
  std::uint64_t x = 0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size()) return std::nullopt;
  return x;
}

std::string numberProblem(const std::string& v, double lo, double hi) {
  const auto x = toNumber(v);
  if (!x) return "expected a number, got '" + v + "'";
  if (*x < lo || *x > hi) {
    std::ostringstream s;
    s << v << " is outside the accepted range " << lo << " to " << hi;
    return s.str();
  }
  return {};
}

std::string wholeProblem(const std::string& v, std::uint64_t lo, std::uint64_t hi) {
  const auto x = toWhole(v);
  if (!x) return "expected a whole number, got '" + v + "'";
  if (*x < lo || *x > hi)
    return v + " is outside the accepted range " + std::to_string(lo) + " to " + std::to_string(hi);
  return {};
}

std::optional<TrialId> toTrialId(const std::string& v) {
  std::int64_t x = 0;
  const auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
  if (ec != std::errc() || p != v.data() + v.size() || x <= 0) return std::nullopt;
  return TrialId{x};
}

std::string trialIdProblem(const std::string& v) {
  return toTrialId(v) ? std::string()
                      : "'" + v + "' is not a trial id (a positive whole number, as `rrf-trial list` shows)";
}

// An empty validator description: CLI11 would append it to the type name in the help ("N:..."); the
// accepted values are in each option's description instead.
CLI::Validator check(std::function<std::string(const std::string&)> problem) {
  return CLI::Validator([problem](std::string& v) { return problem(v); }, "");
}

CLI::Option* addNumber(CLI::App& app, const std::string& name, std::optional<double>& field, double lo, double hi,
                       const std::string& type, const std::string& desc) {
  return app
      .add_option_function<std::string>(
          name, [&field](const std::string& v) { field = *toNumber(v); }, desc)
      ->type_name(type)
      ->check(check([lo, hi](const std::string& v) { return numberProblem(v, lo, hi); }));
}

CLI::Option* addWhole(CLI::App& app, const std::string& name, std::optional<std::uint64_t>& field, std::uint64_t lo,
                      std::uint64_t hi, const std::string& type, const std::string& desc) {
  return app
      .add_option_function<std::string>(
          name, [&field](const std::string& v) { field = *toWhole(v); }, desc)
      ->type_name(type)
      ->check(check([lo, hi](const std::string& v) { return wholeProblem(v, lo, hi); }));
}

CLI::Option* addText(CLI::App& app, const std::string& name, std::optional<std::string>& field, const std::string& type,
                     const std::string& desc) {
  return app
      .add_option_function<std::string>(
          name, [&field](const std::string& v) { field = v; }, desc)
      ->type_name(type);
}

// A word from a list: parse maps the word to its value (nullopt: not in the list); expected lists
// the words for the message, e.g. "pid or adaptive".
template <class T>
CLI::Option* addWord(CLI::App& app, const std::string& name, std::function<std::optional<T>(const std::string&)> parse,
                     std::function<void(T)> store, const std::string& expected, const std::string& desc) {
  const std::string type = [&] {
    std::string t = expected;
    for (const std::string_view sep : {", ", " or "})
      for (std::size_t at = t.find(sep); at != std::string::npos; at = t.find(sep)) t.replace(at, sep.size(), "|");
    return t;
  }();
  return app
      .add_option_function<std::string>(
          name, [parse, store](const std::string& v) { store(*parse(v)); }, desc)
      ->type_name(type)
      ->check(check([parse, expected](const std::string& v) {
        return parse(v) ? std::string() : "expected " + expected + ", got '" + v + "'";
      }));
}

template <class T>
std::function<void(T)> into(std::optional<T>& field) {
  return [&field](T v) { field = v; };
}

std::function<std::optional<std::string>(const std::string&)> among(std::vector<std::string> words) {
  return [words](const std::string& v) -> std::optional<std::string> {
    if (std::find(words.begin(), words.end(), v) == words.end()) return std::nullopt;
    return v;
  };
}

std::function<std::optional<TableFormat>(const std::string&)> formats(bool csv) {
  return [csv](const std::string& v) -> std::optional<TableFormat> {
    if (v == "text") return TableFormat::Text;
    if (v == "json") return TableFormat::Json;
    if (v == "csv" && csv) return TableFormat::Csv;
    return std::nullopt;
  };
}

std::optional<std::pair<double, double>> toNumberPair(const std::string& v) {
  const auto comma = v.find(',');
  if (comma == std::string::npos) return std::nullopt;
  const auto lo = toNumber(v.substr(0, comma)), hi = toNumber(v.substr(comma + 1));
  if (!lo || !hi) return std::nullopt;
  return std::pair{*lo, *hi};
}

std::string psiBoundsProblem(const std::string& v) {
  const auto comma = v.find(',');
  if (comma == std::string::npos) return "expected MIN,MAX (multiples of psi_0), got '" + v + "'";
  for (const std::string& part : {v.substr(0, comma), v.substr(comma + 1)})
    if (auto why = numberProblem(part, 0.01, 1000.0); !why.empty()) return why;
  const auto b = toNumberPair(v);
  if (!(b->first <= 1.0 && 1.0 <= b->second)) return "MIN <= 1 <= MAX (psi_0 must lie within them)";
  return {};
}

std::string bandProblem(const std::string& v) {
  const auto comma = v.find(',');
  if (comma == std::string::npos) return "expected LOW,HIGH in Hz, got '" + v + "'";
  for (const std::string& part : {v.substr(0, comma), v.substr(comma + 1)})
    if (auto why = numberProblem(part, 0.001, 20.0); !why.empty()) return why;
  const auto b = toNumberPair(v);
  if (!(b->first < b->second)) return "LOW < HIGH";
  return {};
}

// The adaptive law's options and the paper-unit reading, shared by paper and run.
void addAdaptiveOptions(CLI::App& app, TrialOptions& o) {
  const std::string g = "Adaptive law and the paper's units";
  addWord<AdaptationVariant>(
      app, "--adaptation", [](const std::string& v) { return parseAdaptationVariant(v); }, into(o.adaptation),
      "literal, projection or desired-compensation",
      "the adaptive law's update (default desired-compensation, docs/adaptive-law.md;\n"
      "projection: the former law at its former bounds)")
      ->group(g);
  app.add_option_function<std::string>(
         "--psi-bounds", [&o](const std::string& v) { o.psi_bounds = toNumberPair(v); },
         "psi^'s projection bounds in multiples of psi_0, each 0.01 to 1000, MIN <= 1 <= MAX\n(e.g. 0.5,1.2)")
      ->type_name("MIN,MAX")
      ->check(check(psiBoundsProblem))
      ->group(g);
  addNumber(app, "--dead-zone", o.dead_zone_deg_s, 0.0, 1000.0, "DEG_S", "dead zone on z2 of the update laws (0: none)")
      ->group(g);
  addNumber(app, "--delta-scale", o.delta_scale, 0.0, 1000.0, "X",
            "delta (psi adaptation gain) times X (0: no psi adaptation)")
      ->group(g);
  addNumber(app, "--boundary-layer", o.boundary_layer_deg_s, 0.0, 1000.0, "DEG_S",
            "replace sign(z2) by a boundary layer of this width (default 0 = sign)")
      ->group(g);
  addNumber(app, "--command-unit", o.command_unit_Nm, 1e-4, 100.0, "NM",
            "how the paper's gains are read: 1 command unit = NM at the proximal pulley\n"
            "(default 0.1, docs/paper-units.md)")
      ->group(g);
  const auto degOrRad = [](const std::string& v) -> std::optional<bool> {
    if (v == "deg") return true;
    if (v == "rad") return false;
    return std::nullopt;
  };
  addWord<bool>(app, "--angle-unit", degOrRad, into(o.angles_in_degrees), "deg or rad",
                "the paper's output-side angles (default deg)")
      ->group(g);
  addWord<bool>(app, "--xi-unit", degOrRad, into(o.xi_in_degrees), "deg or rad",
                "the paper's proximal signals xi (default rad)")
      ->group(g);
}

void addTrialCountOptions(CLI::App& app, TrialOptions& o) {
  addWhole(app, "--trials", o.trials, 1, 1000, "N", "number of trials, one seed each (default 9)");
  addWhole(app, "--seed", o.seed, 0, 1ull << 62, "S", "seed of the first trial (default 1; trial i uses S + i)");
  addNumber(app, "--duration", o.duration_s, 0.01, 86400.0, "SECONDS", "trial length (default 30)");
  addNumber(app, "--steady-start", o.steady_start_s, 0.0, 86400.0, "SECONDS",
            "start of the steady-state window for RMSE, before the end of the trial\n"
            "(default min(5, duration/2))");
  addText(app, "--twin", o.twin, "FILE",
          "twin parameter file (default: the calibrated twin, resources/twin/default-twin.json)");
  app.add_option_function<std::string>(
         "--format", [&o](const std::string& v) { o.json = v == "json"; }, "output format (default text)")
      ->type_name("text|json")
      ->check(check([](const std::string& v) {
        return v == "text" || v == "json" ? std::string() : "expected text or json, got '" + v + "'";
      }));
}

void addFrictionOptions(CLI::App& app, TrialOptions& o) {
  const std::string g = "Friction compensation";
  app.add_flag("--friction-comp", o.friction_comp,
               "add the CCM friction torque of a Bouc-Wen observer on the proximal encoder to the\n"
               "position laws' command (docs/friction-compensation.md)")
      ->group(g);
  addText(app, "--friction-model", o.friction_model, "FILE",
          "the observer's model: the ccm.* keys of a twin parameter file, e.g. an identified twin\n"
          "(default: the calibrated twin's)")
      ->group(g);
  addNumber(app, "--friction-comp-gain", o.friction_comp_gain, 0.0, 1.0, "G",
            "share of the estimated friction torque added, 0-1 (default 1)")
      ->group(g);
}

void definePaper(CLI::App& app, TrialOptions& o) {
  app.add_flag("--ablation", o.ablation,
               "the adaptive law taken apart: PID, the default law, literal (Eqs. 12-16 as printed),\n"
               "projection at the former bounds, no adaptation, delta = 0, and PID and the default law\n"
               "with friction compensation");
  addTrialCountOptions(app, o);
  addAdaptiveOptions(app, o);
  addFrictionOptions(app, o);
}

void defineRun(CLI::App& app, TrialOptions& o) {
  addWord<ControllerKind>(
      app, "--controller", [](const std::string& v) { return parseControllerKind(v); }, into(o.controller),
      "pid or adaptive", "controller (default pid; gains: the paper's Table 2 / Table 1)");
  app.add_flag("--ablation", o.ablation, "every law of `paper --ablation` on this reference (no --controller)");
  addTrialCountOptions(app, o);
  addFrictionOptions(app, o);
  addNumber(app, "--rate", o.rate_hz, 100.0, 5000.0, "HZ",
            "control rate, 100-5000 (default 1000); a CAN rig (--bus virtual|socketcan) needs\n"
            "200-5000 at a period the drives' 0x60C2 holds (200, 250, 400, 500, 1000, 2000,\n"
            "2500, 4000, 5000); the adaptive law tracks like the paper from about 1000 up\n"
            "(docs/rig-setup.md, \"Control rate\", has the measured table)");

  const std::string ref = "Reference and mode";
  addWord<std::string>(app, "--reference", among({"sine", "chirp", "multisine"}), into(o.reference),
                       "sine, chirp or multisine",
                       "the built-in reference when no --profile is given: the paper's sine (default), or\n"
                       "an identification excitation of the joint (--joint) over --band at --amplitude")
      ->group(ref);
  app.add_option_function<std::string>(
         "--band", [&o](const std::string& v) { o.band_hz = toNumberPair(v); },
         "chirp / multisine: the band in Hz, 0 < LOW < HIGH <= 20 (default 0.2,5)")
      ->type_name("LOW,HIGH")
      ->check(check(bandProblem))
      ->group(ref);
  addNumber(app, "--amplitude", o.amplitude_deg, 0.1, 90.0, "DEG", "chirp / multisine: peak angle (default 15)")
      ->group(ref);
  addNumber(app, "--offset", o.offset_deg, -90.0, 90.0, "DEG",
            "chirp / multisine: the angle it swings about (default 0)")
      ->group(ref);
  addNumber(app, "--excitation-period", o.excitation_period_s, 1.0, 600.0, "SECONDS",
            "chirp: one sweep (default 20); multisine: its period, the harmonics are k / period\n"
            "(default 10)")
      ->group(ref);
  addText(app, "--profile", o.profile, "FILE", "gait profile CSV (default: the paper's sine, 25 deg at 1.157 Hz)")
      ->group(ref);
  addText(app, "--map", o.map, "SPEC",
          "column mapping, e.g. time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg\n"
          "(keys: time, pct, stride, period, ankle, mtp, contact, unit)")
      ->group(ref);
  addNumber(app, "--stride", o.stride_s, 0.05, 60.0, "SECONDS",
            "stride period for a %-of-cycle profile (same as stride= in --map)")
      ->group(ref);
  addText(app, "--mtp-profile", o.mtp_profile, "FILE",
          "a second profile for the MTP (e.g. the shipped synthetic one beside the real ankle)")
      ->group(ref);
  addText(app, "--mtp-map", o.mtp_map, "SPEC", "its column mapping (its stride defaults to --stride)")->group(ref);
  addWord<std::string>(app, "--joint", among({"ankle", "mtp", "both"}), into(o.joint), "ankle, mtp or both",
                       "joints to run (default: every joint the reference has; the sine drives the ankle)")
      ->group(ref);
  addNumber(app, "--ramp", o.ramp_s, 0.0, 60.0, "SECONDS",
            "the engine's ramp-in from the measured angle (default 0 for the sine, as in the\n"
            "paper; 1 for profiles)")
      ->group(ref);
  addWord<ControlMode>(
      app, "--mode", [](const std::string& v) { return parseControlMode(v); }, into(o.mode),
      "position, torque or hybrid",
      "position (default); torque: the joint torque follows the profile's synthetic\n"
      "contact torque; hybrid: position in swing, torque in contact (as the workbench)")
      ->group(ref);
  addNumber(app, "--contact-torque", o.contact_torque_Nm, 0.0, 100.0, "NM",
            "torque and hybrid modes: peak of the synthetic half-sine contact torque (default 5)")
      ->group(ref);
  addNumber(app, "--reentry", o.reentry_s, 0.0, 1.0, "SECONDS",
            "hybrid: after each toe-off the angle reference is blended in again from the\n"
            "measured angle over this time (default 0.15; 0: none)")
      ->group(ref);

  addAdaptiveOptions(app, o);

  const std::string ws = "Saving into a workspace";
  addText(app, "--workspace", o.workspace, "FILE",
          "also save every trial: recorded with every sample, event and the full configuration")
      ->group(ws);
  addText(app, "--operator", o.operator_name, "NAME", "stored with each trial (needs --workspace)")->group(ws);
  addText(app, "--footwear", o.footwear, "ID", "stored with each trial (needs --workspace)")->group(ws);
  addText(app, "--notes", o.notes, "TEXT", "stored with each trial (needs --workspace)")->group(ws);
  app.add_option("--tag", o.tags, "stored with each trial, repeatable (needs --workspace)")
      ->type_name("T")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->group(ws);

  const std::string can = "The CAN path";
  addWord<hw::RigKind>(
      app, "--bus", [](const std::string& v) { return hw::parseRigKind(v); }, into(o.bus), "twin, virtual or socketcan",
      "the rig: the in-process twin (default), the twin as two simulated CiA 402 drives\n"
      "on an in-process virtual CAN bus, or drives on a SocketCAN interface (real drives,\n"
      "or rrf-simdrive on vcan; the engine then runs in real time)")
      ->group(can);
  addText(app, "--iface", o.iface, "NAME", "the SocketCAN interface (default can0; needs --bus socketcan)")->group(can);
  addText(app, "--can-log", o.can_log, "FILE", "record the bus traffic in candump -L format (one trial)")->group(can);
  addText(app, "--drive-config", o.drive_config, "FILE",
          "the per-drive configuration (JSON: node ids, PDO numbers, extra SDO writes, each\n"
          "drive's EDS, checked against the drive after bring-up; docs/rig-setup.md)")
      ->group(can);
  addWhole(app, "--sdo-timeout-ms", o.sdo_timeout_ms, 1, 10000, "MS",
           "the master's SDO timeout per try (default 300; slow drives answer in 20-200 ms)")
      ->group(can);
  addWhole(app, "--sdo-retries", o.sdo_retries, 0, 10, "N", "SDO retries at bring-up (default 2)")->group(can);
  addWhole(app, "--boot-timeout-ms", o.boot_timeout_ms, 1, 60000, "MS",
           "wait for a drive's boot-up after NMT reset communication, per try (default 500)")
      ->group(can);
  addWhole(app, "--nmt-retries", o.nmt_retries, 0, 10, "N",
           "reset communication sent again when no boot-up came (default 2)")
      ->group(can);
  addText(app, "--bring-up-log", o.bring_up_log, "FILE",
          "write every drive's bring-up, a step per line with its duration (\"-\": stderr)")
      ->group(can);
}

CLI::Option* addWorkspaceFile(CLI::App& app, WorkspaceOptions& o) {
  return app
      .add_option("--workspace", o.workspace,
                  "the workspace file the GUI uses (it must exist), or a lab store: a postgresql:// URI or a\n"
                  "libpq connection string such as service=rrf-lab (passwords in ~/.pgpass, never here)")
      ->type_name("LOCATION")
      ->required();
}

// Trial ids as `list` shows them; how many a command takes depends on its other options (export
// --csv takes one, --report several), so the count is checked by the command.
void addTrialIds(CLI::App& app, WorkspaceOptions& o, const std::string& desc) {
  app.add_option_function<std::vector<std::string>>(
         "ID",
         [&o](const std::vector<std::string>& v) {
           for (const auto& s : v) o.ids.push_back(*toTrialId(s));
         },
         desc)
      ->type_name("")
      ->check(check(trialIdProblem));
}

void addTableFormat(CLI::App& app, WorkspaceOptions& o, bool csv) {
  addWord<TableFormat>(
      app, "--format", formats(csv), [&o](TableFormat f) { o.format = f; }, csv ? "text, json or csv" : "text or json",
      "output format (default text)");
}

void addComparisonOptions(CLI::App& app, WorkspaceOptions& o) {
  addWord<GroupBy>(
      app, "--group-by", [](const std::string& v) { return parseGroupBy(v); }, into(o.group_by),
      "controller, footwear, tag, rig, operator or none", "one Table 3 column per group (default controller)");
  app.add_option_function<std::string>(
         "--baseline", [&o](const std::string& v) { o.baseline = toTrialId(v); },
         "each trial's deviation is from this trial (default: the golden trial, if any)")
      ->type_name("ID")
      ->check(check(trialIdProblem));
  addNumber(app, "--steady-start", o.steady_start_s, 0.0, 86400.0, "SECONDS",
            "start of the steady-state window for RMSE (default: as each trial was run)");
}

void defineWorkspaceCommands(CLI::App& app, CommandLine& cl) {
  WorkspaceOptions& o = cl.workspace;
  const std::string group = "Workspace commands";
  CLI::App* list = app.add_subcommand("list", "the trials of a workspace or lab store, one a line")->group(group);
  addWorkspaceFile(*list, o);
  addTableFormat(*list, o, true);
  TrialFilter& f = o.filter;
  const std::string by = "Filters (all must match)";
  list->add_option("--rig", f.rig, "recorded by this rig (its name or id)")->type_name("RIG")->group(by);
  list->add_option("--footwear", f.footwear, "this footwear id")->type_name("ID")->group(by);
  list->add_option("--operator", f.operator_name, "this operator")->type_name("NAME")->group(by);
  list->add_option("--tag", f.tag, "carrying this tag")->type_name("TAG")->group(by);
  list->add_option("--controller", f.controller, "this controller (pid, adaptive, ...)")->type_name("NAME")->group(by);
  list->add_option("--profile", f.profile, "this profile name")->type_name("NAME")->group(by);
  list->add_option("--since", f.since_utc, "started on or after this UTC date or time")
      ->type_name("YYYY-MM-DD")
      ->check(check([](const std::string& v) { return utcDateProblem(v); }))
      ->group(by);
  list->add_option("--until", f.until_utc, "started on or before this UTC date (the whole day) or time")
      ->type_name("YYYY-MM-DD")
      ->check(check([](const std::string& v) { return utcDateProblem(v); }))
      ->group(by);

  CLI::App* show =
      app.add_subcommand("show", "one trial: its setup, configuration, figures and adaptive estimates")->group(group);
  addWorkspaceFile(*show, o);
  addTrialIds(*show, o, "the trial");
  addTableFormat(*show, o, false);

  CLI::App* compare = app.add_subcommand("compare",
                                         "Table 3 per group (mean, sample SD, % of range, contact/swing RMSE) and\n"
                                         "each trial's deviation from the baseline")
                          ->group(group);
  addWorkspaceFile(*compare, o);
  addTrialIds(*compare, o, "the trials to compare");
  addComparisonOptions(*compare, o);
  addTableFormat(*compare, o, true);
  addWord<std::string>(*compare, "--units", among({"deg", "rad", "si"}), into(o.units), "deg or rad",
                       "angles of the csv format (default deg)");

  CLI::App* exp = app.add_subcommand("export",
                                     "ID --csv OUT: every channel of every sample; ID... --report OUT.html: the\n"
                                     "comparison table, RMSE bar charts and gait-cycle mean +- SD (inline SVG);\n"
                                     "ID... --mat OUT.mat: the trials and the comparison for Matlab/Octave `load`")
                      ->group(group);
  addWorkspaceFile(*exp, o);
  addTrialIds(*exp, o, "the trial (--csv) or trials (--report, --mat)");
  // One of --csv, --report and --mat; checked by the command, whose message says which ids each takes.
  addText(*exp, "--csv", o.csv, "OUT", "write one trial's samples as CSV");
  addText(*exp, "--report", o.report, "OUT.html", "write an HTML report of the trials");
  addText(*exp, "--mat", o.mat, "OUT.mat",
          "write the trials (one struct each, trial_<id>) and the comparison as a MAT file (level 5)");
  addWord<std::string>(*exp, "--units", among({"si", "deg", "rad"}), into(o.units), "si or deg",
                       "--csv: the unit of angles and speeds (default si)");
  addComparisonOptions(*exp, o);

  CLI::App* golden =
      app.add_subcommand("golden", "mark the golden baseline (one per workspace), or --clear it")->group(group);
  addWorkspaceFile(*golden, o);
  addTrialIds(*golden, o, "the trial");
  golden->add_flag("--clear", o.clear, "no golden trial any more");

  CLI::App* verify = app.add_subcommand("verify",
                                        "check the whole workspace: SQLite's integrity check, every sample batch's\n"
                                        "checksum and decoding, every trial's batches complete; exit 1 when damaged")
                         ->group(group);
  addWorkspaceFile(*verify, o);
  addTableFormat(*verify, o, false);
}

void defineLabCommands(CLI::App& app, LabOptions& o) {
  const std::string group = "Lab store (docs/lab-store.md)";
  CLI::App* sync = app.add_subcommand("sync",
                                      "push the workspace's finished trials to the lab store: once each (by trial\n"
                                      "uid), one transaction a trial, verified by hashing both copies")
                       ->group(group);
  sync->add_option("--workspace", o.workspace, "this rig's workspace file")->type_name("FILE")->required();
  sync->add_option("--to", o.lab, "the lab store: postgresql://HOST/DB or e.g. service=rrf-lab (no password here)")
      ->type_name("LOCATION")
      ->required();
  addNumber(*sync, "--retry-for", o.retry_for_s, 0.0, 86400.0, "SECONDS",
            "keep reconnecting to a lost lab store this long (default 120)");
  sync->add_flag("--recheck", o.recheck, "hash the trials already synced on both sides again");
  addWord<TableFormat>(
      *sync, "--format", formats(false), [&o](TableFormat f) { o.json = f == TableFormat::Json; }, "text or json",
      "output format (default text)");

  CLI::App* init = app.add_subcommand("lab-init",
                                      "create the lab store's tables, roles (rrf_operator, rrf_analyst, rrf_admin),\n"
                                      "grants and row-level security in an empty PostgreSQL database (admin)")
                       ->group(group);
  init->add_option("--lab", o.lab, "the database: postgresql://HOST/DB or a connection string")
      ->type_name("LOCATION")
      ->required();
  CLI::App* user = app.add_subcommand("lab-user", "add a login to the lab store as operator, analyst or admin (admin)")
                       ->group(group);
  user->add_option("--lab", o.lab, "the lab store")->type_name("LOCATION")->required();
  addText(*user, "--add", o.add_user, "NAME", "the login (lower-case letters, digits, _)");
  addText(*user, "--role", o.role, "operator|analyst|admin", "what it may do");
  CLI::App* rig = app.add_subcommand("rig", "this PC's rig identity (id and name), stored with every trial it records")
                      ->group(group);
  addText(*rig, "--name", o.rig_name, "NAME", "name this rig (kept with its id from now on)");
}

void defineIdentifyCommand(CLI::App& app, IdentifyOptions& o) {
  CLI::App* id = app.add_subcommand("identify",
                                    "fit the twin's CCM parameters (Bouc-Wen friction, inertias, cables, drive lag)\n"
                                    "to recorded trials; report each with its standard error; write a twin file")
                     ->group("Workspace commands");
  id->add_option("--workspace", o.workspace, "the SQLite workspace holding the trials")->type_name("FILE")->required();
  id->add_option_function<std::vector<std::string>>(
        "ID",
        [&o](const std::vector<std::string>& v) {
          for (const auto& s : v) o.ids.push_back(*toTrialId(s));
        },
        "the trials to fit (excitation trials in position mode)")
      ->type_name("")
      ->check(check(trialIdProblem))
      ->required();
  id->add_option_function<std::string>(
        "--held-out", [&o](const std::string& v) { o.held_out = *toTrialId(v); },
        "a trial not fitted, predicted by the identified and by the prior twin")
      ->type_name("ID")
      ->check(check(trialIdProblem));
  id->add_option("--joint", o.joints, "ankle or mtp (repeatable; default both)")
      ->type_name("ankle|mtp")
      ->check(CLI::IsMember({"ankle", "mtp"}));
  addText(*id, "--twin", o.twin, "FILE",
          "the prior: start and held parameters (default: the twin the first trial recorded, else the calibrated one)");
  addText(*id, "--out", o.out, "FILE.json", "write the identified twin (the format --twin reads) with its provenance");
  addNumber(*id, "--segment", o.segment_s, 0.1, 10.0, "S", "multiple-shooting segment length (default 1 s)");
  id->add_option_function<std::string>(
        "--max-iterations", [&o](const std::string& v) { o.max_iterations = static_cast<int>(*toWhole(v)); },
        "iterations of the solver (default 50)")
      ->type_name("N")
      ->check(check([](const std::string& v) { return wholeProblem(v, 1, 1000); }));
  id->add_option("--free", o.free, "also estimate this parameter (its key in the twin file, e.g. ccm.bw_n)")
      ->type_name("KEY");
  id->add_option("--fix", o.fix, "hold this parameter at the prior")->type_name("KEY");
  id->add_flag("--quiet", o.quiet, "no line per iteration");
}

void defineDurabilityCommands(CLI::App& app, CommandLine& cl) {
  const std::string group = "Footwear durability";
  CLI::App* d = app.add_subcommand("durability",
                                   "run a footwear durability protocol (thousands of gait cycles, hybrid mode) with\n"
                                   "per-cycle shoe figures, trends and CCM health, or resume one")
                    ->group(group);
  DurabilityOptions& o = cl.durability;
  addText(*d, "--protocol", o.protocol, "FILE", "the protocol file (JSON, docs/footwear.md) of a new run");
  d->add_option_function<std::string>(
       "--resume", [&o](const std::string& v) { o.resume = static_cast<std::int64_t>(*toWhole(v)); },
       "continue run RUN from its last stored cycle (after a pause, a stop or a crash)")
      ->type_name("RUN")
      ->check(check([](const std::string& v) { return wholeProblem(v, 1, 1ull << 62); }));
  d->add_flag("--through-pauses", o.through_pauses, "note the planned pauses without waiting (unattended)");
  addWhole(*d, "--stop-after-cycles", o.stop_after_cycles, 1, 1ull << 40, "N",
           "stop (as an operator would) after N more cycles; resume later");
  d->add_flag("--quiet", o.quiet, "no progress lines");
  defineRun(*d, cl.trial);

  CLI::App* list = app.add_subcommand("durability-list", "list the durability runs of a workspace")->group(group);
  list->add_option("--workspace", cl.durability_workspace, "the workspace")->type_name("FILE")->required();
  CLI::App* rep =
      app.add_subcommand("durability-report", "write a run's footwear report (HTML) and per-cycle table (CSV)")
          ->group(group);
  rep->add_option("--workspace", cl.durability_workspace, "the workspace")->type_name("FILE")->required();
  rep->add_option_function<std::vector<std::string>>(
         "--run",
         [&o](const std::vector<std::string>& v) {
           for (const auto& s : v) o.runs.push_back(static_cast<std::int64_t>(*toWhole(s)));
         },
         "the run (repeatable: the HTML report compares the shoes of several runs)")
      ->type_name("RUN")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->check(check([](const std::string& v) { return wholeProblem(v, 1, 1ull << 62); }))
      ->required();
  addText(*rep, "--csv", o.csv, "OUT.csv", "the per-cycle table");
  addText(*rep, "--html", o.html, "OUT.html", "the footwear report");
}

void defineCommands(CLI::App& app, CommandLine& cl) {
  const std::string trials = "Trials";
  CLI::App* paper = app.add_subcommand("paper",
                                       "reproduce Table 3: PID and robust adaptive, 9 trials each, the paper's sine\n"
                                       "and gains; --ablation: the adaptive law taken apart")
                        ->group(trials);
  definePaper(*paper, cl.trial);
  CLI::App* run =
      app.add_subcommand("run", "run N trials of one controller on a reference or profile, optionally saved")
          ->group(trials);
  defineRun(*run, cl.trial);
  CLI::App* twin = app.add_subcommand("twin-params", "print the twin parameters in use (JSON, the format --twin reads)")
                       ->group(trials);
  addText(*twin, "--twin", cl.twin, "FILE", "a twin parameter file to print (default: the calibrated twin)");

  defineWorkspaceCommands(app, cl);
  defineIdentifyCommand(app, cl.identify);
  defineDurabilityCommands(app, cl);
  defineLabCommands(app, cl.lab);

  CLI::App* replay = app.add_subcommand("can-replay", "decode a candump -L log frame by frame (NMT, SDO, PDO, EMCY...)")
                         ->group("The CAN path");
  replay->add_option("FILE", cl.files, "the candump -L log")->type_name("");
  replay
      ->add_option_function<std::string>(
          "--format", [&cl](const std::string& v) { cl.replay_summary = v == "summary"; },
          "text: one line per frame (default); summary: the counts per kind only")
      ->type_name("text|summary")
      ->check(check([](const std::string& v) {
        return v == "text" || v == "summary" ? std::string() : "expected text or summary, got '" + v + "'";
      }));
}

// CLI11 words a missing value "--trials: 1 required N missing"; this reads as the other messages.
std::string plainMismatch(const std::string& what) {
  static const std::regex missing(R"(^(-[^:]+): \d+ required .* missing$)");
  std::smatch m;
  if (std::regex_match(what, m, missing)) return m[1].str() + ": missing its value";
  return what;
}

std::string commandList(const CLI::App& app) {
  std::string s;
  const auto subs = app.get_subcommands([](const CLI::App*) { return true; });
  for (std::size_t i = 0; i < subs.size(); ++i)
    s += (i == 0 ? "" : i + 1 == subs.size() ? " or " : ", ") + subs[i]->get_name();
  return s;
}

}  // namespace

int reportUsageError(std::ostream& err, const std::string& command, const std::string& message) {
  const std::string who = command.empty() ? "rrf-trial" : "rrf-trial " + command;
  err << who << ": " << message << "\n(" << who << " --help lists "
      << (command.empty() ? "the commands" : "its options") << ")\n";
  return kUsageExit;
}

ParseResult parseCommandLine(const std::vector<std::string>& given, std::ostream& out, std::ostream& err) {
  ParseResult r;
  CommandLine& cl = r.command_line;
  CLI::App app(
      "Runs closed-loop trials of the paper's controllers against the digital twin of the robotic running\n"
      "foot, faster than real time, and reports RMSE in the paper's Table 3 layout. Every trial runs\n"
      "through the real-time engine's control cycle (the same as the workbench's), on a simulated clock\n"
      "unless the rig is real (run --bus socketcan).",
      "rrf-trial");
  app.get_formatter()->column_width(36);
  // An option given twice takes its last value, so a script can override what an earlier line set.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  // Unknown arguments are reported by us, so the message names the subcommand they were given to.
  app.allow_extras();
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", std::string("rrf-trial (RRF Workbench) ") + kVersion);
  defineCommands(app, cl);
  // Set after the subcommands are added, which would otherwise copy it into their own help.
  app.footer("`rrf-trial COMMAND --help` lists the options of a command.");

  // "help [COMMAND]" as well as --help.
  std::vector<std::string> args = given;
  // The rest of the line is dropped: help for a command is wanted, not a check of its options.
  if (!args.empty() && args[0] == "help")
    args = args.size() > 1 ? std::vector{args[1], std::string("--help")} : std::vector<std::string>{"--help"};
  const auto parsedCommand = [&app] {
    const auto subs = app.get_subcommands();
    return subs.empty() ? std::string() : subs.front()->get_name();
  };
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 consumes from the back
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    r.exit_code = 0;
    return r;
  } catch (const CLI::CallForAllHelp&) {
    out << app.help("", CLI::AppFormatMode::All);
    r.exit_code = 0;
    return r;
  } catch (const CLI::CallForVersion& e) {
    out << e.what() << "\n";
    r.exit_code = 0;
    return r;
  } catch (const CLI::ArgumentMismatch& e) {
    r.exit_code = reportUsageError(err, parsedCommand(), plainMismatch(e.what()));
    return r;
  } catch (const CLI::ParseError& e) {
    r.exit_code = reportUsageError(err, parsedCommand(), e.what());
    return r;
  }
  cl.command = parsedCommand();
  if (cl.command.empty()) {
    const auto extra = app.remaining();
    const std::string expected = " (expected " + commandList(app) + ")";
    if (extra.empty())
      r.exit_code = reportUsageError(err, "", "no command given" + expected);
    else if (extra[0].rfind("-", 0) == 0)
      r.exit_code = reportUsageError(err, "", "'" + extra[0] + "' is not an option of rrf-trial" + expected);
    else
      r.exit_code = reportUsageError(err, "", "unknown command '" + extra[0] + "'" + expected);
    return r;
  }
  const auto extra = app.get_subcommands().front()->remaining();
  if (!extra.empty()) {
    const std::string& a = extra[0];
    if (a.rfind("-", 0) == 0)
      r.exit_code = reportUsageError(err, cl.command,
                                     "'" + a.substr(0, a.find('=')) + "' is not an option of '" + cl.command + "'");
    else
      r.exit_code = reportUsageError(err, cl.command, "unexpected argument '" + a + "'");
  }
  return r;
}

}  // namespace rrf::cli
