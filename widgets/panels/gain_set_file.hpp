#pragma once
// The gains as the operator sees them (in the paper's units, Tables 1-2), their conversion to the SI
// gains the engine takes, and named gain sets saved as JSON.
//
// Paper units (core/control/paper_presets.hpp): output-side angles in degrees, the proximal signals xi
// in radians, u_c in the drive's command unit (1 cmd = PaperUnitConvention::command_unit_Nm, 0.1 N m
// on the default twin). The conversion goes through pidFromPaper()/adaptiveFromPaper() and nowhere
// else: both are linear in every gain, so the way back divides by the image of a unit gain.
//
// Gain set file (one JSON object; every key carries its unit):
//   { "format": "rrf-gain-set", "version": 2, "name": "...", "saved_by": "RRF Workbench 0.1.0",
//     "command_unit_Nm": 0.1, "xi_unit": "rad",
//     "joints": { "ankle": { "pid": {...}, "adaptive": {...} }, "mtp": { ... } } }
//   pid:      K_cmd_per_deg, K_I_cmd_per_deg_s, K_D_cmd_s_per_deg, derivative_cutoff_Hz, output_limit_Nm
//   adaptive: k_per_s, lambda_per_s, delta_cmd_s4_per_deg3, mu_per_s2, rho_per_deg2, gamma_1_per_rad2_s2,
//             gamma_2_per_rad2, gamma_3_s2_per_rad2, sigma_per_s, psi_upper_bound_x_psi0,
//             boundary_layer_deg_s; since version 2 also adaptation_variant ("literal" | "projection" |
//             "desired-compensation", control/adaptive_controller.hpp), dead_zone_deg_s,
//             sigma_theta_per_s, psi_lower_bound_x_psi0, b_lower_per_s, b_upper_per_s, H_lower_deg_s2,
//             H_upper_deg_s2, theta_{1,2,3}_{lower,upper}_{deg_s2_per_rad, deg_s_per_rad, deg_per_rad}
//   A version 1 file (written before the variants) means the former law: "projection" at the legacy
//   bounds with no dead zone and sigma_per_s for theta too (legacyAdaptiveFromPaper(), paper_presets.hpp).
// Gains are not range-checked here, so a set outside the plausible ranges can still be loaded, looked at
// and corrected: the Gains panel checks every field against its descriptor (control/gain_limits.hpp) when
// it is applied, and the engine validates what it is sent.
#include <array>
#include <filesystem>
#include <string>

#include "common/joint.hpp"
#include "control/adaptive_controller.hpp"
#include "control/paper_presets.hpp"
#include "control/pid_controller.hpp"

namespace rrf::gui {

inline constexpr const char* kGainSetFormat = "rrf-gain-set";
inline constexpr int kGainSetVersion = 2;

// Eq. 9-10 as in Table 2, plus the two practical settings the operator sets in SI.
struct PaperPidFields {
  double K_cmd_per_deg = 0.0;
  double K_I_cmd_per_deg_s = 0.0;
  double K_D_cmd_s_per_deg = 0.0;
  double derivative_cutoff_hz = 0.0;
  double output_limit_Nm = 0.0;
};

// Eq. 12-16 as in Table 1, plus the robustness settings beyond the paper.
struct PaperAdaptiveFields {
  double k_per_s = 0.0;
  double lambda_per_s = 0.0;
  double delta = 0.0;                 // cmd s^4 / deg^3
  double mu = 0.0;                    // 1/s^2
  double rho = 0.0;                   // 1/deg^2
  std::array<double, 3> gamma{};      // 1/(rad^2 s^2), 1/rad^2, s^2/rad^2 (xi in rad)
  double sigma_per_s = 0.0;           // one leakage for every estimate
  double psi_upper_factor = 0.0;      // upper projection bound of psi^, as a multiple of psi_0
  double boundary_layer_deg_s = 0.0;  // 0: sgn(z2) as in the paper
  // How the estimates adapt, and the variant's settings (AdaptationVariant).
  AdaptationVariant variant = AdaptationVariant::Projection;
  double dead_zone_deg_s = 0.0;    // on z2 in the update laws; 0: none
  double sigma_theta_per_s = 0.0;  // leakage of theta^ (sigma_per_s: psi^, b^, H^)
  // The other projection bounds (the variants but literal), in the paper's units: psi^ as a multiple of
  // psi_0, H^ in deg/s^2, b^ in 1/s, theta^_i so that theta^_i xi_i is in deg/s^2 with xi in rad.
  double psi_lower_factor = 0.0;
  double b_lower_per_s = 0.0;
  double b_upper_per_s = 0.0;
  double H_lower_deg_s2 = 0.0;
  double H_upper_deg_s2 = 0.0;
  std::array<double, 3> theta_lower{};  // deg/(s^2 rad), deg/(s rad), deg/rad
  std::array<double, 3> theta_upper{};
};

struct JointGainFields {
  PaperPidFields pid;
  PaperAdaptiveFields adaptive;
};

using GainFieldsByJoint = std::array<JointGainFields, kJointCount>;  // by jointIndex()

// Table 2 and Table 1 (with the variant and bounds adaptiveFromPaper() sets and no boundary layer).
PaperPidFields paperTable2Fields();
PaperAdaptiveFields paperTable1Fields();

// SI -> paper units.
PaperPidFields paperPidFields(const PidGains& g, const PaperUnitConvention& c = {});
PaperAdaptiveFields paperAdaptiveFields(const AdaptiveGains& g, const PaperUnitConvention& c = {});
// Paper units -> SI. What the fields do not cover (integral limit, speed-limit law, filter cutoffs,
// initial estimates, other projection bounds) is taken from `base`, normally the accepted gains.
PidGains pidGainsFromFields(const PaperPidFields& f, const PidGains& base, const PaperUnitConvention& c = {});
AdaptiveGains adaptiveGainsFromFields(const PaperAdaptiveFields& f, const AdaptiveGains& base,
                                      const PaperUnitConvention& c = {});
JointGainFields fieldsOf(const PidGains& pid, const AdaptiveGains& adaptive, const PaperUnitConvention& c = {});
// The same gains expressed in another convention (another command unit): through SI.
JointGainFields convertFields(const JointGainFields& f, const PaperUnitConvention& from, const PaperUnitConvention& to);

struct GainSet {
  std::string name;
  PaperUnitConvention units;  // the file's command unit (xi is always in rad)
  GainFieldsByJoint joints{};
};

// Writes the set (through a temporary file renamed into place, so a failed save leaves any old file
// intact). Throws std::runtime_error naming the file when it cannot be written.
void saveGainSet(const std::filesystem::path& path, const std::string& name, const GainFieldsByJoint& joints,
                 const PaperUnitConvention& units = {});
// Reads a set. Throws std::runtime_error with a message naming the file and the offending key
// (missing, unknown, not a number, wrong format marker or version, not JSON).
GainSet loadGainSet(const std::filesystem::path& path);

}  // namespace rrf::gui
