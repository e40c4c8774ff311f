#pragma once
// The full record of what a trial was (TrialMeta, stored with it): controller and gains, profile and its
// content hash, twin parameters or drive identity, rate, software version, operator, footwear, notes,
// tags - built from the engine configuration the trial runs with plus what the run knows about itself.
//
// config_json (TrialMeta::config_json) is one JSON object:
//   {
//     "schema": 1,
//     "rate_hz": 1000, "mode": "position", "ramp_in_s": 0, "blend_s": 0.02,
//     "steady_start_s": 5,            // the comparison's steady-state window start (TrialContext)
//     "reference_period_s": 0.8643,   // the gait cycle, when known (null otherwise)
//     "seed": 1,                      // the twin's seed, when on the twin (null otherwise)
//     "profile": {"name": "...", "hash": "fnv1a64:..."},
//     "axes": {"ankle": {"enabled": true, "law": "pid",
//                        "reference": {"min_rad": .., "max_rad": .., "has_contact_phases": false},
//                        "gains_si": {"pid": {...}, "adaptive": {...}, "torque": {...}},
//                        "gains_paper": {"pid": {"K": .., "K_I": .., "K_D": ..},
//                                        "adaptive": {"k": .., "lambda": .., ..., "psi0": .., "H0": ..}},
//                        "friction_compensation": {"enabled": false, "gain": 1, "blend_s": 0.2,
//                                                  "proximal_cutoff_hz": 50, "model_source": "...",
//                                                  "model": {"kappa_phi_Nm_per_rad": .., ... "bw_n": ..}},
//                        "limits_si": {...}},
//              "mtp": {...}},
//     "paper_units": {"command_unit_Nm": 0.1, "xi_in_degrees": false},
//     "extra": {...}                  // TrialContext::extra_json, verbatim (must be a JSON object)
//   }
// SI keys carry their unit in the name (kp_Nm_per_rad); the paper's gains are in the paper's units
// (control/paper_presets.hpp: angles in degrees, u_c in drive command units).
//
// Profile content hash: FNV-1a 64 (reference/gait_profile.hpp fnv1a64), written "fnv1a64:" + 16 lower
// case hex digits, of the profile file's exact bytes, or for a built-in reference of its canonical
// definition text (e.g. "sine amplitude_rad=0.436332312998582 frequency_hz=1.157 offset_rad=0"). A
// fingerprint to tell profiles apart, not a security hash.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "control/paper_presets.hpp"
#include "engine/engine.hpp"
#include "trial/store/trial_store.hpp"
#include "twin/twin_params.hpp"

namespace rrf {

// What the run knows beyond the engine configuration.
struct TrialContext {
  std::string controller;  // "pid" | "adaptive" | ...; empty: from the enabled axes' laws
  std::string profile_name;
  std::string profile_hash;           // profileHashOfFile / profileHashOfDefinition
  std::optional<RigTwinParams> twin;  // on the digital twin: stored as twin_params_json
  std::optional<std::uint64_t> seed;  // the twin's seed
  std::string drive_identity;         // on the rig: vendor/serial/firmware
  std::string operator_name;
  std::string footwear_id;
  std::string notes;
  std::vector<std::string> tags;
  double steady_start_s = 5.0;               // comparison window start, trial time
  std::optional<double> reference_period_s;  // the gait cycle (s), when known
  PaperUnitConvention paper_units;           // for the gains in paper units
  std::string extra_json;                    // optional JSON object stored under "extra"
  // Where the friction compensation's model came from (a twin parameter file, or "calibrated twin").
  std::string friction_model_source;
};

// "fnv1a64:0123456789abcdef" of the bytes.
std::string profileHashOfBytes(std::string_view bytes);
// Of the file's exact bytes. Throws std::runtime_error naming the file when it cannot be read.
std::string profileHashOfFile(const std::filesystem::path& file);
// Of a built-in reference's canonical definition text.
std::string profileHashOfDefinition(std::string_view definition);

// The paper's gains back from SI (the inverse of pidFromPaper / adaptiveFromPaper).
PaperPidTable paperPidFromSi(const PidGains& g, const PaperUnitConvention& c = {});
PaperAdaptiveTable paperAdaptiveFromSi(const AdaptiveGains& g, const PaperUnitConvention& c = {});

// config_json for the configuration (see above). Throws std::invalid_argument when extra_json is not a
// JSON object.
std::string trialConfigJson(const EngineConfig& config, const TrialContext& context);
// Every TrialMeta field: controller, mode, rate, profile, hash, twin parameters (twinParamsToJson) or
// drive identity, software version (rrf::kVersion), operator, footwear, notes, tags, config_json.
// started_utc is left empty (the store fills it).
TrialMeta buildTrialMeta(const EngineConfig& config, const TrialContext& context);

// What the analysis needs back from a stored trial's config_json; fields missing (older or foreign
// records, malformed JSON) stay unset.
struct StoredTrialConfig {
  std::optional<double> steady_start_s;
  std::optional<double> reference_period_s;
  std::optional<double> rate_hz;
  std::optional<std::uint64_t> seed;
  // Per joint, for the figures of a stored trial (trial_metrics_sink.hpp): the adaptive law's variant
  // and projection bounds when the joint ran the adaptive law (the other gains are left at their
  // defaults), and the running law's output limit.
  std::array<std::optional<AdaptiveGains>, kJointCount> adaptive_bounds{};
  std::array<double, kJointCount> clamp_Nm{};
  // Per joint, the CCM friction feed-forward the trial ran with (unset: a record from before it, i.e. off).
  std::array<std::optional<FrictionCompensation>, kJointCount> friction{};
  std::array<std::string, kJointCount> friction_model_source{};
};
StoredTrialConfig parseStoredTrialConfig(std::string_view config_json) noexcept;

}  // namespace rrf
