// What differed between compared trials: profile, gains, rig and controller read from the stored record,
// and a comparison (and each of its groups) says in which respects its trials differ.
#include <gtest/gtest.h>

#include "control/paper_presets.hpp"
#include "support/engine_fixture.hpp"
#include "synthetic_trial.hpp"
#include "trial/trial_comparison.hpp"
#include "trial/trial_metadata.hpp"
#include "trial/trial_setup.hpp"

namespace rrf {
namespace {

TrialContext sineContext() {
  TrialContext ctx;
  ctx.profile_name = "paper sine";
  ctx.profile_hash = profileHashOfDefinition("sine amplitude_rad=0.436");
  ctx.twin = RigTwinParams{};
  return ctx;
}

LoadedTrial trialWith(std::int64_t id, const EngineConfig& c, const TrialContext& ctx, std::string footwear) {
  LoadedTrial t;
  t.meta = buildTrialMeta(c, ctx);
  t.meta.footwear_id = footwear;
  t.summary.id = TrialId{id};
  t.summary.controller = t.meta.controller;
  t.summary.footwear_id = footwear;
  t.samples = test::syntheticTrial(test::SyntheticTrialSpec{});
  return t;
}

TEST(TrialSetup, TellsProfileGainsRigAndControllerApart) {
  const EngineConfig base = test::sineAnkleConfig();
  const TrialSetup a = trialSetup(buildTrialMeta(base, sineContext()));
  const TrialSetup same = trialSetup(buildTrialMeta(base, sineContext()));
  EXPECT_TRUE(setupDifferences({&a, &same}).empty());
  EXPECT_EQ(a[SetupAspect::Profile].text.rfind("paper sine [", 0), 0u) << a[SetupAspect::Profile].text;
  EXPECT_EQ(a[SetupAspect::Gains].text.rfind("ankle pid K=", 0), 0u) << a[SetupAspect::Gains].text;
  EXPECT_NE(a[SetupAspect::Gains].text.find("K=18"), std::string::npos) << a[SetupAspect::Gains].text;
  EXPECT_EQ(a[SetupAspect::Rig].text.rfind("digital twin [", 0), 0u) << a[SetupAspect::Rig].text;
  EXPECT_EQ(a[SetupAspect::Controller].text, "pid (position)");

  TrialContext other_profile = sineContext();
  other_profile.profile_hash = profileHashOfDefinition("sine amplitude_rad=0.5");
  const TrialSetup p = trialSetup(buildTrialMeta(base, other_profile));
  EXPECT_EQ(setupDifferences({&a, &p}), std::vector<SetupAspect>{SetupAspect::Profile});

  EngineConfig softer = base;
  softer.axes[0].pid.kp_Nm_per_rad *= 0.9;
  const TrialSetup g = trialSetup(buildTrialMeta(softer, sineContext()));
  EXPECT_EQ(setupDifferences({&a, &g}), std::vector<SetupAspect>{SetupAspect::Gains});
  EXPECT_NE(g[SetupAspect::Gains].text, a[SetupAspect::Gains].text);

  // Gains of a law that does not drive do not count.
  EngineConfig idle_adaptive = base;
  idle_adaptive.axes[0].adaptive.k_per_s *= 2.0;
  const TrialSetup i = trialSetup(buildTrialMeta(idle_adaptive, sineContext()));
  EXPECT_TRUE(setupDifferences({&a, &i}).empty());

  TrialContext rig = sineContext();
  rig.twin.reset();
  rig.drive_identity = "node 2: vendor 0x0000009A serial 17";
  const TrialSetup r = trialSetup(buildTrialMeta(base, rig));
  EXPECT_EQ(setupDifferences({&a, &r}), std::vector<SetupAspect>{SetupAspect::Rig});
  EXPECT_EQ(r[SetupAspect::Rig].text, rig.drive_identity);

  // Simulated drives (the virtual CAN rig) run a twin: the same rig with other twin parameters differs.
  TrialContext sim = sineContext();
  sim.drive_identity = "digital twin over a virtual CAN bus (2 simulated CiA 402 drives)";
  TrialContext sim_other = sim;
  sim_other.twin->ankle.encoder.joint_noise_rad *= 2.0;
  const TrialSetup s1 = trialSetup(buildTrialMeta(base, sim));
  const TrialSetup s2 = trialSetup(buildTrialMeta(base, sim_other));
  EXPECT_EQ(setupDifferences({&s1, &s2}), std::vector<SetupAspect>{SetupAspect::Rig});
  EXPECT_EQ(s1[SetupAspect::Rig].text.rfind(sim.drive_identity + " [", 0), 0u) << s1[SetupAspect::Rig].text;
  EXPECT_EQ(setupDifferences({&a, &s1}), std::vector<SetupAspect>{SetupAspect::Rig});  // not the in-process twin

  // The adaptive law drives: controller and gains both differ.
  const TrialSetup c = trialSetup(buildTrialMeta(test::sineAnkleConfig(PositionLaw::Adaptive), sineContext()));
  EXPECT_EQ(setupDifferences({&a, &c}), (std::vector<SetupAspect>{SetupAspect::Gains, SetupAspect::Controller}));
  EXPECT_EQ(setupAspectList(setupDifferences({&a, &p, &g})), "profile, gains");

  // A named gain set is shown by its name.
  TrialContext named = sineContext();
  named.extra_json = R"({"gain_set": "paper Table 2"})";
  EXPECT_EQ(trialSetup(buildTrialMeta(base, named))[SetupAspect::Gains].text, "paper Table 2");
}

TEST(TrialSetup, AnOldRecordWithoutConfigurationReadsEmptyAndEqual) {
  TrialMeta m;
  m.controller = "pid";
  const TrialSetup a = trialSetup(m);
  const TrialSetup b = trialSetup(m);
  EXPECT_TRUE(setupDifferences({&a, &b}).empty());
  EXPECT_EQ(a[SetupAspect::Gains].text, "-");
  EXPECT_EQ(a[SetupAspect::Rig].text, "-");
}

TEST(TrialSetup, AComparisonFlagsTheGroupsWhoseTrialsDiffer) {
  const EngineConfig base = test::sineAnkleConfig();
  EngineConfig softer = base;
  softer.axes[0].pid.kp_Nm_per_rad *= 0.9;
  TrialContext other_profile = sineContext();
  other_profile.profile_hash = profileHashOfDefinition("sine amplitude_rad=0.5");
  // shoe-A: two alike trials; shoe-B: different gains and profile.
  const std::vector<LoadedTrial> trials = {
      trialWith(1, base, sineContext(), "shoe-A"), trialWith(2, base, sineContext(), "shoe-A"),
      trialWith(3, base, sineContext(), "shoe-B"), trialWith(4, softer, other_profile, "shoe-B")};
  ComparisonOptions o;
  o.group_by = GroupBy::Footwear;
  const TrialComparison c = compareLoadedTrials(trials, o, nullptr);
  ASSERT_EQ(c.groups.size(), 2u);
  EXPECT_TRUE(c.groups[0].differs_in.empty());
  EXPECT_EQ(c.groups[1].differs_in, (std::vector<SetupAspect>{SetupAspect::Profile, SetupAspect::Gains}));
  EXPECT_EQ(c.differs_in, (std::vector<SetupAspect>{SetupAspect::Profile, SetupAspect::Gains}));
  EXPECT_EQ(c.rows[3].setup[SetupAspect::Gains].key, trialSetup(trials[3].meta)[SetupAspect::Gains].key);
}

}  // namespace
}  // namespace rrf
