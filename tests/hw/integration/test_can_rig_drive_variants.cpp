// The master against drives that behave like other vendors' drives rather than like our own cooperative
// simulation (SimDriveQuirks): slow SDO answers with jitter, every factory PDO enabled, profile torque
// only, no boot-up message at power-on, a first NMT reset missed, a fixed PDO mapping. Each either
// brings up and runs a closed-loop trial that tracks like the default drive, or is refused with a
// reason that names the drive, the object and the cause.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "../canopen/canopen_test_util.hpp"
#include "canopen/bring_up_log.hpp"
#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {

EngineConfig bothAxes() {
  EngineConfig c = rrf::test::sineAnkleConfig(PositionLaw::Pid);
  c.axes[1].enabled = true;
  c.axes[1].reference = std::make_shared<SineReference>(paperSine());
  return c;
}

// Idles until the rig is ready or gives up (max_s of simulated time); returns the cycles it took.
// The rig's configure (Engine::bringUpRig), which may fail (the callers look at the drives); the cycles
// it took, in the master's clock (1 kHz).
std::uint64_t bringUp(CanEngine& e, double max_s) {
  (void)e.engine->bringUpRig();
  const double took_s = e.rig.can_rig->bringUpS();
  EXPECT_LE(took_s, max_s);
  return static_cast<std::uint64_t>(std::llround(took_s * 1000.0));
}

struct TrialFigures {
  bool ran_to_the_end = false;
  double ankle_rmse_deg = 0.0;
};

// A 4 s PID trial of both joints on the paper's sine; RMSE of the ankle over the last 2 s.
TrialFigures closedLoopTrial(CanEngine& e) {
  rrf::test::armAndStart(*e.engine);
  double se = 0.0;
  std::uint64_t n = 0;
  for (int k = 0; k < 4; ++k) {
    e.engine->runCycles(1000);
    for (const EngineSample& s : rrf::test::drainSamples(*e.engine)) {
      if (s.state != EngineState::Running || s.t_s < 2.0) continue;
      se += s.axes[0].error_rad * s.axes[0].error_rad;
      ++n;
    }
  }
  TrialFigures f;
  f.ran_to_the_end = e.engine->status().state == EngineState::Running;
  f.ankle_rmse_deg = n ? std::sqrt(se / static_cast<double>(n)) * 180.0 / M_PI : std::nan("");
  if (!f.ran_to_the_end && e.engine->status().last_trip)
    ADD_FAILURE() << "tripped: " << tripName(e.engine->status().last_trip->cause)
                  << " at t = " << e.engine->status().last_trip->t_s;
  return f;
}

double defaultDriveRmseDeg() {
  CanEngine e = makeCanEngine(bothAxes());
  return closedLoopTrial(e).ankle_rmse_deg;
}

TEST(CanRigDriveVariants, SlowSdoAnswersWithJitterBringUpAndRun) {
  VirtualRigOptions o;
  o.quirks.sdo_delay_min_ms = 20;
  o.quirks.sdo_delay_max_ms = 200;
  o.quirks.jitter_seed = 11;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o, false);
  const std::uint64_t cycles = bringUp(e, 30.0);
  ASSERT_TRUE(e.rig.rig->ready()) << e.rig.rig->status().drives[0].reason.data() << " / "
                                  << e.rig.rig->status().drives[1].reason.data();
  std::printf("slow SDO drive: bring-up took %.2f s\n", static_cast<double>(cycles) * 1e-3);
  // Answers of up to 200 ms against a 300 ms timeout: every transfer done in one try.
  const std::string log = canopen::formatBringUpLog(e.rig.rig->master().node(0));
  EXPECT_EQ(log.find("timeout"), std::string::npos) << log;
  const TrialFigures f = closedLoopTrial(e);
  EXPECT_TRUE(f.ran_to_the_end);
  EXPECT_NEAR(f.ankle_rmse_deg, defaultDriveRmseDeg(), 0.05);
}

// With a timeout shorter than the drive's answers, the retries provoke duplicate answers: they are
// dropped, and the bring-up still succeeds (it failed with "answer not understood" before).
TEST(CanRigDriveVariants, LateDuplicatesOfRetriedSdoRequestsDoNotBreakTheBringUp) {
  VirtualRigOptions o;
  o.quirks.sdo_delay_min_ms = 25;
  o.quirks.sdo_delay_max_ms = 35;
  // A master whose SDO timeout (20 ms) is shorter than the drive's answers (25-35 ms).
  MasterTimeouts t;
  t.sdo_timeout_ms = 20;
  t.sdo_retries = 3;
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0, o, t);
  cia402::CanRigIo& rig = *v.rig;
  RigReading r;
  RigCommand c;
  for (int k = 0; k < 20000 && !rig.ready(); ++k) {
    v.owned->read(r);
    v.owned->write(c);
    if (rig.status().drives[0].phase == canopen::BringUpPhase::Failed) break;
  }
  EXPECT_TRUE(rig.ready()) << rig.status().drives[0].reason.data();
  EXPECT_GT(rig.master().node(0).sdo.staleAnswers(), 0u) << "the test must provoke late duplicates";
  EXPECT_EQ(rig.status().master.unexpected_sdo, 0u);
}

