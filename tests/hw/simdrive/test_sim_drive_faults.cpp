// The simulated drive's error handling: heartbeat consumer timeout, RPDO deadline, the 0x6007 and
// 0x1029 reactions, and every fault-injection hook.
#include <gtest/gtest.h>

#include <thread>

#include "canopen/emcy.hpp"
#include "cia402/cia402_state.hpp"
#include "sim_drive_fixture.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::DriveCommandPdo;
using canopen::NmtState;
using State = DriveState;
using test::bytes;
using test::SimDriveFixture;
using B = std::vector<std::uint8_t>;
constexpr NodeId kNode = SimDriveFixture::kNode;
constexpr std::uint32_t kEmcyId = 0x80 + kNode;
constexpr DriveCommandPdo kRun{0x000F, 200, 3000};

std::vector<std::uint16_t> emcyCodes(const std::vector<CanFrame>& frames) {
  std::vector<std::uint16_t> out;
  for (const auto& f : frames)
    if (auto e = canopen::decodeEmergency(f); e && e->node == kNode) out.push_back(e->code);
  return out;
}

// A drive running in CST with the rig PDOs; the master (node 1) sends heartbeats every 20 ms when asked.
class RunningDrive {
 public:
  RunningDrive() { f.boot(); }
  void run(std::uint32_t consumer_ms = 0, std::int16_t abort_option = 1, std::uint8_t nmt_reaction = 0) {
    if (consumer_ms) {
      ASSERT_EQ(f.write({0x1016, 1}, (1u << 16) | consumer_ms, 4), 0u);
    }
    ASSERT_EQ(f.write(canopen::od::kAbortConnectionOption, static_cast<std::uint16_t>(abort_option), 2), 0u);
    ASSERT_EQ(f.write(canopen::od::kErrorBehaviourComm, nmt_reaction, 1), 0u);
    f.configureRigPdos();
    f.start();
    f.enable();
    ASSERT_EQ(f.drive->state(), State::OperationEnabled);
  }
  // n cycles of 1 ms; a master heartbeat every 20 ms when heartbeat is set. Returns every frame seen.
  std::vector<CanFrame> cycles(int n, bool heartbeat, bool rpdo = true) {
    std::vector<CanFrame> all;
    for (int i = 0; i < n; ++i) {
      if (heartbeat && (f.now_ns / 1'000'000) % 20 == 0) f.send(canopen::encodeHeartbeat(1, NmtState::Operational));
      auto out = f.cycle(rpdo ? std::optional<DriveCommandPdo>(kRun) : std::nullopt);
      all.insert(all.end(), out.begin(), out.end());
    }
    return all;
  }
  SimDriveFixture f;
};
class Running : public ::testing::Test, public RunningDrive {};

TEST_F(Running, HeartbeatConsumerStartsOnlyWithTheFirstHeartbeat) {
  run(100);
  cycles(500, false);  // the master never sent one: no monitoring, no fault
  EXPECT_EQ(f.drive->state(), State::OperationEnabled);
}

TEST_F(Running, HeartbeatTimeoutRaisesEmcy8130FaultsAndGoesPreOperational) {
  run(100);
  cycles(200, true);
  ASSERT_EQ(f.drive->state(), State::OperationEnabled);
  const std::int64_t last_hb = ((f.now_ns - 1) / 20'000'000) * 20'000'000;
  std::vector<CanFrame> seen;
  std::int64_t tripped_at = -1;
  for (int i = 0; i < 200 && tripped_at < 0; ++i) {
    auto out = cycles(1, false);
    seen.insert(seen.end(), out.begin(), out.end());
    if (f.drive->state() == State::Fault) tripped_at = f.now_ns - SimDriveFixture::kPeriodNs;
  }
  ASSERT_GE(tripped_at, 0);
  // Past the 100 ms consumer time, within one cycle of it.
  EXPECT_GT(tripped_at - last_hb, 100'000'000);
  EXPECT_LE(tripped_at - last_hb, 102'000'000);
  const auto emcy = SimDriveFixture::withId(seen, kEmcyId);
  ASSERT_EQ(emcy.size(), 1u);
  EXPECT_EQ(bytes(emcy[0]), (B{0x30, 0x81, 0x11, 0, 0, 0, 0, 0}));  // 0x8130, register: generic + communication
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kErrorCode), 0x8130u);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kErrorRegister) & 0x10u, 0x10u);
  EXPECT_EQ(f.drive->objects().raw({0x1003, 1}), 0x8130u);
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);  // 0x1029:1 = 0
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
}

