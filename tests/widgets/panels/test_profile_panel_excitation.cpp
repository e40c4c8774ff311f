// ProfilePanel's excitation fields: an edit changes the reference the panel produces (checked against
// ChirpReference / MultisineReference built directly), a wrong set is said next to the fields and
// cannot be used, the joint can be switched (the other one held still), and the fields persist.
#include <gtest/gtest.h>

#include <QAbstractButton>
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>
#include <QScrollArea>
#include <QScrollBar>
#include <QSettings>
#include <QTemporaryDir>
#include <QTest>
#include <QWheelEvent>
#include <memory>

#include "common/units.hpp"
#include "panel_test_support.hpp"
#include "panels/excitation_editor.hpp"
#include "panels/profile_panel.hpp"
#include "reference/excitation_reference.hpp"
#include "trial/trial_metadata.hpp"

namespace rrf::gui {
namespace {

using test::makeTwinEngine;

const QString kResources = QStringLiteral(RRF_RESOURCES_DIR);

// Every test reads and writes its own settings, never the operator's nor another test's.
class ProfilePanelExcitation : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(dir_.isValid());
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, dir_.path());
    QSettings().remove(ProfilePanel::excitationSettingsGroup());
  }
  void TearDown() override { QSettings().remove(ProfilePanel::excitationSettingsGroup()); }

  QTemporaryDir dir_;
  std::unique_ptr<Engine> engine_ = makeTwinEngine();
};

// Types a value into a spin box as an operator does: select its text, type, Enter.
void typeInto(QDoubleSpinBox* box, const QString& text) {
  box->setFocus();
  box->selectAll();
  QTest::keyClicks(box, text);
  QTest::keyClick(box, Qt::Key_Return);
}

void expectSameReference(const Reference& got, const Reference& want, double until_s) {
  for (int i = 0; i <= 40; ++i) {
    const double t = until_s * i / 40.0 + 0.0123;
    const ReferenceSample a = got.at(t);
    const ReferenceSample b = want.at(t);
    EXPECT_DOUBLE_EQ(a.angle_rad, b.angle_rad) << "t = " << t;
    EXPECT_DOUBLE_EQ(a.velocity_rad_s, b.velocity_rad_s) << "t = " << t;
    EXPECT_DOUBLE_EQ(a.accel_rad_s2, b.accel_rad_s2) << "t = " << t;
  }
  EXPECT_DOUBLE_EQ(got.minAngleRad(), want.minAngleRad());
  EXPECT_DOUBLE_EQ(got.maxAngleRad(), want.maxAngleRad());
}

void expectHeldStill(const Reference& r) {
  for (const double t : {0.0, 0.7, 11.0, 55.5}) {
    EXPECT_EQ(r.at(t).angle_rad, degToRad(kHeldAngleDeg));
    EXPECT_EQ(r.at(t).velocity_rad_s, 0.0);
    EXPECT_EQ(r.at(t).accel_rad_s2, 0.0);
  }
}

TEST_F(ProfilePanelExcitation, TheFieldsShowOnlyForAnExcitationWithTheDefaults) {
  ProfilePanel panel(*engine_, kResources);
  ExcitationEditor* ed = panel.excitationEditor();
  auto* csv_box = panel.findChild<QWidget*>(QStringLiteral("profile_csv_box"));
  ASSERT_NE(csv_box, nullptr);
  EXPECT_FALSE(ed->isVisibleTo(&panel));  // the paper sine
  EXPECT_TRUE(csv_box->isVisibleTo(&panel));
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp));
  EXPECT_TRUE(ed->isVisibleTo(&panel));
  EXPECT_FALSE(csv_box->isVisibleTo(&panel));  // the fields take its place
  EXPECT_TRUE(ed->sweepBox()->isVisibleTo(&panel));
  EXPECT_TRUE(ed->fadeBox()->isVisibleTo(&panel));
  EXPECT_FALSE(ed->periodBox()->isVisibleTo(&panel));
  EXPECT_EQ(panel.excitationSettings(), ExcitationSettings{});
  expectSameReference(*panel.selectedReference(Joint::Ankle), ChirpReference(ProfilePanel::builtInChirp()), 40.0);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationMultisine));
  EXPECT_FALSE(ed->sweepBox()->isVisibleTo(&panel));
  EXPECT_FALSE(ed->fadeBox()->isVisibleTo(&panel));
  EXPECT_TRUE(ed->periodBox()->isVisibleTo(&panel));
  expectSameReference(*panel.selectedReference(Joint::Ankle), MultisineReference(ProfilePanel::builtInMultisine()),
                      20.0);
  // "CSV file" with nothing loaded yet brings the box back for the file to be chosen.
  panel.sourceBox()->setCurrentIndex(panel.sourceBox()->count() - 1);
  Q_EMIT panel.sourceBox()->activated(panel.sourceBox()->count() - 1);
  EXPECT_TRUE(csv_box->isVisibleTo(&panel));
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::MeasuredAnkle));
  EXPECT_FALSE(ed->isVisibleTo(&panel));
  EXPECT_TRUE(csv_box->isVisibleTo(&panel));
}

