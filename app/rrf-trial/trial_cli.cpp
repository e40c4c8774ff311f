#include "trial_cli.hpp"

#include <algorithm>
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
#include "cia402/rig_frame_text.hpp"
#include "common/units.hpp"
#include "common/version.hpp"
#include "control/paper_presets.hpp"
#include "durability_command.hpp"
#include "engine/io_fault.hpp"
#include "engine_trial.hpp"
#include "footwear/durability_protocol.hpp"
#include "identify_command.hpp"
#include "reference/contact_torque.hpp"
#include "reference/excitation_reference.hpp"
#include "reference/profile_csv.hpp"
#include "reference/sine_reference.hpp"
#include "trial/sim_trial.hpp"
#include "trial/trial_export.hpp"
#include "trial/trial_metadata.hpp"
#include "trial_options.hpp"
#include "trial_report.hpp"
#include "twin/twin_params_file.hpp"
#include "workspace_commands.hpp"

namespace rrf::cli {
namespace {

// One column of a report: a controller with its gains. `paper` runs PID and the adaptive law; the
// ablation adds the adaptive law's variants, each a change to the adaptive gains of every joint.
struct Arm {
  std::string label;        // the column title
  std::string description;  // what differs, in words
  ControllerKind kind = ControllerKind::Pid;
  std::function<void(AdaptiveGains&)> adapt;  // empty: the plan's adaptive gains as they are
  bool friction_comp = false;                 // the plan's friction feed-forward on (docs/friction-compensation.md)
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
  std::string drive_config;  // --drive-config
  hw::MasterTimeouts master_timeouts;
  std::string bring_up_log;  // --bring-up-log: a file, or "-" for stderr
  TrialContext context;      // operator, footwear, notes, tags, profile name and hash, reference period
  // The friction feed-forward of an arm that has it on: per joint, its model (--friction-model, else
  // the calibrated twin's) and gain (--friction-comp-gain); enabled is set per arm.
  std::array<FrictionCompensation, kJointCount> friction{};
};

// The adaptive law of a run: the recommended law (robustAdaptiveFromPaper) or the variant --adaptation
// names, with the bounds and dead zone the options give.
// --command-unit, --xi-unit, --angle-unit: how the paper's gains are read (paper_presets.hpp).

// --command-unit, --xi-unit, --angle-unit: how the paper's gains are read (paper_presets.hpp).
PaperUnitConvention unitsFrom(const TrialOptions& o) {
  PaperUnitConvention c;
  if (o.command_unit_Nm) c.command_unit_Nm = *o.command_unit_Nm;
  if (o.xi_in_degrees) c.xi_in_degrees = *o.xi_in_degrees;
  if (o.angles_in_degrees) c.angles_in_degrees = *o.angles_in_degrees;
  return c;
}

// The adaptive law of a run: the recommended law (robustAdaptiveFromPaper) or the variant --adaptation
// names, with the bounds and dead zone the options give.
AdaptiveGains adaptiveGainsFrom(const TrialOptions& o) {
  const PaperUnitConvention units = unitsFrom(o);
  AdaptiveGains g = robustAdaptiveFromPaper(PaperAdaptiveTable{}, units);
  if (o.adaptation) {
    if (*o.adaptation == AdaptationVariant::Literal)
      g = literalAdaptiveFromPaper(PaperAdaptiveTable{}, units);
    else if (*o.adaptation == AdaptationVariant::Projection)
      g = legacyAdaptiveFromPaper(PaperAdaptiveTable{}, units);
    g.variant = *o.adaptation;
  }
  if (o.psi_bounds) {
    g.lower.psi = o.psi_bounds->first * g.initial.psi;
    g.upper.psi = o.psi_bounds->second * g.initial.psi;
  }
  if (o.dead_zone_deg_s) g.dead_zone_rad_s = degToRad(*o.dead_zone_deg_s);
  if (o.delta_scale) g.delta *= *o.delta_scale;
  if (o.boundary_layer_deg_s) g.boundary_layer_rad_s = degToRad(*o.boundary_layer_deg_s);
  if (auto why = validate(g, 1000.0)) throw UsageError(*why);
  return g;
}

// A --map or --mtp-map spec, refused as a usage error that names the option.
ColumnMapping columnMapping(const char* opt, const std::optional<std::string>& spec) {
  if (!spec) return {};
  try {
    return parseColumnMapping(*spec);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string(opt) + ": " + e.what());
  }
}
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
  arms.push_back(Arm{"pid+fc", "PID with the CCM friction feed-forward", ControllerKind::Pid, {}, true});
  arms.push_back(
      Arm{"adaptive+fc", "the default law with the CCM friction feed-forward", ControllerKind::Adaptive, {}, true});
  return arms;
}

