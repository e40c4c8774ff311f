#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf::cli {
namespace {

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("rrf-identify-" + std::to_string(::getpid()) + "-" + name);
}

// The whole path an operator takes: record two excitation trials on a twin whose friction differs
// from the calibrated one (no drift, so the truth is one number), identify from one with the other
// held out, read the identified twin back with --twin.
TEST(TrialCliIdentify, FitsRecordedTrialsReportsAndWritesATwinFileWithProvenance) {
  const auto ws = tempPath("ws.rrfw");
  const auto rig = tempPath("rig.json");
  const auto out_twin = tempPath("identified.json");
  std::filesystem::remove(ws);
  RigTwinParams changed;
  for (AxisTwinParams* a : {&changed.ankle, &changed.mtp}) {
    a->drift.friction_scale_sd = a->drift.initial_scale_sd = a->drift.offset_sd_Nm = 0.0;
    a->ccm.kappa_eta_Nm *= 1.3;
  }
  std::ofstream(rig) << twinParamsToJson(changed);
  const CliRun rec =
      run({"run",   "--reference",  "chirp",      "--band",      "0.2,3",    "--amplitude", "15", "--joint",
           "ankle", "--controller", "pid",        "--trials",    "2",        "--duration",  "10", "--steady-start",
           "2",     "--twin",       rig.string(), "--workspace", ws.string()});
  ASSERT_EQ(rec.code, 0) << rec.err;

  RigTwinParams prior;
  for (AxisTwinParams* a : {&prior.ankle, &prior.mtp})
    a->drift.friction_scale_sd = a->drift.initial_scale_sd = a->drift.offset_sd_Nm = 0.0;
  const auto prior_file = tempPath("prior.json");
  std::ofstream(prior_file) << twinParamsToJson(prior);
  const CliRun id = run({"identify", "--workspace", ws.string(), "1", "--held-out", "2", "--joint", "ankle", "--twin",
                         prior_file.string(), "--max-iterations", "20", "--out", out_twin.string()});
  ASSERT_EQ(id.code, 0) << id.err << id.out;
  EXPECT_NE(id.out.find("ankle: iteration 1/20"), std::string::npos) << id.out;
  EXPECT_NE(id.out.find("ccm.kappa_eta_Nm"), std::string::npos) << id.out;
  EXPECT_NE(id.out.find("held-out trial 2, joint angle NRMSE: identified twin"), std::string::npos) << id.out;

  const RigTwinParams identified = loadTwinParamsFile(out_twin);
  EXPECT_NEAR(identified.ankle.ccm.kappa_eta_Nm, changed.ankle.ccm.kappa_eta_Nm, 0.05 * changed.ankle.ccm.kappa_eta_Nm);
  EXPECT_EQ(identified.mtp.ccm.kappa_eta_Nm, prior.mtp.ccm.kappa_eta_Nm);  // not fitted: the prior's
  std::ifstream in(out_twin);
  const auto j = nlohmann::json::parse(in);
  const auto& prov = j.at("provenance");
  ASSERT_EQ(prov.at("fitted_trials").size(), 1u);
  EXPECT_EQ(prov.at("fitted_trials")[0].at("trial_id"), 1);
  EXPECT_EQ(prov.at("fitted_trials")[0].at("content_hash").get<std::string>().rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(prov.at("held_out_trial").at("trial_id"), 2);
  EXPECT_FALSE(prov.at("software_version").get<std::string>().empty());
  const auto& k = prov.at("joints").at("ankle").at("parameters").at("ccm.kappa_eta_Nm");
  EXPECT_EQ(k.at("status"), "identified");
  EXPECT_GT(k.at("std_error").get<double>(), 0.0);
  EXPECT_EQ(prov.at("joints").at("ankle").at("parameters").at("joint.inertia_kgm2").at("status"), "fixed");

  // Bad requests say what is wrong.
  const CliRun same = run({"identify", "--workspace", ws.string(), "1", "--held-out", "1"});
  EXPECT_EQ(same.code, 1);
  EXPECT_NE(same.err.find("trial 1 is both fitted and held out"), std::string::npos) << same.err;
  const CliRun missing = run({"identify", "--workspace", ws.string(), "9"});
  EXPECT_NE(missing.code, 0);
  EXPECT_NE(missing.err.find("9"), std::string::npos) << missing.err;
  const CliRun bad_key = run({"identify", "--workspace", ws.string(), "1", "--free", "ccm.nope"});
  EXPECT_EQ(bad_key.code, 1);
  EXPECT_NE(bad_key.err.find("'ccm.nope' is not a parameter the fit can estimate"), std::string::npos) << bad_key.err;
  for (const auto& f : {ws, rig, out_twin, prior_file}) std::filesystem::remove(f);
}

}  // namespace
}  // namespace rrf::cli
