// The EDS check: the shipped EDS of the simulated drive against the simulated drive's identity (no
// difference), then one fault at a time: another identity, an object the rig needs missing, a
// read-only object the master writes, a value the master writes outside the EDS's limits, an extra
// write of the drive configuration.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "canopen/eds_check.hpp"

namespace rrf::hw::canopen {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

std::string shippedText() {
  std::ifstream in(std::string(RRF_RESOURCES_DIR) + "/eds/rrf-simdrive.eds", std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The text with the first `from` after `anchor` replaced by `to`.
std::string patched(std::string text, const std::string& anchor, const std::string& from, const std::string& to) {
  const std::size_t a = text.find(anchor);
  EXPECT_NE(a, std::string::npos) << anchor;
  const std::size_t p = text.find(from, a);
  EXPECT_NE(p, std::string::npos) << from;
  return text.replace(p, from.size(), to);
}

// What the simulated drive reports with its defaults (hw/simdrive DriveIdentity).
EdsIdentityFacts simulatedIdentity() {
  return {0x00020192u, 0x00000F52u, 0x52524644u, 0x00010000u, 1u, kSupportsCyclicSyncTorque | kSupportsProfileTorque,
          2500u};
}

TEST(EdsCheck, ShippedEdsMatchesTheSimulatedDrive) {
  const EdsFile eds = EdsFile::parse(shippedText(), "rrf-simdrive.eds");
  EXPECT_THAT(checkDriveAgainstEds(eds, simulatedIdentity()), IsEmpty());
  // Another node, another rate, other PDO numbers: still every object there.
  RigDriveAccessParams p;
  p.node = 3;
  p.cycle_period_s = 0.5e-3;
  p.command_rpdo = 2;
  p.feedback_tpdo = 3;
  p.joint_tpdo = 4;
  EXPECT_THAT(checkDriveAgainstEds(eds, simulatedIdentity(), p), IsEmpty());
}

TEST(EdsCheck, AnotherIdentityIsNamedInWords) {
  const EdsFile eds = EdsFile::parse(shippedText(), "rrf-simdrive.eds");
  EdsIdentityFacts id = simulatedIdentity();
  id.product = 0x52524645u;
  id.revision = 0x00010001u;
  id.serial = 77;  // per unit: not compared
  EXPECT_THAT(checkIdentityAgainstEds(eds, id),
              ElementsAre("0x1018:02 product code: the EDS says 0x52524644 ([DeviceInfo] ProductNumber), the drive "
                          "reports 0x52524645",
                          "0x1018:03 revision number: the EDS says 0x00010000 ([DeviceInfo] RevisionNumber), the "
                          "drive reports 0x00010001"));
  id = simulatedIdentity();
  id.device_type = 0x00000191u;  // profile 401
  id.supported_modes = kSupportsProfileTorque;
  const auto why = checkIdentityAgainstEds(eds, id);
  ASSERT_EQ(why.size(), 3u);
  EXPECT_EQ(why[0], "0x1000:00 device type: the drive reports 0x00000191, profile 401, not CiA 402");
  EXPECT_EQ(why[1], "0x1000:00 device type: the EDS says 0x00020192, the drive reports 0x00000191");
  EXPECT_EQ(why[2], "0x6502:00 supported drive modes: the EDS says 0x00000208, the drive reports 0x00000008");
  // The 0x1018 defaults count when [DeviceInfo] does not give the number.
  const EdsFile no_info =
      EdsFile::parse(patched(shippedText(), "[DeviceInfo]", "VendorNumber=0x00000F52\r\n", ""), "x.eds");
  id = simulatedIdentity();
  id.vendor = 0x1234;
  EXPECT_THAT(checkIdentityAgainstEds(no_info, id),
              ElementsAre("0x1018:01 vendor id: the EDS says 0x00000F52, the drive reports 0x00001234"));
}

TEST(EdsCheck, AMissingObjectTheRigUsesIsReported) {
  // 0x60E4 (the joint encoder, mapped into TPDO2) moved to another index, in the list and the sections.
  std::string text = patched(shippedText(), "[OptionalObjects]", "=0x60E4", "=0x2FFF");
  for (std::size_t p = text.find("[60E4"); p != std::string::npos; p = text.find("[60E4")) text.replace(p, 5, "[2FFF");
  const EdsFile eds = EdsFile::parse(text, "no-60e4.eds");
  EXPECT_THAT(checkDriveAgainstEds(eds, simulatedIdentity()),
              ElementsAre("0x60E4:01 mapped into a feedback TPDO: the master maps it, the EDS has no such object"));
  // A PDO the rig only disables may be missing (a drive with two TPDOs).
  EXPECT_THAT(
      checkAccessesAgainstEds(
          eds, 2,
          std::vector<PlannedAccess>{{PlannedAccess::Kind::Write, {0x1803, 1}, 4, 0x80000482u, true, "disabling"}}),
      IsEmpty());
}

TEST(EdsCheck, AReadOnlyObjectTheMasterWritesIsReported) {
  const EdsFile eds = EdsFile::parse(patched(shippedText(), "[1017]", "AccessType=rw", "AccessType=ro"), "ro.eds");
  EXPECT_THAT(checkDriveAgainstEds(eds, simulatedIdentity()),
              ElementsAre("0x1017:00 heartbeat producer time: the master writes it, the EDS says access ro"));
  const EdsFile not_mappable =
      EdsFile::parse(patched(shippedText(), "[6080]", "PDOMapping=1", "PDOMapping=0"), "map.eds");
  EXPECT_THAT(
      checkDriveAgainstEds(not_mappable, simulatedIdentity()),
      ElementsAre("0x6080:00 mapped into the command RPDO: the rig maps it into a PDO, the EDS says PDOMapping=0"));
  const EdsFile small = EdsFile::parse(patched(shippedText(), "[6007]", "DataType=0x0003", "DataType=0x0002"), "s.eds");
  EXPECT_THAT(checkDriveAgainstEds(small, simulatedIdentity()),
              ElementsAre("0x6007:00 abort connection option code: the master writes 2 byte(s), the EDS gives INTEGER8 "
                          "(1 byte(s))"));
}

TEST(EdsCheck, AValueOutsideTheLimitsIsReported) {
  // The rig writes 0x6072 = 2000 per mille (40 N m at the pulley, gear 8, 2.5 N m rated).
  const EdsFile eds = EdsFile::parse(patched(shippedText(), "[6072]", "DefaultValue=3000\r\nPDOMapping=1",
                                             "DefaultValue=1000\r\nPDOMapping=1\r\nLowLimit=0\r\nHighLimit=1500"),
                                     "limits.eds");
  EXPECT_THAT(
      checkDriveAgainstEds(eds, simulatedIdentity()),
      ElementsAre("0x6072:00 max torque: the master writes 2000 (0x000007D0), outside the EDS's limits 0 .. 1500"));
  // A signed limit: 0x6007 = 1 but the EDS allows only 2..3.
  const EdsFile signed_limits = EdsFile::parse(
      patched(shippedText(), "[6007]", "DefaultValue=1\r\nLowLimit=0", "DefaultValue=2\r\nLowLimit=2"), "s.eds");
  EXPECT_THAT(
      checkDriveAgainstEds(signed_limits, simulatedIdentity()),
      ElementsAre("0x6007:00 abort connection option code: the master writes 1, outside the EDS's limits 2 .. 3"));
}

TEST(EdsCheck, ExtraWritesAreCheckedToo) {
  const EdsFile eds = EdsFile::parse(shippedText(), "rrf-simdrive.eds");
  const std::vector<ExtraSdoWrite> ok{{0x6087, 0, 4, 500000}, {0x605A, 0, 2, 6}};
  EXPECT_THAT(checkDriveAgainstEds(eds, simulatedIdentity(), {}, ok), IsEmpty());
  const std::vector<ExtraSdoWrite> bad{{0x6076, 0, 4, 3000}, {0x605A, 0, 2, 9}, {0x2100, 0, 1, 1}};
  EXPECT_THAT(
      checkDriveAgainstEds(eds, simulatedIdentity(), {}, bad),
      ElementsAre("0x6076:00 extra write of the drive configuration: the master writes it, the EDS says access ro",
                  "0x605A:00 extra write of the drive configuration: the master writes 9, outside the EDS's "
                  "limits 0 .. 7",
                  "0x2100:00 extra write of the drive configuration: the master writes it, the EDS has no such "
                  "object"));
}

TEST(EdsCheck, TheRigsAccessesFollowItsLayoutAndIdentity) {
  RigDriveAccessParams p;
  EdsIdentityFacts id = simulatedIdentity();
  id.supported_modes = kSupportsProfileTorque;  // no CST: PT, mode 4
  id.rated_torque_mNm = 1000;                   // 40 N m / (8 x 1 mN m) = 5000 per mille
  const auto acc = rigDriveAccesses(p, id);
  auto writeOf = [&](ObjectAddress a) {  // the last write of the object
    std::uint32_t v = 0xFFFFFFFFu;
    for (const auto& x : acc)
      if (x.kind == PlannedAccess::Kind::Write && x.address == a) v = x.value;
    return v;
  };
  EXPECT_EQ(writeOf(od::kModesOfOperation), 4u);
  EXPECT_EQ(writeOf(od::kMaxTorque), 5000u);
  EXPECT_EQ(writeOf(od::kConsumerHeartbeat1), 0x00010064u);
  EXPECT_EQ(writeOf({0x1400, 5}), 10u);
  EXPECT_EQ(writeOf({0x1801, 1}), 0x282u);  // TPDO2 enabled last, after its remap
  EXPECT_EQ(writeOf({0x1802, 1}), 0x80000382u);
  EXPECT_EQ(writeOf(od::kInterpolationPeriodExponent), 0xFDu);
}

}  // namespace
}  // namespace rrf::hw::canopen
