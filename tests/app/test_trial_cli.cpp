#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "trial_cli.hpp"

namespace rrf::cli {
namespace {

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = runTrialCli(args, out, err);
  return {code, out.str(), err.str()};
}

TEST(TrialCli, PaperJsonHasOneRowPerControllerInTable3Terms) {
  const CliRun r = run({"paper", "--trials", "3", "--duration", "8", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][0]["controller"], "pid");
  EXPECT_EQ(j["rows"][1]["controller"], "adaptive");
  for (const auto& row : j["rows"]) {
    ASSERT_EQ(row["rmse_deg"].size(), 3u);
    double sum = 0.0;
    for (const auto& v : row["rmse_deg"]) sum += v.get<double>();
    EXPECT_NEAR(row["mean_deg"].get<double>(), sum / 3.0, 1e-12);
    EXPECT_GT(row["sd_deg"].get<double>(), 0.0);
    // % of range = mean / 50 deg x 100 on the paper's sine.
    EXPECT_NEAR(row["pct_of_range"].get<double>(), row["mean_deg"].get<double>() / 50.0 * 100.0, 1e-3);
    EXPECT_EQ(row["paper"]["mean_deg"].is_number(), true);
  }
}

TEST(TrialCli, PaperTextIsLaidOutLikeTable3) {
  const CliRun r = run({"paper", "--trials", "2", "--duration", "6"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* s : {"Control Trials", "PID Control", "Robust Adaptive Control", "Average", "% to Max Range", "SD",
                        "Paper (Table 3)", "0.8001 ± 0.0051°"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
}

TEST(TrialCli, ForeignCsvRunsThroughAColumnMappingWithoutEditing) {
  const CliRun r = run({"run", "--profile", RRF_TEST_DATA_DIR "/cli/foreign_time_s.csv", "--map",
                        "time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg", "--trials", "2", "--duration",
                        "6", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 1u);
  EXPECT_EQ(j["rows"][0]["joint"], "ankle");
  EXPECT_TRUE(j["rows"][0]["contact_rmse_deg"][0].is_number());  // contact phases were mapped
  EXPECT_TRUE(j["rows"][0]["swing_rmse_deg"][0].is_number());
}

TEST(TrialCli, ShippedRealProfileRunsBothControllersEachInTurn) {
  for (const char* c : {"pid", "adaptive"}) {
    const CliRun r = run({"run", "--controller", c, "--profile",
                          RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv", "--map",
                          "pct=pct_gait_cycle,stride=0.7,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms", "--trials",
                          "1", "--duration", "6"});
    EXPECT_EQ(r.code, 0) << c << ": " << r.err;
    EXPECT_NE(r.out.find("Contact RMSE"), std::string::npos);
  }
}

TEST(TrialCli, RealAnkleAndSyntheticMtpRunTogether) {
  const CliRun r = run({"run", "--profile", RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv", "--map",
                        "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms", "--stride", "0.864",
                        "--mtp-profile", RRF_RESOURCES_DIR "/profiles/synthetic_mtp_running_3p5ms.csv", "--mtp-map",
                        "pct=pct_gait_cycle,mtp=mtp_deg,contact=contact", "--trials", "1", "--duration", "6", "--format",
                        "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][0]["joint"], "ankle");
  EXPECT_EQ(j["rows"][1]["joint"], "mtp");
  EXPECT_NE(j["reference"].get<std::string>().find("MTP:"), std::string::npos);
}

TEST(TrialCli, BadArgumentsSayWhatIsWrongAndExit2) {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{}, "no command"},
      {{"fly"}, "unknown command 'fly'"},
      {{"run", "--controller", "fuzzy"}, "--controller: expected pid or adaptive, got 'fuzzy'"},
      {{"run", "--trials", "x"}, "--trials: expected a whole number, got 'x'"},
      {{"run", "--trials", "0"}, "--trials: 0 is outside the accepted range"},
      {{"run", "--duration", "-3"}, "--duration: -3 is outside the accepted range"},
      {{"run", "--rate", "50"}, "--rate: 50 is outside"},
      {{"run", "--format", "xml"}, "--format: expected text or json"},
      {{"run", "--map", "time=t"}, "--map, --stride, --mtp-profile and --mtp-map need --profile"},
      {{"run", "--trials"}, "--trials: missing its value"},
      {{"paper", "--controller", "pid"}, "'--controller' is not an option of 'paper'"},
      {{"run", "--joint", "mtp"}, "give --profile to run the MTP"},
      {{"run", "--profile", RRF_TEST_DATA_DIR "/cli/foreign_time_s.csv", "--map", "time=time_s,ankle=ankle_angle_r_deg", "--mtp-map", "x=y"}, "--mtp-map needs --mtp-profile"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.message;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << r.err;
  }
}

TEST(TrialCli, BadFilesNameTheFileAndExit1) {
  CliRun r = run({"run", "--profile", "/nonexistent/walk.csv"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/walk.csv"), std::string::npos) << r.err;
  r = run(
      {"run", "--profile", RRF_TEST_DATA_DIR "/cli/foreign_time_s.csv", "--map", "time=time_s,ankle=no_such_column"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("no_such_column"), std::string::npos) << r.err;
  r = run({"run", "--twin", "/nonexistent/twin.json"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("twin parameters"), std::string::npos) << r.err;
}

TEST(TrialCli, TwinParamsPrintsTheFileFormatItReads) {
  const CliRun r = run({"twin-params"});
  ASSERT_EQ(r.code, 0);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["format"], "rrf-twin-params");
  EXPECT_TRUE(j["ankle"]["ccm"]["kappa_eta_Nm"].is_number());
}

TEST(TrialCli, HelpAndVersion) {
  EXPECT_EQ(run({"--help"}).code, 0);
  EXPECT_NE(run({"--help"}).out.find("reproduce Table 3"), std::string::npos);
  EXPECT_NE(run({"--version"}).out.find("0."), std::string::npos);
}

}  // namespace
}  // namespace rrf::cli
