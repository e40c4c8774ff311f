// The rig's lifecycle as the engine uses it: a rig is built unconfigured, only an active rig can be
// armed, a failed bring-up says why and leaves the rig where it was, and a rig can be replaced while
// the engine idles but not during a trial.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "engine/engine.hpp"
#include "engine/twin_rig_io.hpp"
#include "support/engine_fixture.hpp"

namespace rrf {
namespace {

using test::sineAnkleConfig;

// The twin behind a lifecycle that can be told to fail, and that counts its transitions.
class ScriptedRig final : public RigIo {
 public:
  explicit ScriptedRig(double period_s, double ratio_scale = 1.0)
      : twin_(RigTwinParams{}, 1, period_s), ratio_scale_(ratio_scale) {}
  void read(RigReading& out) noexcept override { twin_.read(out); }
  void write(const RigCommand& cmd) noexcept override {
    ++writes;
    twin_.write(cmd);
  }
  double transmissionRatio(Joint j) const noexcept override { return ratio_scale_ * twin_.transmissionRatio(j); }
  double motorTurnsPerJointTurn(Joint j) const noexcept override { return twin_.motorTurnsPerJointTurn(j); }
  const char* describe() const noexcept override { return "scripted rig"; }
  std::string notReadyReason() const override { return refuse_configure ? "node 2: no boot-up" : ""; }

  std::optional<std::string> refuse_configure;
  std::optional<std::string> refuse_deactivate;
  int configures = 0, activates = 0, deactivates = 0;
  std::atomic<int> writes{0};  // read by the test while a loop thread writes

 protected:
  std::optional<std::string> onConfigure() override {
    ++configures;
    return refuse_configure;
  }
  std::optional<std::string> onActivate() override {
    ++activates;
    return std::nullopt;
  }
  std::optional<std::string> onDeactivate() override {
    ++deactivates;
    return refuse_deactivate;
  }

 private:
  TwinRigIo twin_;
  double ratio_scale_;
};

TEST(RigLifecycle, TransitionsFollowTheStatesAndRefuseOutOfOrder) {
  ScriptedRig rig(1e-3);
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Unconfigured);
  const auto early = rig.activate();
  ASSERT_TRUE(early.has_value());
  EXPECT_NE(early->find("unconfigured"), std::string::npos) << *early;
  EXPECT_FALSE(rig.configure());
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Inactive);
  EXPECT_FALSE(rig.activate());
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Active);
  const auto busy = rig.configure();
  ASSERT_TRUE(busy.has_value());
  EXPECT_NE(busy->find("deactivate it first"), std::string::npos) << *busy;
  EXPECT_FALSE(rig.deactivate());
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Inactive);
  EXPECT_FALSE(rig.configure());  // configuring again: a fresh bring-up
  EXPECT_EQ(rig.configures, 2);
  EXPECT_EQ(rig.activates, 1);
  EXPECT_EQ(rig.deactivates, 1);
}

TEST(RigLifecycle, TheEngineRefusesToArmARigThatIsNotActiveAndSaysWhy) {
  EngineConfig c = sineAnkleConfig();
  auto owned = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* rig = owned.get();
  rig->refuse_configure = "node 2: no boot-up within 500 ms";
  Engine e(c, std::move(owned), std::make_unique<SimulatedClock>());
  const auto never = e.arm();
  ASSERT_TRUE(never.has_value());
  EXPECT_NE(never->find("unconfigured, not active"), std::string::npos) << *never;

  const auto failed = e.bringUpRig();
  ASSERT_TRUE(failed.has_value());
  EXPECT_NE(failed->find("no boot-up within 500 ms"), std::string::npos) << *failed;
  EXPECT_EQ(rig->lifecycleState(), RigLifecycle::Unconfigured);
  const auto refused = e.arm();
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("node 2: no boot-up"), std::string::npos) << *refused;  // the rig's own reason

  rig->refuse_configure.reset();
  EXPECT_FALSE(e.bringUpRig());
  EXPECT_EQ(rig->lifecycleState(), RigLifecycle::Active);
  EXPECT_FALSE(e.arm());
}

