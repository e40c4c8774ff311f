// ProfilePanel over the digital twin: built-in references, CSV files through a mapping, errors with
// file, line and column, the preview, and handing the reference to the engine.
#include <gtest/gtest.h>

#include <QComboBox>
#include <QLabel>
#include <QPushButton>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "panel_test_support.hpp"
#include "panels/profile_panel.hpp"
#include "reference/gait_profile.hpp"

namespace rrf::gui {
namespace {

using test::drainEvents;
using test::hasParamsApplied;
using test::makeTwinEngine;
using test::TempDir;

const QString kResources = QStringLiteral(RRF_RESOURCES_DIR);

// One cycle in the native columns: pct 0, 5, .., 95; a 10 deg sine on the ankle, the MTP around 10 deg.
std::string nativeCsv(bool ankle, bool mtp) {
  std::ostringstream s;
  s << "# test profile\npct_gait_cycle" << (ankle ? ",ankle_deg" : "") << (mtp ? ",mtp_deg" : "") << ",contact\n";
  for (int i = 0; i < 20; ++i) {
    const double pct = 5.0 * i;
    const double x = std::sin(2.0 * std::numbers::pi * pct / 100.0);
    s << pct;
    if (ankle) s << "," << 10.0 * x;
    if (mtp) s << "," << 10.0 + 8.0 * x;
    s << "," << (pct < 35.0 ? 1 : 0) << "\n";
  }
  return s.str();
}

struct Recorder {
  std::vector<QString> references;
  std::vector<QString> errors;
  explicit Recorder(ProfilePanel& p) {
    QObject::connect(&p, &ProfilePanel::referenceChanged, [this](const QString& d) { references.push_back(d); });
    QObject::connect(&p, &ProfilePanel::errorShown, [this](const QString& m) { errors.push_back(m); });
  }
};

TEST(ProfilePanel, StartsOnThePaperSine) {
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  ASSERT_TRUE(panel.hasSelection());
  EXPECT_EQ(panel.previewCurveCount(), 1);
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("1.157 Hz")), -1);
  EXPECT_NE(panel.selectedReference(Joint::Ankle), nullptr);
  EXPECT_EQ(panel.selectedReference(Joint::Mtp), nullptr);
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("ankle: -25.0 to 25.0 deg")), -1)
      << panel.peaksText().toStdString();
  EXPECT_TRUE(panel.lastError().isEmpty());
}

TEST(ProfilePanel, BuiltInProfilesLoadFromTheResources) {
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkle)) << panel.lastError().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 1);
  auto ankle = std::dynamic_pointer_cast<const ProfileJointReference>(panel.selectedReference(Joint::Ankle));
  ASSERT_NE(ankle, nullptr);
  EXPECT_DOUBLE_EQ(ankle->periodS(), 0.864);
  EXPECT_TRUE(ankle->hasContactPhases());
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("R_ankle_deg_3p5ms")), -1);

  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::SyntheticMtp)) << panel.lastError().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 1);
  EXPECT_NE(panel.selectedReference(Joint::Mtp), nullptr);
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("SYNTHETIC")), -1);

  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkleAndSyntheticMtp))
      << panel.lastError().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 2);
  // Velocity and acceleration peaks against the limits, per joint.
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("ankle:")), -1);
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("MTP:")), -1);
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("peak velocity")), -1);
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("% of the limit 1146 deg/s")), -1)
      << panel.peaksText().toStdString();
  EXPECT_EQ(panel.peaksText().indexOf(QStringLiteral("BEYOND")), -1);
}

TEST(ProfilePanel, AMissingResourcesFolderShowsTheErrorAndKeepsTheSelection) {
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, QStringLiteral("/nonexistent/resources"));
  const QString before = panel.selectedDescription();
  EXPECT_FALSE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkle));
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("fukuchi2017_RBDS001_mean_cycle_ankle.csv")), -1)
      << panel.lastError().toStdString();
  EXPECT_EQ(panel.selectedDescription(), before);
  EXPECT_EQ(panel.previewCurveCount(), 1);
}

TEST(ProfilePanel, AMalformedCsvShowsFileLineAndColumnAndKeepsTheSelection) {
  TempDir tmp;
  std::string text = nativeCsv(true, false);
  // Line 1 comment, line 2 header, data from line 3: break the 4th data row (line 6), column 2.
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  lines[5] = "15,abc,1";
  std::string broken;
  for (const auto& l : lines) broken += l + "\n";
  const QString file = tmp.write("bad.csv", broken);

  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  Recorder rec(panel);
  const QString before = panel.selectedDescription();
  EXPECT_FALSE(panel.loadFile(file, QString(), 1.0));
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("bad.csv:6: column 2 'ankle_deg': 'abc' is not a number")), -1)
      << panel.lastError().toStdString();
  ASSERT_EQ(rec.errors.size(), 1u);
  auto* label = panel.findChild<QLabel*>(QStringLiteral("profile_error"));
  ASSERT_NE(label, nullptr);
  EXPECT_FALSE(label->isHidden());
  EXPECT_EQ(label->text(), panel.lastError());
  // Nothing already loaded is lost.
  EXPECT_EQ(panel.selectedDescription(), before);
  EXPECT_EQ(panel.previewCurveCount(), 1);
  EXPECT_TRUE(rec.references.empty());
}

