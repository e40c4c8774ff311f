// What the rig configuration says per drive, end to end on the virtual bus: the layout in other PDO
// numbers (RPDO2 for the command, TPDO3/TPDO4 for the feedback) brings up and runs a closed-loop trial;
// the extra SDO writes go out after the standard configuration, and one the drive aborts fails the
// bring-up naming the object and the abort code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "../canopen/canopen_test_util.hpp"
#include "canopen/bring_up_log.hpp"
#include "rig/virtual_can_attach.hpp"
#include "simdrive/virtual_can_rig.hpp"
#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {

using canopen::BringUpPhase;

// The virtual rig (hub, two simulated drives, a sniffing endpoint 3) under a CanRigIo built from a
// configuration the test edits first.
struct ConfiguredRig {
  std::shared_ptr<simdrive::VirtualCanRig> vr;
  std::unique_ptr<cia402::CanRigIo> io;
  cia402::CanRigIo* rig = nullptr;  // io, or the engine's once handed over
};

template <typename Edit>
ConfiguredRig makeConfiguredRig(Edit edit) {
  simdrive::VirtualCanRigConfig vc;
  vc.period_s = 1e-3;
  vc.extra_endpoints = 1;
  ConfiguredRig r;
  r.vr = std::make_shared<simdrive::VirtualCanRig>(vc);
  cia402::CanRigIoConfig c = canRigIoConfigFor(vc);
  edit(c);
  r.io = std::make_unique<cia402::CanRigIo>(r.vr->masterBus(), c);
  attachVirtualCanRig(r.vr, *r.io);
  r.rig = r.io.get();
  return r;
}

// Runs idle cycles until ready or a drive fails; every frame the sniffer saw.
std::vector<CanFrame> bringUpSniffing(ConfiguredRig& r, int max_cycles) {
  std::vector<CanFrame> seen;
  RigReading in;
  RigCommand out;
  for (int k = 0; k < max_cycles && !r.rig->ready(); ++k) {
    r.rig->read(in);
    r.rig->write(out);
    for (const CanFrame& f : sniff(r.vr->hub())) seen.push_back(f);
    const cia402::RigStatus s = r.rig->status();
    if (s.drives[0].phase == BringUpPhase::Failed || s.drives[1].phase == BringUpPhase::Failed) break;
  }
  return seen;
}

