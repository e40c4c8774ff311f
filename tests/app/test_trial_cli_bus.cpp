// rrf-trial's CAN path: --bus virtual runs the same trial through the CANopen master and two simulated
// CiA 402 drives; --can-log records the traffic; can-replay decodes a log offline.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.hpp"

namespace rrf::cli {
namespace {

double firstRmseDeg(const std::string& json_text) {
  const auto j = nlohmann::json::parse(json_text);
  return j["rows"][0]["rmse_deg"][0].get<double>();
}

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "rrf_cli_bus_tests";
  std::filesystem::create_directories(dir);
  return dir / name;
}

// The CAN path adds one period of loop delay and quantises torque (1 per mille = 0.02 N m) and the speed
// limit (1 rpm); the hw integration test states and asserts the tolerance of the engine-level trial
// (tests/hw/integration). Here: the CLI really takes that path (different, close numbers) and reports it.
TEST(TrialCliBus, VirtualBusRunsTheSameTrialThroughTheCanPath) {
  const CliRun twin = run({"run", "--bus", "twin", "--trials", "1", "--duration", "6", "--format", "json"});
  const CliRun can = run({"run", "--bus", "virtual", "--trials", "1", "--duration", "6", "--format", "json"});
  ASSERT_EQ(twin.code, 0) << twin.err;
  ASSERT_EQ(can.code, 0) << can.err;
  EXPECT_NE(can.err.find("virtual CAN bus"), std::string::npos) << can.err;
  const double a = firstRmseDeg(twin.out), b = firstRmseDeg(can.out);
  EXPECT_GT(a, 0.3);
  EXPECT_NE(a, b) << "the CAN path must not be the in-process twin";
  EXPECT_NEAR(a, b, 0.05) << "twin " << a << " deg vs CAN " << b << " deg";
}

// A trial that trips before its first running sample (here: an ankle encoder so noisy that the
// supervisor sees a jump at t = 0) has no figures: it is reported with its trip reason, its rows show
// no number, and the exit code is 1 (it used to crash on an empty result).
TEST(TrialCliBus, ATrialThatTripsAtOnceIsReportedWithItsReasonAndFails) {
  const CliRun params = run({"twin-params"});
  ASSERT_EQ(params.code, 0);
  nlohmann::json twin = nlohmann::json::parse(params.out);
  twin["ankle"]["encoder"]["joint_noise_rad"] = 1.0;
  const auto file = scratch("noisy_twin.json");
  std::ofstream(file) << twin.dump(1);
  for (const char* bus : {"twin", "virtual"}) {
    SCOPED_TRACE(bus);
    const CliRun r = run({"run", "--bus", bus, "--twin", file.string(), "--trials", "1", "--duration", "2"});
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_NE(r.err.find("stopped by the supervisor: encoder jump on the ankle at t = 0 s"), std::string::npos)
        << r.err;
    EXPECT_NE(r.err.find("before its first running sample"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("- (unstable)"), std::string::npos) << r.out;
    const CliRun j =
        run({"run", "--bus", bus, "--twin", file.string(), "--trials", "1", "--duration", "2", "--format", "json"});
    EXPECT_EQ(j.code, 1);
    const auto parsed = nlohmann::json::parse(j.out, nullptr, false);
    EXPECT_FALSE(parsed.is_discarded()) << j.out;
  }
}

TEST(TrialCliBus, CanLogIsCandumpFormatAndReplaysIntoTheDecoders) {
  const auto log = scratch("trial.log");
  std::filesystem::remove(log);
  const CliRun r =
      run({"run", "--bus", "virtual", "--trials", "1", "--duration", "1", "--steady-start", "0.5", "--can-log", log});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists(log));
  std::ifstream in(log);
  std::string first;
  std::getline(in, first);
  EXPECT_EQ(first.rfind("(", 0), 0u) << first;  // "(seconds.micros) vcan0 ID#DATA"
  EXPECT_NE(first.find(" vcan0 "), std::string::npos) << first;

  const CliRun replay = run({"can-replay", log.string(), "--format", "summary"});
  ASSERT_EQ(replay.code, 0) << replay.err;
  for (const char* kind : {"NMT", "SDO", "SYNC", "PDO", "heartbeat"})
    EXPECT_NE(replay.out.find(kind), std::string::npos) << kind << "\n" << replay.out;
  const CliRun text = run({"can-replay", log.string()});
  ASSERT_EQ(text.code, 0);
  EXPECT_NE(text.out.find("NMT reset communication, node 2"), std::string::npos);
  EXPECT_NE(text.out.find("SDO read from node 2: 0x6502:00"), std::string::npos);
  EXPECT_NE(text.out.find("TPDO1 from node 2: statusword"), std::string::npos);
}

TEST(TrialCliBus, ReplayOfAMalformedLogNamesTheLineAndColumnAndKeepsTheRest) {
  const auto log = scratch("bad.log");
  {
    std::ofstream out(log);
    out << "(1.000000) can0 080#\n(1.001000) can0 7G2#05\n(1.002000) can0 702#05\n";
  }
  const CliRun r = run({"can-replay", log.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("bad.log:2:"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("2 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("heartbeat of node 2: operational"), std::string::npos) << r.out;
}

TEST(TrialCliBus, BusOptionsAreCheckedBeforeAnythingRuns) {
  EXPECT_EQ(run({"run", "--bus", "ethercat"}).code, 2);
  EXPECT_EQ(run({"run", "--iface", "can0"}).code, 2);          // needs --bus socketcan
  EXPECT_EQ(run({"run", "--can-log", "/tmp/x.log"}).code, 2);  // needs a CAN rig
  EXPECT_EQ(run({"run", "--bus", "virtual", "--trials", "2", "--can-log", "/tmp/x.log"}).code, 2);
  EXPECT_EQ(run({"can-replay"}).code, 2);
  const CliRun missing = run({"can-replay", "/nonexistent/traffic.log"});
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/traffic.log"), std::string::npos) << missing.err;
}

// This host has no AF_CAN (the qemu stage runs the real thing): the error must say so and name the
// interface, and nothing must be left half-done.
TEST(TrialCliBus, SocketCanWithoutTheInterfaceSaysWhy) {
  const CliRun r = run({"run", "--bus", "socketcan", "--iface", "rrfnone0", "--trials", "1", "--duration", "1"});
  if (r.code == 0) GTEST_SKIP() << "an interface rrfnone0 exists here";
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("rrfnone0"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace rrf::cli