TEST(SimDriveFaults, AbortConnectionOptionSelectsThe402Reaction) {
  struct Case {
    std::int16_t option;
    State after;
  };
  for (const Case c : {Case{0, State::OperationEnabled}, Case{2, State::SwitchOnDisabled},
                       Case{3, State::SwitchOnDisabled}, Case{1, State::Fault}}) {
    RunningDrive d;
    d.run(50, c.option, 1);  // 0x1029:1 = 1: no NMT change, so PDOs keep flowing
    d.cycles(60, true);
    d.cycles(100, false);
    EXPECT_EQ(d.f.drive->state(), c.after) << "0x6007 = " << c.option;
    EXPECT_EQ(d.f.drive->nmtState(), NmtState::Operational);
  }
}

TEST_F(Running, NmtReactionStoppedOnHeartbeatLoss) {
  run(50, 1, 2);
  cycles(60, true);
  cycles(100, false);
  EXPECT_EQ(f.drive->nmtState(), NmtState::Stopped);
  EXPECT_EQ(f.drive->state(), State::Fault);
}

TEST_F(Running, MasterBootUpSuspendsMonitoringUntilItsNextHeartbeat) {
  run(50);
  cycles(60, true);
  f.send(canopen::encodeHeartbeat(1, NmtState::BootUp));
  cycles(200, false);
  EXPECT_EQ(f.drive->state(), State::OperationEnabled);
}

TEST_F(Running, RpdoTimeoutRaisesEmcy8250AndTheReaction) {
  ASSERT_EQ(f.write({0x1400, 5}, 10, 2), 0u);  // RPDO1 deadline 10 ms
  run();
  cycles(50, false);
  ASSERT_EQ(f.drive->state(), State::OperationEnabled);
  const auto out = cycles(12, false, /*rpdo=*/false);
  EXPECT_EQ(emcyCodes(out), (std::vector<std::uint16_t>{0x8250}));
  EXPECT_EQ(f.drive->state(), State::Fault);
  EXPECT_EQ(f.drive->objects().raw(canopen::od::kErrorCode), 0x8250u);
  // SYNC keeps coming and the TPDOs still report the fault.
  const auto t1 = SimDriveFixture::withId(cycles(1, false, false), 0x180 + kNode);
  ASSERT_EQ(t1.size(), 1u);
  EXPECT_EQ(cia402::decodeState(canopen::decodeTpdo1(t1[0], kNode)->statusword), cia402::State::Fault);
}

TEST_F(Running, OverCurrentFaultsAtOnceAndResetClearsWithEmcy0000) {
  run();
  cycles(10, false);
  f.drive->injectOverCurrent();
  auto out = cycles(1, false);
  EXPECT_EQ(emcyCodes(out), (std::vector<std::uint16_t>{0x2310}));
  EXPECT_EQ(bytes(SimDriveFixture::withId(out, kEmcyId)[0]), (B{0x10, 0x23, 0x03, 0, 0, 0, 0, 0}));
  EXPECT_EQ(f.drive->state(), State::Fault);
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
  f.cycle(DriveCommandPdo{0x0000, 0, 3000});
  out = f.cycle(DriveCommandPdo{0x0080, 0, 3000});
  EXPECT_EQ(emcyCodes(out), (std::vector<std::uint16_t>{0x0000}));
  EXPECT_EQ(f.drive->state(), State::SwitchOnDisabled);
}

TEST_F(Running, EncoderFaultFreezesPositionAndBlocksTheResetWhileActive) {
  run();
  cycles(100, false);
  f.drive->setEncoderFault(true);
  auto out = cycles(1, false);
  EXPECT_EQ(emcyCodes(out), (std::vector<std::uint16_t>{0x7305}));
  EXPECT_EQ(f.drive->state(), State::Fault);
  const auto frozen = f.drive->objects().value(canopen::od::kJointPositionActual);
  cycles(50, false);  // the joint coasts on; the reading does not
  EXPECT_NE(f.drive->twin().truth().joint_velocity_rad_s, 0.0);
  EXPECT_EQ(f.drive->objects().value(canopen::od::kJointPositionActual), frozen);
  f.cycle(DriveCommandPdo{0x0000, 0, 3000});
  f.cycle(DriveCommandPdo{0x0080, 0, 3000});
  EXPECT_EQ(f.drive->state(), State::Fault);
  f.drive->setEncoderFault(false);
  f.cycle(DriveCommandPdo{0x0000, 0, 3000});
  f.cycle(DriveCommandPdo{0x0080, 0, 3000});
  EXPECT_EQ(f.drive->state(), State::SwitchOnDisabled);
  EXPECT_NE(f.drive->objects().value(canopen::od::kJointPositionActual), frozen);
}

