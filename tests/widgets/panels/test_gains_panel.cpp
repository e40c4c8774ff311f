// GainsPanel over the digital twin: fields in the paper's units, Apply through the gain descriptors
// (refused beyond the hard limit, an inline confirmation outside the plausible range, messages in the
// field's unit) and the engine's validated setters, presets, gain set files.
#include <gtest/gtest.h>

#include <QApplication>
#include <QFile>
#include <QLabel>
#include <QPushButton>
#include <QTest>
#include <cmath>
#include <vector>

#include "control/gain_limits.hpp"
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
  EXPECT_EQ(GainsPanel::fieldNames().size(), 29);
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

TEST(GainsPanel, ANegativeGainIsRefusedInTheFieldsUnitsAndKeepsTheOldValue) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  Recorder rec(panel);
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;

  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), -5.0));
  EXPECT_FALSE(panel.apply());
  // In cmd/deg, the unit the field is typed in, with the hard limit (control/gain_limits.hpp).
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("ankle: PID K = -5 cmd/deg is refused: it must be within "
                                                     "0-180 cmd/deg (hard limit)")),
            -1)
      << panel.lastError().toStdString();
  EXPECT_EQ(panel.lastError().indexOf(QStringLiteral("rad")), -1) << panel.lastError().toStdString();
  EXPECT_FALSE(panel.confirmationPending());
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

TEST(GainsPanel, AMillionCmdPerDegIsRefusedBeyondTheHardLimit) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 1e6));
  EXPECT_FALSE(panel.apply());
  EXPECT_FALSE(panel.confirmationPending());  // refused outright: no "Apply anyway" for it
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("ankle: PID K = 1e+06 cmd/deg is refused")), -1)
      << panel.lastError().toStdString();
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("0-180 cmd/deg")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);
  engine->runCycles(1);
  EXPECT_FALSE(hasParamsApplied(drainEvents(*engine), ParamKind::Pid, Joint::Ankle));
}

// The banner: its text, and that it is a part of the panel, not a window (nothing modal blocks the E-stop).
QWidget* banner(GainsPanel& p) { return p.findChild<QWidget*>(QStringLiteral("gains_confirm")); }
QPushButton* button(GainsPanel& p, const char* name) { return p.findChild<QPushButton*>(QString::fromLatin1(name)); }

TEST(GainsPanel, AGainOutsideItsPlausibleRangeWaitsForAnInlineConfirmation) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  panel.show();
  Recorder rec(panel);
  std::vector<QString> asked;
  QObject::connect(&panel, &GainsPanel::confirmationRequested, [&](const QString& m) { asked.push_back(m); });
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;

  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 100.0));
  EXPECT_FALSE(panel.apply());
  ASSERT_TRUE(panel.confirmationPending());
  ASSERT_EQ(asked.size(), 1u);
  const QString text = panel.confirmationText();
  EXPECT_EQ(asked[0], text);
  // Which field, its value and plausible range in its own unit, and what may happen.
  EXPECT_NE(text.indexOf(QStringLiteral("ankle: PID K = 100 cmd/deg is outside its plausible range 6-54 cmd/deg "
                                        "(paper: 18 cmd/deg)")),
            -1)
      << text.toStdString();
  EXPECT_NE(text.indexOf(QStringLiteral("limit cycle")), -1) << text.toStdString();
  EXPECT_TRUE(panel.lastError().isEmpty());  // a question, not an error
  EXPECT_TRUE(rec.errors.empty());
  QWidget* b = banner(panel);
  ASSERT_NE(b, nullptr);
  EXPECT_TRUE(b->isVisible());
  EXPECT_FALSE(b->isWindow());
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);
  // Nothing is sent while the question is open.
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);
  engine->runCycles(1);
  EXPECT_FALSE(hasParamsApplied(drainEvents(*engine), ParamKind::Pid, Joint::Ankle));

  // Cancel: nothing sent, the field keeps the value.
  ASSERT_NE(button(panel, "gains_cancel_apply"), nullptr);
  button(panel, "gains_cancel_apply")->click();
  EXPECT_FALSE(panel.confirmationPending());
  EXPECT_FALSE(b->isVisible());
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), 100.0);
  EXPECT_TRUE(panel.isModified());
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);

  // Apply again, then Apply anyway: sent.
  EXPECT_FALSE(panel.apply());
  ASSERT_TRUE(panel.confirmationPending());
  ASSERT_NE(button(panel, "gains_apply_anyway"), nullptr);
  button(panel, "gains_apply_anyway")->click();
  EXPECT_FALSE(panel.confirmationPending());
  EXPECT_FALSE(b->isVisible());
  EXPECT_DOUBLE_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad,
                   pidFromPaper(PaperPidTable{100.0, 3.0, 0.432}).kp_Nm_per_rad);
  EXPECT_FALSE(panel.isModified());
  ASSERT_EQ(rec.applied.size(), 1u);
  engine->runCycles(1);
  EXPECT_TRUE(hasParamsApplied(drainEvents(*engine), ParamKind::Pid, Joint::Ankle));
}

