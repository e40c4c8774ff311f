// The simulated drive's CiA 402 state machine (every transition of docs/canopen-cia402.md section
// 2.1/2.2, quick stop, the fault-reset edge), mode display, the torque path and its limits, and the physics through it.
#include <gtest/gtest.h>

#include <cmath>

#include "canopen/emcy.hpp"
#include "cia402/cia402_state.hpp"
#include "cia402/drive_scaling.hpp"
#include "sim_drive_fixture.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::DriveCommandPdo;
using State = DriveState;
using test::SimDriveFixture;
constexpr NodeId kNode = SimDriveFixture::kNode;

// Drives the state machine through the controlword over SDO (the FSA steps at every service).
class Fsa {
 public:
  explicit Fsa(SimDriveConfig cfg = {}) : f(cfg) { f.boot(); }
  void cw(std::uint16_t w) { EXPECT_EQ(f.write(canopen::od::kControlword, w, 2), 0u); }
  void reach(State s) {
    switch (s) {
      case State::SwitchOnDisabled:
        break;
      case State::ReadyToSwitchOn:
        cw(0x06);
        break;
      case State::SwitchedOn:
        cw(0x06);
        cw(0x07);
        break;
      case State::OperationEnabled:
        cw(0x06);
        cw(0x07);
        cw(0x0F);
        break;
      case State::QuickStopActive:
        EXPECT_EQ(f.write({0x605A, 0}, 6, 2), 0u);  // stay in quick stop active when done
        reach(State::OperationEnabled);
        cw(0x02);
        break;
      case State::Fault:
        cw(0x00);
        f.drive->injectOverCurrent();
        f.service();
        f.service();
        break;
      default:
        FAIL() << "no path to " << driveStateName(s);
    }
    ASSERT_EQ(f.drive->state(), s) << driveStateName(s);
  }
  SimDriveFixture f;
};

struct Row {
  State from;
  std::uint16_t controlword;
  State to;
  const char* transition;
};

TEST(SimDriveFsa, EveryTransitionOfTheControlwordTable) {
  const Row rows[] = {
      {State::SwitchOnDisabled, 0x0006, State::ReadyToSwitchOn, "2"},
      {State::SwitchOnDisabled, 0x0007, State::SwitchOnDisabled, "none: switch on needs ready"},
      {State::SwitchOnDisabled, 0x000F, State::SwitchOnDisabled, "none"},
      {State::SwitchOnDisabled, 0x0086, State::SwitchOnDisabled, "none: bit 7 set is no command"},
      {State::ReadyToSwitchOn, 0x0007, State::SwitchedOn, "3"},
      {State::ReadyToSwitchOn, 0x000F, State::OperationEnabled, "3+4"},
      {State::ReadyToSwitchOn, 0x0000, State::SwitchOnDisabled, "7 (disable voltage)"},
      {State::ReadyToSwitchOn, 0x0002, State::SwitchOnDisabled, "7 (quick stop)"},
      {State::SwitchedOn, 0x000F, State::OperationEnabled, "4"},
      {State::SwitchedOn, 0x0006, State::ReadyToSwitchOn, "6"},
      {State::SwitchedOn, 0x0000, State::SwitchOnDisabled, "10 (disable voltage)"},
      {State::SwitchedOn, 0x0002, State::SwitchOnDisabled, "10 (quick stop)"},
      {State::OperationEnabled, 0x0007, State::SwitchedOn, "5"},
      {State::OperationEnabled, 0x0006, State::ReadyToSwitchOn, "8"},
      {State::OperationEnabled, 0x0000, State::SwitchOnDisabled, "9"},
      {State::OperationEnabled, 0x0002, State::QuickStopActive, "11"},
      {State::QuickStopActive, 0x000F, State::OperationEnabled, "16"},
      {State::QuickStopActive, 0x0000, State::SwitchOnDisabled, "12 (disable voltage)"},
      {State::Fault, 0x0080, State::SwitchOnDisabled, "15 (rising edge of bit 7)"},
      {State::Fault, 0x000F, State::Fault, "none: only a reset leaves Fault"},
  };
  for (const Row& r : rows) {
    Fsa m;
    m.reach(r.from);
    m.cw(r.controlword);
    EXPECT_EQ(m.f.drive->state(), r.to) << "transition " << r.transition << " from " << driveStateName(r.from)
                                        << " with 0x" << std::hex << r.controlword;
  }
}

