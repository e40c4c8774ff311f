#pragma once
// Identification from a workspace's trials: reads the recorded samples, fits each joint
// (ccm_identification.hpp), scores the fit on a held-out trial with the identified and with the prior
// parameters, and writes the result as a twin parameter file (the format --twin reads) with its
// provenance. Used by `rrf-trial identify` and by the Trials view's Identify.
#include <optional>
#include <string>
#include <vector>

#include "identify/ccm_identification.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf {

// One joint's record of a recorded trial. Refuses (IdentificationError, naming the trial and sample)
// samples that a fit cannot use: a joint that is not enabled, lost I/O, or ground contact (the fit
// models the unloaded joint). The actuator torque is the recorded joint torque estimate / n.
AxisRecord axisRecordOf(const std::vector<EngineSample>& samples, Joint joint, double rate_hz,
                        const AxisTwinParams& params, const std::string& label);

struct TrialProvenance {
  std::int64_t trial_id = 0;
  std::string started_utc;
  std::string content_hash;  // "fnv1a64:..." of the channels fitted, as the trial store returned them
};

struct IdentificationRequest {
  std::vector<TrialId> fit_trials;
  std::optional<TrialId> held_out;  // scored, not fitted
  std::vector<Joint> joints{Joint::Ankle, Joint::Mtp};
  RigTwinParams prior;  // the starting point and every parameter the fit holds
  // false: each joint's prior is the twin the first fitted trial recorded (TrialMeta::twin_params_json)
  // when it has one, else prior.
  bool prior_given = false;
  FitOptions options;
};

struct JointIdentification {
  JointFit fit;
  std::optional<RecordFit> held_out_identified;  // the held-out trial predicted by the identified twin
  std::optional<RecordFit> held_out_prior;       // ... and by the prior
};

struct IdentificationResult {
  std::vector<JointIdentification> joints;
  RigTwinParams identified;  // the prior with every fitted joint's estimates in
  std::vector<TrialProvenance> fitted;
  std::optional<TrialProvenance> held_out;
  std::string finished_utc;
  std::string software_version;
  bool cancelled = false;
};

// Runs the request against the store. Throws IdentificationError (and TrialStoreError from the store).
IdentificationResult identifyTrials(const TrialStore& store, const IdentificationRequest& request);

// The identified twin as a parameter file: every parameter, and a "provenance" object (fitted and
// held-out trials with their hashes, the date, the software version, each estimate with its standard
// error and status). loadTwinParamsFile reads it back; the provenance is kept, not interpreted.
std::string identifiedTwinJson(const IdentificationResult& result);

// A plain-text table of the result (the CLI prints it; the GUI shows it in a dialog).
std::string identificationReportText(const IdentificationResult& result);

}  // namespace rrf
