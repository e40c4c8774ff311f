#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "support/allocation_counter.hpp"
#include "twin/axis_twin.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf {
namespace {

std::vector<double> runOpenLoop(std::uint64_t seed) {
  AxisTwin twin(defaultAnkleTwin(), seed);
  std::vector<double> out;
  for (int i = 0; i < 2000; ++i) {
    const auto m = twin.read();
    out.push_back(m.joint_angle_rad);
    out.push_back(m.proximal_angle_rad);
    twin.advance(AxisCommand{0.5 * std::sin(0.01 * i), 300.0, 0.0}, 1e-3);
  }
  return out;
}

TEST(AxisTwin, SameSeedGivesTheSameTrialBitForBit) {
  const auto a = runOpenLoop(42);
  const auto b = runOpenLoop(42);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(double)));
  EXPECT_NE(a, runOpenLoop(43));
}

TEST(AxisTwin, EncodersReportWholeCounts) {
  AxisTwinParams p = defaultAnkleTwin();
  p.encoder.joint_noise_rad = 0.0;
  AxisTwin twin(p, 1);
  for (int i = 0; i < 500; ++i) twin.advance(AxisCommand{0.3, 300.0, 0.0}, 1e-3);
  const auto m = twin.read();
  const double step = 2.0 * 3.141592653589793 / 30000.0;  // 7500 pulses/rev x4
  const double counts = m.joint_angle_rad / step;
  EXPECT_NEAR(counts, std::round(counts), 1e-6);
  EXPECT_LE(m.joint_angle_rad, twin.truth().joint_angle_rad);  // counts are floored
  EXPECT_GT(m.joint_angle_rad, twin.truth().joint_angle_rad - step);
}

TEST(AxisTwin, CommandDelayHoldsTheCommandForTheConfiguredCycles) {
  AxisTwinParams p = defaultAnkleTwin();
  p.drive.command_delay_s = 2e-3;  // two 1 ms periods
  AxisTwin twin(p, 1);
  twin.advance(AxisCommand{5.0, 300.0, 0.0}, 1e-3);
  twin.advance(AxisCommand{5.0, 300.0, 0.0}, 1e-3);
  // Nothing of the 5 N m has reached the drive yet (the drive idles with a zero speed limit, so it
  // only brakes the creep the friction offset causes: a few mN m).
  EXPECT_LT(std::abs(twin.truth().actuator_torque_Nm), 0.05);
  twin.advance(AxisCommand{5.0, 300.0, 0.0}, 1e-3);
  EXPECT_GT(twin.truth().actuator_torque_Nm, 4.0);  // 1 ms of a 0.5 ms lag: 86 % of the step
}

TEST(AxisTwin, ReadAndAdvanceNeverAllocate) {
  AxisTwin twin(defaultAnkleTwin(), 3);
  test::CountAllocations allocs;
  for (int i = 0; i < 1000; ++i) {
    twin.read();
    twin.advance(AxisCommand{0.1, 300.0, 0.0}, 1e-3);
  }
  EXPECT_EQ(allocs.count(), 0u);
}

TEST(TwinParamsFile, ShippedDefaultFileIsTheCalibratedDefault) {
  const RigTwinParams fromFile = loadTwinParamsFile(RRF_RESOURCES_DIR "/twin/default-twin.json");
  EXPECT_EQ(twinParamsToJson(fromFile), twinParamsToJson(RigTwinParams{}));
}

TEST(TwinParamsFile, RoundTripsAndAcceptsPartialFiles) {
  RigTwinParams p;
  p.ankle.ccm.kappa_eta_Nm = 0.123;
  p.mtp.drive.command_delay_s = 0.0;
  const RigTwinParams q = parseTwinParams(twinParamsToJson(p), "mem");
  EXPECT_EQ(twinParamsToJson(q), twinParamsToJson(p));
  const RigTwinParams partial =
      parseTwinParams(R"({"format":"rrf-twin-params","version":1,"ankle":{"ccm":{"kappa_eta_Nm":0.9}}})", "part.json");
  EXPECT_DOUBLE_EQ(partial.ankle.ccm.kappa_eta_Nm, 0.9);
  EXPECT_DOUBLE_EQ(partial.mtp.ccm.kappa_eta_Nm, defaultMtpTwin().ccm.kappa_eta_Nm);
}

void expectError(const std::string& json, const std::string& needle) {
  try {
    parseTwinParams(json, "bad.json");
    FAIL() << "accepted: " << json;
  } catch (const TwinParamsError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(TwinParamsFile, BadFilesNameTheKeyThatIsWrong) {
  expectError("{not json", "bad.json: not valid JSON");
  expectError(R"({"format":"other"})", "not a twin parameter file");
  expectError(R"({"format":"rrf-twin-params","version":1,"ankle":{"ccm":{"kappa_eta":0.9}}})",
              "ankle.ccm.kappa_eta: unknown parameter");
  expectError(R"({"format":"rrf-twin-params","version":1,"ankle":{"joint":{"inertia_kgm2":"heavy"}}})",
              "ankle.joint.inertia_kgm2: expected a number");
  expectError(R"({"format":"rrf-twin-params","version":1,"mtp":{"joint":{"inertia_kgm2":-1}}})",
              "mtp: inertias must be > 0");
  expectError(R"({"format":"rrf-twin-params","version":1,"knee":{}})", "unknown section 'knee'");
  EXPECT_THROW(loadTwinParamsFile("/nonexistent/twin.json"), TwinParamsError);
}

}  // namespace
}  // namespace rrf