TEST(GainsPanel, TheEStopWorksWhileTheConfirmationShows) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  panel.show();
  test::startTrial(*engine);
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 100.0));
  EXPECT_FALSE(panel.apply());
  ASSERT_TRUE(panel.confirmationPending());
  // apply() has returned: the GUI thread is free (no nested event loop), so the E-stop goes through.
  QApplication::processEvents();
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);
  engine->eStop();
  engine->runCycles(2);
  ASSERT_TRUE(engine->status().last_trip.has_value());
  EXPECT_EQ(engine->status().last_trip->cause, TripCause::EStop);
  EXPECT_TRUE(panel.confirmationPending());  // the question is still there, unanswered
}

TEST(GainsPanel, AnEditWithdrawsThePendingConfirmation) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  const double kp_before = engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad;
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 100.0));
  EXPECT_FALSE(panel.apply());
  ASSERT_TRUE(panel.confirmationPending());
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K"), 120.0));  // the banner spoke of 100
  EXPECT_FALSE(panel.confirmationPending());
  EXPECT_FALSE(panel.applyConfirmed());  // nothing to confirm: nothing sent
  EXPECT_EQ(engine->acceptedConfig().axes[0].pid.kp_Nm_per_rad, kp_before);
  // Several fields outside their ranges: one banner names each of them.
  ASSERT_TRUE(panel.setFieldForTest(QStringLiteral("K_D"), 2.0));
  EXPECT_FALSE(panel.apply());
  EXPECT_NE(panel.confirmationText().indexOf(QStringLiteral("PID K = 120 cmd/deg")), -1);
  EXPECT_NE(panel.confirmationText().indexOf(QStringLiteral("PID K_D = 2 cmd s/deg is outside its plausible range "
                                                            "0.144-1.3 cmd s/deg")),
            -1)
      << panel.confirmationText().toStdString();
}

TEST(GainsPanel, EveryFieldHasADescriptorThatGivesItsUnitAndRanges) {
  auto engine = makeTwinEngine();
  GainsPanel panel(*engine);
  for (const QString& n : GainsPanel::fieldNames()) {
    const GainLimit* g = findGainLimit(n.toStdString());
    ASSERT_NE(g, nullptr) << n.toStdString();
    EXPECT_NE(
        panel.field(n)->toolTip().indexOf(QStringLiteral("Plausible: ") + QString::fromStdString(formatGainRange(
                                                                              *g, g->plausible_min, g->plausible_max))),
        -1)
        << n.toStdString();
    // The unit label beside the field is the descriptor's.
    bool found = g->unit.empty();
    for (auto* l : panel.findChildren<QLabel*>())
      found = found || (l->text() == QString::fromUtf8(g->unit.data(), static_cast<int>(g->unit.size())) &&
                        l->parentWidget() == panel.field(n)->parentWidget());
    EXPECT_TRUE(found) << n.toStdString();
    // The paper's tables are plausible.
    EXPECT_EQ(checkGain(*g, g->reference).verdict, GainVerdict::Plausible) << n.toStdString();
  }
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
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("ankle: adaptive k = 0 1/s is refused: it must be above 0 1/s")),
            -1)
      << panel.lastError().toStdString();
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
  // 0.9 x the paper's values: off the tables, within every plausible range.
  for (const char* n :
       {"K", "K_I", "K_D", "k", "lambda", "delta", "mu", "rho", "gamma_1", "gamma_2", "gamma_3", "sigma"})
    ASSERT_TRUE(panel.setFieldForTest(QLatin1String(n), 0.9 * findGainLimit(n)->reference));
  ASSERT_TRUE(panel.apply()) << panel.lastError().toStdString();
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("K")), 16.2, 1e-12);

  panel.loadPreset(GainsPanel::Preset::PaperTable2Pid);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K")), 18.0);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K_I")), 3.0);
  EXPECT_EQ(panel.fieldValue(QStringLiteral("K_D")), 0.432);
  EXPECT_NEAR(panel.fieldValue(QStringLiteral("k")), 270.0, 1e-9);  // the other table stays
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
              pidFromPaper(PaperPidTable{16.2, 2.7, 0.9 * 0.432}).kp_Nm_per_rad, 1e-9);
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
  auto* table2 = panel.findChild<QPushButton*>(QStringLiteral("gains_preset_table2"));
  ASSERT_NE(table2, nullptr);
  EXPECT_EQ(table2->text(), QStringLiteral("Table 2 (PID)"));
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
