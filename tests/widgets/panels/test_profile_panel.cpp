// ProfilePanel over the digital twin: built-in references, CSV files through a mapping, errors with
// file, line and column, the preview, and handing the reference to the engine.
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFile>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QRegularExpression>
#include <QScrollArea>
#include <QScrollBar>
#include <QTest>
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "panel_test_support.hpp"
#include "panels/profile_panel.hpp"
#include "plot/qwt_cxx20.hpp"  // before any Qwt header
//
#include <qwt_abstract_legend.h>
#include <qwt_plot.h>
#include <qwt_plot_canvas.h>
#include <qwt_scale_widget.h>

#include "reference/gait_profile.hpp"
#include "reference/profile_csv.hpp"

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

TEST(ProfilePanel, TheExcitationsArePreviewedAndTheEngineTakesThem) {
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp)) << panel.lastError().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 2);  // the excited ankle and the MTP, held still
  ASSERT_NE(panel.selectedReference(Joint::Ankle), nullptr);
  ASSERT_NE(panel.selectedReference(Joint::Mtp), nullptr);
  for (const double t : {0.0, 3.3, 17.0}) {
    const ReferenceSample held = panel.selectedReference(Joint::Mtp)->at(t);
    EXPECT_EQ(held.angle_rad, 0.0);
    EXPECT_EQ(held.velocity_rad_s, 0.0);
    EXPECT_EQ(held.accel_rad_s2, 0.0);
  }
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("chirp 0.2-3 Hz, 15 deg, sweep 20 s")), -1)
      << panel.selectedDescription().toStdString();
  EXPECT_EQ(panel.peaksText().indexOf(QStringLiteral("BEYOND")), -1) << panel.peaksText().toStdString();
  ASSERT_TRUE(panel.useSelected()) << panel.lastError().toStdString();
  EXPECT_FALSE(panel.inUseHash().empty());
  EXPECT_DOUBLE_EQ(panel.inUsePeriodS(), 20.0);

  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationMultisine)) << panel.lastError().toStdString();
  // 0.2 to 3 Hz in steps of 1/10 s: k = 2..30, 29 harmonics.
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("29 harmonics of 1/10 s")), -1)
      << panel.selectedDescription().toStdString();
  const std::string chirp_hash = panel.inUseHash();
  ASSERT_TRUE(panel.useSelected()) << panel.lastError().toStdString();
  EXPECT_NE(panel.inUseHash(), chirp_hash);
  // The list offers both, by name, before the CSV entry.
  EXPECT_GE(panel.sourceBox()->findText(QStringLiteral("Excitation: chirp"), Qt::MatchStartsWith), 0);
  EXPECT_GE(panel.sourceBox()->findText(QStringLiteral("Excitation: multisine"), Qt::MatchStartsWith), 0);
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
  EXPECT_EQ(label->text().remove(QChar(0x200B)), panel.lastError());  // as shown, less its break hints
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
  // The same stride in both is no contradiction.
  EXPECT_TRUE(panel.loadFile(file, QStringLiteral("stride=0.7"), 0.7)) << panel.lastError().toStdString();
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

// ------------------------------------------------------------------------------------------ stride

const QString kDocs = kResources + QStringLiteral("/../docs/profiles.md");
const QString kFukuchi = kResources + QStringLiteral("/profiles/fukuchi2017_RBDS001_mean_cycle_ankle.csv");

QString readText(const QString& path) {
  QFile f(path);
  if (!f.open(QIODevice::ReadOnly)) return {};
  return QString::fromUtf8(f.readAll());
}

double periodOf(const ProfilePanel& panel, Joint j) {
  auto r = std::dynamic_pointer_cast<const ProfileJointReference>(panel.selectedReference(j));
  return r ? r->periodS() : 0.0;
}

QPushButton* loadButton(ProfilePanel& panel) { return panel.findChild<QPushButton*>(QStringLiteral("profile_load")); }

