// GainsPanel over the digital twin: fields in the paper's units, Apply through the engine's validated
// setters, refusals shown with the engine's reason, presets, gain set files.
#include <gtest/gtest.h>

#include <QFile>
#include <QLabel>
#include <QPushButton>
#include <QTest>
#include <cmath>
#include <vector>

#include "control/paper_presets.hpp"
#include "panel_test_support.hpp"
#include "panels/gain_set_file.hpp"
#include "panels/gains_panel.hpp"

namespace rrf::gui {
namespace {

using test::drainEvents;
using test::hasParamsApplied;
using test::makeTwinEngine;
using test::TempDir;

struct Recorder {
  std::vector<Joint> applied;
  std::vector<QString> errors;
  explicit Recorder(GainsPanel& p) {
    QObject::connect(&p, &GainsPanel::gainsApplied, [this](Joint j) { applied.push_back(j); });
    QObject::connect(&p, &GainsPanel::errorShown, [this](const QString& m) { errors.push_back(m); });
  }
};

TEST(GainsPanel, ShowsTheEngineGainsInPaperUnits) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  // The engine starts on Table 2 (pidFromPaper) and Table 1 (adaptiveFromPaper).
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K")), 18.0, 1e-9);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K_I")), 3.0, 1e-9);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K_D")), 0.432, 1e-9);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("delta")), 1e-4, 1e-12);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("rho")), 0.05, 1e-12);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("psi_upper_factor")), 1.2, 1e-12);
  EXPECT_FALSE(panel.isModified());
  EXPECT_EQ(panel.field(QStringLiteral("K"))->text(), QStringLiteral("18"));
  EXPECT_EQ(panel.field(QStringLiteral("delta"))->text(), QStringLiteral("0.0001"));
  EXPECT_EQ(GainsPanel::fieldNames().size(), 16);
  for (const QString& n : GainsPanel::fieldNames()) EXPECT_NE(panel.field(n), nullptr) << n.toStdString();
}

TEST(GainsPanel, ApplyingAValidGainChangesTheAcceptedConfigAndTheLoop) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  Recorder rec(panel);
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;

  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 20.0));
  EXPECT_TRUE(panel.isModified());
  // Editing alone sends nothing.
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);

  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  const double kp = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;
  EXPECT_DOUBLE_EQ(kp, pidFromPaper(PaperPidTable{20.0, 3.0, 0.432}).kp_Nm_per_rad);
  EXPECT_NEAR(kp, 0.1 * kDegPerRad * 20.0, 1e-9);  // 1 cmd = 0.1 N m, per degree
  EXPECT_DOUBLE_EQ(engine->acceptedConfig().axes[0].pid.ki_Nm_per_rad_s, pidFromPaper().ki_Nm_per_rad_s);
  EXPECT_FALSE(panel.isModified());
  EXPECT_TRUE(panel.lastError().isEmpty());
  ASSERT_EQ(rec.applied.size(), 1u);
  EXPECT_EQ(rec.applied[0], Joint::Ankle);

  engine->runCycles(1);
  const auto events = drainEvents(*engine);
  EXPECT_TRUE(hasParamsApplied(events, ParamKind::Pid, Joint::Ankle));
  EXPECT_FALSE(hasParamsApplied(events, ParamKind::Adaptive, Joint::Ankle));  // only what changed is sent
}

TEST(GainsPanel, TypingMarksModifiedAndNothingIsSentUntilApply) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;
  GainSpinBox* k = panel.field(QStringLiteral("K"));
  k->selectAll();
  QTest::keyClicks(k, QStringLiteral("2.5e1"));  // exponents are taken
  EXPECT_TRUE(panel.isModified());
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);
  QTest::keyClick(k, Qt::Key_Return);
  EXPECT_EQ(k->value(), 25.0);
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);

  // Text typed without Enter counts when Apply is pressed.
  GainSpinBox* kd = panel.field(QStringLiteral("K_D"));
  kd->selectAll();
  QTest::keyClicks(kd, QStringLiteral("0.5"));
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  const PidGains want = pidFromPaper(PaperPidTable{25.0, 3.0, 0.5});
  EXPECT_DOUBLE_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, want.kp_Nm_per_rad);
  EXPECT_DOUBLE_EQ(engine->acceptedConfig().axes[0].pid.kd_Nm_s_per_rad, want.kd_Nm_s_per_rad);

  // A decimal comma is a decimal point, never a thousands separator.
  k->selectAll();
  QTest::keyClicks(k, QStringLiteral("2,5"));
  QTest::keyClick(k, Qt::Key_Return);
  EXPECT_EQ(k->value(), 2.5);
  EXPECT_EQ(k->text(), QStringLiteral("2.5"));
  k->setValue(25.0);

  // Letters are not taken at all.
  k->selectAll();
  QTest::keyClicks(k, QStringLiteral("abc"));
  EXPECT_EQ(k->value(), 25.0);
}

