#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/units.hpp"

#include "cli_run.hpp"

namespace rrf::cli {
namespace {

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

TEST(TrialCli, AStrideBesidesADifferentStrideInTheMappingIsRefused) {
  const std::string profile = RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv";
  const std::string map = "pct=pct_gait_cycle,stride=0.70,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms,unit=deg";
  const CliRun refused = run({"run", "--profile", profile, "--map", map, "--stride", "0.9", "--duration", "2"});
  EXPECT_EQ(refused.code, 2) << refused.out;
  EXPECT_NE(refused.err.find("contradicts the stride= in --map"), std::string::npos) << refused.err;
  // The same stride twice is no contradiction.
  const CliRun same = run({"run", "--profile", profile, "--map", map, "--stride", "0.70", "--duration", "2"});
  EXPECT_EQ(same.code, 0) << same.err;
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
  const CliRun r =
      run({"run", "--profile", RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv", "--map",
           "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms", "--stride", "0.864", "--mtp-profile",
           RRF_RESOURCES_DIR "/profiles/synthetic_mtp_running_3p5ms.csv", "--mtp-map",
           "pct=pct_gait_cycle,mtp=mtp_deg,contact=contact", "--trials", "1", "--duration", "6", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][0]["joint"], "ankle");
  EXPECT_EQ(j["rows"][1]["joint"], "mtp");
  EXPECT_NE(j["reference"].get<std::string>().find("MTP:"), std::string::npos);
}

TEST(TrialCli, AblationTakesTheAdaptiveLawApartInOneTable) {
  const CliRun r = run({"paper", "--ablation", "--trials", "2", "--duration", "6", "--format", "json"});
  // The literal law diverges on the twin (the supervisor stops it): the run says so and exits 1.
  EXPECT_EQ(r.code, 1) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  std::vector<std::string> labels;
  for (const auto& row : j["rows"]) labels.push_back(row["label"]);
  EXPECT_EQ(labels, (std::vector<std::string>{"pid", "adaptive", "literal", "projection-old", "no-adaptation",
                                              "delta=0", "pid+fc", "adaptive+fc"}));
  for (const auto& row : j["rows"]) {
    ASSERT_EQ(row["figures"].size(), 2u) << row["label"];
    if (row["label"] == "literal") {
      EXPECT_EQ(row["unstable_trials"], 2);
      EXPECT_NE(row["trip_causes"][0].get<std::string>(), "");
      continue;
    }
    EXPECT_EQ(row["unstable_trials"], 0) << row["label"];
    EXPECT_GT(row["figures"][0]["command_rms_Nm"].get<double>(), 0.0);
  }
  // The former law sits at its psi bound; with no adaptation nothing moves off psi_0.
  EXPECT_GT(j["rows"][3]["figures"][0]["at_bound_fraction"]["psi"].get<double>(), 0.5);
  EXPECT_EQ(j["rows"][4]["figures"][0]["final_estimates"]["psi_Nm_s2_per_rad"].get<double>(),
            j["rows"][4]["figures"][1]["final_estimates"]["psi_Nm_s2_per_rad"].get<double>());
  const CliRun text = run({"paper", "--ablation", "--trials", "2", "--duration", "6"});
  for (const char* s :
       {"ablation of the robust adaptive law", "projection-old", "no-adaptation", "delta=0", "stopped: "})
    EXPECT_NE(text.out.find(s), std::string::npos) << s << "\n" << text.out;
}

TEST(TrialCli, HybridModeReportsTheSwitchingInstants) {
  const CliRun r = run({"run", "--controller", "pid", "--mode", "hybrid", "--profile",
                        RRF_RESOURCES_DIR "/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv", "--map",
                        "pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms", "--stride", "0.864",
                        "--trials", "1", "--duration", "8", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mode"], "hybrid");
  const auto& f = j["rows"][0]["figures"][0];
  // 8 s at a 0.864 s stride: 9 foot strikes and toe-offs, give or take the first and the last.
  EXPECT_GE(f["foot_strike_error_deg"]["count"].get<int>(), 8);
  EXPECT_GE(f["toe_off_error_deg"]["count"].get<int>(), 8);
  EXPECT_TRUE(f["switch_command_step_Nm"]["max_abs"].is_number());
  EXPECT_TRUE(f["contact_torque_rmse_Nm"].is_number());
}

TEST(TrialCli, ExcitationReferencesRunAndAreRecordedAsBuiltIn) {
  const CliRun chirp = run({"run", "--reference", "chirp", "--band", "0.2,3", "--amplitude", "15", "--trials", "1",
                            "--duration", "8", "--steady-start", "2", "--format", "json"});
  ASSERT_EQ(chirp.code, 0) << chirp.err;
  EXPECT_NE(chirp.out.find("chirp 0.2-3 Hz, 15 deg, sweep 20 s"), std::string::npos) << chirp.out;
  const CliRun ms = run({"run", "--reference", "multisine", "--band", "0.5,2", "--excitation-period", "4", "--joint",
                         "mtp", "--trials", "1", "--duration", "8", "--steady-start", "2", "--format", "json"});
  ASSERT_EQ(ms.code, 0) << ms.err;
  // 0.5 to 2 Hz in steps of 1/4 s: k = 2..8, 7 harmonics.
  EXPECT_NE(ms.out.find("multisine 0.5-2 Hz (7 harmonics of 1/4 s), 15 deg"), std::string::npos) << ms.out;
  EXPECT_NE(ms.out.find("\"mtp\""), std::string::npos) << ms.out;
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
      {{"run", "--reference", "square"}, "--reference: expected sine, chirp or multisine, got 'square'"},
      {{"run", "--band", "0.2,5"}, "--band, --amplitude, --offset and --excitation-period need --reference chirp"},
      {{"run", "--reference", "chirp", "--band", "5,0.2"}, "--band: LOW < HIGH"},
      {{"run", "--reference", "multisine", "--band", "1,1.05", "--excitation-period", "5"}, "fewer than 2 harmonics"},
      {{"run", "--reference", "chirp", "--profile", "x.csv"}, "--reference and --profile exclude each other"},
      {{"run", "--reference", "chirp", "--mode", "hybrid"}, "needs a profile with contact phases"},
      {{"run", "--trials", "0"}, "--trials: 0 is outside the accepted range"},
      {{"run", "--duration", "-3"}, "--duration: -3 is outside the accepted range"},
      {{"run", "--rate", "50"}, "--rate: 50 is outside"},
      {{"run", "--format", "xml"}, "--format: expected text or json"},
      {{"run", "--map", "time=t"}, "--map, --stride, --mtp-profile and --mtp-map need --profile"},
      {{"run", "--trials"}, "--trials: missing its value"},
      {{"paper", "--controller", "pid"}, "'--controller' is not an option of 'paper'"},
      {{"run", "--joint", "mtp"}, "give --profile to run the MTP"},
      {{"run", "--profile", RRF_TEST_DATA_DIR "/cli/foreign_time_s.csv", "--map", "time=time_s,ankle=ankle_angle_r_deg",
        "--mtp-map", "x=y"},
       "--mtp-map needs --mtp-profile"},
      {{"run", "--mode", "walk"}, "--mode: expected position, torque or hybrid, got 'walk'"},
      {{"run", "--mode", "hybrid"}, "needs a profile with contact phases (--profile): the paper's sine has none"},
      {{"run", "--profile", RRF_TEST_DATA_DIR "/cli/foreign_time_s.csv", "--map", "time=time_s,ankle=ankle_angle_r_deg",
        "--mode", "hybrid"},
       "has no contact phases for the ankle"},
      {{"run", "--contact-torque", "3"}, "--contact-torque needs --mode torque or --mode hybrid"},
      {{"run", "--adaptation", "magic"}, "--adaptation: expected literal, projection or desired-compensation"},
      {{"run", "--psi-bounds", "2"}, "--psi-bounds: expected MIN,MAX"},
      {{"run", "--psi-bounds", "1.1,2"}, "MIN <= 1 <= MAX"},
      {{"paper", "--ablation", "--controller", "pid"}, "'--controller' is not an option of 'paper'"},
      {{"run", "--ablation", "--controller", "pid"}, "--ablation runs every controller"},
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

TEST(TrialCli, HelpListsTheSubcommands) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--help"}, {"-h"}, {"help"}}) {
    const CliRun r = run(args);
    EXPECT_EQ(r.code, 0) << args[0];
    EXPECT_EQ(r.err, "") << args[0];
    for (const char* c : {"paper", "run", "twin-params", "list", "show", "compare", "export", "golden", "verify",
                          "identify", "can-replay"})
      EXPECT_NE(r.out.find("\n  " + std::string(c) + " "), std::string::npos) << c << "\n" << r.out;
  }
}

// Each subcommand's help is generated from its option definitions: it exits 0 and names every option.
TEST(TrialCli, EachSubcommandsHelpNamesItsOptions) {
  const std::map<std::string, std::vector<std::string>> options = {
      {"paper",
       {"--ablation", "--trials N", "--seed S", "--duration SECONDS", "--steady-start SECONDS", "--twin FILE",
        "--format text|json", "--adaptation literal|projection|desired-compensation", "--psi-bounds MIN,MAX",
        "--dead-zone DEG_S", "--delta-scale X", "--boundary-layer DEG_S", "--command-unit NM", "--angle-unit deg|rad",
        "--xi-unit deg|rad"}},
      {"run",
       {"--controller pid|adaptive",
        "--trials N",
        "--rate HZ",
        "--profile FILE",
        "--map SPEC",
        "--stride SECONDS",
        "--mtp-profile FILE",
        "--mtp-map SPEC",
        "--joint ankle|mtp|both",
        "--ramp SECONDS",
        "--mode position|torque|hybrid",
        "--contact-torque NM",
        "--reentry SECONDS",
        "--workspace FILE",
        "--operator NAME",
        "--footwear ID",
        "--notes TEXT",
        "--tag T",
        "--bus twin|virtual|socketcan",
        "--iface NAME",
        "--can-log FILE",
        "--sdo-timeout-ms MS",
        "--sdo-retries N",
        "--boot-timeout-ms MS",
        "--nmt-retries N",
        "--bring-up-log FILE",
        "--psi-bounds MIN,MAX"}},
      {"twin-params", {"--twin FILE"}},
      {"list", {"--workspace LOCATION", "--format text|json|csv", "--rig RIG", "--since YYYY-MM-DD"}},
      {"show", {"--workspace LOCATION", "ID", "--format text|json"}},
      {"compare",
       {"--workspace LOCATION", "ID", "--group-by controller|footwear|tag|rig|operator|none", "--baseline ID",
        "--steady-start SECONDS", "--format text|json|csv", "--units deg|rad"}},
      {"export",
       {"--workspace LOCATION", "ID", "--csv OUT", "--report OUT.html", "--mat OUT.mat", "--units si|deg",
        "--group-by"}},
      {"golden", {"--workspace LOCATION", "ID", "--clear"}},
      {"verify", {"--workspace LOCATION", "--format text|json"}},
      {"sync", {"--workspace FILE", "--to LOCATION", "--retry-for SECONDS", "--recheck", "--format text|json"}},
      {"lab-user", {"--lab LOCATION", "--add NAME", "--role operator|analyst|admin"}},
      {"rig", {"--name NAME"}},
      {"can-replay", {"FILE", "--format text|summary"}},
  };
  for (const auto& [command, names] : options) {
    const CliRun r = run({command, "--help"});
    EXPECT_EQ(r.code, 0) << command << ": " << r.err;
    EXPECT_NE(r.out.find("Usage: rrf-trial " + command), std::string::npos) << r.out;
    for (const auto& n : names) EXPECT_NE(r.out.find(n), std::string::npos) << command << ": " << n << "\n" << r.out;
    // The options of one subcommand only (list filters by --controller NAME; run's is pid|adaptive).
    if (command != "run") {
      EXPECT_EQ(r.out.find("--controller pid|adaptive"), std::string::npos) << command;
    }
    EXPECT_EQ(run({"help", command}).out, r.out) << command;
    EXPECT_EQ(run({"help", command, "--trials"}).code, 0) << command;
  }
  // Help wins over whatever else is on the line, and runs nothing.
  const CliRun r = run({"run", "--trials", "3", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_EQ(r.out.find("Control Trials"), std::string::npos) << r.out;
}

// One form for every usage error: the subcommand, the option and what is wrong, where the help is,
// exit code 2.
TEST(TrialCli, UsageErrorsNameTheSubcommandAndTheOptionAndExit2) {
  struct Case {
    std::vector<std::string> args;
    std::string first_line;
    std::string help;
  };
  const std::vector<Case> cases = {
      {{"run", "--speed", "3"}, "rrf-trial run: '--speed' is not an option of 'run'", "rrf-trial run --help"},
      {{"compare", "--workspace", "w.rrf", "1", "--colour=red"},
       "rrf-trial compare: '--colour' is not an option of 'compare'",
       "rrf-trial compare --help"},
      {{"run", "--duration"}, "rrf-trial run: --duration: missing its value", "rrf-trial run --help"},
      {{"paper", "--format"}, "rrf-trial paper: --format: missing its value", "rrf-trial paper --help"},
      // An option's value is the next argument, even another option's name: the message says what it got.
      {{"paper", "--seed", "--trials", "2"},
       "rrf-trial paper: --seed: expected a whole number, got '--trials'",
       "rrf-trial paper --help"},
      {{"paper", "--trials", "1001"},
       "rrf-trial paper: --trials: 1001 is outside the accepted range 1 to 1000",
       "rrf-trial paper --help"},
      {{"run", "--bus", "virtual", "--sdo-retries", "11"},
       "rrf-trial run: --sdo-retries: 11 is outside the accepted range 0 to 10",
       "rrf-trial run --help"},
      {{"run", "--rate", "1e4"},
       "rrf-trial run: --rate: 1e4 is outside the accepted range 100 to 5000",
       "rrf-trial run --help"},
      {{"run", "--rate", "fast"}, "rrf-trial run: --rate: expected a number, got 'fast'", "rrf-trial run --help"},
      {{"list", "--workspace", "w.rrf", "--format", "xml"},
       "rrf-trial list: --format: expected text, json or csv, got 'xml'",
       "rrf-trial list --help"},
      {{"can-replay", "x.log", "--format", "json"},
       "rrf-trial can-replay: --format: expected text or summary, got 'json'",
       "rrf-trial can-replay --help"},
      {{"compare", "--workspace", "w.rrf", "1", "--baseline", "zz"},
       "rrf-trial compare: --baseline: 'zz' is not a trial id",
       "rrf-trial compare --help"},
      {{"run", "--profile", RRF_TEST_DATA_DIR "/cli/foreign_time_s.csv", "--map", "ankle"},
       "rrf-trial run: --map: mapping entry 'ankle' has no '='",
       "rrf-trial run --help"},
      {{"show", "--workspace", "w.rrf", "1", "2", "extra"},
       "rrf-trial show: ID: 'extra' is not a trial id",
       "rrf-trial show --help"},
      {{"list", "--workspace", "w.rrf", "3"}, "rrf-trial list: unexpected argument '3'", "rrf-trial list --help"},
      {{"fly"},
       "rrf-trial: unknown command 'fly' (expected paper, run, twin-params, list, show, compare, export, golden, "
       "verify, identify, durability, durability-list, durability-report, sync, lab-init, lab-user, rig or "
       "can-replay)",
       "rrf-trial --help"},
      {{"--fly"}, "rrf-trial: '--fly' is not an option of rrf-trial", "rrf-trial --help"},
      {{}, "rrf-trial: no command given (expected paper, run,", "rrf-trial --help"},
  };
  for (const auto& c : cases) {
    const CliRun r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.first_line << "\n" << r.err;
    EXPECT_EQ(r.out, "") << c.first_line;
    EXPECT_EQ(r.err.rfind(c.first_line, 0), 0u) << "expected '" << c.first_line << "' first in: " << r.err;
    EXPECT_NE(r.err.find("\n(" + c.help + " lists"), std::string::npos) << r.err;
  }
}

// An option given twice takes the last value, and --opt=value reads as --opt value (--tag collects:
// Workspace.RunSavesEveryTrialAndCompareReportsTheSameRmse).
TEST(TrialCli, RepeatedOptionsTakeTheLastValueAndTagsCollect) {
  const CliRun r = run({"paper", "--trials", "5", "--trials", "1", "--duration=4", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rows"][0]["rmse_deg"].size(), 1u);
}

}  // namespace
}  // namespace rrf::cli

// --- workspace commands -------------------------------------------------------------------------------

namespace rrf::cli {
namespace {

class Workspace : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (std::filesystem::temp_directory_path() / "rrf-cli-ws-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    ws_ = (dir_ / "ws.rrf").string();
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::filesystem::path dir_;
  std::string ws_;
};

TEST_F(Workspace, ShowReportsTheEstimatesAndTheirTimeAtABoundAsTheRunDid) {
  const CliRun r = run({"run", "--controller", "adaptive", "--adaptation", "projection", "--trials", "1", "--duration",
                        "6", "--workspace", ws_, "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ran = nlohmann::json::parse(r.out)["rows"][0];
  const CliRun s =
      run({"show", "--workspace", ws_, std::to_string(ran["trial_ids"][0].get<std::int64_t>()), "--format", "json"});
  ASSERT_EQ(s.code, 0) << s.err;
  const auto shown = nlohmann::json::parse(s.out)["metrics"]["ankle"];
  // The former law pins psi^ at its bound: the stored trial says so, with the run's own figures.
  EXPECT_GT(shown["at_bound_fraction"]["psi"].get<double>(), 0.5);
  EXPECT_EQ(shown["at_bound_fraction"]["psi"].get<double>(),
            ran["figures"][0]["at_bound_fraction"]["psi"].get<double>());
  EXPECT_EQ(shown["final_estimates"]["psi_Nm_s2_per_rad"].get<double>(),
            ran["figures"][0]["final_estimates"]["psi_Nm_s2_per_rad"].get<double>());
  EXPECT_EQ(shown["command_rms_Nm"].get<double>(), ran["figures"][0]["command_rms_Nm"].get<double>());
  const CliRun text = run({"show", "--workspace", ws_, std::to_string(ran["trial_ids"][0].get<std::int64_t>())});
  EXPECT_NE(text.out.find("adaptive (projection): final psi"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("at a projection bound: psi"), std::string::npos) << text.out;
}

TEST_F(Workspace, RunSavesEveryTrialAndCompareReportsTheSameRmse) {
  // The RMSE each run printed, by the id it was saved under.
  std::map<std::int64_t, double> printed_deg;
  for (const char* c : {"pid", "adaptive"}) {
    const CliRun r = run({"run",
                          "--controller",
                          c,
                          "--trials",
                          "2",
                          "--duration",
                          "6",
                          "--workspace",
                          ws_,
                          "--operator",
                          "ana",
                          "--footwear",
                          std::string(c) == "pid" ? "shoeA" : "shoeB",
                          "--tag",
                          "dry",
                          "--tag",
                          "warm",
                          "--notes",
                          "a note",
                          "--format",
                          "json"});
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["workspace"], ws_);
    ASSERT_EQ(j["saved_trials"].size(), 2u);
    ASSERT_EQ(j["rows"][0]["trial_ids"].size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) printed_deg[j["rows"][0]["trial_ids"][i]] = j["rows"][0]["rmse_deg"][i];
  }
  ASSERT_EQ(printed_deg.size(), 4u);

  const CliRun list = run({"list", "--workspace", ws_, "--format", "json"});
  ASSERT_EQ(list.code, 0) << list.err;
  const auto l = nlohmann::json::parse(list.out);
  ASSERT_EQ(l["trials"].size(), 4u);
  for (const auto& t : l["trials"]) {
    EXPECT_EQ(t["status"], "complete");
    EXPECT_EQ(t["outcome"], "completed");                      // ran its --duration and was stopped there
    EXPECT_GE(t["sample_count"].get<std::uint64_t>(), 6000u);  // every cycle: armed, 6 s running, stopping
    EXPECT_GE(t["event_count"].get<std::uint64_t>(), 6u);      // arm, start, stop: state change + command each
  }
  EXPECT_EQ(l["trials"][0]["operator"], "ana");
  EXPECT_EQ(l["trials"][0]["footwear_id"], "shoeA");
  EXPECT_EQ(l["trials"][2]["controller"], "adaptive");
  EXPECT_EQ(l["trials"][0]["tags"], (std::vector<std::string>{"dry", "warm"}));

  const CliRun cmp = run({"compare", "--workspace", ws_, "1", "2", "3", "4", "--format", "json"});
  ASSERT_EQ(cmp.code, 0) << cmp.err;
  const auto c = nlohmann::json::parse(cmp.out);
  ASSERT_EQ(c["rows"].size(), 4u);
  for (const auto& row : c["rows"]) {
    const std::int64_t id = row["id"];
    // Exactly: the same samples (stored bit for bit) through the same function.
    EXPECT_EQ(radToDeg(row["joints"]["ankle"]["steady_rmse_rad"].get<double>()), printed_deg.at(id)) << "trial " << id;
  }
  ASSERT_EQ(c["groups"].size(), 2u);
  EXPECT_EQ(c["groups"][0]["key"], "pid");
  EXPECT_EQ(c["groups"][0]["trials"].size(), 2u);

  const CliRun show = run({"show", "--workspace", ws_, "1", "--format", "json"});
  ASSERT_EQ(show.code, 0) << show.err;
  const auto s = nlohmann::json::parse(show.out);
  EXPECT_EQ(s["notes"], "a note");
  EXPECT_EQ(s["profile_hash"].get<std::string>().rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(s["config"]["axes"]["ankle"]["law"], "pid");
  EXPECT_NEAR(s["config"]["axes"]["ankle"]["gains_paper"]["pid"]["K"].get<double>(), 18.0, 1e-9);
  EXPECT_EQ(s["config"]["seed"], 1);
  EXPECT_TRUE(s["twin_params"].is_object());
  EXPECT_EQ(s["metrics"]["ankle"]["steady_rmse_rad"], c["rows"][0]["joints"]["ankle"]["steady_rmse_rad"]);
  const CliRun text = run({"show", "--workspace", ws_, "3"});
  ASSERT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("Trial #3 (complete)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  outcome      completed\n"), std::string::npos) << text.out;
  const CliRun listed = run({"list", "--workspace", ws_});
  ASSERT_EQ(listed.code, 0) << listed.err;
  EXPECT_NE(listed.out.find("outcome"), std::string::npos) << listed.out;
  EXPECT_NE(listed.out.find("complete    completed   pid"), std::string::npos) << listed.out;
}

TEST_F(Workspace, CompareTextIsTable3WithGroupsAndTheGoldenBaseline) {
  ASSERT_EQ(run({"run", "--trials", "2", "--duration", "6", "--workspace", ws_, "--footwear", "A"}).code, 0);
  ASSERT_EQ(run({"run", "--controller", "adaptive", "--trials", "1", "--duration", "6", "--workspace", ws_,
                 "--footwear", "B"})
                .code,
            0);
  CliRun g = run({"golden", "--workspace", ws_, "2"});
  ASSERT_EQ(g.code, 0) << g.err;
  CliRun r = run({"compare", "--workspace", ws_, "1", "2", "3", "--group-by", "footwear"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* s : {"Table 3 (ankle)", "Control Trials", "Average", "% to Max Range", "SD",
                        "baseline (golden) trial #2", "#2*", "dRMSE", "grouped by footwear"})
    EXPECT_NE(r.out.find(s), std::string::npos) << s << "\n" << r.out;
  // What differed: pid and adaptive differ in their gains and law; each footwear group is alike.
  EXPECT_NE(r.out.find("Note: the compared trials differ in: gains, controller"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Setup and outcome per trial"), std::string::npos) << r.out;
  r = run({"compare", "--workspace", ws_, "1", "3", "--group-by", "none"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("WARNING: group all: these trials differ in: gains, controller"), std::string::npos) << r.out;
  r = run({"compare", "--workspace", ws_, "1", "3", "--group-by", "none", "--format", "json"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["groups"][0]["differs_in"], (std::vector<std::string>{"gains", "controller"}));
  r = run({"compare", "--workspace", ws_, "1", "3", "--baseline", "3", "--format", "csv"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("row_kind,group,trial_id", 0), 0u);
  EXPECT_NE(r.out.find("steady_rmse_deg"), std::string::npos);
  g = run({"golden", "--workspace", ws_, "--clear"});
  EXPECT_EQ(g.code, 0);
  r = run({"compare", "--workspace", ws_, "1", "2"});
  EXPECT_EQ(r.out.find("baseline"), std::string::npos);
}

TEST_F(Workspace, ExportWritesTheSamplesCsvAndAnHtmlReport) {
  ASSERT_EQ(run({"run", "--trials", "2", "--duration", "6", "--workspace", ws_}).code, 0);
  const std::string csv = (dir_ / "t1.csv").string();
  CliRun r = run({"export", "--workspace", ws_, "1", "--csv", csv});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("cycle,t_s,state,mode,", 0), 0u);
  std::size_t lines = 0;
  for (std::string l; std::getline(in, l);) ++lines;
  const auto list = nlohmann::json::parse(run({"list", "--workspace", ws_, "--format", "json"}).out);
  EXPECT_EQ(lines, list["trials"][0]["sample_count"].get<std::size_t>());

  const std::string html = (dir_ / "report.html").string();
  r = run({"export", "--workspace", ws_, "1", "2", "--report", html});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream h(html);
  std::ostringstream buf;
  buf << h.rdbuf();
  const std::string text = buf.str();
  EXPECT_NE(text.find("<table>"), std::string::npos);
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("Gait cycles"), std::string::npos);
  EXPECT_NE(text.find("cycles (period"), std::string::npos);  // the sine's period was recorded
}

TEST_F(Workspace, ErrorsSayWhatAndWhereAndExitNonZero) {
  // A missing workspace is not created by the reading commands.
  CliRun r = run({"list", "--workspace", ws_});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(ws_), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(ws_));

  // A file that is not a workspace is refused and left as it was.
  const std::string foreign = (dir_ / "notes.txt").string();
  {
    std::ofstream f(foreign);
    f << "not a database\n";
  }
  r = run({"list", "--workspace", foreign});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("notes.txt"), std::string::npos) << r.err;
  r = run({"run", "--trials", "1", "--duration", "2", "--workspace", foreign});
  EXPECT_EQ(r.code, 1);
  std::ifstream back(foreign);
  std::string content;
  std::getline(back, content);
  EXPECT_EQ(content, "not a database");

  ASSERT_EQ(run({"run", "--trials", "1", "--duration", "2", "--workspace", ws_}).code, 0);
  r = run({"show", "--workspace", ws_, "42"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("42"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
  r = run({"compare", "--workspace", ws_, "1", "9"});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("9"), std::string::npos) << r.err;
  r = run({"golden", "--workspace", ws_, "7"});
  EXPECT_EQ(r.code, 1);

  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> usage = {
      {{"list"}, "rrf-trial list: --workspace is required"},
      {{"show", "--workspace", ws_}, "'show' needs one trial id"},
      {{"show", "--workspace", ws_, "x1"}, "'x1' is not a trial id"},
      {{"compare", "--workspace", ws_}, "'compare' needs at least one trial id"},
      {{"compare", "--workspace", ws_, "1", "--group-by", "colour"},
       "--group-by: expected controller, footwear, tag, rig, operator or none"},
      {{"compare", "--workspace", ws_, "1", "--format", "xml"}, "--format: expected text, json or csv"},
      {{"export", "--workspace", ws_, "1"}, "'export' needs one of --csv OUT, --report OUT.html and --mat OUT.mat"},
      {{"export", "--workspace", ws_, "1", "2", "--csv", "x.csv"}, "'export' needs one trial id with --csv"},
      {{"run", "--operator", "ana"}, "--operator needs --workspace"},
      {{"run", "--tag", "x"}, "--tag needs --workspace"},
  };
  for (const auto& c : usage) {
    const CliRun u = run(c.args);
    EXPECT_EQ(u.code, 2) << c.message;
    EXPECT_NE(u.err.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << u.err;
  }
  r = run({"export", "--workspace", ws_, "1", "--csv", (dir_ / "no" / "such" / "dir.csv").string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("dir.csv"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rrf::cli
