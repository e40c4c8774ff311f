// The friction feed-forward is stored with each trial (config_json, per axis), read back from the
// workspace as it ran, and a comparison tells trials with it from trials without it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "store/store_test_support.hpp"
#include "support/engine_fixture.hpp"
#include "trial/sim_trial.hpp"
#include "trial/trial_metadata.hpp"
#include "trial/trial_setup.hpp"
#include "twin/twin_params.hpp"

namespace rrf {
namespace {

EngineConfig withCompensation(bool on) {
  EngineConfig c = test::sineAnkleConfig(PositionLaw::Pid);
  FrictionCompensation& f = c.axes[0].friction;
  f.enabled = on;
  f.gain = 0.75;
  f.blend_s = 0.3;
  f.proximal_cutoff_hz = 40.0;
  f.model = frictionModelFromTwin(defaultAnkleTwin());
  f.model.kappa_eta_Nm = 0.55;  // as an identified twin would have it
  f.model.bw_rho_per_rad = 61.0;
  return c;
}

TEST(FrictionCompMetadata, StoredWithTheTrialAndReadBackFromTheWorkspace) {
  const EngineConfig c = withCompensation(true);
  TrialContext ctx;
  ctx.friction_model_source = "identified-twin.json";
  ctx.twin = RigTwinParams{};
  const TrialMeta meta = buildTrialMeta(c, ctx);
  const auto j = nlohmann::json::parse(meta.config_json);
  const auto& fc = j["axes"]["ankle"]["friction_compensation"];
  EXPECT_EQ(fc["enabled"], true);
  EXPECT_EQ(fc["model_source"], "identified-twin.json");
  EXPECT_EQ(fc["model"]["kappa_eta_Nm"], 0.55);
  EXPECT_EQ(j["axes"]["mtp"]["friction_compensation"]["enabled"], false);

  test::TempDir dir;
  TrialId id;
  {
    TrialStore store = TrialStore::open(dir / "w.rrfw");
    id = store.beginTrial(meta);
    store.finishTrial(id);
  }
  const TrialStore store = TrialStore::open(dir / "w.rrfw");
  const StoredTrialConfig back = parseStoredTrialConfig(store.meta(id).config_json);
  ASSERT_TRUE(back.friction[0].has_value());
  const FrictionCompensation& f = *back.friction[0];
  const FrictionCompensation& want = c.axes[0].friction;
  EXPECT_TRUE(f.enabled);
  EXPECT_EQ(f.gain, want.gain);
  EXPECT_EQ(f.blend_s, want.blend_s);
  EXPECT_EQ(f.proximal_cutoff_hz, want.proximal_cutoff_hz);
  EXPECT_EQ(f.model.kappa_phi_Nm_per_rad, want.model.kappa_phi_Nm_per_rad);
  EXPECT_EQ(f.model.kappa_eta_Nm, want.model.kappa_eta_Nm);
  EXPECT_EQ(f.model.nu_c_Nm_s_per_rad, want.model.nu_c_Nm_s_per_rad);
  EXPECT_EQ(f.model.offset_T0_Nm, want.model.offset_T0_Nm);
  EXPECT_EQ(f.model.bw_rho_per_rad, want.model.bw_rho_per_rad);
  EXPECT_EQ(f.model.bw_sigma, want.model.bw_sigma);
  EXPECT_EQ(f.model.bw_n, want.model.bw_n);
  EXPECT_EQ(back.friction_model_source[0], "identified-twin.json");
  ASSERT_TRUE(back.friction[1].has_value());
  EXPECT_FALSE(back.friction[1]->enabled);
}

TEST(FrictionCompMetadata, ARecordFromBeforeItReadsAsOff) {
  nlohmann::json j = nlohmann::json::parse(buildTrialMeta(withCompensation(true), {}).config_json);
  for (auto& [name, ax] : j["axes"].items()) ax.erase("friction_compensation");
  const StoredTrialConfig back = parseStoredTrialConfig(j.dump());
  EXPECT_FALSE(back.friction[0].has_value());
  EXPECT_FALSE(back.friction[1].has_value());
}

TEST(FrictionCompMetadata, AComparisonSeesWhetherAndHowItWasOn) {
  const TrialSetup off = trialSetup(buildTrialMeta(withCompensation(false), {}));
  const TrialSetup on = trialSetup(buildTrialMeta(withCompensation(true), {}));
  EngineConfig other = withCompensation(true);
  other.axes[0].friction.gain = 0.5;
  const TrialSetup on_half = trialSetup(buildTrialMeta(other, {}));
  EXPECT_NE(on[SetupAspect::Controller].key, off[SetupAspect::Controller].key);
  EXPECT_NE(on[SetupAspect::Gains].key, off[SetupAspect::Gains].key);
  EXPECT_NE(on[SetupAspect::Gains].key, on_half[SetupAspect::Gains].key);
  EXPECT_NE(on[SetupAspect::Gains].text.find("friction comp. g=0.75"), std::string::npos)
      << on[SetupAspect::Gains].text;
  EXPECT_EQ(off[SetupAspect::Gains].text.find("friction"), std::string::npos) << off[SetupAspect::Gains].text;
  // Off, whatever the model says, compares equal to off with another model.
  EngineConfig off_other = withCompensation(false);
  off_other.axes[0].friction.model.kappa_eta_Nm = 0.1;
  EXPECT_EQ(trialSetup(buildTrialMeta(off_other, {}))[SetupAspect::Gains].key, off[SetupAspect::Gains].key);
}

}  // namespace
}  // namespace rrf