TEST(GainsPanel, ANegativeGainShowsTheEngineReasonAndKeepsTheOldValue) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  Recorder rec(panel);
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;

  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), -5.0));
  EXPECT_FALSE(panel.apply());
  // The engine's own words (Engine::setPidGains -> validate(PidGains)).
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("ankle: PID K must be finite and >= 0")), -1)
      << panel.lastError().toStdString();
  ASSERT_EQ(rec.errors.size(), 1u);
  EXPECT_EQ(rec.errors[0], panel.lastError());
  EXPECT_TRUE(rec.applied.empty());
  auto* error_label = panel.findChild<QLabel*>(QStringLiteral("gains_error"));
  ASSERT_NE(error_label, nullptr);
  EXPECT_FALSE(error_label->isHidden());
  EXPECT_EQ(error_label->text(), panel.lastError());

  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);
  engine->runCycles(1);
  EXPECT_FALSE(hasParamsApplied(drainEvents(*engine), ParamKind::Pid, Joint::Ankle));
  // The refused value stays in the field to be corrected; Revert brings back what the engine has.
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), -5.0);
  EXPECT_TRUE(panel.isModified());
  panel.revert();
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K")), 18.0, 1e-9);
  EXPECT_FALSE(panel.isModified());
  EXPECT_TRUE(panel.lastError().isEmpty());
  EXPECT_TRUE(error_label->isHidden());
}

TEST(GainsPanel, ARefusedJointSendsNothingForTheOtherJoint) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  panel.setCurrentJoint(Joint::Mtp);
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 12.0));
  panel.setCurrentJoint(Joint::Ankle);
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("k"), 0.0));  // k must be > 0
  const double mtp_kp = engine->acceptedConfig().axes[1].pid.kp_Nm_per_rad;
  EXPECT_FALSE(panel.apply());
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("adaptive k must be > 0")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(engine->acceptedConfig().axes[1].pid.kp_Nm_per_rad, mtp_kp);
}

TEST(GainsPanel, JointsKeepTheirOwnEditsAndApplyTogether) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  Recorder rec(panel);
  panel.setCurrentJoint(Joint::Mtp);
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 7.0));
  panel.setCurrentJoint(Joint::Ankle);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K")), 18.0, 1e-9);  // the ankle's own value
  EXPECT_EQ(panel.fieldValue(Joint::Mtp, QStringLiteral("K")), 7.0);
  EXPECT_TRUE(panel.isModified(Joint::Mtp));
  EXPECT_FALSE(panel.isModified(Joint::Ankle));
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("boundary_layer_deg_s"), 2.0));
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  EXPECT_NEAR(engine->acceptedConfig().axes[1].pid.kp_Nm_per_rad,
              pidFromPaper(PaperPidTable{7.0, 3.0, 0.432}).kp_Nm_per_rad, 1e-12);
  EXPECT_DOUBLE_EQ(engine->acceptedConfig().axes[0].adaptive.boundary_layer_rad_s, degToRad(2.0));  // SI inside
  EXPECT_DOUBLE_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, pidFromPaper().kp_Nm_per_rad);
  EXPECT_EQ(rec.applied.size(), 2u);
  engine->runCycles(1);
  const auto events = drainEvents(*engine);
  EXPECT_TRUE(hasParamsApplied(events, ParamKind::Pid, Joint::Mtp));
  EXPECT_TRUE(hasParamsApplied(events, ParamKind::Adaptive, Joint::Ankle));
}

TEST(GainsPanel, SyncFromTheEngineLeavesAFieldBeingEditedAlone) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  ASSERT_FALSE(engine->setPidGains(Joint::Mtp, pidFromPaper(PaperPidTable{9.0, 1.0, 0.1})).has_value());
  ASSERT_FALSE(engine->setPidGains(Joint::Ankle, pidFromPaper(PaperPidTable{30.0, 1.0, 0.1})).has_value());
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 25.0));  // the user is editing the ankle
  panel.syncFromEngine();
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), 25.0);
  EXPECT_NEAR(panel.fieldValue(Joint::Mtp, QStringLiteral("K")), 9.0, 1e-9);
}

