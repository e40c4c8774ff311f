// The master against the simulated drives on the virtual bus: bring-up, the exact bytes of the
// configuration, torque gating, status snapshot, refusal of a drive without torque mode.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "../canopen/canopen_test_util.hpp"
#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {

using canopen::BringUpPhase;

void runIdle(cia402::CanRigIo& rig, int cycles, bool power = false) {
  RigReading r;
  RigCommand c;
  for (auto& a : c.axes) a.power_enabled = power;
  for (int k = 0; k < cycles; ++k) {
    rig.read(r);
    rig.write(c);
  }
}

TEST(CanRigBringUp, BothDrivesBecomeOperationalWithTheirIdentity) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  int cycles = 0;
  RigReading r;
  RigCommand c;
  while (!v.rig->ready() && cycles < 1000) {
    v.rig->read(r);
    if (cycles < 10) {
      EXPECT_EQ(r.axes[0].fault_detail, packIoFault(IoFaultKind::DriveNotReady, 2));
    }
    v.rig->write(c);
    ++cycles;
  }
  ASSERT_TRUE(v.rig->ready()) << v.rig->status().drives[0].reason.data();
  EXPECT_LT(cycles, 100) << "bring-up of both drives in parallel, about 40 SDO round trips";
  v.rig->read(r);
  EXPECT_TRUE(r.axes[0].ok);
  EXPECT_TRUE(r.axes[1].ok);
  const cia402::RigStatus s = v.rig->status();
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(s.drives[i].phase, BringUpPhase::Operational);
    EXPECT_EQ(s.drives[i].identity.device_type & 0xFFFFu, 402u);
    EXPECT_EQ(s.drives[i].identity.rated_torque_mNm, 2500u);
    EXPECT_EQ(s.drives[i].identity.serial, 1u + i);  // the factory numbers the simulated drives
    EXPECT_EQ(s.drives[i].mode_requested, 10);
    EXPECT_EQ(s.drives[i].fault_detail, 0u);
  }
  EXPECT_EQ(s.layout_load.nominal_bits, 649u);
  EXPECT_EQ(s.layout_load.worst_bits, 785u);
  std::printf("bring-up: %d cycles; layout bus load %.0f us nominal / %.0f us worst per 1 ms cycle\n", cycles,
              s.layout_load.nominal_s * 1e6, s.layout_load.worst_s * 1e6);
}

TEST(CanRigBringUp, ConfigurationBytesOnTheWire) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  std::vector<std::string> to_ankle;  // the master's SDO requests to node 2, in order
  std::vector<std::string> nmt;
  for (int k = 0; k < 200 && !v.rig->ready(); ++k) {
    runIdle(*v.rig, 1);
    for (const CanFrame& f : sniff(*v.hub)) {
      if (f.id == 0x602) to_ankle.push_back(str(f));
      if (f.id == 0x000) nmt.push_back(str(f));
    }
  }
  ASSERT_TRUE(v.rig->ready());
  const std::vector<std::string> expected = {
      "602#4000100000000000",  // read device type
      "602#4018100100000000", "602#4018100200000000", "602#4018100300000000", "602#4018100400000000",
      "602#4002650000000000",  // supported modes
      "602#4076600000000000",  // rated torque
      "602#2B17100014000000",  // producer heartbeat 20 ms
      "602#23161001A0000100",  // consumer of node 1, 160 ms (3 x 20 ms + jitter allowance)
      "602#2F29100100000000",  // error behaviour: pre-operational
      "602#2B07600001000000",  // 0x6007 = 1 (fault signal)
      // RPDO1: invalidate, clear, map cw/torque/vmax, count, type 1, event timer 110 ms (10 periods +
      // jitter allowance), validate
      "602#2300140102020080", "602#2F00160000000000", "602#2300160110004060", "602#2300160210007160",
      "602#2300160320008060", "602#2F00160003000000", "602#2F00140201000000", "602#2B0014056E000000",
      "602#2300140102020000",
      // TPDO1
      "602#2300180182010080", "602#2F001A0000000000", "602#23001A0110004160", "602#23001A0220006460",
      "602#23001A0310007760", "602#2F001A0003000000", "602#2F00180201000000", "602#2300180182010000",
      // TPDO2: joint position 0x60E4:1
      "602#2301180182020080", "602#2F011A0000000000", "602#23011A012001E460", "602#2F011A0001000000",
      "602#2F01180201000000", "602#2301180182020000",
      // every PDO the layout does not use: disabled (COB-ID bit 31)
      "602#2301140102030080", "602#2302140102040080", "602#2303140102050080",  // RPDO2-4
      "602#2302180182030080", "602#2303180182040080",                          // TPDO3-4
      "602#2FC2600101000000",                                                  // 0x60C2:1 = 1
      "602#2FC26002FD000000",                                                  // 0x60C2:2 = -3: 1 ms
      "602#2B726000D0070000",  // 0x6072 = 2000 per mille (40 N m at the pulley)
      "602#2F6060000A000000",  // CST
  };
  const std::vector<std::string>& exp = expected;
  ASSERT_GE(to_ankle.size(), exp.size());
  for (std::size_t k = 0; k < exp.size(); ++k) EXPECT_EQ(to_ankle[k], exp[k]) << "SDO request " << k;
  ASSERT_GE(nmt.size(), 4u);
  EXPECT_EQ(nmt[0], "000#8202");
  EXPECT_EQ(nmt[1], "000#8203");
  EXPECT_NE(std::find(nmt.begin(), nmt.end(), "000#0102"), nmt.end());
  EXPECT_NE(std::find(nmt.begin(), nmt.end(), "000#0103"), nmt.end());
}

