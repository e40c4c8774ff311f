// The rig's frames in words as rrf-trial can-replay prints them: the generic decoder with the CiA 402
// state each statusword shows.
#include <gtest/gtest.h>

#include "canopen/rig_pdo_layout.hpp"
#include "cia402/rig_frame_text.hpp"

namespace rrf::hw::cia402 {
namespace {

TEST(RigFrameText, NamesTheDriveStateOfATpdo1) {
  const canopen::FrameText tpdo =
      describeRigFrame(canopen::encodeTpdo1(2, canopen::DriveFeedbackPdo1{0x0237, -1234, 55}));
  EXPECT_EQ(tpdo.cls, canopen::FrameClass::Pdo);
  EXPECT_EQ(tpdo.text,
            "TPDO1 from node 2: statusword 0x0237 (operation enabled), position -1234 counts, torque 55 per mille");
  EXPECT_EQ(describeRigFrame(canopen::encodeRpdo1(3, canopen::DriveCommandPdo{0x000F, -20, 2500})).text,
            "RPDO1 to node 3: controlword 0x000F, target torque -20 per mille, max motor speed 2500 rpm");
}

}  // namespace
}  // namespace rrf::hw::cia402