TEST_F(ProfilePanelExcitation, AFieldIsReadAsItShowsAndAWheelPassingOverItLeavesIt) {
  ProfilePanel panel(*engine_, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp));
  ExcitationEditor* ed = panel.excitationEditor();
  for (int i = 0; i < 5; ++i) ed->fadeBox()->stepBy(-1);  // 0.5 - 5 x 0.1: shows 0.00
  EXPECT_EQ(panel.excitationSettings().fade_s, 0.0);
  EXPECT_EQ(panel.excitationProblem(), QStringLiteral("Fade: must be above 0 s, got 0 s"));
  ed->fadeBox()->setValue(0.5);
  ASSERT_TRUE(panel.excitationProblem().isEmpty());

  QWidget top;
  panel.setParent(&top);
  top.show();
  ed->jointBox()->setFocus();
  QApplication::processEvents();
  EXPECT_FALSE(ed->amplitudeBox()->hasFocus());
  QWheelEvent wheel(QPointF(5, 5), ed->amplitudeBox()->mapToGlobal(QPoint(5, 5)), QPoint(), QPoint(0, 120),
                    Qt::NoButton, Qt::NoModifier, Qt::NoScrollPhase, false);
  QApplication::sendEvent(ed->amplitudeBox(), &wheel);
  EXPECT_EQ(ed->amplitudeBox()->value(), 15.0);
  panel.setParent(nullptr);
}

TEST_F(ProfilePanelExcitation, EditingAFieldChangesTheChirpThePanelProduces) {
  ProfilePanel panel(*engine_, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp));
  ExcitationEditor* ed = panel.excitationEditor();
  typeInto(ed->amplitudeBox(), QStringLiteral("12"));
  typeInto(ed->highBox(), QStringLiteral("4"));
  typeInto(ed->offsetBox(), QStringLiteral("-5"));
  typeInto(ed->sweepBox(), QStringLiteral("30"));
  typeInto(ed->fadeBox(), QStringLiteral("1.5"));
  typeInto(ed->lowBox(), QStringLiteral("0.5"));
  ASSERT_TRUE(panel.excitationProblem().isEmpty()) << panel.excitationProblem().toStdString();
  const ChirpParams want{degToRad(12.0), 0.5, 4.0, 30.0, degToRad(-5.0), 1.5};
  ASSERT_NE(panel.selectedReference(Joint::Ankle), nullptr);
  expectSameReference(*panel.selectedReference(Joint::Ankle), ChirpReference(want), 65.0);
  expectHeldStill(*panel.selectedReference(Joint::Mtp));

  // The description names every parameter, the list's entry follows, the preview is of the new sweep.
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral(
                "chirp 0.5-4 Hz, 12 deg, sweep 30 s, fade 1.5 s, offset -5 deg (ankle; MTP held at 0 deg")),
            -1)
      << panel.selectedDescription().toStdString();
  EXPECT_EQ(panel.sourceBox()->currentText(), QStringLiteral("Excitation: chirp 0.5-4 Hz, 12 deg, sweep 30 s (ankle)"));
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("ankle: -17.0 to 7.0 deg")), -1)
      << panel.peaksText().toStdString();
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("cycle 30 s")), -1) << panel.peaksText().toStdString();
  EXPECT_EQ(panel.previewCurveCount(), 2);

  // Use hands the very references over; the trial record's name and hash are the new ones.
  const std::string default_hash =
      profileHashOfDefinition(buildExcitation(ExcitationKind::Chirp, ExcitationSettings{}).definition);
  ASSERT_TRUE(panel.useButton()->isEnabled());
  QTest::mouseClick(panel.useButton(), Qt::LeftButton);
  ASSERT_TRUE(panel.lastError().isEmpty()) << panel.lastError().toStdString();
  EXPECT_EQ(engine_->acceptedConfig().axes[jointIndex(Joint::Ankle)].reference, panel.selectedReference(Joint::Ankle));
  EXPECT_EQ(engine_->acceptedConfig().axes[jointIndex(Joint::Mtp)].reference, panel.selectedReference(Joint::Mtp));
  EXPECT_EQ(panel.inUseDescription(), panel.selectedDescription());
  EXPECT_DOUBLE_EQ(panel.inUsePeriodS(), 30.0);
  EXPECT_FALSE(panel.inUseHash().empty());
  EXPECT_NE(panel.inUseHash(), default_hash);
}