TEST(SimDriveFsa, StatuswordOfEveryStateDecodesToIt) {
  for (State s : {State::SwitchOnDisabled, State::ReadyToSwitchOn, State::SwitchedOn, State::OperationEnabled,
                  State::QuickStopActive, State::Fault}) {
    Fsa m;
    m.reach(s);
    const std::uint16_t sw = m.f.drive->statusword();
    // The master decodes the oracle's statusword to the same state (its own tables, compared by name).
    EXPECT_STREQ(cia402::stateName(cia402::decodeState(sw)), driveStateName(s)) << " 0x" << std::hex << sw;
    EXPECT_EQ(m.f.read(canopen::od::kStatusword), sw);
    EXPECT_NE(sw & cia402::statusword::kRemote, 0);
  }
  Fsa m;
  EXPECT_EQ(m.f.drive->statusword(), 0x0240);
  m.reach(State::ReadyToSwitchOn);
  EXPECT_EQ(m.f.drive->statusword(), 0x0231);
}

TEST(SimDriveFsa, FaultResetNeedsARisingEdgeAndOnlyActsInFault) {
  Fsa m;
  m.cw(0x0080);  // bit 7 high before the fault: no edge later
  m.f.drive->injectOverCurrent();
  m.f.service();
  m.f.service();
  ASSERT_EQ(m.f.drive->state(), State::Fault);
  m.cw(0x0080);
  m.cw(0x0086);
  EXPECT_EQ(m.f.drive->state(), State::Fault);
  m.cw(0x0000);
  m.cw(0x0080);  // the edge
  EXPECT_EQ(m.f.drive->state(), State::SwitchOnDisabled);
  EXPECT_EQ(m.f.read(canopen::od::kErrorCode), 0u);
  EXPECT_EQ(m.f.read(canopen::od::kErrorRegister), 0u);
}

TEST(SimDriveFsa, QuickStopRampsTheTorqueToZeroThenSwitchOnDisabled) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  ASSERT_EQ(f.write(canopen::od::kTorqueSlope, 100000, 4), 0u);  // 100 per mille per 1 ms period
  f.start();
  f.enable();
  for (int i = 0; i < 10; ++i) f.cycle(DriveCommandPdo{0x000F, 500, 3000});
  ASSERT_EQ(f.drive->torqueDemandPermille(), 500);
  f.cycle(DriveCommandPdo{0x0002, 500, 3000});
  EXPECT_EQ(f.drive->state(), State::QuickStopActive);
  EXPECT_EQ(f.drive->torqueDemandPermille(), 400);
  std::vector<int> ramp;
  for (int i = 0; i < 6 && f.drive->state() == State::QuickStopActive; ++i) {
    f.cycle(DriveCommandPdo{0x0002, 500, 3000});
    ramp.push_back(f.drive->torqueDemandPermille());
  }
  EXPECT_EQ(ramp, (std::vector<int>{300, 200, 100, 0}));  // switch on disabled once the ramp is done
  EXPECT_EQ(f.drive->state(), State::SwitchOnDisabled);
}

TEST(SimDriveFsa, ModeDisplayFollowsOnlyInOperationEnabledAndOnlySupportedModes) {
  SimDriveFixture f;
  f.boot();
  ASSERT_EQ(f.write(canopen::od::kModesOfOperation, 10, 1), 0u);
  ASSERT_EQ(f.write(canopen::od::kControlword, 0x06, 2), 0u);
  ASSERT_EQ(f.write(canopen::od::kControlword, 0x07, 2), 0u);
  EXPECT_EQ(f.read(canopen::od::kModesOfOperationDisplay), 0u);
  ASSERT_EQ(f.write(canopen::od::kControlword, 0x0F, 2), 0u);
  EXPECT_EQ(f.read(canopen::od::kModesOfOperationDisplay), 10u);
  EXPECT_NE(f.drive->statusword() & 0x1000, 0);  // CST: following the target
  ASSERT_EQ(f.write(canopen::od::kModesOfOperation, 4, 1), 0u);
  f.service();
  EXPECT_EQ(f.read(canopen::od::kModesOfOperationDisplay), 4u);
  ASSERT_EQ(f.write(canopen::od::kModesOfOperation, 8, 1), 0u);  // CSP: not in 0x6502
  f.service();
  EXPECT_EQ(f.read(canopen::od::kModesOfOperationDisplay), 0u);
}

