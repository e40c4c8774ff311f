// The simulated drive's generic PDO engine: synchronous RPDOs latched until SYNC, TPDOs after SYNC
// carrying the twin's sensors in counts, other transmission types, a remapped layout, length errors.
#include <gtest/gtest.h>

#include <numbers>

#include "canopen/emcy.hpp"
#include "cia402/cia402_state.hpp"
#include "cia402/drive_scaling.hpp"
#include "sim_drive_fixture.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::DriveCommandPdo;
using test::bytes;
using test::rawFrame;
using test::SimDriveFixture;
constexpr NodeId kNode = SimDriveFixture::kNode;

class SimDrivePdo : public ::testing::Test {
 protected:
  void SetUp() override {
    f.boot();
    f.configureRigPdos();
    f.start();
  }
  SimDriveFixture f;
};

TEST_F(SimDrivePdo, SynchronousRpdoIsLatchedAndAppliedOnlyAtTheNextSync) {
  f.send(canopen::encodeRpdo1(kNode, DriveCommandPdo{0x0006, 123, 2000}));
  f.service();
  f.service();
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 0u);  // latched, not applied
  EXPECT_EQ(f.drive->objects().value(canopen::od::kTargetTorque), 0);
  EXPECT_EQ(f.drive->state(), DriveState::SwitchOnDisabled);
  // Two RPDOs before one SYNC: the last one wins.
  f.send(canopen::encodeRpdo1(kNode, DriveCommandPdo{0x0006, 321, 2500}));
  f.cycle(std::nullopt);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 6u);
  EXPECT_EQ(f.drive->objects().value(canopen::od::kTargetTorque), 321);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kMaxMotorSpeed), 2500u);
  EXPECT_EQ(f.drive->state(), DriveState::ReadyToSwitchOn);
  EXPECT_EQ(f.drive->counters().rpdos_applied, 1u);
}

TEST_F(SimDrivePdo, TpdosAfterSyncCarryTheTwinsSensorsInCounts) {
  f.enable();
  for (int i = 0; i < 150; ++i) f.cycle(DriveCommandPdo{0x000F, 300, 3000});  // the joint moves
  // The drive reads its twin once at SYNC; a copy of the twin predicts that reading exactly.
  AxisTwin predictor = *f.twin;
  const AxisMeasurement m = predictor.read();
  const auto out = f.cycle(DriveCommandPdo{0x000F, 300, 3000});
  const auto t1 = SimDriveFixture::withId(out, 0x180 + kNode);
  const auto t2 = SimDriveFixture::withId(out, 0x280 + kNode);
  ASSERT_EQ(t1.size(), 1u);
  ASSERT_EQ(t2.size(), 1u);
  const auto p1 = canopen::decodeTpdo1(t1[0], kNode);
  const auto p2 = canopen::decodeTpdo2(t2[0], kNode);
  ASSERT_TRUE(p1 && p2);
  const auto& s = f.drive->scaling();
  const auto counts = [](double rad, double cpr) {
    return static_cast<std::int32_t>(std::lround(rad * cpr / (2.0 * std::numbers::pi)));
  };
  EXPECT_EQ(p1->position_counts, counts(m.proximal_angle_rad, 10000.0));
  EXPECT_EQ(p2->joint_position_counts, counts(m.joint_angle_rad, 30000.0));
  EXPECT_EQ(p1->torque_actual_permille, s.permilleFromTorqueNm(m.actuator_torque_Nm));
  EXPECT_EQ(cia402::decodeState(p1->statusword), cia402::State::OperationEnabled);
  // The master's decoding (its own scaling, set up with the drive's parameters) gets the angles back
  // to within one count.
  cia402::DriveScaling master;
  master.rated_torque_mNm = s.rated_torque_mNm;
  master.gear_ratio = s.gear_ratio;
  master.position_counts_per_rev = s.position_counts_per_rev;
  master.joint_counts_per_rev = s.joint_counts_per_rev;
  EXPECT_NEAR(master.proximalAngleRad(p1->position_counts), m.proximal_angle_rad, 2 * std::numbers::pi / 10000.0);
  EXPECT_NEAR(master.jointAngleRad(p2->joint_position_counts), m.joint_angle_rad, 2 * std::numbers::pi / 30000.0);
  EXPECT_GT(p2->joint_position_counts, 100);  // positive torque, positive joint motion
  EXPECT_EQ(f.drive->objects().value(canopen::od::kVelocityActual),
            std::lround(cia402::DriveScaling::rpmFromRadS(m.motor_velocity_rad_s)));
}

