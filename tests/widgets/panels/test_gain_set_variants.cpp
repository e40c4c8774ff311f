// The adaptation variant and every projection bound as configuration: in gain set files (version 2,
// and version 1 files read as the former law) and in the Gains panel (shown, applied to the engine).
#include <gtest/gtest.h>

#include <QComboBox>
#include <nlohmann/json.hpp>
#include <string>

#include "common/units.hpp"
#include "control/paper_presets.hpp"
#include "panel_test_support.hpp"
#include "panels/gain_set_file.hpp"
#include "panels/gains_panel.hpp"

namespace rrf::gui {
namespace {

using test::makeTwinEngine;
using test::TempDir;

TEST(GainSetVariants, RoundTripKeepsTheVariantAndEveryBound) {
  TempDir tmp;
  GainFieldsByJoint g{};
  g[0] = JointGainFields{paperTable2Fields(), paperAdaptiveFields(robustAdaptiveFromPaper())};
  g[1] = JointGainFields{paperTable2Fields(), paperAdaptiveFields(literalAdaptiveFromPaper())};
  g[0].adaptive.theta_lower = {-100.0, -40.0, -4.0};
  g[0].adaptive.H_upper_deg_s2 = 750.0;
  g[0].adaptive.psi_lower_factor = 0.6;
  const QString file = tmp.path("variants.json");
  saveGainSet(file.toStdString(), "variants", g);
  const GainSet s = loadGainSet(file.toStdString());
  const PaperAdaptiveFields& a = s.joints[0].adaptive;
  EXPECT_EQ(a.variant, AdaptationVariant::DesiredCompensation);
  EXPECT_NEAR(a.dead_zone_deg_s, radToDeg(kDefaultAdaptationDeadZoneRadS), 1e-9);
  EXPECT_EQ(a.sigma_theta_per_s, kDefaultThetaLeakagePerS);
  EXPECT_EQ(a.theta_lower[1], -40.0);
  EXPECT_EQ(a.H_upper_deg_s2, 750.0);
  EXPECT_EQ(a.psi_lower_factor, 0.6);
  EXPECT_EQ(s.joints[1].adaptive.variant, AdaptationVariant::Literal);

  // In SI, the bounds land where the paper-unit fields say: H in rad/s^2, theta per rad of xi.
  const AdaptiveGains si = adaptiveGainsFromFields(a, adaptiveFromPaper());
  EXPECT_EQ(si.variant, AdaptationVariant::DesiredCompensation);
  EXPECT_NEAR(si.upper.H, 750.0 / kDegPerRad, 1e-12);
  EXPECT_NEAR(si.lower.theta[1], -40.0 / kDegPerRad, 1e-12);
  EXPECT_NEAR(si.lower.psi, 0.6 * si.initial.psi, 1e-15);
  EXPECT_NEAR(si.dead_zone_rad_s, kDefaultAdaptationDeadZoneRadS, 1e-15);
  EXPECT_FALSE(validate(si, 1000.0));

  const auto doc = nlohmann::json::parse(std::ifstream(file.toStdString()));
  EXPECT_EQ(doc.at("version"), 2);
  EXPECT_EQ(doc.at("joints").at("ankle").at("adaptive").at("adaptation_variant"), "desired-compensation");
}

// A file written before the variants (version 1, as saved by the previous release).
std::string versionOneFile() {
  const std::string joint = R"({"pid": {"K_cmd_per_deg": 18, "K_I_cmd_per_deg_s": 3, "K_D_cmd_s_per_deg": 0.432,
      "derivative_cutoff_Hz": 100, "output_limit_Nm": 20},
    "adaptive": {"k_per_s": 300, "lambda_per_s": 3.5, "delta_cmd_s4_per_deg3": 0.0001, "mu_per_s2": 0.4,
      "rho_per_deg2": 0.05, "gamma_1_per_rad2_s2": 0.1, "gamma_2_per_rad2": 0.05, "gamma_3_s2_per_rad2": 0.01,
      "sigma_per_s": 0.02, "psi_upper_bound_x_psi0": 1.2, "boundary_layer_deg_s": 0}})";
  return R"({"format": "rrf-gain-set", "version": 1, "name": "old", "saved_by": "RRF Workbench 0.1.0",
    "command_unit_Nm": 0.1, "xi_unit": "rad", "joints": {"ankle": )" +
         joint + R"(, "mtp": )" + joint + "}}";
}

