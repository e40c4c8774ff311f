// The simulated drive's SDO server and object dictionary against a scripted client: exact response
// bytes, every abort code, the PDO remap procedure.
#include <gtest/gtest.h>

#include "sim_drive_fixture.hpp"

namespace rrf::hw::simdrive {
namespace {

using test::bytes;
using test::rawFrame;
using test::SimDriveFixture;
using B = std::vector<std::uint8_t>;
constexpr std::uint32_t kReq = 0x605;
constexpr std::uint32_t kResp = 0x585;

class SdoServer : public ::testing::Test {
 protected:
  void SetUp() override { f.boot(); }
  SimDriveFixture f;
};

TEST_F(SdoServer, UploadsDeviceTypeIdentityAndTorqueObjectsWithExactBytes) {
  CanFrame r = f.sdo(rawFrame(kReq, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(r.id, kResp);
  EXPECT_EQ(bytes(r), (B{0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));  // 0x00020192: profile 402
  r = f.sdo(rawFrame(kReq, {0x40, 0x76, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bytes(r), (B{0x43, 0x76, 0x60, 0x00, 0xC4, 0x09, 0x00, 0x00}));  // 2500 mN m
  r = f.sdo(rawFrame(kReq, {0x40, 0x02, 0x65, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bytes(r), (B{0x43, 0x02, 0x65, 0x00, 0x08, 0x02, 0x00, 0x00}));  // CST | PT
  r = f.sdo(rawFrame(kReq, {0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}));           // U16: 0x4B
  EXPECT_EQ(r.data[0], 0x4B);
  r = f.sdo(rawFrame(kReq, {0x40, 0x18, 0x10, 0x00, 0, 0, 0, 0}));  // U8: 0x4F
  EXPECT_EQ(bytes(r), (B{0x4F, 0x18, 0x10, 0x00, 0x04, 0x00, 0x00, 0x00}));
  r = f.sdo(rawFrame(kReq, {0x40, 0xC2, 0x60, 0x02, 0, 0, 0, 0}));  // I8 exponent -3
  EXPECT_EQ(bytes(r), (B{0x4F, 0xC2, 0x60, 0x02, 0xFD, 0x00, 0x00, 0x00}));
}

TEST_F(SdoServer, DownloadsAnswerWithTheWorkedFramesOfTheNotes) {
  // Write 0x6060:00 = 10 (CST): 605#2F6060000A000000 -> 585#6060600000000000.
  CanFrame r = f.sdo(rawFrame(kReq, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_EQ(bytes(r), (B{0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(f.drive->objects().value(canopen::od::kModesOfOperation), 10);
  // Write 0x1017 = 4000 ms.
  r = f.sdo(rawFrame(kReq, {0x2B, 0x17, 0x10, 0x00, 0xA0, 0x0F, 0, 0}));
  EXPECT_EQ(bytes(r), (B{0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  // Consume node 1's heartbeat with a 250 ms timeout.
  r = f.sdo(rawFrame(kReq, {0x23, 0x16, 0x10, 0x01, 0xFA, 0x00, 0x01, 0x00}));
  EXPECT_EQ(bytes(r), (B{0x60, 0x16, 0x10, 0x01, 0, 0, 0, 0}));
  EXPECT_EQ(f.read({0x1016, 1}), 0x000100FAu);
  // Size not indicated (0x22): the object's own size is taken.
  r = f.sdo(rawFrame(kReq, {0x22, 0x72, 0x60, 0x00, 0xE8, 0x03, 0, 0}));
  EXPECT_EQ(r.data[0], 0x60);
  EXPECT_EQ(f.read(canopen::od::kMaxTorque), 1000u);
}

TEST_F(SdoServer, EveryAbortCodeWithExactBytes) {
  // Object does not exist.
  EXPECT_EQ(bytes(f.sdo(rawFrame(kReq, {0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0}))),
            (B{0x80, 0x00, 0x20, 0x00, 0x00, 0x00, 0x02, 0x06}));
  // Sub-index does not exist (the example frame of docs/canopen-cia402.md section 1.3).
  EXPECT_EQ(bytes(f.sdo(rawFrame(kReq, {0x40, 0x18, 0x10, 0x05, 0, 0, 0, 0}))),
            (B{0x80, 0x18, 0x10, 0x05, 0x11, 0x00, 0x09, 0x06}));
  // Length mismatch: 4 bytes into the U16 controlword.
  EXPECT_EQ(bytes(f.sdo(rawFrame(kReq, {0x23, 0x40, 0x60, 0x00, 0x06, 0, 0, 0}))),
            (B{0x80, 0x40, 0x60, 0x00, 0x10, 0x00, 0x07, 0x06}));
  // Read-only.
  EXPECT_EQ(bytes(f.sdo(rawFrame(kReq, {0x23, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}))),
            (B{0x80, 0x00, 0x10, 0x00, 0x02, 0x00, 0x01, 0x06}));
  // Value range: 0x1029:1 accepts 0..2.
  EXPECT_EQ(bytes(f.sdo(rawFrame(kReq, {0x2F, 0x29, 0x10, 0x01, 0x03, 0, 0, 0}))),
            (B{0x80, 0x29, 0x10, 0x01, 0x30, 0x00, 0x09, 0x06}));
  // Unknown command specifier (a segmented download initiate): 0x05040001.
  EXPECT_EQ(bytes(f.sdo(rawFrame(kReq, {0x21, 0x40, 0x60, 0x00, 0x02, 0, 0, 0}))),
            (B{0x80, 0x40, 0x60, 0x00, 0x01, 0x00, 0x04, 0x05}));
  // Nothing was written by the refused requests.
  EXPECT_EQ(f.read(canopen::od::kControlword), 0u);
  EXPECT_EQ(f.read(canopen::od::kErrorBehaviourComm), 0u);
  EXPECT_EQ(f.drive->counters().sdo_aborts, 6u);
}

TEST_F(SdoServer, MoreRangeAndIncompatibilityChecks) {
  using canopen::sdo_abort::kIncompatible;
  using canopen::sdo_abort::kValueRange;
  EXPECT_EQ(f.write(canopen::od::kAbortConnectionOption, 9, 2), kValueRange);
  EXPECT_EQ(f.write({0x1003, 0}, 1, 1), kValueRange);  // only 0 clears the history
  EXPECT_EQ(f.write({0x1003, 0}, 0, 1), 0u);
  EXPECT_EQ(f.write({0x1016, 1}, 0x000100FAu, 4), 0u);
  EXPECT_EQ(f.write({0x1016, 2}, 0x00010064u, 4), kIncompatible);  // the same producer twice
  EXPECT_EQ(f.write({0x1016, 2}, 0x01020064u, 4), kValueRange);    // bits 31-24 must be 0
  EXPECT_EQ(f.write({0x1800, 2}, 245, 1), kValueRange);            // reserved transmission type
}

TEST_F(SdoServer, ClientAbortIsNotAnsweredAndStoppedNodeServesNoSdo) {
  auto out = f.exchange(rawFrame(kReq, {0x80, 0x40, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05}));
  EXPECT_TRUE(SimDriveFixture::withId(out, kResp).empty());
  f.exchange(canopen::encodeNmt(canopen::NmtCommand::Stop, SimDriveFixture::kNode));
  const auto unexpected = f.drive->counters().unexpected;
  out = f.exchange(canopen::encodeSdoUpload(SimDriveFixture::kNode, canopen::od::kDeviceType));
  EXPECT_TRUE(SimDriveFixture::withId(out, kResp).empty());
  EXPECT_EQ(f.drive->counters().unexpected, unexpected + 1);
}

TEST_F(SdoServer, RemapProcedureIsAcceptedAndReadsBack) {
  f.configureRigPdos();
  EXPECT_EQ(f.read({0x1600, 0}), 3u);
  EXPECT_EQ(f.read({0x1600, 3}), 0x60800020u);
  EXPECT_EQ(f.read({0x1A00, 2}), 0x60640020u);
  EXPECT_EQ(f.read({0x1A01, 1}), 0x60E40120u);
  EXPECT_EQ(f.read({0x1801, 1}), 0x285u);
  EXPECT_EQ(f.read({0x1400, 2}), 1u);
}

TEST_F(SdoServer, MappingIsRefusedWhileThePdoIsValidOrSub0IsSet) {
  using canopen::sdo_abort::kUnsupportedAccess;
  // RPDO1 is valid by default (COB-ID bit 31 clear).
  EXPECT_EQ(f.write({0x1600, 0}, 0, 1), kUnsupportedAccess);
  EXPECT_EQ(f.write({0x1600, 1}, 0x60710010u, 4), kUnsupportedAccess);
  ASSERT_EQ(f.write({0x1400, 1}, 0x80000205u, 4), 0u);
  // sub0 is still 1: the entries stay locked.
  EXPECT_EQ(f.write({0x1600, 1}, 0x60710010u, 4), kUnsupportedAccess);
  ASSERT_EQ(f.write({0x1600, 0}, 0, 1), 0u);
  EXPECT_EQ(f.write({0x1600, 1}, 0x60710010u, 4), 0u);
  // The identifier may change only while the PDO is disabled.
  ASSERT_EQ(f.write({0x1600, 0}, 1, 1), 0u);
  ASSERT_EQ(f.write({0x1400, 1}, 0x205u, 4), 0u);
  EXPECT_EQ(f.write({0x1400, 1}, 0x206u, 4), canopen::sdo_abort::kValueRange);
}

TEST_F(SdoServer, MappingEntriesAreValidated) {
  using canopen::sdo_abort::kNotMappable;
  using canopen::sdo_abort::kPdoLength;
  ASSERT_EQ(f.write({0x1400, 1}, 0x80000205u, 4), 0u);
  ASSERT_EQ(f.write({0x1600, 0}, 0, 1), 0u);
  EXPECT_EQ(f.write({0x1600, 1}, 0x10000020u, 4), kNotMappable);  // device type is not mappable
  EXPECT_EQ(f.write({0x1600, 1}, 0x60410010u, 4), kNotMappable);  // read-only into an RPDO
  EXPECT_EQ(f.write({0x1600, 1}, 0x60400020u, 4), kNotMappable);  // wrong length for a U16
  EXPECT_EQ(f.write({0x1600, 1}, 0x20000010u, 4), canopen::sdo_abort::kNoObject);
  // Three 32-bit objects are 96 bits: sub0 = 3 is refused.
  ASSERT_EQ(f.write({0x1600, 1}, 0x60800020u, 4), 0u);
  ASSERT_EQ(f.write({0x1600, 2}, 0x607F0020u, 4), 0u);
  ASSERT_EQ(f.write({0x1600, 3}, 0x60870020u, 4), 0u);
  EXPECT_EQ(f.write({0x1600, 0}, 3, 1), kPdoLength);
  EXPECT_EQ(f.write({0x1600, 0}, 2, 1), 0u);
  // A TPDO may map read-only objects.
  ASSERT_EQ(f.write({0x1800, 1}, 0x80000185u, 4), 0u);
  ASSERT_EQ(f.write({0x1A00, 0}, 0, 1), 0u);
  EXPECT_EQ(f.write({0x1A00, 1}, 0x60410010u, 4), 0u);
  EXPECT_EQ(f.write({0x1A00, 0}, 9, 1), canopen::sdo_abort::kValueRange);
}

TEST_F(SdoServer, MalformedSdoFramesAreCountedNotAnswered) {
  const auto before = f.drive->counters().malformed;
  auto out = f.exchange(rawFrame(kReq, {0x40, 0x00, 0x10}));  // 3 bytes
  EXPECT_TRUE(SimDriveFixture::withId(out, kResp).empty());
  EXPECT_EQ(f.drive->counters().malformed, before + 1);
}

TEST(ObjectDictionary, DefaultsAndConfigurableIdentity) {
  DriveIdentity id;
  id.supported_modes = canopen::kSupportsCyclicSyncTorque;
  id.rated_torque_mNm = 1800;
  id.cycle_period_us = 2000;
  // The drive's dictionary: the slave's communication area and the CiA 402 profile's objects.
  VirtualCanHub hub(VirtualCanHubConfig{1, 16});
  AxisTwin twin(test::quietAnkle(), 1);
  SimDriveConfig cfg;
  cfg.node_id = 3;
  cfg.identity = id;
  SimCia402Drive drive(hub.endpoint(0), cfg, twin);
  ObjectDictionary& od = drive.slave().od();
  EXPECT_EQ(od.raw(canopen::od::kSupportedDriveModes), canopen::kSupportsCyclicSyncTorque);
  EXPECT_EQ(od.raw(canopen::od::kRatedTorque), 1800u);
  EXPECT_EQ(od.raw({0x1014, 0}), 0x83u);
  EXPECT_EQ(od.raw({0x1400, 1}), 0x203u);
  EXPECT_EQ(od.raw({0x1401, 1}), 0x80000303u);
  EXPECT_EQ(od.raw(canopen::od::kInterpolationPeriodValue), 2u);
  EXPECT_EQ(od.value(canopen::od::kInterpolationPeriodExponent), -3);
  // Entries are sorted and unique (lookups are binary searches).
  for (std::size_t i = 1; i < od.size(); ++i) {
    const auto& a = od.entry(i - 1).address;
    const auto& b = od.entry(i).address;
    EXPECT_TRUE(a.index < b.index || (a.index == b.index && a.sub < b.sub)) << std::hex << b.index;
  }
  // Every object the master uses exists.
  for (auto a : {canopen::od::kDeviceType,
                 canopen::od::kErrorRegister,
                 canopen::od::kSyncCobId,
                 canopen::od::kCommCyclePeriod,
                 canopen::od::kConsumerHeartbeat1,
                 canopen::od::kProducerHeartbeat,
                 canopen::od::kIdentityVendor,
                 canopen::od::kIdentitySerial,
                 canopen::od::kErrorBehaviourComm,
                 canopen::od::kAbortConnectionOption,
                 canopen::od::kErrorCode,
                 canopen::od::kControlword,
                 canopen::od::kStatusword,
                 canopen::od::kModesOfOperation,
                 canopen::od::kModesOfOperationDisplay,
                 canopen::od::kPositionActual,
                 canopen::od::kVelocityActual,
                 canopen::od::kTargetTorque,
                 canopen::od::kMaxTorque,
                 canopen::od::kRatedTorque,
                 canopen::od::kTorqueActual,
                 canopen::od::kMaxMotorSpeed,
                 canopen::od::kTorqueSlope,
                 canopen::od::kInterpolationPeriodValue,
                 canopen::od::kInterpolationPeriodExponent,
                 canopen::od::kJointPositionActual,
                 canopen::od::kSupportedDriveModes})
    EXPECT_NE(od.find(a), nullptr) << std::hex << a.index << ":" << int{a.sub};
  // Writes reset with resetCommunication only in the communication area.
  ASSERT_EQ(od.write(canopen::od::kProducerHeartbeat, {20, 2}), 0u);
  ASSERT_EQ(od.write(canopen::od::kModesOfOperation, {10, 1}), 0u);
  od.resetCommunication();
  EXPECT_EQ(od.raw(canopen::od::kProducerHeartbeat), 0u);
  EXPECT_EQ(od.value(canopen::od::kModesOfOperation), 10);
  od.resetAll();
  EXPECT_EQ(od.value(canopen::od::kModesOfOperation), 0);
}

}  // namespace
}  // namespace rrf::hw::simdrive