TEST(ProfilePanelStride, TheDocumentedFukuchiCommandLoadsAsWrittenAndTheBoxShowsItsStride) {
  // The spec docs/profiles.md gives for the shipped measured ankle, taken from the docs themselves.
  const QString docs = readText(kDocs);
  const int shipped = docs.indexOf(QStringLiteral("## Shipped profiles"));
  ASSERT_NE(shipped, -1);
  const QRegularExpressionMatch doc =
      QRegularExpression(QStringLiteral("`(pct=pct_gait_cycle,stride=[^`]*R_ankle_deg_3p5ms[^`]*)`"))
          .match(docs, shipped);
  ASSERT_TRUE(doc.hasMatch()) << "no Fukuchi mapping with stride= in " << kDocs.toStdString();
  const QString spec = doc.captured(1);
  const double documented_stride = parseColumnMapping(spec.toStdString()).stride_period_s;
  ASSERT_GT(documented_stride, 0.0);
  ASSERT_NE(documented_stride, ProfilePanel::kBuiltInStrideS) << "the test needs a stride other than the box's";

  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  EXPECT_DOUBLE_EQ(panel.strideBox()->value(), ProfilePanel::kBuiltInStrideS);
  EXPECT_TRUE(panel.strideBox()->isEnabled());
  panel.pathEdit()->setText(kFukuchi);
  panel.mappingEdit()->setText(spec);
  // The box shows the mapping's stride and cannot contradict it.
  EXPECT_DOUBLE_EQ(panel.strideBox()->value(), documented_stride);
  EXPECT_FALSE(panel.strideBox()->isEnabled());
  loadButton(panel)->click();
  ASSERT_TRUE(panel.lastError().isEmpty()) << panel.lastError().toStdString();
  EXPECT_DOUBLE_EQ(periodOf(panel, Joint::Ankle), documented_stride);
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("cycle %1 s").arg(documented_stride)), -1)
      << panel.selectedDescription().toStdString();

  // Without stride= in the mapping the box is the operator's again, with the value they had.
  panel.mappingEdit()->setText(QStringLiteral("pct=pct_gait_cycle,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  EXPECT_TRUE(panel.strideBox()->isEnabled());
  EXPECT_DOUBLE_EQ(panel.strideBox()->value(), ProfilePanel::kBuiltInStrideS);
  panel.strideBox()->setValue(0.75);
  loadButton(panel)->click();
  ASSERT_TRUE(panel.lastError().isEmpty()) << panel.lastError().toStdString();
  EXPECT_DOUBLE_EQ(periodOf(panel, Joint::Ankle), 0.75);
  // A stride typed into the mapping again takes over, and leaving it gives back 0.75.
  panel.mappingEdit()->setText(spec);
  EXPECT_DOUBLE_EQ(panel.strideBox()->value(), documented_stride);
  panel.mappingEdit()->clear();
  EXPECT_DOUBLE_EQ(panel.strideBox()->value(), 0.75);
}

TEST(ProfilePanelStride, BuiltInEntriesAndTheDocsAgreeOnTheStride) {
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  const QString docs = readText(kDocs);
  ASSERT_FALSE(docs.isEmpty());
  for (const auto b : {ProfilePanel::BuiltIn::MeasuredAnkle, ProfilePanel::BuiltIn::SyntheticMtp,
                       ProfilePanel::BuiltIn::MeasuredAnkleAndSyntheticMtp}) {
    const QString entry = panel.sourceBox()->itemText(panel.sourceBox()->findData(static_cast<int>(b)));
    // The docs name the entry as the list shows it, stride included.
    EXPECT_NE(docs.indexOf(entry), -1) << "docs/profiles.md does not name the built-in entry '" << entry.toStdString()
                                       << "'";
    const QRegularExpressionMatch m = QRegularExpression(QStringLiteral("stride ([0-9.]+) s")).match(entry);
    ASSERT_TRUE(m.hasMatch()) << entry.toStdString();
    ASSERT_TRUE(panel.selectBuiltIn(b)) << panel.lastError().toStdString();
    for (Joint j : kAllJoints) {
      if (panel.selectedReference(j)) {
        EXPECT_DOUBLE_EQ(periodOf(panel, j), m.captured(1).toDouble()) << entry.toStdString();
      }
    }
  }
}

TEST(ProfilePanelStride, ATimeFileIgnoresTheStrideBox) {
  // Before, the box's stride went into every load and a time file was refused for it.
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  const QString foreign = QStringLiteral(RRF_TEST_DATA_DIR) + QStringLiteral("/profiles/foreign_time_ankle_r.csv");
  panel.pathEdit()->setText(foreign);
  panel.mappingEdit()->setText(QStringLiteral("time=time_s,ankle=ankle_angle_r_deg,contact=contact_r"));
  EXPECT_FALSE(panel.strideBox()->isEnabled());
  EXPECT_EQ(panel.strideBox()->text(), QStringLiteral("not used: time file"));
  loadButton(panel)->click();
  EXPECT_TRUE(panel.lastError().isEmpty()) << panel.lastError().toStdString();
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("foreign_time_ankle_r.csv")), -1);

  // A native time file with the box at its stride: the header says it is a time file.
  TempDir tmp;
  std::string text = "time_s,ankle_deg\n";
  for (int i = 0; i < 20; ++i)
    text += std::to_string(0.05 * i) + "," + std::to_string(10.0 * std::sin(2.0 * std::numbers::pi * i / 20.0)) + "\n";
  panel.mappingEdit()->clear();
  EXPECT_TRUE(panel.strideBox()->isEnabled());
  EXPECT_TRUE(panel.loadFile(tmp.write("native_time.csv", text), QString(), panel.strideBox()->value()))
      << panel.lastError().toStdString();
  EXPECT_NEAR(periodOf(panel, Joint::Ankle), 1.0, 1e-9);
}

