// The rig's PDO layout B: mapping entries, frame bytes, length checks, and its bus load.
#include <gtest/gtest.h>

#include <array>

#include "can/bus_timing.hpp"
#include "canopen/rig_pdo_layout.hpp"
#include "canopen_test_util.hpp"

namespace rrf::hw::canopen {
namespace {
using test::cf;
using test::str;

TEST(RigPdoLayout, MappingEntriesOfTheNotes) {
  EXPECT_EQ(mappingEntry(od::kControlword, 16), 0x60400010u);
  EXPECT_EQ(mappingEntry(od::kTargetTorque, 16), 0x60710010u);
  EXPECT_EQ(mappingEntry(od::kMaxMotorSpeed, 32), 0x60800020u);
  EXPECT_EQ(mappingEntry(od::kStatusword, 16), 0x60410010u);
  EXPECT_EQ(mappingEntry(od::kPositionActual, 32), 0x60640020u);
  EXPECT_EQ(mappingEntry(od::kTorqueActual, 16), 0x60770010u);
  EXPECT_EQ(mappingEntry(od::kJointPositionActual, 32), 0x60E40120u);
  EXPECT_EQ(kRpdo1.bytes(), 8);
  EXPECT_EQ(kTpdo1.bytes(), 8);
  EXPECT_EQ(kTpdo2.bytes(), 4);
}

TEST(RigPdoLayout, Rpdo1Bytes) {
  const CanFrame f = encodeRpdo1(2, DriveCommandPdo{0x000F, -250, 3000});
  EXPECT_EQ(str(f), "202#0F0006FFB80B0000");
  const auto d = decodeRpdo1(f, 2);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->controlword, 0x000F);
  EXPECT_EQ(d->target_torque_permille, -250);
  EXPECT_EQ(d->max_motor_speed_rpm, 3000u);
}

TEST(RigPdoLayout, Tpdo1AndTpdo2Bytes) {
  EXPECT_EQ(str(encodeTpdo1(3, DriveFeedbackPdo1{0x0237, -2, 12})), "183#3702FEFFFFFF0C00");
  const auto t1 = decodeTpdo1(cf("183#3702FEFFFFFF0C00"), 3);
  ASSERT_TRUE(t1);
  EXPECT_EQ(t1->statusword, 0x0237);
  EXPECT_EQ(t1->position_counts, -2);
  EXPECT_EQ(t1->torque_actual_permille, 12);
  EXPECT_EQ(str(encodeTpdo2(3, DriveFeedbackPdo2{100000})), "283#A0860100");
  const auto t2 = decodeTpdo2(cf("283#A0860100"), 3);
  ASSERT_TRUE(t2);
  EXPECT_EQ(t2->joint_position_counts, 100000);
}

TEST(RigPdoLayout, WrongLengthOrIdIsRejected) {
  EXPECT_FALSE(decodeTpdo1(cf("183#3702FEFFFFFF0C"), 3));  // 7 bytes
  EXPECT_FALSE(decodeTpdo1(cf("183#3702FEFFFFFF0C00"), 2));
  EXPECT_FALSE(decodeTpdo2(cf("283#A08601"), 3));
  EXPECT_FALSE(decodeTpdo2(cf("283#A086010000"), 3));
  EXPECT_FALSE(decodeRpdo1(cf("202#0F00"), 2));
}

TEST(RigPdoLayout, BusLoadOfTwoDrivesAtOneKilohertz) {
  std::array<std::uint8_t, 7> lengths{};
  std::size_t n = 0;
  for (int drive = 0; drive < 2; ++drive)
    for (const PdoMapping& m : kRigPdos) lengths[n++] = m.bytes();
  lengths[n++] = 0;  // SYNC
  const BusLoad load = busLoad(lengths, 1e6, 1000.0);
  EXPECT_EQ(load.nominal_bits, 649u);
  EXPECT_EQ(load.worst_bits, 785u);
  EXPECT_LT(load.worst_fraction, 0.8);
}

}  // namespace
}  // namespace rrf::hw::canopen
