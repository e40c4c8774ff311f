// The offline decoder of recorded traffic: each kind of frame of this network in words, and frames
// that are not what their identifier promises called malformed rather than guessed at.
#include <gtest/gtest.h>

#include "canopen/emcy.hpp"
#include "canopen/frame_text.hpp"
#include "canopen/nmt.hpp"
#include "canopen/rig_pdo_layout.hpp"
#include "canopen/sdo_codec.hpp"

namespace rrf::hw::canopen {
namespace {

TEST(FrameText, DescribesEachObjectOfTheNetwork) {
  EXPECT_EQ(describeFrame(encodeNmt(NmtCommand::Start, 2)).text, "NMT start, node 2");
  EXPECT_EQ(describeFrame(encodeNmt(NmtCommand::ResetCommunication, 0)).text, "NMT reset communication, all nodes");
  EXPECT_EQ(describeFrame(encodeSync()).text, "SYNC");
  EXPECT_EQ(describeFrame(encodeHeartbeat(3, NmtState::BootUp)).text, "boot-up of node 3");
  EXPECT_EQ(describeFrame(encodeHeartbeat(3, NmtState::Operational)).text, "heartbeat of node 3: operational");
  EXPECT_EQ(describeFrame(encodeSdoDownload(2, od::kModesOfOperation, SdoValue{10, 1})).text,
            "SDO write to node 2: 0x6060:00 = 0xA (1 bytes)");
  EXPECT_EQ(describeFrame(encodeSdoAbort(0x582, {0x1010, 1}, sdo_abort::kNoSubIndex)).text,
            "SDO abort from node 2, 0x1010:01: 0x06090011 sub-index does not exist");
  Emergency e;
  e.node = 2;
  e.code = 0x2310;
  const FrameText emcy = describeFrame(encodeEmergency(e));
  EXPECT_EQ(emcy.cls, FrameClass::Emcy);
  EXPECT_NE(emcy.text.find("0x2310 continuous over-current"), std::string::npos) << emcy.text;
  // Without a profile's hook the statusword is a number (the CiA 402 words: cia402/rig_frame_text.hpp).
  const FrameText tpdo = describeFrame(encodeTpdo1(2, DriveFeedbackPdo1{0x0237, -1234, 55}));
  EXPECT_EQ(tpdo.text, "TPDO1 from node 2: statusword 0x0237, position -1234 counts, torque 55 per mille");
  const auto hook = [](std::uint16_t sw) noexcept { return sw == 0x0237 ? "state of 0x0237" : "?"; };
  EXPECT_EQ(describeFrame(encodeTpdo1(2, DriveFeedbackPdo1{0x0237, -1234, 55}), +hook).text,
            "TPDO1 from node 2: statusword 0x0237 (state of 0x0237), position -1234 counts, torque 55 per mille");
  EXPECT_EQ(describeFrame(encodeRpdo1(3, DriveCommandPdo{0x000F, -20, 2500})).text,
            "RPDO1 to node 3: controlword 0x000F, target torque -20 per mille, max motor speed 2500 rpm");
}

TEST(FrameText, FramesThatBreakTheirObjectsFormatAreMalformed) {
  CanFrame short_tpdo = encodeTpdo1(2, DriveFeedbackPdo1{});
  short_tpdo.len = 5;
  EXPECT_EQ(describeFrame(short_tpdo).cls, FrameClass::Malformed);
  CanFrame bad_hb = encodeHeartbeat(2, NmtState::Operational);
  bad_hb.data[0] = 0x33;
  EXPECT_EQ(describeFrame(bad_hb).cls, FrameClass::Malformed);
  CanFrame nmt = encodeNmt(NmtCommand::Start, 2);
  nmt.len = 1;
  EXPECT_EQ(describeFrame(nmt).cls, FrameClass::Malformed);
  CanFrame empty_hb;
  empty_hb.id = 0x77F;  // the heartbeat of node 127, without its state byte
  empty_hb.len = 0;
  EXPECT_EQ(describeFrame(empty_hb).cls, FrameClass::Malformed);
  CanFrame unknown;
  unknown.id = 0x7FF;  // beyond the predefined connection set
  EXPECT_EQ(describeFrame(unknown).cls, FrameClass::Unknown);
  CanFrame ext;
  ext.id = 0x18FF0001;
  ext.flags = CanFrame::kExtended;
  EXPECT_EQ(describeFrame(ext).cls, FrameClass::Unknown);
}

}  // namespace
}  // namespace rrf::hw::canopen