TEST_F(SimDrivePdo, NoPdosBeforeNmtStartAndNoneAfterStop) {
  SimDriveFixture g;
  g.boot();
  g.configureRigPdos();
  auto out = g.cycle(DriveCommandPdo{0x0006, 0, 0});
  EXPECT_TRUE(SimDriveFixture::withId(out, 0x180 + kNode).empty());
  EXPECT_EQ(g.drive->objects().raw(canopen::od::kControlword), 0u);  // the RPDO was not taken
  g.start();
  out = g.cycle(std::nullopt);
  EXPECT_EQ(SimDriveFixture::withId(out, 0x180 + kNode).size(), 1u);
  g.exchange(canopen::encodeNmt(canopen::NmtCommand::EnterPreOperational, kNode));
  out = g.cycle(std::nullopt);
  EXPECT_TRUE(SimDriveFixture::withId(out, 0x180 + kNode).empty());
}

TEST_F(SimDrivePdo, TransmissionTypesEveryNthSyncAndEventDriven) {
  f.exchange(canopen::encodeNmt(canopen::NmtCommand::EnterPreOperational, kNode));
  // TPDO2 every 3rd SYNC; TPDO1 event-driven with a 5 ms event timer.
  ASSERT_EQ(f.write({0x1801, 2}, 3, 1), 0u);
  ASSERT_EQ(f.write({0x1800, 2}, 255, 1), 0u);
  ASSERT_EQ(f.write({0x1800, 5}, 5, 2), 0u);
  // The first event-driven TPDO leaves as soon as the node is operational.
  int t1 = static_cast<int>(
      SimDriveFixture::withId(f.exchange(canopen::encodeNmt(canopen::NmtCommand::Start, kNode)), 0x180 + kNode).size());
  int t2 = 0;
  for (int i = 0; i < 12; ++i) {
    const auto out = f.cycle(std::nullopt);
    t1 += static_cast<int>(SimDriveFixture::withId(out, 0x180 + kNode).size());
    t2 += static_cast<int>(SimDriveFixture::withId(out, 0x280 + kNode).size());
  }
  EXPECT_EQ(t2, 4);
  // Nothing changes (drive at rest, switch on disabled): the first send, then one per 5 ms (at 5 and 10 ms).
  EXPECT_EQ(t1, 3);
  // A change goes out at once.
  f.send(canopen::encodeRpdo1(kNode, DriveCommandPdo{0x0006, 0, 0}));
  const auto out = SimDriveFixture::withId(f.cycle(std::nullopt), 0x180 + kNode);  // 2 ms after the last send
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(cia402::decodeState(canopen::decodeTpdo1(out[0], kNode)->statusword), cia402::State::ReadyToSwitchOn);
}

TEST_F(SimDrivePdo, EventDrivenRpdoIsAppliedAtOnce) {
  f.exchange(canopen::encodeNmt(canopen::NmtCommand::EnterPreOperational, kNode));
  ASSERT_EQ(f.write({0x1400, 2}, 255, 1), 0u);
  f.start();
  f.send(canopen::encodeRpdo1(kNode, DriveCommandPdo{0x0006, 0, 0}));
  f.service();
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 6u);
  EXPECT_EQ(f.drive->state(), DriveState::ReadyToSwitchOn);  // no SYNC needed
}