TEST(GainsPanel, PresetsFillThePaperTables) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  for (const char* n :
       {"K", "K_I", "K_D", "k", "lambda", "delta", "mu", "rho", "gamma_1", "gamma_2", "gamma_3", "sigma"})
    ASSERT_TRUE(panel.setFieldForTest(QLatin1String(n), 1.5));
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K")), 1.5, 1e-12);

  panel.loadPreset(GainsPanel::Preset::PaperTable2Pid);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), 18.0);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K_I")), 3.0);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K_D")), 0.432);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("k")), 1.5, 1e-12);  // the other table stays
  EXPECT_TRUE(panel.isModified());

  panel.loadPreset(GainsPanel::Preset::PaperTable1Adaptive);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("k")), 300.0);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("lambda")), 3.5);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("delta")), 0.0001);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("mu")), 0.4);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("rho")), 0.05);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("gamma_1")), 0.1);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("gamma_2")), 0.05);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("gamma_3")), 0.01);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("sigma")), 0.01);

  // Presets fill, Apply sends: then the engine has exactly the paper's gains in SI.
  EXPECT_NEAR(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad,
              pidFromPaper(PaperPidTable{1.5, 1.5, 1.5}).kp_Nm_per_rad, 1e-12);
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  const AxisConfig& a = engine->acceptedConfig().axes[0];
  const PidGains pid = pidFromPaper();
  const AdaptiveGains ad = adaptiveFromPaper();
  EXPECT_DOUBLE_EQ(a.pid.kp_Nm_per_rad, pid.kp_Nm_per_rad);
  EXPECT_DOUBLE_EQ(a.pid.ki_Nm_per_rad_s, pid.ki_Nm_per_rad_s);
  EXPECT_DOUBLE_EQ(a.pid.kd_Nm_s_per_rad, pid.kd_Nm_s_per_rad);
  EXPECT_DOUBLE_EQ(a.adaptive.k_per_s, ad.k_per_s);
  EXPECT_DOUBLE_EQ(a.adaptive.delta, ad.delta);
  EXPECT_DOUBLE_EQ(a.adaptive.rho, ad.rho);
  EXPECT_DOUBLE_EQ(a.adaptive.mu, ad.mu);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(a.adaptive.gamma[i], ad.gamma[i]);
  EXPECT_DOUBLE_EQ(a.adaptive.sigma_H_per_s, ad.sigma_H_per_s);
  EXPECT_DOUBLE_EQ(a.adaptive.upper.psi, ad.upper.psi);
}

TEST(GainsPanel, PresetButtonsAreThere) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  QPushButton* table2 = nullptr;
  for (auto* b : panel.findChildren<QPushButton*>())
    if (b->text() == QStringLiteral("Paper Table 2 (PID)")) table2 = b;
  ASSERT_NE(table2, nullptr);
  panel.setFieldForTest(QStringLiteral("K_D"), 1.0);
  table2->click();
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K_D")), 0.432);
}

TEST(GainsPanel, GainSetSaveAndLoadRoundTrip) {
  TempDir tmp;
  const QString file = tmp.path("fast ankle.json");
  auto engine = makeTwinEngine();
  {
    GainsPanel panel(*engine);
    panel.setCurrentJoint(Joint::Mtp);
    ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 12.5));
    ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("delta"), 2e-5));
    panel.setCurrentJoint(Joint::Ankle);
    ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K_D"), 0.5));
    ASSERT_TRUE(panel.saveGainSetTo(file)) << panel.lastError().toStdString();
  }
  GainsPanel panel(*engine);  // a fresh panel on the engine's (unchanged) gains
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K_D")), 0.432, 1e-12);
  ASSERT_TRUE(panel.loadGainSetFrom(file)) << panel.lastError().toStdString();
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K_D")), 0.5);
  EXPECT_EQ(panel.fieldValue(Joint::Mtp, QStringLiteral("K")), 12.5);
  EXPECT_EQ(panel.fieldValue(Joint::Mtp, QStringLiteral("delta")), 2e-5);
  EXPECT_NEAR(panel.fieldValue(Joint::Mtp, QStringLiteral("K_I")), 3.0, 1e-12);
  EXPECT_TRUE(panel.isModified());
  // Loading fills the fields; Apply sends them.
  EXPECT_NEAR(engine->acceptedConfig().axes[1].pid.kp_Nm_per_rad, pidFromPaper().kp_Nm_per_rad, 1e-12);
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  EXPECT_NEAR(engine->acceptedConfig().axes[1].pid.kp_Nm_per_rad,
              pidFromPaper(PaperPidTable{12.5, 3.0, 0.432}).kp_Nm_per_rad, 1e-12);
}

TEST(GainsPanel, ACorruptGainFileShowsAnErrorAndChangesNothing) {
  TempDir tmp;
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  Recorder rec(panel);
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 19.0));
  const QString corrupt = tmp.write("corrupt.json", "{\"format\": \"rrf-gain-set\", \"version\": 1, \"joints\": {");
  EXPECT_FALSE(panel.loadGainSetFrom(corrupt));
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("corrupt.json")), -1) << panel.lastError().toStdString();
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("not a JSON file")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(rec.errors.size(), 1u);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), 19.0);
  EXPECT_NEAR(panel.fieldValue(Joint::Mtp, QStringLiteral("K")), 18.0, 1e-9);
  EXPECT_FALSE(panel.isModified(Joint::Mtp));
  EXPECT_EQ(panel.gainSetName(), QStringLiteral("paper tables"));

  EXPECT_FALSE(panel.loadGainSetFrom(tmp.path("missing.json")));
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("missing.json")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), 19.0);
}

}  // namespace
}  // namespace rrf::gui