TEST(SimDriveTorque, TorqueOnlyInOperationEnabledAndInATorqueMode) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  f.start();
  const double per = f.drive->scaling().proximalTorqueNmPerPermille();
  // Ready to switch on / switched on: a target is ignored.
  f.cycle(DriveCommandPdo{0x0006, 400, 3000});
  f.cycle(DriveCommandPdo{0x0007, 400, 3000});
  f.cycle(DriveCommandPdo{0x0007, 400, 3000});
  EXPECT_EQ(f.drive->state(), State::SwitchedOn);
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
  // Operation enabled without a mode: still nothing.
  f.cycle(DriveCommandPdo{0x000F, 400, 3000});
  f.cycle(DriveCommandPdo{0x000F, 400, 3000});
  EXPECT_EQ(f.drive->state(), State::OperationEnabled);
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
  // CST: the torque follows at once.
  ASSERT_EQ(f.write(canopen::od::kModesOfOperation, 10, 1), 0u);
  f.cycle(DriveCommandPdo{0x000F, 400, 3000});
  EXPECT_DOUBLE_EQ(f.drive->torqueCommandNm(), 400 * per);
  EXPECT_DOUBLE_EQ(per, 2500e-6 * 8.0);  // rated torque x gear ratio per 1000 per mille
  EXPECT_NEAR(f.drive->speedLimitMotorRadS(), 3000.0 * 2.0 * std::numbers::pi / 60.0, 1e-9);
  // Disable operation: zero at once.
  f.cycle(DriveCommandPdo{0x0007, 400, 3000});
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
}

TEST(SimDriveTorque, DriveWithoutTorqueModesNeverMakesTorque) {
  SimDriveConfig cfg;
  cfg.identity.supported_modes = 1u << 7;  // CSP only
  SimDriveFixture f(cfg);
  f.boot();
  EXPECT_EQ(f.read(canopen::od::kSupportedDriveModes), 0x80u);
  f.configureRigPdos();
  f.start();
  f.enable(10);
  EXPECT_EQ(f.drive->state(), State::OperationEnabled);
  EXPECT_EQ(f.read(canopen::od::kModesOfOperationDisplay), 0u);
  for (int i = 0; i < 5; ++i) f.cycle(DriveCommandPdo{0x000F, 500, 3000});
  EXPECT_EQ(f.drive->torqueCommandNm(), 0.0);
}

TEST(SimDriveTorque, CstClampsToTheLimitsAddsTheOffsetAndFlagsTheInternalLimit) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  ASSERT_EQ(f.write(canopen::od::kMaxTorque, 1500, 2), 0u);
  ASSERT_EQ(f.write({0x60E0, 0}, 1000, 2), 0u);
  ASSERT_EQ(f.write({0x60E1, 0}, 2000, 2), 0u);
  f.start();
  f.enable();
  f.cycle(DriveCommandPdo{0x000F, 5000, 3000});
  EXPECT_EQ(f.drive->torqueDemandPermille(), 1000);  // min(0x6072, 0x60E0)
  EXPECT_NE(f.drive->statusword() & cia402::statusword::kInternalLimit, 0);
  f.cycle(DriveCommandPdo{0x000F, -5000, 3000});
  EXPECT_EQ(f.drive->torqueDemandPermille(), -1500);  // min(0x6072, 0x60E1)
  f.cycle(DriveCommandPdo{0x000F, 200, 3000});
  EXPECT_EQ(f.drive->torqueDemandPermille(), 200);
  EXPECT_EQ(f.drive->statusword() & cia402::statusword::kInternalLimit, 0);
  ASSERT_EQ(f.write({0x60B2, 0}, 50, 2), 0u);
  f.cycle(DriveCommandPdo{0x000F, 200, 3000});
  EXPECT_EQ(f.drive->torqueDemandPermille(), 250);
  EXPECT_EQ(f.read({0x6074, 0}), 250u);
}

