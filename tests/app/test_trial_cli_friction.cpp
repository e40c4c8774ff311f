// rrf-trial's friction compensation: --friction-comp [--friction-model FILE] [--friction-comp-gain G]
// on run and paper, the ablation's two rows with it, the refusals, and the trial stored with it.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.hpp"

namespace rrf::cli {
namespace {

class FrictionCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "rrf-cli-fc-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string file(const char* name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << text;
    return path;
  }
  std::filesystem::path dir_;
};

// On the paper's sine the CCM friction is a large share of the PID's error: compensating it must show.
TEST_F(FrictionCli, RunWithCompensationTracksTheSineBetterThanWithout) {
  const std::vector<std::string> base{"run", "--trials", "1", "--duration", "10", "--format", "json"};
  std::vector<std::string> with = base;
  with.push_back("--friction-comp");
  const CliRun off = run(base), on = run(with);
  ASSERT_EQ(off.code, 0) << off.err;
  ASSERT_EQ(on.code, 0) << on.err;
  const auto a = nlohmann::json::parse(off.out)["rows"][0], b = nlohmann::json::parse(on.out)["rows"][0];
  EXPECT_EQ(a["friction_compensation"], false);
  EXPECT_EQ(b["friction_compensation"], true);
  EXPECT_EQ(b["label"], "pid+fc");
  EXPECT_LT(b["mean_deg"].get<double>(), 0.9 * a["mean_deg"].get<double>());
  EXPECT_NE(
      nlohmann::json::parse(on.out)["twin"].get<std::string>().find("friction compensation: model calibrated twin"),
      std::string::npos);
}

TEST_F(FrictionCli, AblationHasThePidAndAdaptiveRowsWithCompensation) {
  const CliRun r = run({"paper", "--ablation", "--trials", "1", "--duration", "4", "--format", "json"});
  ASSERT_EQ(r.code, 1) << r.err;  // the literal law trips, as without these rows
  std::vector<std::string> labels;
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& row : j["rows"]) labels.push_back(row["label"]);
  ASSERT_GE(labels.size(), 2u);
  EXPECT_EQ(labels[labels.size() - 2], "pid+fc");
  EXPECT_EQ(labels.back(), "adaptive+fc");
  const CliRun text = run({"paper", "--ablation", "--trials", "1", "--duration", "4"});
  EXPECT_NE(text.out.find("adaptive+fc"), std::string::npos) << text.out;
}

TEST_F(FrictionCli, PaperWithCompensationTitlesItsColumns) {
  const CliRun r = run({"paper", "--friction-comp", "--friction-comp-gain", "0.5", "--trials", "1", "--duration", "4"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* s : {"PID + friction comp.", "Adaptive + friction comp.", "gain 0.5"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST_F(FrictionCli, RefusalsSayWhatIsWrong) {
  const CliRun no_flag = run({"run", "--friction-comp-gain", "0.5", "--duration", "2", "--trials", "1"});
  EXPECT_EQ(no_flag.code, 2);
  EXPECT_NE(no_flag.err.find("--friction-model and --friction-comp-gain need --friction-comp"), std::string::npos)
      << no_flag.err;
  const CliRun gain = run({"run", "--friction-comp", "--friction-comp-gain", "1.5"});
  EXPECT_EQ(gain.code, 2);
  EXPECT_NE(gain.err.find("--friction-comp-gain"), std::string::npos) << gain.err;
  const std::string bad =
      file("bad.json", R"({"format":"rrf-twin-params","version":1,"mtp":{"ccm":{"kappa_eta_Nm":50}}})");
  const CliRun model = run({"run", "--friction-comp", "--friction-model", bad, "--duration", "2", "--trials", "1"});
  EXPECT_EQ(model.code, 2);
  EXPECT_NE(model.err.find("mtp: friction model: ccm.kappa_eta_Nm = 50 is outside [0, 10] N m"), std::string::npos)
      << model.err;
  const CliRun both = run({"paper", "--ablation", "--friction-comp"});
  EXPECT_EQ(both.code, 2);
  EXPECT_NE(both.err.find("leave out --friction-comp"), std::string::npos) << both.err;
}

TEST_F(FrictionCli, TheModelFileAndTheGainAreStoredWithTheTrialAndShown) {
  const std::string model =
      file("identified.json", R"({"format":"rrf-twin-params","version":1,"ankle":{"ccm":{"kappa_eta_Nm":0.55}}})");
  const std::string ws = (dir_ / "ws.rrfw").string();
  const CliRun r = run({"run", "--friction-comp", "--friction-model", model, "--friction-comp-gain", "0.8", "--trials",
                        "1", "--duration", "3", "--workspace", ws, "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string id = std::to_string(nlohmann::json::parse(r.out)["rows"][0]["trial_ids"][0].get<std::int64_t>());
  const CliRun j = run({"show", "--workspace", ws, id, "--format", "json"});
  ASSERT_EQ(j.code, 0) << j.err;
  const auto fc = nlohmann::json::parse(j.out)["config"]["axes"]["ankle"]["friction_compensation"];
  EXPECT_EQ(fc["enabled"], true);
  EXPECT_EQ(fc["gain"], 0.8);
  EXPECT_EQ(fc["model"]["kappa_eta_Nm"], 0.55);
  EXPECT_EQ(fc["model_source"], model);
  const CliRun text = run({"show", "--workspace", ws, id});
  EXPECT_NE(
      text.out.find("friction     ankle: compensated, gain 0.8, blend 0.2 s, model " + model + " (kappa_eta 0.55 N m"),
      std::string::npos)
      << text.out;
}

}  // namespace
}  // namespace rrf::cli