TEST_F(ProfilePanelExcitation, EditingAFieldChangesTheMultisineAndShowsHarmonicsAndCrestFactor) {
  ProfilePanel panel(*engine_, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationMultisine));
  ExcitationEditor* ed = panel.excitationEditor();
  typeInto(ed->periodBox(), QStringLiteral("8"));
  typeInto(ed->lowBox(), QStringLiteral("0.5"));
  typeInto(ed->amplitudeBox(), QStringLiteral("10"));
  ASSERT_TRUE(panel.excitationProblem().isEmpty()) << panel.excitationProblem().toStdString();
  const MultisineReference want(MultisineParams{degToRad(10.0), 0.5, 3.0, 8.0, 0.0});
  expectSameReference(*panel.selectedReference(Joint::Ankle), want, 16.0);
  expectHeldStill(*panel.selectedReference(Joint::Mtp));
  // 0.5 to 3 Hz in steps of 1/8 Hz: k = 4..24, 21 harmonics; crest factor = peak / rms.
  ASSERT_EQ(want.frequenciesHz().size(), 21U);
  const double crest = degToRad(10.0) / (want.componentAmplitudeRad() * std::sqrt(21.0 / 2.0));
  EXPECT_EQ(ed->current().harmonics, 21U);
  EXPECT_NEAR(ed->current().crest_factor, crest, 1e-3);
  const QString crest_text = QString::number(crest, 'f', 2);
  EXPECT_NE(
      ed->infoLabel()->text().indexOf(QStringLiteral("21 harmonics, every 0.125 Hz; crest factor %1").arg(crest_text)),
      -1)
      << ed->infoLabel()->text().toStdString();
  EXPECT_TRUE(ed->infoLabel()->isVisibleTo(&panel));
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("multisine 0.5-3 Hz (21 harmonics of 1/8 s), 10 deg")),
            -1)
      << panel.selectedDescription().toStdString();
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("crest factor %1").arg(crest_text)), -1);
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("cycle 8 s")), -1) << panel.peaksText().toStdString();
}

TEST_F(ProfilePanelExcitation, AWrongAmplitudeIsSaidNextToTheFieldsAndCannotBeUsed) {
  ProfilePanel panel(*engine_, kResources);
  const auto before = engine_->acceptedConfig().axes[jointIndex(Joint::Ankle)].reference;
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp));
  ExcitationEditor* ed = panel.excitationEditor();
  typeInto(ed->amplitudeBox(), QStringLiteral("45"));
  QLabel* msg = ed->messageLabel();
  ASSERT_TRUE(msg->isVisibleTo(&panel));
  EXPECT_EQ(msg->text(), QStringLiteral("Amplitude: offset 0 +- 45 deg spans -45 to 45 deg, beyond the ankle's limits "
                                        "-40 to 35 deg"));
  EXPECT_EQ(panel.excitationProblem(), msg->text());
  EXPECT_EQ(panel.lastError(), msg->text());
  EXPECT_TRUE(ed->isAncestorOf(msg));                     // beside the fields, in the panel
  EXPECT_EQ(QApplication::activeModalWidget(), nullptr);  // not in a dialog
  EXPECT_FALSE(panel.useButton()->isEnabled());
  EXPECT_FALSE(panel.useSelected());
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("Not used: Amplitude:")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(engine_->acceptedConfig().axes[jointIndex(Joint::Ankle)].reference, before);  // nothing reached the engine
  EXPECT_TRUE(panel.inUseDescription().isEmpty());
  // Still previewed against the limits, so the operator sees how far out it is.
  EXPECT_NE(panel.peaksText().indexOf(QStringLiteral("BEYOND THE LIMITS")), -1);

  // Corrected, it goes.
  typeInto(ed->amplitudeBox(), QStringLiteral("30"));
  EXPECT_FALSE(msg->isVisibleTo(&panel));
  EXPECT_TRUE(panel.excitationProblem().isEmpty());
  EXPECT_TRUE(panel.useButton()->isEnabled());
  EXPECT_TRUE(panel.useSelected()) << panel.lastError().toStdString();
}