TEST(CanRigDriveVariants, FactoryPdosAreDisabledAtBringUp) {
  VirtualRigOptions o;
  o.factory_pdos_enabled = true;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o);
  ASSERT_TRUE(e.rig.rig->ready());
  sniff(*e.rig.hub);
  e.engine->runCycles(100);
  int extra = 0;
  for (const CanFrame& f : sniff(*e.rig.hub))
    if ((f.id & 0x780u) == 0x380u || (f.id & 0x780u) == 0x480u) ++extra;  // TPDO3 / TPDO4 of any node
  EXPECT_EQ(extra, 0) << "a factory TPDO the rig does not use still answers SYNC";
  for (auto* d : e.rig.drives)
    for (std::uint16_t k = 0; k < 4; ++k) {
      const bool used_t = k < 2, used_r = k == 0;
      EXPECT_EQ((d->objects().raw({static_cast<std::uint16_t>(0x1800 + k), 1}) & 0x80000000u) == 0, used_t) << k;
      EXPECT_EQ((d->objects().raw({static_cast<std::uint16_t>(0x1400 + k), 1}) & 0x80000000u) == 0, used_r) << k;
    }
  const auto s = e.rig.rig->status();
  EXPECT_EQ(s.undisabled_pdos, 0u);
  EXPECT_EQ(s.layout_load.nominal_bits, 649u) << "the load is the layout's alone";
  const TrialFigures f = closedLoopTrial(e);
  EXPECT_TRUE(f.ran_to_the_end);
}

// A drive that refuses to switch its factory TPDO3/4 off (abort 0x08000020) is still brought up, and
// the bus load counts what it goes on sending.
TEST(CanRigDriveVariants, PdosThatCannotBeDisabledCountInTheBusLoad) {
  VirtualRigOptions o;
  o.factory_pdos_enabled = true;
  o.quirks.refuse_tpdo34_disable = true;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o, false);
  bringUp(e, 5.0);
  ASSERT_TRUE(e.rig.rig->ready()) << e.rig.rig->status().drives[0].reason.data();
  const auto s = e.rig.rig->status();
  EXPECT_EQ(s.undisabled_pdos, 4u);
  EXPECT_GT(s.layout_load.nominal_bits, 649u + 4u * 100u);
}

TEST(CanRigDriveVariants, ProfileTorqueOnlyDrivesRunInPt) {
  VirtualRigOptions o;
  o.supported_modes = canopen::kSupportsProfileTorque;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o);
  ASSERT_TRUE(e.rig.rig->ready());
  EXPECT_EQ(e.rig.rig->drive(Joint::Ankle).mode(), canopen::OperationMode::ProfileTorque);
  const TrialFigures f = closedLoopTrial(e);
  EXPECT_TRUE(f.ran_to_the_end);
  EXPECT_LT(f.ankle_rmse_deg, 2.0);
}

TEST(CanRigDriveVariants, ADriveSilentAtPowerOnIsFoundByTheReset) {
  VirtualRigOptions o;
  o.quirks.silent_power_on = true;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o);
  ASSERT_TRUE(e.rig.rig->ready());
  EXPECT_TRUE(closedLoopTrial(e).ran_to_the_end);
}

TEST(CanRigDriveVariants, AMissedNmtResetIsSentAgain) {
  VirtualRigOptions o;
  o.quirks.silent_power_on = true;  // else its power-on boot-up message is answer enough
  o.quirks.missed_nmt_resets = 1;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o, false);
  const std::uint64_t cycles = bringUp(e, 5.0);
  ASSERT_TRUE(e.rig.rig->ready()) << e.rig.rig->status().drives[0].reason.data();
  EXPECT_GT(cycles, e.rig.rig->config().master.boot_timeout_ms) << "came up only after the retry";
  const std::string log = canopen::formatBringUpLog(e.rig.rig->master().node(0));
  EXPECT_NE(log.find("NMT reset communication"), std::string::npos) << log;
  EXPECT_NE(log.find("(2 tries)"), std::string::npos) << log;
  EXPECT_TRUE(closedLoopTrial(e).ran_to_the_end);
}

TEST(CanRigDriveVariants, AFixedPdoMappingIsRefusedNamingTheObject) {
  VirtualRigOptions o;
  o.quirks.refuse_pdo_remap = true;
  CanEngine e = makeCanEngine(bothAxes(), 1, RigTwinParams{}, o, false);
  bringUp(e, 5.0);
  const auto s = e.rig.rig->status();
  EXPECT_FALSE(e.rig.rig->ready());
  EXPECT_EQ(s.drives[0].phase, canopen::BringUpPhase::Failed);
  EXPECT_STREQ(s.drives[0].reason.data(),
               "drive node 2 refused the SDO write of 0x1600:00: attempt to write a read-only object");
}

}  // namespace
}  // namespace rrf::hw::test