TEST_F(SimDrivePdo, GenericEnginePacksWhatTheMasterMapped) {
  f.exchange(canopen::encodeNmt(canopen::NmtCommand::EnterPreOperational, kNode));
  // RPDO2: target torque then controlword (reversed order, 4 bytes). TPDO3: mode display, statusword,
  // max motor speed echo (7 bytes).
  ASSERT_EQ(f.write({0x1401, 1}, 0x80000305u, 4), 0u);
  ASSERT_EQ(f.write({0x1601, 0}, 0, 1), 0u);
  ASSERT_EQ(f.write({0x1601, 1}, 0x60710010u, 4), 0u);
  ASSERT_EQ(f.write({0x1601, 2}, 0x60400010u, 4), 0u);
  ASSERT_EQ(f.write({0x1601, 0}, 2, 1), 0u);
  ASSERT_EQ(f.write({0x1401, 2}, 1, 1), 0u);
  ASSERT_EQ(f.write({0x1401, 1}, 0x305u, 4), 0u);
  ASSERT_EQ(f.write({0x1802, 1}, 0x80000385u, 4), 0u);
  ASSERT_EQ(f.write({0x1A02, 0}, 0, 1), 0u);
  ASSERT_EQ(f.write({0x1A02, 1}, 0x60610008u, 4), 0u);
  ASSERT_EQ(f.write({0x1A02, 2}, 0x60410010u, 4), 0u);
  ASSERT_EQ(f.write({0x1A02, 3}, 0x60800020u, 4), 0u);
  ASSERT_EQ(f.write({0x1A02, 0}, 3, 1), 0u);
  ASSERT_EQ(f.write({0x1802, 2}, 1, 1), 0u);
  ASSERT_EQ(f.write({0x1802, 1}, 0x385u, 4), 0u);
  ASSERT_EQ(f.write(canopen::od::kMaxMotorSpeed, 0x01020304u, 4), 0u);
  f.start();
  f.send(rawFrame(0x305, {0xF4, 0x01, 0x06, 0x00}));  // torque 500, controlword 0x0006
  f.cycle(std::nullopt);
  EXPECT_EQ(f.drive->objects().value(canopen::od::kTargetTorque), 500);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 6u);
  const auto out = SimDriveFixture::withId(f.cycle(std::nullopt), 0x385);
  ASSERT_EQ(out.size(), 1u);
  // mode display 0 | statusword 0x0231 (ready to switch on, remote) | 0x01020304.
  EXPECT_EQ(bytes(out[0]), (std::vector<std::uint8_t>{0x00, 0x31, 0x02, 0x04, 0x03, 0x02, 0x01}));
  // Longer than the 4-byte mapping: refused with EMCY 0x8220.
  f.send(rawFrame(0x305, {0x00, 0x00, 0x07, 0x00, 0x00}));
  const auto emcy = SimDriveFixture::withId(f.cycle(std::nullopt), 0x80 + kNode);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(canopen::decodeEmergency(emcy[0])->code, 0x8220);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 6u);
}

TEST_F(SimDrivePdo, RpdoOfTheWrongLengthIsCountedRefusedAndReportedOnce) {
  const auto before = f.drive->counters().malformed;
  for (int i = 0; i < 3; ++i) {
    f.send(rawFrame(0x205, {0x06, 0x00, 0x00}));  // 3 bytes for an 8-byte mapping
    const auto out = f.cycle(std::nullopt);
    const auto emcy = SimDriveFixture::withId(out, 0x80 + kNode);
    if (i == 0) {
      ASSERT_EQ(emcy.size(), 1u);
      EXPECT_EQ(canopen::decodeEmergency(emcy[0])->code, 0x8210);
    } else {
      EXPECT_TRUE(emcy.empty());
    }
  }
  EXPECT_EQ(f.drive->counters().malformed, before + 3);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 0u);
  // A frame of the right length clears the episode and is applied.
  f.send(canopen::encodeRpdo1(kNode, DriveCommandPdo{0x0006, 0, 0}));
  f.cycle(std::nullopt);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kControlword), 6u);
}

}  // namespace
}  // namespace rrf::hw::simdrive