// ------------------------------------------------------------------------------------------ Enter

TEST(ProfilePanelKeys, EnterInAnyTextFieldLoadsTheProfile) {
  TempDir tmp;
  const QString file = tmp.write("enter.csv", nativeCsv(true, false));
  auto engine = makeTwinEngine();
  ProfilePanel panel(*engine, kResources);
  panel.pathEdit()->setText(file);
  QWidget* fields[] = {panel.pathEdit(), panel.mappingEdit(), panel.strideBox()};
  for (const Qt::Key key : {Qt::Key_Return, Qt::Key_Enter}) {
    for (QWidget* field : fields) {
      ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::PaperSine));
      QTest::keyClick(field, key);
      EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("enter.csv")), -1)
          << field->objectName().toStdString() << " key " << key << ": " << panel.selectedDescription().toStdString()
          << " / " << panel.lastError().toStdString();
    }
  }
  // A stride typed into the box counts as typed when Enter is pressed.
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::PaperSine));
  panel.strideBox()->selectAll();
  QTest::keyClicks(panel.strideBox(), QStringLiteral("1.25"));
  QTest::keyClick(panel.strideBox(), Qt::Key_Return);
  EXPECT_DOUBLE_EQ(periodOf(panel, Joint::Ankle), 1.25) << panel.lastError().toStdString();
  // Enter on an empty file field says what is missing.
  panel.pathEdit()->clear();
  QTest::keyClick(panel.pathEdit(), Qt::Key_Return);
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("choose a file first")), -1);
}

// ------------------------------------------------------------------------------------------ layout

QRect rectIn(const QWidget* w, const QWidget* ancestor) { return {w->mapTo(ancestor, QPoint(0, 0)), w->size()}; }

// The panel as the main window's dock holds it: in a scroll area that fits the panel's height to its
// width, at the given width and a 1366x768 screen's height for a dock.
struct DockedPanel {
  std::unique_ptr<Engine> engine = makeTwinEngine();
  QScrollArea area;
  ProfilePanel* panel = new ProfilePanel(*engine, kResources);
  explicit DockedPanel(int width, int height = 560) {
    area.setWidgetResizable(true);
    area.setFrameShape(QFrame::NoFrame);
    area.setHorizontalScrollBarPolicy(Qt::ScrollBarAsNeeded);
    area.setWidget(panel);
    area.resize(width, height);
    area.show();
    settle();
  }
  void settle() {
    for (int i = 0; i < 3; ++i) QApplication::processEvents();
  }
};