Plan makePlan(const CommandLine& cl) {
  const TrialOptions& o = cl.trial;
  Plan p;
  p.header.software = std::string("RRF Workbench ") + kVersion;
  p.header.twin = "calibrated default";
  if (o.twin) {
    p.twin = loadTwinParamsFile(*o.twin);
    p.header.twin = *o.twin;
  }
  p.json = o.json;
  p.trials = o.trials.value_or(9);
  p.first_seed = o.seed.value_or(1);
  p.header.duration_s = o.duration_s.value_or(30.0);
  p.header.steady_start_s = o.steady_start_s.value_or(std::min(5.0, p.header.duration_s / 2.0));
  if (p.header.steady_start_s >= p.header.duration_s)
    throw UsageError("--steady-start must be before the end of the trial (" + std::to_string(p.header.duration_s) +
                     " s)");
  p.header.control_rate_hz = o.rate_hz.value_or(1000.0);
  if (!o.workspace) {
    const std::pair<const char*, bool> stored[] = {{"--operator", o.operator_name.has_value()},
                                                   {"--footwear", o.footwear.has_value()},
                                                   {"--notes", o.notes.has_value()},
                                                   {"--tag", !o.tags.empty()}};
    for (const auto& [opt, given] : stored)
      if (given) throw UsageError(std::string(opt) + " needs --workspace (it is stored with the saved trial)");
  } else {
    p.workspace = *o.workspace;
    p.context.operator_name = o.operator_name.value_or("");
    p.context.footwear_id = o.footwear.value_or("");
    p.context.notes = o.notes.value_or("");
    p.context.tags = o.tags;
    p.header.workspace = p.workspace;
  }
  for (std::uint64_t i = 0; i < p.trials; ++i) p.header.seeds.push_back(p.first_seed + i);
  p.bus = o.bus.value_or(hw::RigKind::Twin);
  if (o.iface) {
    if (p.bus != hw::RigKind::SocketCan) throw UsageError("--iface needs --bus socketcan");
    p.iface = *o.iface;
  }
  if (o.can_log) {
    if (p.bus == hw::RigKind::Twin) throw UsageError("--can-log needs a CAN rig: --bus virtual or --bus socketcan");
    if (p.trials != 1) throw UsageError("--can-log records one trial: give --trials 1");
    p.can_log = *o.can_log;
  }
  if (o.drive_config) {
    if (p.bus == hw::RigKind::Twin)
      throw UsageError("--drive-config needs a CAN rig: --bus virtual or --bus socketcan");
    p.drive_config = *o.drive_config;
  }
  // The master's bring-up timing only means something on a CAN rig.
  const auto canOnly = [&](const char* opt, bool given) {
    if (given && p.bus == hw::RigKind::Twin)
      throw UsageError(std::string(opt) + " needs a CAN rig: --bus virtual or --bus socketcan");
  };
  canOnly("--sdo-timeout-ms", o.sdo_timeout_ms.has_value());
  canOnly("--sdo-retries", o.sdo_retries.has_value());
  canOnly("--boot-timeout-ms", o.boot_timeout_ms.has_value());
  canOnly("--nmt-retries", o.nmt_retries.has_value());
  canOnly("--bring-up-log", o.bring_up_log.has_value());
  if (o.sdo_timeout_ms) p.master_timeouts.sdo_timeout_ms = static_cast<std::uint16_t>(*o.sdo_timeout_ms);
  if (o.sdo_retries) p.master_timeouts.sdo_retries = static_cast<std::uint8_t>(*o.sdo_retries);
  if (o.boot_timeout_ms) p.master_timeouts.boot_timeout_ms = static_cast<std::uint16_t>(*o.boot_timeout_ms);
  if (o.nmt_retries) p.master_timeouts.nmt_reset_retries = static_cast<std::uint8_t>(*o.nmt_retries);
  p.bring_up_log = o.bring_up_log.value_or("");
  if (p.bus != hw::RigKind::Twin) p.header.twin += std::string(" (rig: --bus ") + hw::rigKindName(p.bus) + ")";

  p.adaptive = adaptiveGainsFrom(o);
  const PaperUnitConvention units = unitsFrom(o);
  p.pid = pidFromPaper(PaperPidTable{}, units);
  if (o.command_unit_Nm || o.xi_in_degrees || o.angles_in_degrees) {
    std::ostringstream s;
    s << "; paper units read as: command unit " << units.command_unit_Nm << " N m, angles in "
      << (units.angles_in_degrees ? "deg" : "rad") << ", xi in " << (units.xi_in_degrees ? "deg" : "rad");
    p.header.twin += s.str();
  }
  p.ablation = o.ablation;
  // The friction feed-forward's model and gain (used by the arms that have it on).
  if ((o.friction_model || o.friction_comp_gain) && !o.friction_comp && !o.ablation)
    throw UsageError("--friction-model and --friction-comp-gain need --friction-comp (or --ablation)");
  if (o.friction_comp && o.ablation)
    throw UsageError("--ablation runs every law with and without friction compensation: leave out --friction-comp");
  {
    const RigTwinParams model_twin = o.friction_model ? loadTwinParamsFile(*o.friction_model) : RigTwinParams{};
    for (Joint j : kAllJoints) {
      FrictionCompensation& f = p.friction[jointIndex(j)];
      f.model = frictionModelFromTwin(model_twin.axis(j));
      f.gain = o.friction_comp_gain.value_or(1.0);
      f.enabled = true;
      if (auto why = validate(f, p.header.control_rate_hz))
        throw UsageError((o.friction_model ? "--friction-model " + *o.friction_model + ": " : std::string()) +
                         std::string(jointName(j)) + ": " + *why);
    }
    p.context.friction_model_source = o.friction_model ? *o.friction_model : std::string("calibrated twin");
  }
  const bool fc = o.friction_comp;
  if (p.ablation) {
    if (o.controller) throw UsageError("--ablation runs every controller: leave out --controller");
    p.arms = ablationArms(p.adaptive, units);
  } else if (cl.command == "paper") {
    p.arms = {Arm{"pid", "Table 2", ControllerKind::Pid, {}, fc},
              Arm{"adaptive", "Table 1", ControllerKind::Adaptive, {}, fc}};
  } else {
    const ControllerKind kind = o.controller.value_or(ControllerKind::Pid);
    p.arms = {
        Arm{std::string(controllerName(kind)), kind == ControllerKind::Pid ? "Table 2" : "Table 1", kind, {}, fc}};
  }
  if (fc) {
    for (Arm& a : p.arms) {
      a.label += "+fc";
      a.description += ", with the CCM friction feed-forward";
    }
    std::ostringstream s;
    s << "; friction compensation: model " << p.context.friction_model_source << ", gain "
      << o.friction_comp_gain.value_or(1.0);
    p.header.twin += s.str();
  }
  p.mode = o.mode.value_or(ControlMode::Position);
  p.header.mode = p.mode;
  if (o.reentry_s) {
    if (p.mode != ControlMode::Hybrid) throw UsageError("--reentry needs --mode hybrid");
    p.hybrid_reentry_s = *o.reentry_s;
  }
  if (o.contact_torque_Nm && p.mode == ControlMode::Position)
    throw UsageError("--contact-torque needs --mode torque or --mode hybrid");

  std::array<bool, kJointCount> wanted{true, true};
  if (o.joint == "ankle") wanted = {true, false};
  if (o.joint == "mtp") wanted = {false, true};

  const std::string reference = o.reference.value_or("sine");
  const bool excitation = reference == "chirp" || reference == "multisine";
  if (!excitation && (o.band_hz || o.amplitude_deg || o.offset_deg || o.excitation_period_s))
    throw UsageError("--band, --amplitude, --offset and --excitation-period need --reference chirp or multisine");
  if (o.reference && o.profile) throw UsageError("--reference and --profile exclude each other: give one");
  if (excitation) {
    if (o.map || o.stride_s || o.mtp_profile || o.mtp_map)
      throw UsageError("--map, --stride, --mtp-profile and --mtp-map need --profile");
    if (p.mode != ControlMode::Position)
      throw UsageError(std::string("--mode ") + modeName(p.mode) + " needs a profile with contact phases (--profile)");
    if (!o.joint) wanted = {true, false};  // the ankle unless told
    const auto [lo_hz, hi_hz] = o.band_hz.value_or(std::pair{0.2, 5.0});
    const double amplitude_rad = degToRad(o.amplitude_deg.value_or(15.0));
    const double offset_rad = degToRad(o.offset_deg.value_or(0.0));
    std::shared_ptr<const Reference> r;
    std::ostringstream def, name;
    def << std::setprecision(17);
    try {
      if (reference == "chirp") {
        const ChirpParams cp{amplitude_rad, lo_hz, hi_hz, o.excitation_period_s.value_or(20.0), offset_rad, 0.5};
        r = std::make_shared<ChirpReference>(cp);
        def << "chirp amplitude_rad=" << cp.amplitude_rad << " f_start_hz=" << cp.f_start_hz
            << " f_end_hz=" << cp.f_end_hz << " sweep_s=" << cp.sweep_s << " offset_rad=" << cp.offset_rad
            << " fade_s=" << cp.fade_s;
        name << "chirp " << lo_hz << "-" << hi_hz << " Hz, " << radToDeg(amplitude_rad) << " deg, sweep " << cp.sweep_s
             << " s";
        p.context.reference_period_s = cp.sweep_s;
      } else {
        const MultisineParams mp{amplitude_rad, lo_hz, hi_hz, o.excitation_period_s.value_or(10.0), offset_rad};
        auto ms = std::make_shared<MultisineReference>(mp);
        def << "multisine amplitude_rad=" << mp.amplitude_rad << " f_low_hz=" << mp.f_low_hz
            << " f_high_hz=" << mp.f_high_hz << " period_s=" << mp.period_s << " offset_rad=" << mp.offset_rad;
        name << "multisine " << lo_hz << "-" << hi_hz << " Hz (" << ms->frequenciesHz().size() << " harmonics of 1/"
             << mp.period_s << " s), " << radToDeg(amplitude_rad) << " deg";
        p.context.reference_period_s = mp.period_s;
        r = std::move(ms);
      }
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--reference ") + reference + ": " + e.what());
    }
    // The multisine starts moving; the ramp-in blends it in from wherever the joint stands.
    const double ramp_s = o.ramp_s.value_or(1.0);
    p.ramp_in_s = ramp_s;
    def << " ramp_s=" << ramp_s;
    for (Joint j : kAllJoints)
      if (wanted[jointIndex(j)]) p.references[jointIndex(j)] = r;
    p.header.reference = name.str() + (ramp_s > 0.0 ? ", ramp-in " + std::to_string(ramp_s) + " s" : std::string());
    p.context.profile_name = name.str() + " (built-in excitation)";
    p.context.profile_hash = profileHashOfDefinition(def.str());
    return p;
  }
  if (!o.profile) {
    if (o.map || o.stride_s || o.mtp_profile || o.mtp_map)
      throw UsageError("--map, --stride, --mtp-profile and --mtp-map need --profile");
    if (!wanted[0]) throw UsageError("the paper's sine drives the ankle; give --profile to run the MTP");
    if (p.mode != ControlMode::Position)
      throw UsageError(std::string("--mode ") + modeName(p.mode) +
                       " needs a profile with contact phases (--profile): the paper's sine has none");
    const double ramp_s = o.ramp_s.value_or(0.0);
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
  const std::string& profile_file = *o.profile;
  ColumnMapping map = columnMapping("--map", o.map);
  if (o.stride_s) {
    // As the workbench's Stride box: a mapping that carries its own stride is not overridden silently.
    if (map.stride_period_s > 0.0 && map.stride_period_s != *o.stride_s) {
      std::ostringstream s;
      s << "--stride " << *o.stride_s << " contradicts the stride= in --map; give one of them";
      throw UsageError(s.str());
    }
    map.stride_period_s = *o.stride_s;
  }
  const GaitProfile profile = loadGaitProfileCsv(profile_file, map);
  // The joint starts at rest at the profile's first angle (the operator homes it there before a
  // trial); the engine ramps the reference in from the measured angle over --ramp.
  p.ramp_in_s = o.ramp_s.value_or(1.0);
  const double contact_torque_Nm = o.contact_torque_Nm.value_or(5.0);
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
    torqueFor(j, *profile.joint(j), profile_file);
  }
  if (o.mtp_map && !o.mtp_profile) throw UsageError("--mtp-map needs --mtp-profile");
  // Two profiles of different cycles have no one gait cycle: the segmentation is left to the contact flags.
  bool same_cycle = true;
  std::string mtp_note;
  if (o.mtp_profile && wanted[jointIndex(Joint::Mtp)]) {
    ColumnMapping mm = columnMapping("--mtp-map", o.mtp_map);
    if (mm.stride_period_s == 0.0) mm.stride_period_s = map.stride_period_s;
    const GaitProfile mtp = loadGaitProfileCsv(*o.mtp_profile, mm);
    if (!mtp.hasJoint(Joint::Mtp)) throw UsageError("--mtp-profile " + *o.mtp_profile + ": no MTP column mapped");
    p.references[jointIndex(Joint::Mtp)] = mtp.joint(Joint::Mtp);
    torqueFor(Joint::Mtp, *mtp.joint(Joint::Mtp), *o.mtp_profile);
    same_cycle = std::abs(mtp.periodS() - profile.periodS()) <= 1e-9;
    std::ostringstream d;
    d << "; MTP: " << *o.mtp_profile << " (cycle " << mtp.periodS() << " s)";
    if (!same_cycle) d << " - its cycle differs from the ankle's";
    mtp_note = d.str();
  }
  if (!p.references[0] && !p.references[1])
    throw UsageError("--joint " + o.joint.value_or("both") + ": the profile has no such joint column");
  p.context.profile_name = profile_file;
  p.context.profile_hash = profileHashOfFile(profile_file);
  p.context.reference_period_s = profile.periodS();
  if (o.mtp_profile && wanted[jointIndex(Joint::Mtp)]) {
    p.context.profile_name += " + MTP " + *o.mtp_profile;
    p.context.profile_hash += " + " + profileHashOfFile(*o.mtp_profile);
    if (!same_cycle) p.context.reference_period_s.reset();
  }
  std::ostringstream d;
  d << profile_file << " (" << profile.pointCount() << " points, cycle " << profile.periodS() << " s"
    << (profile.hasContact() ? ", with contact phases" : "") << (o.map ? ", map " + *o.map : "") << ")";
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
    if (arm.friction_comp) s.friction = p.friction[jointIndex(j)];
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
  spec.drive_config = p.drive_config;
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
  for (const std::string& line : o.eds_report) err << "rrf-trial: " << line << "\n";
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
  // A rig records into its own workspace file, never across the network (the control loop must not
  // wait on a server): `rrf-trial sync` pushes the finished trials to the lab store.
  if (TrialStore::isLabStoreLocation(p.workspace))
    throw UsageError(
        "--workspace: trials are recorded into a workspace file on this PC, not into the lab store "
        "(push them with rrf-trial sync --workspace FILE --to " +
        p.workspace + ")");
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
      row.friction_comp = arm.friction_comp;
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

// Decodes a candump -L log (ours, or any candump -L of this rig's bus) frame by frame for offline
// diagnosis: one line per frame (time, interface, raw frame, meaning), then counts per kind, and the
// malformed lines with file:line:column. Exit 1 when the file cannot be read or has malformed lines.
int canReplay(const std::string& file, bool summary, std::ostream& out, std::ostream& err) {
  std::map<std::string, std::size_t> counts;
  const auto r = hw::replayCandumpFile(file, [&](const hw::CandumpEntry& e) {
    const hw::canopen::FrameText t = hw::cia402::describeRigFrame(e.frame);
    ++counts[hw::canopen::frameClassName(t.cls)];
    if (!summary) {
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

// The engine trial the trial options of a durability run describe (one arm, the first seed).
EngineTrialSpec durabilitySegmentSpec(const std::vector<std::string>& trial_args) {
  std::vector<std::string> args{"run"};
  args.insert(args.end(), trial_args.begin(), trial_args.end());
  std::ostringstream quiet_out, errors;
  const ParseResult parsed = parseCommandLine(args, quiet_out, errors);
  if (parsed.exit_code) {
    // reportUsageError's first line, "rrf-trial run: <what>", without its prefix.
    std::string msg = errors.str();
    msg = msg.substr(0, msg.find('\n'));
    const std::string prefix = "rrf-trial run: ";
    if (msg.rfind(prefix, 0) == 0) msg = msg.substr(prefix.size());
    throw UsageError(msg);
  }
  const TrialOptions& o = parsed.command_line.trial;
  if (o.ablation) throw UsageError("--ablation: a durability run drives one controller");
  if (o.trials) throw UsageError("--trials: a durability run is one run (its segments are its trials)");
  // A run's excitation trials (its CCM checks) have their own length; its gait segments take the protocol's.
  if (o.duration_s && !o.reference) throw UsageError("--duration: the protocol says how long the run lasts");
  const Plan p = makePlan(parsed.command_line);
  EngineTrialSpec spec;
  spec.trial = trialConfig(p, p.arms.front(), p.first_seed);
  spec.context = p.context;
  spec.rig = p.bus;
  spec.iface = p.iface;
  spec.can_log = p.can_log;
  spec.drive_config = p.drive_config;
  spec.master_timeouts = p.master_timeouts;
  return spec;
}

int runCommand(const CommandLine& cl, const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  if (cl.command == "durability")
    return durabilityCommand(cl.durability, cl.trial.workspace.value_or(""),
                             std::vector<std::string>(args.begin() + 1, args.end()), durabilitySegmentSpec, out, err);
  if (cl.command == "durability-list") return durabilityListCommand(cl.durability_workspace, out);
  if (cl.command == "durability-report") return durabilityReportCommand(cl.durability, cl.durability_workspace, out);
  if (cl.command == "list" || cl.command == "show" || cl.command == "compare" || cl.command == "export" ||
      cl.command == "golden" || cl.command == "verify")
    return workspaceCommand(cl.command, cl.workspace, out, err);  // workspace_commands.cpp
  if (cl.command == "identify") return identifyCommand(cl.identify, out, err);
  if (cl.command == "sync" || cl.command == "lab-init" || cl.command == "lab-user" || cl.command == "rig")
    return labCommand(cl.command, cl.lab, out, err);  // lab_commands.cpp
  if (cl.command == "can-replay") {
    if (cl.files.size() != 1) throw UsageError("'can-replay' needs one candump -L log file");
    return canReplay(cl.files[0], cl.replay_summary, out, err);
  }
  if (cl.command == "twin-params") {
    const RigTwinParams t = cl.twin ? loadTwinParamsFile(*cl.twin) : RigTwinParams{};
    out << twinParamsToJson(t);
    return 0;
  }
  return execute(makePlan(cl), out, err);
}

}  // namespace

int runTrialCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  const ParseResult parsed = parseCommandLine(args, out, err);
  if (parsed.exit_code) return *parsed.exit_code;
  const CommandLine& cl = parsed.command_line;
  try {
    return runCommand(cl, args, out, err);
  } catch (const UsageError& e) {
    return reportUsageError(err, cl.command, e.what());
  } catch (const ProfileError& e) {
    err << "rrf-trial: profile: " << e.what() << "\n";
    return 1;
  } catch (const DurabilityProtocolError& e) {
    err << "rrf-trial: durability protocol: " << e.what() << "\n";
    return 1;
  } catch (const TwinParamsError& e) {
    err << "rrf-trial: twin parameters: " << e.what() << "\n";
    return 1;
  } catch (const TrialStoreError& e) {
    err << "rrf-trial: " << e.what() << "\n";  // "trial store FILE: ..." or "lab store u@host:port/db: ..."
    return 1;
  } catch (const std::invalid_argument& e) {
    // A configuration the engine refuses: a usage error like the others.
    return reportUsageError(err, cl.command, e.what());
  } catch (const std::exception& e) {
    err << "rrf-trial: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace rrf::cli