TEST_F(ProfilePanelExcitation, EachWrongFieldIsNamedWithTheReason) {
  ProfilePanel panel(*engine_, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp));
  struct Case {
    ProfilePanel::BuiltIn which;
    ExcitationSettings s;
    const char* field;
    const char* text;
  };
  const auto with = [](auto f) {
    ExcitationSettings s;
    f(s);
    return s;
  };
  const Case cases[] = {
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.high_hz = 25.0; }), "excitation_high",
       "Band high: 25 Hz is above the highest frequency an excitation may ask of the rig, 20 Hz"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.low_hz = 3.0; }), "excitation_high",
       "Band: the low end (3 Hz) must be below the high end (3 Hz)"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.low_hz = 0.0; }), "excitation_low",
       "Band low: must be above 0 Hz"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.fade_s = 12.0; }), "excitation_fade",
       "Fade: 12 s at each end is more than half the 20 s sweep"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.sweep_s = 0.5; }), "excitation_sweep",
       "Sweep: must last 1 to 3600 s"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.offset_deg = 30.0; }), "excitation_amplitude",
       "Amplitude: offset 30 +- 15 deg spans 15 to 45 deg, beyond the ankle's limits -40 to 35 deg"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.offset_deg = -50.0; }), "excitation_offset",
       "Offset: -50 deg is outside the ankle's limits, -40 to 35 deg"},
      {ProfilePanel::BuiltIn::ExcitationChirp, with([](auto& s) { s.high_hz = 20.0; }), "excitation_amplitude",
       "Amplitude: 15 deg up to 20 Hz needs a peak velocity of"},
      {ProfilePanel::BuiltIn::ExcitationMultisine, with([](auto& s) { s.period_s = 600.0; }), "excitation_period",
       "Period: 0.2 to 3 Hz over 600 s is 1681 harmonics, more than 400"},
      {ProfilePanel::BuiltIn::ExcitationMultisine, with([](auto& s) { s.high_hz = 0.25; }), "excitation_high",
       "Band: 0.2 to 0.25 Hz holds 1 harmonic(s) of 1/10 s, a multisine needs at least 2"},
  };
  for (const Case& c : cases) {
    panel.setExcitationSettings(c.s);
    EXPECT_FALSE(panel.selectBuiltIn(c.which)) << c.text;
    const BuiltExcitation& e = panel.excitationEditor()->current();
    EXPECT_EQ(e.problem_field, QString::fromLatin1(c.field)) << c.text << " / " << e.problem.toStdString();
    EXPECT_TRUE(e.problem.startsWith(QString::fromUtf8(c.text))) << e.problem.toStdString();
    EXPECT_TRUE(panel.excitationEditor()->messageLabel()->isVisibleTo(&panel));
    EXPECT_FALSE(panel.useButton()->isEnabled());
    EXPECT_FALSE(panel.useSelected());
  }
  panel.setExcitationSettings(ExcitationSettings{});
  EXPECT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationMultisine)) << panel.lastError().toStdString();
  EXPECT_TRUE(panel.useButton()->isEnabled());
}

TEST_F(ProfilePanelExcitation, SwitchingTheJointExcitesTheMtpAndHoldsTheAnkle) {
  ProfilePanel panel(*engine_, kResources);
  ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationChirp));
  ExcitationEditor* ed = panel.excitationEditor();
  ed->jointBox()->setCurrentIndex(ed->jointBox()->findData(static_cast<int>(Joint::Mtp)));
  // 20 +- 25 deg: inside the MTP's -20 to 50 deg, not the ankle's -40 to 35 deg.
  typeInto(ed->offsetBox(), QStringLiteral("20"));
  typeInto(ed->amplitudeBox(), QStringLiteral("25"));
  ASSERT_TRUE(panel.excitationProblem().isEmpty()) << panel.excitationProblem().toStdString();
  expectSameReference(*panel.selectedReference(Joint::Mtp),
                      ChirpReference(ChirpParams{degToRad(25.0), 0.2, 3.0, 20.0, degToRad(20.0), 0.5}), 40.0);
  expectHeldStill(*panel.selectedReference(Joint::Ankle));
  EXPECT_NE(panel.selectedDescription().indexOf(QStringLiteral("(MTP; ankle held at 0 deg")), -1)
      << panel.selectedDescription().toStdString();
  EXPECT_NE(panel.sourceBox()->currentText().indexOf(QStringLiteral("(MTP)")), -1);
  ASSERT_TRUE(panel.useSelected()) << panel.lastError().toStdString();
  EXPECT_EQ(engine_->acceptedConfig().axes[jointIndex(Joint::Mtp)].reference, panel.selectedReference(Joint::Mtp));
  EXPECT_EQ(engine_->acceptedConfig().axes[jointIndex(Joint::Ankle)].reference, panel.selectedReference(Joint::Ankle));
  const std::string mtp_hash = panel.inUseHash();

  // Back on the ankle the same set is beyond its limits, and says so with the ankle's.
  ed->jointBox()->setCurrentIndex(ed->jointBox()->findData(static_cast<int>(Joint::Ankle)));
  EXPECT_EQ(
      panel.excitationProblem(),
      QStringLiteral("Amplitude: offset 20 +- 25 deg spans -5 to 45 deg, beyond the ankle's limits -40 to 35 deg"));
  EXPECT_FALSE(panel.useSelected());
  typeInto(ed->offsetBox(), QStringLiteral("0"));
  ASSERT_TRUE(panel.useSelected()) << panel.lastError().toStdString();
  expectHeldStill(*panel.selectedReference(Joint::Mtp));
  EXPECT_NE(panel.inUseHash(), mtp_hash);
}