TEST(ProfilePanelLayout, FitsA360PxDockWithEveryControlInsideAndMessagesWrapped) {
  DockedPanel d(360);
  ProfilePanel& panel = *d.panel;
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkleAndSyntheticMtp));
  // A message with a long run without blanks (the spec it echoes) and a long file name.
  EXPECT_FALSE(panel.loadFile(
      QStringLiteral("/tmp/a_rather_long_folder_name/another_long_folder_name/profile_export_session_03.csv"),
      QStringLiteral("pct=pct_gait_cycle,stride=0.70,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms,ankel=x"), 0.0));
  d.settle();
  EXPECT_LE(panel.minimumSizeHint().width(), 360 - d.area.verticalScrollBar()->sizeHint().width());
  EXPECT_EQ(d.area.horizontalScrollBar()->maximum(), 0)
      << "the panel needs " << panel.minimumSizeHint().width() << " px";
  EXPECT_LE(panel.width(), d.area.viewport()->width());

  int controls = 0;
  for (QWidget* w : panel.findChildren<QWidget*>()) {
    if (!w->isVisibleTo(&panel)) continue;
    const bool control = qobject_cast<QAbstractButton*>(w) || qobject_cast<QLineEdit*>(w) ||
                         qobject_cast<QComboBox*>(w) || qobject_cast<QAbstractSpinBox*>(w);
    if (!control && !qobject_cast<QLabel*>(w)) continue;
    controls += control ? 1 : 0;
    const QRect r = rectIn(w, &panel);
    EXPECT_TRUE(panel.rect().contains(r))
        << w->metaObject()->className() << " '" << w->objectName().toStdString() << "' at " << r.x() << "," << r.y()
        << " " << r.width() << "x" << r.height() << " outside the panel " << panel.width() << "x" << panel.height();
    EXPECT_LE(r.right(), d.area.viewport()->width()) << w->objectName().toStdString();
  }
  EXPECT_GE(controls, 7);  // source, Use, path, Browse, mapping, stride, Load

  // The whole message is shown: wrapped, as wide as the panel at most, and as tall as its lines need.
  QLabel* error = panel.errorLabel();
  ASSERT_TRUE(error->isVisibleTo(&panel));
  EXPECT_TRUE(error->wordWrap());
  EXPECT_EQ(error->text().remove(QChar(0x200B)), panel.lastError());
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("unknown mapping key 'ankel'")), -1)
      << panel.lastError().toStdString();
  EXPECT_LE(error->minimumSizeHint().width(), error->width());
  EXPECT_GE(error->height(), error->heightForWidth(error->width()));
  for (QLabel* l : panel.findChildren<QLabel*>()) {
    if (!l->isVisibleTo(&panel) || l->text().isEmpty()) continue;
    if (l->wordWrap())
      EXPECT_GE(l->height(), l->heightForWidth(l->width())) << "cut at the bottom: " << l->text().toStdString();
    else
      EXPECT_GE(l->width(), l->minimumSizeHint().width()) << "cut: " << l->text().toStdString();
  }

  // A file name too long for the line is shown whole as well.
  EXPECT_FALSE(
      panel.loadFile(QStringLiteral("/tmp/") + QString(90, QLatin1Char('x')) + QStringLiteral(".csv"), QString(), 0.0));
  d.settle();
  EXPECT_LE(error->minimumSizeHint().width(), error->width());
  EXPECT_GE(error->height(), error->heightForWidth(error->width()));
  EXPECT_EQ(d.area.horizontalScrollBar()->maximum(), 0);
}

TEST(ProfilePanelLayout, TheStatisticsDoNotOverlapTheAxisTitlesOrTheLegend) {
  for (const int width : {360, 480}) {
    DockedPanel d(width, 420);  // shorter than the panel: the dock scrolls, the panel is not squeezed
    ProfilePanel& panel = *d.panel;
    ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkleAndSyntheticMtp));
    d.settle();
    QLabel* stats = panel.statisticsLabel();
    ASSERT_FALSE(stats->text().isEmpty());
    const QRect s = rectIn(stats, &panel);
    QwtPlot* plot = panel.previewPlot();
    ASSERT_NE(plot->legend(), nullptr);
    const std::vector<std::pair<const char*, const QWidget*>> drawn = {
        {"legend", plot->legend()},
        {"x axis and its title", plot->axisWidget(QwtPlot::xBottom)},
        {"y axis and its title", plot->axisWidget(QwtPlot::yLeft)},
        {"canvas", plot->canvas()}};
    for (const auto& [what, w] : drawn) {
      ASSERT_TRUE(w->isVisibleTo(&panel)) << what;
      const QRect r = rectIn(w, &panel);
      EXPECT_FALSE(s.intersects(r)) << "statistics " << s.y() << ".." << s.bottom() << " overlap the " << what << " "
                                    << r.y() << ".." << r.bottom() << " at " << width << " px";
    }
    // Nor do the plot's own parts overlap: the legend is below the x axis title.
    EXPECT_FALSE(rectIn(plot->legend(), &panel).intersects(rectIn(plot->axisWidget(QwtPlot::xBottom), &panel)));
    // All of the statistics are shown, under the plot.
    EXPECT_GE(s.top(), rectIn(plot, &panel).bottom());
    EXPECT_GE(stats->height(), stats->heightForWidth(stats->width()));
  }
}

}  // namespace
}  // namespace rrf::gui