TEST(GainSetVariants, AVersionOneFileMeansProjectionAtTheLegacyBounds) {
  TempDir tmp;
  const GainSet s = loadGainSet(tmp.write("old.json", versionOneFile()).toStdString());
  const PaperAdaptiveFields& a = s.joints[0].adaptive;
  EXPECT_EQ(a.variant, AdaptationVariant::Projection);
  EXPECT_EQ(a.dead_zone_deg_s, 0.0);
  EXPECT_EQ(a.sigma_theta_per_s, 0.02);  // one leakage for every estimate, as the file meant
  const AdaptiveGains si = adaptiveGainsFromFields(a, adaptiveFromPaper());
  const AdaptiveGains old = legacyAdaptiveFromPaper();
  EXPECT_DOUBLE_EQ(si.lower.psi, old.lower.psi);
  EXPECT_DOUBLE_EQ(si.upper.psi, old.upper.psi);
  EXPECT_NEAR(si.upper.H, old.upper.H, 1e-12);
  EXPECT_EQ(si.lower.b, old.lower.b);
  EXPECT_EQ(si.upper.b, old.upper.b);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(si.lower.theta[i], old.lower.theta[i], 1e-12);
    EXPECT_NEAR(si.upper.theta[i], old.upper.theta[i], 1e-12);
  }
}

TEST(GainSetVariants, NewKeysInAVersionOneFileAndUnknownVariantsAreRefused) {
  TempDir tmp;
  std::string v1 = versionOneFile();
  const std::string with_variant = v1.replace(v1.find("\"sigma_per_s\""), 0, "\"adaptation_variant\": \"literal\", ");
  EXPECT_THROW(loadGainSet(tmp.write("mixed.json", with_variant).toStdString()), std::runtime_error);

  GainFieldsByJoint g{};
  g[0] = g[1] = JointGainFields{paperTable2Fields(), paperTable1Fields()};
  const QString file = tmp.path("bad.json");
  saveGainSet(file.toStdString(), "bad", g);
  auto doc = nlohmann::json::parse(std::ifstream(file.toStdString()));
  doc["joints"]["mtp"]["adaptive"]["adaptation_variant"] = "sigma";
  const QString bad = tmp.write("bad2.json", doc.dump());
  try {
    loadGainSet(bad.toStdString());
    FAIL() << "an unknown variant was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("joints.mtp.adaptive.adaptation_variant"), std::string::npos) << e.what();
  }
}

TEST(GainsPanelVariants, ShowsAndAppliesTheVariantAndABound) {
  auto engine = makeTwinEngine();
  {
    GainsPanel fresh(*engine);  // the engine starts on adaptiveFromPaper(), the default law
    EXPECT_EQ(fresh.variant(), AdaptationVariant::DesiredCompensation);
  }
  // From the former law (projection at its former bounds), as a workspace of before the variants has it.
  for (Joint j : kAllJoints)
    ASSERT_FALSE(engine->setAdaptiveGains(j, withFiltersForRate(legacyAdaptiveFromPaper(), 1.0 / engine->periodS())));
  GainsPanel panel(*engine);
  EXPECT_EQ(panel.variant(), AdaptationVariant::Projection);
  auto* combo = panel.findChild<QComboBox*>(QStringLiteral("gain_adaptation_variant"));
  ASSERT_NE(combo, nullptr);
  EXPECT_EQ(combo->count(), 3);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("psi_lower_factor")), 0.5, 1e-12);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("H_upper_deg_s2")), 1000.0, 1e-9);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("theta_3_lower")), 0.0);

  panel.setVariantForTest(AdaptationVariant::DesiredCompensation);
  EXPECT_TRUE(panel.isModified());
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("dead_zone_deg_s"), 19.0));
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("sigma_theta"), 1.0));
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("theta_3_lower"), -114.0));
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  const AdaptiveGains& a = engine->acceptedConfig().axes[0].adaptive;
  EXPECT_EQ(a.variant, AdaptationVariant::DesiredCompensation);
  EXPECT_NEAR(a.dead_zone_rad_s, degToRad(19.0), 1e-12);
  EXPECT_EQ(a.sigma_theta_per_s[2], 1.0);
  EXPECT_NEAR(a.lower.theta[2], -114.0 / kDegPerRad, 1e-12);
  EXPECT_FALSE(panel.isModified());
  EXPECT_EQ(panel.variant(), AdaptationVariant::DesiredCompensation);

  // A variant change alone is a change of the adaptive gains.
  panel.setVariantForTest(AdaptationVariant::Literal);
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  EXPECT_EQ(engine->acceptedConfig().axes[0].adaptive.variant, AdaptationVariant::Literal);
}

TEST(GainsPanelVariants, ABoundBeyondItsHardLimitIsRefused) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("theta_1_upper"), -5.0));
  EXPECT_FALSE(panel.apply());
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("θ^₁ upper bound")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(engine->acceptedConfig().axes[0].adaptive.upper.theta[0], adaptiveFromPaper().upper.theta[0]);
}

}  // namespace
}  // namespace rrf::gui