std::vector<std::string> requestsTo(const std::vector<CanFrame>& frames, std::uint32_t id) {
  std::vector<std::string> out;
  for (const CanFrame& f : frames)
    if (f.id == id) out.push_back(str(f));
  return out;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// An engine whose rig has a lifecycle arms only once the rig is active: bring it up through the engine
// (the rig is up already, so this reconfigures and activates it). An engine without one arms a rig
// that is ready.
template <typename E>
void activate(E& engine) {
  if constexpr (requires { engine.bringUpRig(); }) {
    const auto why = engine.bringUpRig();
    ASSERT_FALSE(why.has_value()) << why.value_or("");
  }
}

struct TrialRun {
  bool ran_to_the_end = false;
  double rmse_deg = 0.0;
  std::array<std::uint64_t, 3> pdos{};  // node 2's frames on 0x302, 0x382, 0x482
  std::uint64_t default_pdos = 0;       // node 2's frames on 0x202, 0x182, 0x282
  cia402::RigStatus status{};
};

// A 4 s PID trial of the ankle on the paper's sine (the rig brought up already); RMSE over the last 2 s.
TrialRun closedLoopTrial(ConfiguredRig& r) {
  EngineConfig ec = rrf::test::sineAnkleConfig(PositionLaw::Pid);
  cia402::CanRigIo* rig = r.rig;
  Engine engine(ec, std::move(r.io), std::make_unique<SimulatedClock>());
  activate(engine);
  rrf::test::armAndStart(engine);
  TrialRun out;
  double se = 0.0;
  std::uint64_t n = 0;
  for (int k = 0; k < 4; ++k) {
    for (int c = 0; c < 1000; ++c) {
      engine.runCycles(1);
      for (const CanFrame& f : sniff(r.vr->hub())) {
        out.pdos[0] += f.id == 0x302;
        out.pdos[1] += f.id == 0x382;
        out.pdos[2] += f.id == 0x482;
        out.default_pdos += f.id == 0x202 || f.id == 0x182 || f.id == 0x282;
      }
    }
    for (const EngineSample& s : rrf::test::drainSamples(engine)) {
      if (s.state != EngineState::Running || s.t_s < 2.0) continue;
      se += s.axes[0].error_rad * s.axes[0].error_rad;
      ++n;
    }
  }
  out.ran_to_the_end = engine.status().state == EngineState::Running;
  if (!out.ran_to_the_end) ADD_FAILURE() << "the trial stopped: " << rig->notReadyReason();
  out.rmse_deg = n ? std::sqrt(se / static_cast<double>(n)) * 180.0 / M_PI : std::nan("");
  out.status = rig->status();
  return out;
}

void usePdos234(cia402::CanRigIoConfig& c) {
  for (cia402::DriveNodeConfig& d : c.master.drives) {
    d.command_rpdo = 2;
    d.feedback_tpdo = 3;
    d.joint_tpdo = 4;
  }
}

TEST(CanRigDriveConfig, OtherPdoNumbersBringUpAndRunAClosedLoopTrial) {
  ConfiguredRig r = makeConfiguredRig(usePdos234);
  const std::vector<CanFrame> frames = bringUpSniffing(r, 1000);
  ASSERT_TRUE(r.rig->ready()) << r.rig->status().drives[0].reason.data() << " / "
                              << r.rig->status().drives[1].reason.data();
  const std::vector<std::string> sdo = requestsTo(frames, 0x602);
  // The remap lands in RPDO2 (0x1401/0x1601, COB-ID 0x302) and TPDO3/TPDO4 (0x1802/0x1803, 0x382/0x482) ...
  EXPECT_TRUE(contains(sdo, "602#2301140102030080")) << "RPDO2 invalidated";
  EXPECT_TRUE(contains(sdo, "602#2301160110004060")) << "RPDO2 maps the controlword";
  EXPECT_TRUE(contains(sdo, "602#2B0114056E000000")) << "RPDO2's event timer";
  EXPECT_TRUE(contains(sdo, "602#2301140102030000")) << "RPDO2 valid";
  EXPECT_TRUE(contains(sdo, "602#23021A0110004160")) << "TPDO3 maps the statusword";
  EXPECT_TRUE(contains(sdo, "602#2302180182030000")) << "TPDO3 valid";
  EXPECT_TRUE(contains(sdo, "602#23031A012001E460")) << "TPDO4 maps the joint encoder";
  EXPECT_TRUE(contains(sdo, "602#2303180182040000")) << "TPDO4 valid";
  // ... and the default PDOs are disabled instead.
  EXPECT_TRUE(contains(sdo, "602#2300140102020080")) << "RPDO1 disabled";
  EXPECT_TRUE(contains(sdo, "602#2300180182010080")) << "TPDO1 disabled";
  EXPECT_TRUE(contains(sdo, "602#2301180182020080")) << "TPDO2 disabled";
  EXPECT_FALSE(contains(sdo, "602#2300140102020000")) << "RPDO1 must not be made valid";
  EXPECT_NE(canopen::formatBringUpLog(r.rig->master().node(0)).find("NMT start -> first TPDO3"), std::string::npos);

  // The closed loop over the renumbered PDOs tracks exactly as over the default layout, with the
  // process data on 0x302, 0x382 and 0x482 only.
  const TrialRun renumbered = closedLoopTrial(r);
  ConfiguredRig d = makeConfiguredRig([](cia402::CanRigIoConfig&) {});
  bringUpSniffing(d, 1000);
  ASSERT_TRUE(d.rig->ready());
  const TrialRun standard = closedLoopTrial(d);
  std::printf("ankle RMSE over the last 2 s of 4: RPDO2/TPDO3/TPDO4 %.6f deg, RPDO1/TPDO1/TPDO2 %.6f deg\n",
              renumbered.rmse_deg, standard.rmse_deg);
  EXPECT_TRUE(renumbered.ran_to_the_end);
  EXPECT_EQ(renumbered.rmse_deg, standard.rmse_deg);
  EXPECT_LT(renumbered.rmse_deg, 1.5);
  EXPECT_GE(renumbered.pdos[0], 3990u);  // RPDO2 of node 2
  EXPECT_GE(renumbered.pdos[1], 3990u);  // TPDO3
  EXPECT_GE(renumbered.pdos[2], 3990u);  // TPDO4
  EXPECT_EQ(renumbered.default_pdos, 0u);
  EXPECT_EQ(standard.pdos[0], 0u);
  EXPECT_GE(standard.default_pdos, 3 * 3990u);
  EXPECT_EQ(renumbered.status.master.malformed_pdo, 0u);
  EXPECT_EQ(renumbered.status.master.unexpected_pdo, 0u);
  EXPECT_EQ(renumbered.status.drives[0].stale_cycles, 0u);
}

TEST(CanRigDriveConfig, ThePdoNumbersAreChecked) {
  EXPECT_THROW(makeConfiguredRig([](cia402::CanRigIoConfig& c) { c.master.drives[0].joint_tpdo = 1; }),
               std::invalid_argument);
  EXPECT_THROW(makeConfiguredRig([](cia402::CanRigIoConfig& c) { c.master.drives[1].command_rpdo = 5; }),
               std::invalid_argument);
}

void addExtraWrite(cia402::DriveNodeConfig& d, std::uint16_t index, std::uint8_t sub, std::uint8_t size,
                   std::uint32_t value) {
  d.extra_writes.writes[d.extra_writes.count++] = canopen::ExtraSdoWrite{index, sub, size, value};
}

TEST(CanRigDriveConfig, ExtraWritesGoOutAfterTheStandardConfiguration) {
  ConfiguredRig r = makeConfiguredRig([](cia402::CanRigIoConfig& c) {
    addExtraWrite(c.master.drives[0], 0x605B, 0, 2, 1);   // shutdown option code
    addExtraWrite(c.master.drives[0], 0x1015, 0, 2, 10);  // EMCY inhibit time, 1 ms
  });
  const std::vector<CanFrame> frames = bringUpSniffing(r, 1000);
  ASSERT_TRUE(r.rig->ready()) << r.rig->status().drives[0].reason.data();
  const std::vector<std::string> sdo = requestsTo(frames, 0x602);
  const auto mode = std::find(sdo.begin(), sdo.end(), "602#2F6060000A000000");
  ASSERT_NE(mode, sdo.end()) << "the standard configuration ends with 0x6060";
  ASSERT_GE(sdo.end() - mode, 3);
  EXPECT_EQ(*(mode + 1), "602#2B5B600001000000");
  EXPECT_EQ(*(mode + 2), "602#2B1510000A000000");
  EXPECT_TRUE(contains(requestsTo(frames, 0x582), "582#605B600000000000")) << "confirmed by the drive";
  // Only the drive they were configured for gets them.
  EXPECT_FALSE(contains(requestsTo(frames, 0x603), "603#2B5B600001000000"));
  EXPECT_EQ(r.vr->drive(Joint::Ankle).objects().value({0x605B, 0}), 1);
  EXPECT_EQ(r.vr->drive(Joint::Ankle).objects().value({0x1015, 0}), 10);
  const std::string log = canopen::formatBringUpLog(r.rig->master().node(0));
  EXPECT_NE(log.find("write 0x605B:00 = 0x1"), std::string::npos) << log;
  EXPECT_NE(log.find("write 0x1015:00 = 0xA"), std::string::npos) << log;
}

TEST(CanRigDriveConfig, AnAbortedExtraWriteFailsTheBringUpWithTheObjectAndTheCode) {
  ConfiguredRig r = makeConfiguredRig([](cia402::CanRigIoConfig& c) {
    addExtraWrite(c.master.drives[1], 0x605B, 0, 2, 1);
    addExtraWrite(c.master.drives[1], 0x605A, 0, 2, 9);  // quick stop option 9: beyond the drive's 0..7
  });
  bringUpSniffing(r, 1000);
  const cia402::RigStatus s = r.rig->status();
  EXPECT_FALSE(r.rig->ready());
  EXPECT_EQ(s.drives[0].phase, BringUpPhase::Operational);
  ASSERT_EQ(s.drives[1].phase, BringUpPhase::Failed);
  EXPECT_EQ(s.drives[1].fault_detail, packIoFault(IoFaultKind::BringUpFailed, 3));
  const std::string why = s.drives[1].reason.data();
  EXPECT_NE(why.find("drive node 3 refused the extra SDO write of the rig configuration, 0x605A:00 = 0x9: abort "
                     "0x0609003"),
            std::string::npos)
      << why;
  EXPECT_NE(r.rig->notReadyReason().find("0x605A:00"), std::string::npos) << r.rig->notReadyReason();
  const std::string log = canopen::formatBringUpLog(r.rig->master().node(1));
  EXPECT_NE(log.find("write 0x605A:00 = 0x9"), std::string::npos) << log;
  EXPECT_NE(log.find("aborted"), std::string::npos) << log;
}

}  // namespace
}  // namespace rrf::hw::test
