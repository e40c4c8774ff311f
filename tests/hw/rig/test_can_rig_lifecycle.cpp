// The CAN rig's lifecycle on the virtual bus (hw::CanRig): built unconfigured, configure() is the
// bring-up (no cycle of the engine needed), deactivate() leaves the drives disabled, configure() again
// is a fresh bring-up; a rig with nobody on the bus fails configure() with each drive's reason and
// stays unconfigured. With a per-drive configuration file, each drive is checked against its EDS.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "engine/engine.hpp"
#include "rig/can_rig.hpp"
#include "rig/rig_factory.hpp"
#include "support/engine_fixture.hpp"

namespace rrf::hw {
namespace {

BuiltRig virtualRig(const VirtualRigOptions& o = {}, const std::string& drive_config = {}) {
  RigSpec spec;
  spec.kind = RigKind::VirtualCan;
  spec.virtual_rig = o;
  spec.drive_config_path = drive_config;
  spec.bring_up_timeout_s = 5.0;
  return makeRig(spec);
}

bool anyEnabled(const cia402::CanRigIo& io) {
  const cia402::RigStatus st = io.status();
  for (std::size_t i = 0; i < st.drive_count; ++i)
    if (st.drives[i].state == cia402::State::OperationEnabled) return true;
  return false;
}

TEST(CanRigLifecycle, ConfigureIsTheBringUpAndDeactivateLeavesTheDrivesDisabled) {
  BuiltRig b = virtualRig();
  ASSERT_NE(b.can_rig, nullptr);
  CanRig& rig = *b.can_rig;
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Unconfigured);
  EXPECT_FALSE(rig.ready());
  EXPECT_EQ(rig.canIo().cycle(), 0u);  // nothing has run yet: building the rig sends nothing

  ASSERT_FALSE(rig.configure());
  EXPECT_TRUE(rig.ready());
  EXPECT_GT(rig.bringUpS(), 0.0);
  EXPECT_LT(rig.bringUpS(), 5.0);
  EXPECT_NE(rig.bringUpLog().find("0x1018"), std::string::npos) << rig.bringUpLog();
  EXPECT_NE(rig.identityText().find("node 2: vendor"), std::string::npos) << rig.identityText();
  ASSERT_FALSE(rig.activate());
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Active);

  // An engine runs a trial on it; deactivating afterwards disables the drives.
  Engine e(rrf::test::sineAnkleConfig(), std::move(b.io), std::make_unique<SimulatedClock>());
  ASSERT_FALSE(e.arm());
  for (int k = 0; k < 500 && !rig.torqueApplied(); ++k) e.runCycles(1);
  ASSERT_TRUE(rig.torqueApplied());
  EXPECT_TRUE(anyEnabled(rig.canIo()));
  ASSERT_FALSE(e.stop());
  for (int k = 0; k < 2000 && e.status().state != EngineState::Idle; ++k) e.runCycles(1);
  ASSERT_EQ(e.status().state, EngineState::Idle);
  ASSERT_FALSE(rig.deactivate());
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Inactive);
  EXPECT_FALSE(anyEnabled(rig.canIo()));

  // Configuring again is a fresh bring-up (reset communication, reconfiguration).
  const std::uint64_t boot_ups = rig.canIo().status().master.boot_ups;
  ASSERT_FALSE(e.bringUpRig());
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Active);
  EXPECT_GT(rig.canIo().status().master.boot_ups, boot_ups);
  EXPECT_TRUE(rig.ready());
}