TEST(ProfilePanel, MappingAndStrideErrorsAreShown) {
  TempDir tmp;
  const QString file = tmp.write("ok.csv", nativeCsv(true, false));
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  EXPECT_FALSE(panel.loadFile(file, QStringLiteral("pct=pct_gait_cycle,ankel=ankle_deg"), 1.0));
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("unknown mapping key 'ankel'")), -1)
      << panel.lastError().toStdString();
  EXPECT_FALSE(panel.loadFile(file, QStringLiteral("stride=0.7"), 1.0));
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("stride is given twice")), -1) << panel.lastError().toStdString();
  EXPECT_FALSE(panel.loadFile(file, QString(), 0.0));  // a % file needs a stride
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("ok.csv:")), -1) << panel.lastError().toStdString();
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("stride")), -1) << panel.lastError().toStdString();
  EXPECT_TRUE(panel.loadFile(file, QStringLiteral("stride=0.7"), 0.0)) << panel.lastError().toStdString();
  EXPECT_TRUE(panel.lastError().isEmpty());
}

TEST(ProfilePanel, AGoodFilePreviewsACurvePerJoint) {
  TempDir tmp;
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  ASSERT_TRUE(panel.loadFile(tmp.write("both.csv", nativeCsv(true, true)), QString(), 1.0))
      << panel.lastError().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 2);
  EXPECT_NE(panel.selectedReference(Joint::Ankle), nullptr);
  EXPECT_NE(panel.selectedReference(Joint::Mtp), nullptr);
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("both.csv")), -1);
  EXPECT_NE(panel.sourceBox()->currentText().indexOf(QStringLiteral("both.csv")), -1);

  ASSERT_TRUE(panel.loadFile(tmp.write("mtp.csv", nativeCsv(false, true)),
                             QStringLiteral("pct=pct_gait_cycle,mtp=mtp_deg,contact=contact"), 1.0))
      << panel.lastError().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 1);
  EXPECT_EQ(panel.selectedReference(Joint::Ankle), nullptr);
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("MTP: 2.0 to 18.0 deg (limits -20 to 50 deg)")), -1)
      << panel.peaksText().toStdString();
}

TEST(ProfilePanel, UseSetsTheEngineReferenceWhenIdle) {
  TempDir tmp;
  EngineConfig c = test::sineAnkleConfig();
  c.axes[1].enabled = true;
  c.axes[1].reference = std::make_shared<SineReference>(SineParams{degToRad(10.0), 1.0, degToRad(10.0)});
  auto engine = makeTwinEngine(c);
  ProfilePanel panel(*engine, kResources);
  Recorder rec(panel);
  ASSERT_TRUE(panel.loadFile(tmp.write("both.csv", nativeCsv(true, true)), QString(), 1.0));
  // Selecting previews only.
  EXPECT_NE(engine->acceptedConfig().axes[0].reference, panel.selectedReference(Joint::Ankle));

  ASSERT_TRUE(panel.useSelected()) << panel.lastError().toStdString();
  EXPECT_EQ(engine->acceptedConfig().axes[0].reference, panel.selectedReference(Joint::Ankle));
  EXPECT_EQ(engine->acceptedConfig().axes[1].reference, panel.selectedReference(Joint::Mtp));
  ASSERT_EQ(rec.references.size(), 1u);
  EXPECT_EQ(rec.references[0], panel.selectedDescription());
  EXPECT_EQ(panel.inUseDescription(), panel.selectedDescription());
  engine->runCycles(1);
  const auto events = drainEvents(*engine);
  EXPECT_TRUE(hasParamsApplied(events, ParamKind::Reference, Joint::Ankle));
  EXPECT_TRUE(hasParamsApplied(events, ParamKind::Reference, Joint::Mtp));

  // The built-in sine through the Use button.
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::PaperSine));
  panel.useButton()->click();
  EXPECT_TRUE(panel.lastError().isEmpty()) << panel.lastError().toStdString();
  EXPECT_EQ(engine->acceptedConfig().axes[0].reference, panel.selectedReference(Joint::Ankle));
  EXPECT_EQ(rec.references.size(), 2u);
}

TEST(ProfilePanel, UseIsRefusedDuringATrialWithTheEngineReason) {
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkle)) << panel.lastError().toStdString();
  test::startTrial(*engine);
  const auto before = engine->acceptedConfig().axes[0].reference;
  Recorder rec(panel);
  EXPECT_FALSE(panel.useSelected());
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("cannot change during a trial")), -1)
      << panel.lastError().toStdString();
  EXPECT_EQ(rec.errors.size(), 1u);
  EXPECT_TRUE(rec.references.empty());
  EXPECT_EQ(engine->acceptedConfig().axes[0].reference, before);
}

}  // namespace
}  // namespace rrf::gui
