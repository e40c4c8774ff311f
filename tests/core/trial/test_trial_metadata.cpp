// Trial metadata: every TrialMeta field from the configuration and the run's context, gains in SI and
// in the paper's units, the profile hash, and what the analysis reads back.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "common/version.hpp"
#include "reference/gait_profile.hpp"
#include "store/store_test_support.hpp"
#include "support/engine_fixture.hpp"
#include "trial/trial_metadata.hpp"
#include "twin/twin_params_file.hpp"

namespace rrf {
namespace {

TEST(TrialMetadata, BuildsEveryField) {
  EngineConfig c = test::sineAnkleConfig(PositionLaw::Adaptive);
  c.rate_hz = 2000.0;
  TrialContext ctx;
  ctx.profile_name = "paper sine";
  ctx.profile_hash = profileHashOfDefinition("sine amplitude_rad=0.4363 frequency_hz=1.157");
  ctx.twin = RigTwinParams{};
  ctx.seed = 7;
  ctx.operator_name = "ana";
  ctx.footwear_id = "shoe-12";
  ctx.notes = "first try";
  ctx.tags = {"dry", "warm"};
  ctx.steady_start_s = 4.0;
  ctx.reference_period_s = 1.0 / 1.157;
  ctx.extra_json = R"({"cli":"rrf-trial run"})";
  const TrialMeta m = buildTrialMeta(c, ctx);
  EXPECT_EQ(m.controller, "adaptive");  // from the enabled axis
  EXPECT_EQ(m.mode, "position");
  EXPECT_EQ(m.rate_hz, 2000.0);
  EXPECT_EQ(m.profile_name, "paper sine");
  EXPECT_EQ(m.profile_hash.rfind("fnv1a64:", 0), 0u);
  EXPECT_EQ(m.profile_hash.size(), 8u + 16u);
  EXPECT_EQ(m.twin_params_json, twinParamsToJson(RigTwinParams{}));
  EXPECT_EQ(m.software_version, kVersion);
  EXPECT_EQ(m.operator_name, "ana");
  EXPECT_EQ(m.footwear_id, "shoe-12");
  EXPECT_EQ(m.notes, "first try");
  EXPECT_EQ(m.tags, ctx.tags);

  const auto j = nlohmann::json::parse(m.config_json);
  EXPECT_EQ(j["rate_hz"], 2000.0);
  EXPECT_EQ(j["seed"], 7);
  EXPECT_EQ(j["extra"]["cli"], "rrf-trial run");
  EXPECT_EQ(j["axes"]["ankle"]["law"], "adaptive");
  EXPECT_EQ(j["axes"]["mtp"]["enabled"], false);
  EXPECT_DOUBLE_EQ(j["axes"]["ankle"]["gains_si"]["pid"]["kp_Nm_per_rad"].get<double>(), c.axes[0].pid.kp_Nm_per_rad);
  // The paper's Table 2 and Table 1 numbers come back in the paper's units.
  EXPECT_NEAR(j["axes"]["ankle"]["gains_paper"]["pid"]["K"].get<double>(), 18.0, 1e-12);
  EXPECT_NEAR(j["axes"]["ankle"]["gains_paper"]["pid"]["K_D"].get<double>(), 0.432, 1e-12);
  EXPECT_NEAR(j["axes"]["ankle"]["gains_paper"]["adaptive"]["delta"].get<double>(), 0.0001, 1e-15);
  EXPECT_NEAR(j["axes"]["ankle"]["gains_paper"]["adaptive"]["H0"].get<double>(), 200.0, 1e-9);
  EXPECT_NEAR(j["axes"]["ankle"]["gains_paper"]["adaptive"]["psi0"].get<double>(), 0.01, 1e-15);
  EXPECT_NEAR(j["axes"]["ankle"]["reference"]["max_rad"].get<double>(), degToRad(25.0), 1e-12);

  const StoredTrialConfig back = parseStoredTrialConfig(m.config_json);
  EXPECT_EQ(back.steady_start_s, 4.0);
  EXPECT_NEAR(*back.reference_period_s, 1.0 / 1.157, 1e-15);
  EXPECT_EQ(back.rate_hz, 2000.0);
  EXPECT_EQ(back.seed, 7u);

  ctx.extra_json = "[1]";
  EXPECT_THROW(buildTrialMeta(c, ctx), std::invalid_argument);
}

TEST(TrialMetadata, PaperUnitsRoundTrip) {
  PaperPidTable p{20.0, 2.5, 0.5};
  const PaperPidTable back = paperPidFromSi(pidFromPaper(p));
  EXPECT_NEAR(back.K, 20.0, 1e-12);
  EXPECT_NEAR(back.K_I, 2.5, 1e-12);
  EXPECT_NEAR(back.K_D, 0.5, 1e-12);
  PaperAdaptiveTable a;
  a.gamma = {0.2, 0.1, 0.03};
  a.theta0 = {1.0, 2.0, 3.0};
  const PaperAdaptiveTable b = paperAdaptiveFromSi(adaptiveFromPaper(a));
  EXPECT_NEAR(b.rho, a.rho, 1e-15);
  EXPECT_NEAR(b.mu, a.mu, 1e-15);
  EXPECT_NEAR(b.theta0[2], 3.0, 1e-12);
  EXPECT_NEAR(b.gamma[1], 0.1, 1e-15);
}

TEST(TrialMetadata, ProfileHashIsFnv1a64OfTheFileBytes) {
  test::TempDir dir;
  const auto f = dir / "p.csv";
  {
    std::ofstream o(f, std::ios::binary);
    o << "time_s,ankle_deg\n0,1\n";
  }
  EXPECT_EQ(profileHashOfFile(f), profileHashOfBytes("time_s,ankle_deg\n0,1\n"));
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(fnv1a64("time_s,ankle_deg\n0,1\n")));
  EXPECT_EQ(profileHashOfBytes("time_s,ankle_deg\n0,1\n"), std::string("fnv1a64:") + hex);
  EXPECT_EQ(profileHashOfBytes(""), "fnv1a64:cbf29ce484222325");  // the FNV-1a 64 offset basis
  EXPECT_NE(profileHashOfBytes("a"), profileHashOfBytes("b"));
  try {
    profileHashOfFile(dir / "missing.csv");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.csv"), std::string::npos);
  }
}

TEST(TrialMetadata, MalformedStoredConfigReadsAsUnknown) {
  EXPECT_FALSE(parseStoredTrialConfig("").steady_start_s.has_value());
  EXPECT_FALSE(parseStoredTrialConfig("{not json").steady_start_s.has_value());
  EXPECT_FALSE(parseStoredTrialConfig(R"({"steady_start_s":"5"})").steady_start_s.has_value());
  EXPECT_FALSE(parseStoredTrialConfig(R"({"reference_period_s":-1})").reference_period_s.has_value());
  EXPECT_EQ(parseStoredTrialConfig(R"({"steady_start_s":3})").steady_start_s, 3.0);
}

}  // namespace
}  // namespace rrf