TEST(CanRigLifecycle, ABusWithNobodyOnItFailsConfigureWithEachDrivesReason) {
  VirtualRigOptions o;
  o.with_drives = false;
  BuiltRig b = virtualRig(o);
  CanRig& rig = *b.can_rig;
  const auto why = rig.configure();
  ASSERT_TRUE(why.has_value());
  EXPECT_NE(why->find("did not come up"), std::string::npos) << *why;
  EXPECT_NE(why->find("node 2"), std::string::npos) << *why;
  EXPECT_NE(why->find("node 3"), std::string::npos) << *why;
  EXPECT_NE(why->find("bring-up log"), std::string::npos) << *why;
  EXPECT_EQ(rig.lifecycleState(), RigLifecycle::Unconfigured);
  // The boot-up waits (3 tries of 500 ms) end it, well before the 5 s timeout.
  EXPECT_LT(rig.bringUpS(), 2.0);
  // The reason stays with the rig for whoever asks (the engine's arm refusal, the Rig dock).
  EXPECT_NE(rig.notReadyReason().find("did not come up"), std::string::npos) << rig.notReadyReason();
  Engine e(rrf::test::sineAnkleConfig(), std::move(b.io), std::make_unique<SimulatedClock>());
  const auto refused = e.arm();
  ASSERT_TRUE(refused.has_value());
  EXPECT_NE(refused->find("not active"), std::string::npos) << *refused;
  EXPECT_NE(refused->find("did not come up"), std::string::npos) << *refused;
}

std::filesystem::path writeConfig(const std::string& name, const std::string& json) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << json;
  return path;
}

TEST(CanRigLifecycle, TheShippedExampleConfigurationBringsUpAndBothDrivesMatchTheirEds) {
  BuiltRig b = virtualRig({}, std::string(RRF_RESOURCES_DIR) + "/rig/example-drive-config.json");
  CanRig& rig = *b.can_rig;
  ASSERT_FALSE(rig.configure()) << rig.bringUpLog();
  const auto& report = rig.edsReport();
  ASSERT_EQ(report.size(), 2u);
  EXPECT_NE(report[0].find("node 2 (ankle), EDS rrf-simdrive.eds: the drive matches its EDS"), std::string::npos)
      << report[0];
  EXPECT_NE(report[1].find("node 3 (mtp)"), std::string::npos) << report[1];
  EXPECT_NE(report[1].find("matches"), std::string::npos) << report[1];
  // The extra writes ran, logged like the rest of the configuration.
  EXPECT_NE(rig.bringUpLog().find("0x6087"), std::string::npos) << rig.bringUpLog();
}

TEST(CanRigLifecycle, AnEdsOfAnotherDriveIsSaidWithWhatDiffers) {
  const auto path = writeConfig("rrf-can-rig-other-eds.json", R"({
    "format": "rrf-drive-config", "version": 1,
    "drives": [ { "node": 2, "joint": "ankle", "eds": ")" + std::string(RRF_TEST_DATA_DIR) +
                                                                  R"(/eds/test-drive.eds" } ] })");
  BuiltRig b = virtualRig({}, path.string());
  CanRig& rig = *b.can_rig;
  ASSERT_FALSE(rig.configure());  // said, not refused
  const auto& report = rig.edsReport();
  ASSERT_FALSE(report.empty());
  bool names_identity = false;
  for (const std::string& line : report) {
    EXPECT_EQ(line.rfind("node 2 (ankle), EDS test-drive.eds: ", 0), 0u) << line;
    names_identity = names_identity || line.find("0x1018:0") != std::string::npos;
  }
  EXPECT_TRUE(names_identity) << report.front();
}

TEST(CanRigLifecycle, AMalformedDriveConfigurationIsARigSetupErrorNamingTheFile) {
  const auto path = writeConfig("rrf-can-rig-bad-config.json", R"({ "format": "rrf-drive-config", "version": 1,
    "drives": [ { "node": 200, "joint": "ankle" } ] })");
  try {
    (void)virtualRig({}, path.string());
    FAIL() << "a node id of 200 was accepted";
  } catch (const RigSetupError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("rrf-can-rig-bad-config.json"), std::string::npos) << what;
    EXPECT_NE(what.find("node"), std::string::npos) << what;
  }
  RigSpec twin;
  twin.drive_config_path = path.string();
  EXPECT_THROW((void)makeRig(twin), RigSetupError);  // the in-process twin has no drives to configure
}

}  // namespace
}  // namespace rrf::hw