TEST(SimDriveTorque, ProfileTorqueRampsAtTheSlopeAndReportsTargetReached) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  ASSERT_EQ(f.write(canopen::od::kTorqueSlope, 100000, 4), 0u);  // 100 per mille per ms
  f.start();
  f.enable(4);
  ASSERT_EQ(f.read(canopen::od::kModesOfOperationDisplay), 4u);
  std::vector<int> ramp;
  for (int i = 0; i < 6; ++i) {
    f.cycle(DriveCommandPdo{0x000F, 450, 3000});
    ramp.push_back(f.drive->torqueDemandPermille());
    EXPECT_EQ((f.drive->statusword() & cia402::statusword::kTargetReached) != 0, ramp.back() == 450);
  }
  EXPECT_EQ(ramp, (std::vector<int>{100, 200, 300, 400, 450, 450}));
  // Halt (bit 8) ramps back to zero.
  f.cycle(DriveCommandPdo{0x010F, 450, 3000});
  EXPECT_EQ(f.drive->torqueDemandPermille(), 350);
}

// Physics through the drive.
TEST(SimDrivePhysics, ZeroTorqueAndFootAtRestNothingMoves) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  f.start();
  f.enable();
  for (int i = 0; i < 2000; ++i) f.cycle(DriveCommandPdo{0x000F, 0, 3000});
  EXPECT_EQ(f.drive->twin().truth().joint_angle_rad, 0.0);
  EXPECT_EQ(f.drive->twin().truth().proximal_angle_rad, 0.0);
  EXPECT_EQ(f.drive->objects().value(canopen::od::kPositionActual), 0);
  EXPECT_EQ(f.drive->objects().value(canopen::od::kJointPositionActual), 0);
}

TEST(SimDrivePhysics, ConstantCstTorqueAcceleratesTheJointInItsDirection) {
  for (int sign : {+1, -1}) {
    SimDriveFixture f;
    f.boot();
    f.configureRigPdos();
    f.start();
    f.enable();
    for (int i = 0; i < 200; ++i) f.cycle(DriveCommandPdo{0x000F, static_cast<std::int16_t>(sign * 150), 6000});
    const auto& x = f.drive->twin().truth();
    EXPECT_GT(sign * x.joint_velocity_rad_s, 0.5) << sign;
    EXPECT_GT(sign * x.joint_angle_rad, 0.02) << sign;
    EXPECT_GT(sign * f.drive->objects().value(canopen::od::kJointPositionActual), 0) << sign;
  }
}

TEST(SimDrivePhysics, MaxMotorSpeedHoldsTheMotorNearTheLimit) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  f.start();
  f.enable();
  // 1000 per mille = 20 N m at the pulley would run the free axis far past 1000 rpm.
  constexpr std::uint32_t kLimitRpm = 1000;
  double worst_rpm = 0.0;
  for (int i = 0; i < 2000; ++i) {
    f.cycle(DriveCommandPdo{0x000F, 1000, kLimitRpm});
    const double rpm = cia402::DriveScaling::rpmFromRadS(f.drive->twin().truth().proximal_velocity_rad_s *
                                                         f.drive->twin().plant().params().drive.gear_ratio);
    if (i > 500) worst_rpm = std::max(worst_rpm, rpm);
  }
  // As the twin's own speed-limit test: settles just under the limit, never far above it.
  EXPECT_LT(worst_rpm, kLimitRpm * 1.005);
  EXPECT_GT(worst_rpm, kLimitRpm * 0.95);
  EXPECT_NE(f.drive->statusword() & cia402::statusword::kInternalLimit, 0);
  const auto rpm_reported = f.drive->objects().value(canopen::od::kVelocityActual);
  EXPECT_NEAR(static_cast<double>(rpm_reported), worst_rpm, 0.05 * kLimitRpm);
}

TEST(SimDrivePhysics, GroundContactLoadsTheJoint) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  f.start();
  f.enable();
  for (int i = 0; i < 50; ++i) f.cycle(DriveCommandPdo{0x000F, 100, 6000});
  f.drive->setGroundContact(true);
  f.cycle(DriveCommandPdo{0x000F, 100, 6000});
  f.cycle(DriveCommandPdo{0x000F, 100, 6000});
  // The joint moves on from its touchdown angle: the ground pushes back (load of the same sign).
  EXPECT_GT(f.drive->lastLoadTorqueNm(), 0.0);
  f.drive->setGroundContact(false);
  f.cycle(DriveCommandPdo{0x000F, 100, 6000});
  EXPECT_EQ(f.drive->lastLoadTorqueNm(), 0.0);
}

}  // namespace
}  // namespace rrf::hw::simdrive
