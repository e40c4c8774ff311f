// The Operate panel's friction compensation: the check box and the gain reach both joints through the
// engine's validated call (the parameter mailbox), during a trial too, and a refusal puts the controls
// back to what the engine has.
#include <gtest/gtest.h>

#include <QCheckBox>
#include <QDoubleSpinBox>

#include "panel_test_support.hpp"
#include "panels/control_panel.hpp"
#include "trial/sim_trial.hpp"

namespace rrf::gui {
namespace {

EngineConfig configWithModel() {
  EngineConfig c = test::sineAnkleConfig();
  for (Joint j : kAllJoints) c.axes[jointIndex(j)].friction.model = frictionModelFromTwin(RigTwinParams{}.axis(j));
  return c;
}

TEST(ControlPanelFriction, TheCheckBoxAndTheGainReachBothJointsDuringATrial) {
  auto engine = test::makeTwinEngine(configWithModel());
  ControlPanel panel(*engine);
  EXPECT_FALSE(panel.frictionBox()->isChecked());
  EXPECT_EQ(panel.frictionGainBox()->value(), 1.0);
  test::startTrial(*engine);
  engine->runCycles(500);
  test::drainEvents(*engine);
  panel.frictionBox()->setChecked(true);
  panel.frictionGainBox()->setValue(0.6);
  EXPECT_TRUE(panel.lastError().isEmpty()) << panel.lastError().toStdString();
  for (Joint j : kAllJoints) {
    EXPECT_TRUE(engine->acceptedConfig().axes[jointIndex(j)].friction.enabled);
    EXPECT_EQ(engine->acceptedConfig().axes[jointIndex(j)].friction.gain, 0.6);
    // the model stays the engine's
    EXPECT_EQ(engine->acceptedConfig().axes[jointIndex(j)].friction.model.kappa_eta_Nm,
              frictionModelFromTwin(RigTwinParams{}.axis(j)).kappa_eta_Nm);
  }
  engine->runCycles(400);
  const auto events = test::drainEvents(*engine);
  EXPECT_TRUE(test::hasParamsApplied(events, ParamKind::FrictionCompensation, Joint::Ankle));
  EXPECT_TRUE(test::hasParamsApplied(events, ParamKind::FrictionCompensation, Joint::Mtp));
  EXPECT_EQ(engine->status().state, EngineState::Running);
}

TEST(ControlPanelFriction, ARefusalPutsTheControlsBackToWhatTheEngineHas) {
  auto engine = test::makeTwinEngine(configWithModel());
  ControlPanel panel(*engine);
  // Nothing drains the mailbox (no cycle runs): after enough changes the engine refuses one.
  for (int k = 0; k < 200 && panel.lastError().isEmpty(); ++k) panel.frictionBox()->setChecked(k % 2 == 0);
  ASSERT_FALSE(panel.lastError().isEmpty());
  EXPECT_NE(panel.lastError().indexOf(QStringLiteral("mailbox full")), -1) << panel.lastError().toStdString();
  EXPECT_EQ(panel.frictionBox()->isChecked(), engine->acceptedConfig().axes[0].friction.enabled);
}

}  // namespace
}  // namespace rrf::gui