TEST(CanRigBringUp, TorqueOnlyAfterOperationEnabledAndModeDisplayMatches) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  runIdle(*v.rig, 200);
  ASSERT_TRUE(v.rig->ready());
  sniff(*v.hub);
  RigReading r;
  RigCommand c;
  c.axes[0].power_enabled = true;
  c.axes[0].torque_cmd_Nm = 1.0;  // asked from the first cycle on
  c.axes[0].speed_limit_motor_rad_s = 100.0;
  std::vector<std::string> rpdo;
  bool saw_mode_read = false;
  int first_torque = -1;
  for (int k = 0; k < 20; ++k) {
    v.rig->read(r);
    v.rig->write(c);
    for (const CanFrame& f : sniff(*v.hub)) {
      if (f.id == 0x202) {
        rpdo.push_back(str(f));
        const bool torque = f.data[2] != 0 || f.data[3] != 0;
        if (torque && first_torque < 0) {
          first_torque = k;
          EXPECT_TRUE(saw_mode_read) << "torque before 0x6061 was read";
          EXPECT_EQ(v.drives[0]->state(), simdrive::DriveState::OperationEnabled);
        }
      }
      if (f.id == 0x602 && f.data[0] == 0x40 && f.data[1] == 0x61 && f.data[2] == 0x60) saw_mode_read = true;
    }
  }
  ASSERT_GE(rpdo.size(), 6u);
  // The drive's statusword answers a controlword one SYNC later, so each step may repeat once.
  std::vector<std::string> steps;
  for (const std::string& f : rpdo)
    if (steps.empty() || steps.back() != f) steps.push_back(f);
  ASSERT_GE(steps.size(), 4u);
  EXPECT_EQ(steps[0], "202#0600000000000000");  // shutdown
  EXPECT_EQ(steps[1], "202#0700000000000000");  // switch on
  EXPECT_EQ(steps[2], "202#0F00000000000000");  // enable operation, still no torque
  ASSERT_GT(first_torque, 2);
  // 1 N m at the pulley = 50 per mille; 100 rad/s = 954.9 rpm -> 955.
  EXPECT_EQ(rpdo[static_cast<std::size_t>(first_torque)], "202#0F003200BB030000");
  EXPECT_TRUE(v.rig->drive(Joint::Ankle).torquePermitted());
  EXPECT_EQ(v.rig->status().drives[0].mode_display, 10);
  // The MTP axis was never asked for power: it stays disabled, torque 0.
  EXPECT_EQ(v.rig->drive(Joint::Mtp).lastCommand().controlword, 0);
  // Power off: disable voltage and zero torque in the next RPDO.
  c.axes[0].power_enabled = false;
  v.rig->read(r);
  v.rig->write(c);
  EXPECT_EQ(v.rig->drive(Joint::Ankle).lastCommand().controlword, 0);
  EXPECT_EQ(v.rig->drive(Joint::Ankle).lastCommand().target_torque_permille, 0);
}

TEST(CanRigBringUp, ProfileTorqueWhenTheDriveHasNoCst) {
  VirtualRigOptions o;
  o.supported_modes = canopen::kSupportsProfileTorque | 0x1u;
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0, o);
  runIdle(*v.rig, 200);
  ASSERT_TRUE(v.rig->ready()) << v.rig->status().drives[0].reason.data();
  EXPECT_EQ(v.rig->status().drives[0].mode_requested, 4);
  runIdle(*v.rig, 20, true);
  EXPECT_TRUE(v.rig->drive(Joint::Ankle).torquePermitted());
  EXPECT_EQ(v.rig->status().drives[0].mode_display, 4);
}

