#pragma once
// The CCM health check of a durability run: every reidentify_every_cycles cycles (and before the first
// one), each joint the run drives is lifted off the shoe's load and excited with a chirp (position
// mode, no contact) for a few seconds; the trial is recorded in the workspace and the CCM's friction
// (kappa_eta, nu_c and the rest of the identification's default free set) is fitted to it
// (identify/trial_identification.hpp). The run compares each check with its first: friction up by more
// than the protocol's maintenance.friction_rise is a maintenance warning (docs/footwear.md, "CCM health").
#include <cstdint>
#include <string>
#include <vector>

#include "durability_command.hpp"
#include "footwear/durability_protocol.hpp"
#include "trial/store/trial_store.hpp"

namespace rrf::cli {

struct CcmCheckJoint {
  Joint joint = Joint::Ankle;
  TrialId trial;
  double kappa_eta_Nm = 0.0, kappa_eta_se_Nm = 0.0;
  double nu_c_Nm_s_per_rad = 0.0, nu_c_se_Nm_s_per_rad = 0.0;
};

// The setup's arguments with the gait profile's options replaced by a chirp on one joint.
std::vector<std::string> excitationArgs(const std::vector<std::string>& setup_args, Joint joint, double duration_s);

// Runs and fits one check. adjust: applied to each excitation trial's spec before it runs (the twin's
// wear so far). Throws what identification and the store throw.
std::vector<CcmCheckJoint> runCcmCheck(const DurabilityProtocol& protocol, const std::vector<std::string>& setup_args,
                                       const std::string& workspace, const SegmentSpecFor& spec_for,
                                       const std::function<void(EngineTrialSpec&)>& adjust, TrialStore& store,
                                       const std::string& note);

// The check as a notice's JSON evidence, and read back.
std::string ccmCheckJson(const std::vector<CcmCheckJoint>& c);
std::vector<CcmCheckJoint> ccmCheckFromJson(const std::string& json);

}  // namespace rrf::cli