TEST_F(ProfilePanelExcitation, TheFieldsPersistAndAWrongSetIsNotKept) {
  const ExcitationSettings chosen{Joint::Mtp, 0.5, 4.0, 12.0, 5.0, 30.0, 1.0, 8.0};
  {
    ProfilePanel panel(*engine_, kResources);
    panel.setExcitationSettings(chosen);
    ASSERT_TRUE(panel.excitationProblem().isEmpty()) << panel.excitationProblem().toStdString();
  }
  {
    ProfilePanel panel(*engine_, kResources);
    EXPECT_EQ(panel.excitationSettings(), chosen);
    EXPECT_GE(panel.sourceBox()->findText(QStringLiteral("Excitation: chirp 0.5-4 Hz, 12 deg, sweep 30 s (MTP)")), 0);
    ASSERT_TRUE(panel.selectBuiltIn(ProfilePanel::BuiltIn::ExcitationMultisine)) << panel.lastError().toStdString();
    expectSameReference(*panel.selectedReference(Joint::Mtp),
                        MultisineReference(MultisineParams{degToRad(12.0), 0.5, 4.0, 8.0, degToRad(5.0)}), 16.0);
    typeInto(panel.excitationEditor()->amplitudeBox(), QStringLiteral("80"));  // beyond the MTP's limits
    ASSERT_FALSE(panel.excitationProblem().isEmpty());
  }
  ProfilePanel panel(*engine_, kResources);
  EXPECT_EQ(panel.excitationSettings(), chosen);
  // Settings that are not numbers keep the defaults.
  QSettings().setValue(ProfilePanel::excitationSettingsGroup() + QStringLiteral("/amplitude_deg"), QStringLiteral("x"));
  ProfilePanel other(*engine_, kResources);
  EXPECT_EQ(other.excitationSettings().amplitude_deg, ExcitationSettings{}.amplitude_deg);
  EXPECT_EQ(other.excitationSettings().period_s, chosen.period_s);
}

TEST_F(ProfilePanelExcitation, TheFieldsFitA360PxDock) {
  QScrollArea area;
  auto* panel = new ProfilePanel(*engine_, kResources);
  area.setWidgetResizable(true);
  area.setFrameShape(QFrame::NoFrame);
  area.setWidget(panel);
  area.resize(360, 560);
  area.show();
  ASSERT_TRUE(panel->selectBuiltIn(ProfilePanel::BuiltIn::ExcitationMultisine));
  panel->setExcitationSettings([] {
    ExcitationSettings s;
    s.period_s = 600.0;  // a long message
    return s;
  }());
  for (int i = 0; i < 3; ++i) QApplication::processEvents();
  EXPECT_EQ(area.horizontalScrollBar()->maximum(), 0)
      << "the panel needs " << panel->minimumSizeHint().width() << " px";
  ExcitationEditor* ed = panel->excitationEditor();
  const QRect box(ed->mapTo(panel, QPoint(0, 0)), ed->size());
  EXPECT_TRUE(panel->rect().contains(box));
  for (QWidget* w : ed->findChildren<QWidget*>()) {
    if (!w->isVisibleTo(panel)) continue;
    const QRect r(w->mapTo(ed, QPoint(0, 0)), w->size());
    EXPECT_TRUE(ed->rect().contains(r)) << w->objectName().toStdString();
    if (auto* l = qobject_cast<QLabel*>(w); l != nullptr && l->wordWrap() && !l->text().isEmpty()) {
      EXPECT_GE(l->height(), l->heightForWidth(l->width())) << "cut: " << l->text().toStdString();
    }
    if (auto* b = qobject_cast<QDoubleSpinBox*>(w)) {
      EXPECT_GE(b->width(), b->minimumSizeHint().width()) << w->objectName().toStdString();
    }
  }
}

}  // namespace
}  // namespace rrf::gui