TEST(CanRigBringUp, DriveWithoutTorqueModeIsRefusedWithItsModes) {
  VirtualRigOptions o;
  o.supported_modes = 0x85;  // PP, PV, CSP
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0, o);
  runIdle(*v.rig, 200);
  EXPECT_FALSE(v.rig->ready());
  const cia402::RigStatus s = v.rig->status();
  EXPECT_EQ(s.drives[0].phase, BringUpPhase::Failed);
  EXPECT_EQ(s.drives[0].fault_detail, packIoFault(IoFaultKind::BringUpFailed, 2));
  EXPECT_STREQ(s.drives[0].reason.data(),
               "drive node 2 cannot run torque mode: 0x6502 = 0x00000085 offers PP, PV, CSP (needs CST, bit 9, or PT, "
               "bit 3)");
  RigReading r;
  v.rig->read(r);
  EXPECT_FALSE(r.axes[0].ok);
  EXPECT_EQ(r.axes[0].fault_detail, packIoFault(IoFaultKind::BringUpFailed, 2));
  EXPECT_NE(describeIoFault(r.axes[0].fault_detail).find("drive node 2 was refused at bring-up"), std::string::npos);
}

TEST(CanRigBringUp, NoDriveAtAllEndsInNoDrive) {
  VirtualRigOptions o;
  o.with_drives = false;
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0, o);
  // Reset communication is sent 1 + nmt_reset_retries times, boot_timeout_ms apart (1 cycle = 1 ms).
  const auto& mc = v.rig->config().master;
  ASSERT_EQ(mc.nmt_reset_retries, 2u);
  const int wait_ms = (mc.nmt_reset_retries + 1) * mc.boot_timeout_ms;
  std::vector<std::string> nmt;
  RigReading r;
  for (int k = 0; k < wait_ms; ++k) {
    runIdle(*v.rig, 1);
    for (const CanFrame& f : sniff(*v.hub))
      if (f.id == 0x000) nmt.push_back(str(f));
  }
  v.rig->read(r);
  EXPECT_EQ(r.axes[0].fault_detail, packIoFault(IoFaultKind::DriveNotReady, 2))
      << "still waiting at " << wait_ms << " ms";
  EXPECT_EQ(std::count(nmt.begin(), nmt.end(), "000#8202"), 3) << "reset communication, then 2 retries";
  RigCommand c;
  v.rig->write(c);
  runIdle(*v.rig, 10);
  v.rig->read(r);
  EXPECT_EQ(r.axes[0].fault_detail, packIoFault(IoFaultKind::NoDrive, 2));
  EXPECT_EQ(r.axes[1].fault_detail, packIoFault(IoFaultKind::NoDrive, 3));
  EXPECT_EQ(describeIoFault(r.axes[1].fault_detail),
            "no answer from drive node 3 (not powered, wrong node id or bitrate)");
  EXPECT_NE(std::string(v.rig->status().drives[0].reason.data())
                .find("no boot-up from drive node 2 after 3 reset-communication commands, 500 ms each"),
            std::string::npos)
      << v.rig->status().drives[0].reason.data();
}

TEST(CanRigBringUp, SdoTimeoutDuringBringUpNamesTheObject) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  // Node 3 never answers its SDO requests.
  v.hub->dropFrames(FrameMatch::exact(0x583));
  // 1 + sdo_retries tries of sdo_timeout_ms each (300 ms x 3 by default), after the boot-up.
  const auto& mc = v.rig->config().master;
  runIdle(*v.rig, (mc.sdo_retries + 1) * mc.sdo_timeout_ms + 100);
  const cia402::RigStatus s = v.rig->status();
  EXPECT_EQ(s.drives[0].phase, BringUpPhase::Operational);
  EXPECT_EQ(s.drives[1].phase, BringUpPhase::Failed);
  EXPECT_EQ(s.drives[1].fault_detail, packIoFault(IoFaultKind::SdoTimeout, 3));
  EXPECT_STREQ(s.drives[1].reason.data(),
               "drive node 3 did not answer the SDO read of 0x1000:00 (3 tries, 300 ms each)");
  EXPECT_EQ(s.master.sdo_timeouts, 1u);
}

TEST(CanRigBringUp, ReBringUpOnlyWhileNoPowerIsRequested) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  runIdle(*v.rig, 200);
  ASSERT_TRUE(v.rig->ready());
  v.drives[1]->injectReboot();
  runIdle(*v.rig, 2, true);
  EXPECT_EQ(v.rig->status().drives[1].fault_detail, packIoFault(IoFaultKind::DriveRebooted, 3));
  v.rig->requestBringUp();
  runIdle(*v.rig, 50, true);  // power requested: not honoured
  EXPECT_EQ(v.rig->status().drives[1].fault_detail, packIoFault(IoFaultKind::DriveRebooted, 3));
  EXPECT_TRUE(v.rig->status().bring_up_requested);
  runIdle(*v.rig, 200, false);
  EXPECT_TRUE(v.rig->ready()) << v.rig->status().drives[1].reason.data();
  EXPECT_EQ(v.rig->status().drives[1].fault_detail, 0u);
}

}  // namespace
}  // namespace rrf::hw::test