TEST_F(Running, SilentHeartbeatKeepsThePdosFlowing) {
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 10, 2), 0u);
  run();
  auto out = cycles(50, false);
  EXPECT_EQ(SimDriveFixture::withId(out, 0x700 + kNode).size(), 5u);
  f.drive->setHeartbeatSilent(true);
  out = cycles(50, false);
  EXPECT_TRUE(SimDriveFixture::withId(out, 0x700 + kNode).empty());
  EXPECT_EQ(SimDriveFixture::withId(out, 0x180 + kNode).size(), 50u);
  EXPECT_EQ(f.drive->state(), State::OperationEnabled);
}

TEST_F(Running, PoweredOffSendsNothingAndBootsAfreshOnPowerOn) {
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 10, 2), 0u);
  run();
  cycles(100, false);
  f.drive->setPoweredOff(true);
  f.send(canopen::encodeSdoUpload(kNode, canopen::od::kDeviceType));
  const auto out = cycles(100, false);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
  f.drive->setPoweredOff(false);
  const auto back = f.service();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].id, 0x700u + kNode);
  EXPECT_EQ(bytes(back[0]), (B{0x00}));
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);
  EXPECT_EQ(f.read(canopen::od::kProducerHeartbeat), 0u);  // configuration lost
  EXPECT_EQ(f.read({0x1600, 0}), 1u);
  EXPECT_EQ(f.drive->state(), State::SwitchOnDisabled);
}

TEST_F(Running, RebootMidRunLosesTheConfiguration) {
  run();
  cycles(20, false);
  f.drive->injectReboot();
  const auto out = cycles(1, false);
  const auto boot = SimDriveFixture::withId(out, 0x700 + kNode);
  ASSERT_EQ(boot.size(), 1u);
  EXPECT_EQ(bytes(boot[0]), (B{0x00}));
  EXPECT_TRUE(SimDriveFixture::withId(out, 0x180 + kNode).empty());  // pre-operational: no PDOs
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);
  EXPECT_EQ(f.drive->state(), State::SwitchOnDisabled);
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
  EXPECT_EQ(f.read({0x1A00, 0}), 1u);  // default mapping again
  EXPECT_EQ(f.read(canopen::od::kModesOfOperation), 0u);
}

TEST_F(Running, DelayedTpdosArriveTheGivenNumberOfSyncsLate) {
  run();
  f.drive->setTpdoDelaySyncs(2);
  std::vector<std::int32_t> sent_joint;
  std::vector<std::int32_t> got_joint;
  for (int i = 0; i < 10; ++i) {
    auto out = f.cycle(kRun);
    sent_joint.push_back(static_cast<std::int32_t>(f.drive->objects().value(canopen::od::kJointPositionActual)));
    for (const auto& fr : SimDriveFixture::withId(out, 0x280 + kNode))
      got_joint.push_back(canopen::decodeTpdo2(fr, kNode)->joint_position_counts);
  }
  ASSERT_EQ(got_joint.size(), 8u);
  for (std::size_t i = 0; i < got_joint.size(); ++i) EXPECT_EQ(got_joint[i], sent_joint[i]) << i;
  f.drive->setTpdoDelaySyncs(0);
}

TEST_F(Running, HooksMayBeArmedFromAnotherThread) {
  run();
  std::thread t([&] {
    f.drive->setGroundContact(true);
    f.drive->setHeartbeatSilent(true);
    f.drive->injectOverCurrent();
  });
  for (int i = 0; i < 20; ++i) f.cycle(kRun);
  t.join();
  f.cycle(kRun);
  EXPECT_EQ(f.drive->state(), State::Fault);
  EXPECT_GE(f.drive->counters().emcys_sent, 1u);
}

}  // namespace
}  // namespace rrf::hw::simdrive

namespace rrf::hw::simdrive {
namespace {

TEST_F(Running, LeavingOperationalWhileEnabledDropsThePowerStage) {
  run();
  cycles(20, false);
  f.exchange(canopen::encodeNmt(canopen::NmtCommand::EnterPreOperational, kNode));
  EXPECT_EQ(f.drive->state(), State::SwitchOnDisabled);
  f.cycle(std::nullopt);  // SYNC still clocks the physics: without torque
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
}

TEST_F(Running, WhilePoweredOffTheJointCoastsByWallTime) {
  run();
  cycles(200, false);  // moving
  const double before = f.drive->twin().truth().joint_angle_rad;
  const double w = f.drive->twin().truth().joint_velocity_rad_s;
  ASSERT_GT(w, 0.0);
  f.drive->setPoweredOff(true);
  f.service();
  f.advance(50'000'000);  // 50 ms, no SYNC (nobody would get an answer)
  f.service();
  const auto& x = f.drive->twin().truth();
  EXPECT_GT(x.joint_angle_rad, before);  // it rolled on
  EXPECT_LT(x.joint_velocity_rad_s, w);  // friction slows it: no torque
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
}

}  // namespace
}  // namespace rrf::hw::simdrive