TEST(RigLifecycle, BringUpIsRefusedDuringATrialAndTheRigIsReplacedOnlyWhileIdle) {
  EngineConfig c = sineAnkleConfig();
  auto first = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* old_rig = first.get();
  Engine e(c, std::move(first), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.bringUpRig());
  test::armAndStart(e);
  e.runCycles(100);
  ASSERT_EQ(e.status().state, EngineState::Running);
  const auto busy = e.bringUpRig();
  ASSERT_TRUE(busy.has_value());
  EXPECT_NE(busy->find("stop the trial first"), std::string::npos) << *busy;
  const auto busy_replace = e.replaceRig(std::make_unique<ScriptedRig>(1.0 / c.rate_hz), 0.0);
  ASSERT_TRUE(busy_replace.has_value());
  EXPECT_EQ(&e.io(), old_rig);  // the running trial keeps its rig

  ASSERT_FALSE(e.stop());
  for (int k = 0; k < 5000 && e.status().state != EngineState::Idle; ++k) e.runCycles(1);
  ASSERT_EQ(e.status().state, EngineState::Idle);
  auto second = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* new_rig = second.get();
  ASSERT_FALSE(e.replaceRig(std::move(second), 0.0));
  ASSERT_EQ(&e.io(), new_rig);
  EXPECT_EQ(new_rig->lifecycleState(), RigLifecycle::Active);
  // The new rig runs the next trial.
  const int writes_before = new_rig->writes;
  test::armAndStart(e);
  e.runCycles(100);
  EXPECT_EQ(e.status().state, EngineState::Running);
  EXPECT_GT(new_rig->writes, writes_before + 90);
}

TEST(RigLifecycle, ARigWithAnotherTransmissionIsRefusedAndTheOldOneStays) {
  EngineConfig c = sineAnkleConfig();
  auto first = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* old_rig = first.get();
  Engine e(c, std::move(first), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.bringUpRig());
  const auto refused = e.replaceRig(std::make_unique<ScriptedRig>(1.0 / c.rate_hz, 2.0), 0.0);
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("transmission differs"), std::string::npos) << *refused;
  EXPECT_EQ(&e.io(), old_rig);
  EXPECT_EQ(old_rig->lifecycleState(), RigLifecycle::Active);
  EXPECT_FALSE(e.arm());
}

TEST(RigLifecycle, BringingAnActiveRigUpAgainDeactivatesItFirst) {
  EngineConfig c = sineAnkleConfig();
  auto owned = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* rig = owned.get();
  Engine e(c, std::move(owned), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.bringUpRig());
  EXPECT_EQ(rig->deactivates, 0);
  ASSERT_FALSE(e.bringUpRig());
  EXPECT_EQ(rig->deactivates, 1);
  EXPECT_EQ(rig->configures, 2);
  EXPECT_EQ(rig->activates, 2);
  EXPECT_EQ(rig->lifecycleState(), RigLifecycle::Active);
}

TEST(RigLifecycle, ARigThatWouldNotPowerDownIsBroughtUpAgainAllTheSame) {
  EngineConfig c = sineAnkleConfig();
  auto owned = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* rig = owned.get();
  Engine e(c, std::move(owned), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.bringUpRig());
  rig->refuse_deactivate = "a drive stayed in operation enabled";
  // The bring-up that follows resets the drives: one press of Reconnect is enough.
  EXPECT_FALSE(e.bringUpRig());
  EXPECT_EQ(rig->configures, 2);
  EXPECT_EQ(rig->lifecycleState(), RigLifecycle::Active);
}

TEST(RigLifecycle, AFailedBringUpLeavesNothingConfiguredAndDropsAnArmAcceptedBefore) {
  EngineConfig c = sineAnkleConfig();
  auto owned = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
  ScriptedRig* rig = owned.get();
  Engine e(c, std::move(owned), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.bringUpRig());
  // Arm is accepted while the rig is up; before the loop applies it, a bring-up fails.
  ASSERT_FALSE(e.arm());
  rig->refuse_configure = "node 3: no boot-up";
  ASSERT_TRUE(e.bringUpRig().has_value());
  EXPECT_EQ(rig->lifecycleState(), RigLifecycle::Unconfigured);  // not "inactive": nothing is configured
  e.runCycles(10);
  EXPECT_EQ(e.status().state, EngineState::Idle);  // the pending arm did not power a rig that is down
}

TEST(RigLifecycle, BringUpAndReplaceStopAndRestartARunningLoopThread) {
  EngineConfig c = sineAnkleConfig();
  c.lock_memory = false;
  Engine e(c, std::make_unique<ScriptedRig>(1.0 / c.rate_hz), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.bringUpRig());
  e.startThread();
  ASSERT_TRUE(e.threadRunning());
  for (int k = 0; k < 3; ++k) {
    ASSERT_FALSE(e.bringUpRig());
    EXPECT_TRUE(e.threadRunning());
    auto next = std::make_unique<ScriptedRig>(1.0 / c.rate_hz);
    ScriptedRig* raw = next.get();
    ASSERT_FALSE(e.replaceRig(std::move(next), 0.0));
    EXPECT_TRUE(e.threadRunning());
    EXPECT_EQ(&e.io(), raw);
    // The restarted loop cycles the new rig.
    for (int wait = 0; wait < 1000 && raw->writes.load() == 0; ++wait)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    EXPECT_GT(raw->writes.load(), 0);
  }
  e.stopThread();
  EXPECT_EQ(e.io().lifecycleState(), RigLifecycle::Active);
}

}  // namespace
}  // namespace rrf
