// The in-process digital twin over CAN: the same twins as TwinRigIo (parameters and per-axis seeds),
// the master's CanRigIo bringing the two simulated drives up, torque reaching the joints, the ground
// contact forwarded, and the loop delay the CAN path adds (exactly one period).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/twin_rig_io.hpp"
#include "rig/rig_factory.hpp"
#include "sim_drive_fixture.hpp"
#include "simdrive/virtual_can_rig.hpp"

namespace rrf::hw::simdrive {
namespace {

RigTwinParams quietRig() {
  RigTwinParams p;
  for (Joint j : kAllJoints) {
    AxisTwinParams& a = p.axis(j);
    a.encoder.joint_noise_rad = 0.0;
    a.encoder.proximal_noise_rad = 0.0;
    a.drift.friction_scale_sd = 0.0;
    a.drift.offset_sd_Nm = 0.0;
    a.drift.initial_scale_sd = 0.0;
    a.ccm.offset_T0_Nm = 0.0;
  }
  return p;
}

RigCommand command(bool power, double torque_Nm, bool contact = false) {
  RigCommand c;
  for (auto& a : c.axes) {
    a.power_enabled = power;
    a.torque_cmd_Nm = torque_Nm;
    a.speed_limit_motor_rad_s = 300.0;
  }
  c.ground_contact = contact;
  return c;
}

// Runs idle cycles until the rig is ready and then powered cycles until both drives stream torque.
// The rig as the executables build it (hw::makeRig) from a VirtualCanRigConfig's twin, seed and period.
BuiltRig viaFactory(const VirtualCanRigConfig& cfg) {
  RigSpec spec;
  spec.kind = RigKind::VirtualCan;
  spec.twin = cfg.twin;
  spec.seed = cfg.seed;
  spec.rate_hz = 1.0 / cfg.period_s;
  return makeRig(spec);
}

void bringUp(cia402::CanRigIo& io, VirtualCanRig& vr) {
  RigReading r;
  int k = 0;
  for (; k < 2000 && !io.ready(); ++k) {
    io.read(r);
    io.write(command(false, 0.0));
  }
  ASSERT_TRUE(io.ready()) << io.status().drives[0].reason.data();
  for (int i = 0; i < 50; ++i) {
    io.read(r);
    io.write(command(true, 0.0));
  }
  for (Joint j : kAllJoints) {
    ASSERT_EQ(vr.drive(j).state(), DriveState::OperationEnabled) << jointName(j);
    ASSERT_EQ(vr.drive(j).objects().value(canopen::od::kModesOfOperationDisplay), 10);
  }
}

TEST(VirtualCanRig, DrivesRunTheSameTwinsAsTheInProcessRig) {
  VirtualCanRigConfig cfg;  // the calibrated twin with its noise and drift
  cfg.seed = 42;
  VirtualCanRig vr(cfg);
  TwinRigIo twin(cfg.twin, cfg.seed, cfg.period_s);
  EXPECT_EQ(vr.hub().endpointCount(), 3u);
  for (Joint j : kAllJoints) {
    EXPECT_EQ(vr.drive(j).nodeId(), j == Joint::Ankle ? 2 : 3);
    AxisTwin a = vr.drive(j).twin();
    AxisTwin b = twin.axis(j);
    EXPECT_EQ(a.frictionScale(), b.frictionScale());
    for (int i = 0; i < 10; ++i) {  // the same noise stream
      const AxisMeasurement ma = a.read();
      const AxisMeasurement mb = b.read();
      EXPECT_EQ(ma.joint_angle_rad, mb.joint_angle_rad);
      EXPECT_EQ(ma.proximal_angle_rad, mb.proximal_angle_rad);
    }
    EXPECT_EQ(vr.drive(j).scaling().gear_ratio, cfg.twin.axis(j).drive.gear_ratio);
  }
}

TEST(VirtualCanRig, MasterBringsBothDrivesUpAndTorqueMovesTheJoints) {
  VirtualCanRigConfig cfg;
  BuiltRig built = viaFactory(cfg);
  cia402::CanRigIo* io = built.can;
  VirtualCanRig* vr = built.virtual_rig;
  ASSERT_TRUE(vr);
  bringUp(*io, *vr);
  RigReading r;
  for (int i = 0; i < 300; ++i) {
    io->read(r);
    io->write(command(true, 1.0));
  }
  for (Joint j : kAllJoints) {
    EXPECT_TRUE(r.axes[jointIndex(j)].ok) << jointName(j);
    EXPECT_GT(r.axes[jointIndex(j)].joint_angle_rad, 0.01) << jointName(j);
    EXPECT_NEAR(vr->drive(j).torqueCommandNm(), 1.0, vr->drive(j).scaling().proximalTorqueNmPerPermille());
  }
  // The ground contact reaches the drives.
  for (int i = 0; i < 5; ++i) {
    io->read(r);
    io->write(command(true, 1.0, true));
  }
  for (Joint j : kAllJoints) EXPECT_NE(vr->drive(j).lastLoadTorqueNm(), 0.0) << jointName(j);
  io->read(r);
  io->write(command(true, 1.0, false));
  io->read(r);
  io->write(command(true, 1.0, false));
  for (Joint j : kAllJoints) EXPECT_EQ(vr->drive(j).lastLoadTorqueNm(), 0.0) << jointName(j);
}

// The CAN path's readings are the in-process twin's readings one period later, exactly: the drive
// samples at SYNC k (before applying command k), the master reads that TPDO in cycle k+1.
TEST(VirtualCanRig, AddsExactlyOnePeriodOfLoopDelay) {
  VirtualCanRigConfig cfg;
  cfg.twin = quietRig();
  BuiltRig built = viaFactory(cfg);
  cia402::CanRigIo* io = built.can;
  VirtualCanRig* vr = built.virtual_rig;
  bringUp(*io, *vr);
  ASSERT_EQ(vr->drive(Joint::Ankle).twin().truth().joint_angle_rad, 0.0);  // still at rest
  TwinRigIo twin(cfg.twin, cfg.seed, cfg.period_s);
  constexpr int kN = 200;
  std::vector<RigReading> can(kN), in(kN);
  for (int k = 0; k < kN; ++k) {
    const double torque = k < 100 ? 2.0 : -1.0;  // per mille exact: 100 and -50 (ankle), 67 -> rounded (MTP)
    io->read(can[static_cast<std::size_t>(k)]);
    twin.read(in[static_cast<std::size_t>(k)]);
    io->write(command(true, torque));
    twin.write(command(true, torque));
  }
  // Ankle: 2 N m = 100 per mille of 2.5 N m x 8 exactly, so the twins integrate the same input.
  const std::size_t a = jointIndex(Joint::Ankle);
  int moved_at_can = -1;
  int moved_at_in = -1;
  for (int k = 0; k < kN; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (moved_at_can < 0 && can[i].axes[a].proximal_angle_rad != 0.0) moved_at_can = k;
    if (moved_at_in < 0 && in[i].axes[a].proximal_angle_rad != 0.0) moved_at_in = k;
    if (k + 1 < kN) {
      EXPECT_NEAR(can[i + 1].axes[a].joint_angle_rad, in[i].axes[a].joint_angle_rad, 1e-12) << k;
      EXPECT_NEAR(can[i + 1].axes[a].proximal_angle_rad, in[i].axes[a].proximal_angle_rad, 1e-12) << k;
    }
  }
  ASSERT_GT(moved_at_in, 0);
  EXPECT_EQ(moved_at_can - moved_at_in, 1);
  EXPECT_GT(in[kN - 100].axes[a].joint_angle_rad, 0.0);
}

TEST(VirtualCanRig, RefusesParametersTheTwinCannotRun) {
  VirtualCanRigConfig cfg;
  cfg.nodes = {4, 4};
  EXPECT_THROW(VirtualCanRig{cfg}, std::invalid_argument);
  cfg.nodes = {2, 3};
  cfg.period_s = 1e-6;  // 1 MHz: the 0.5 ms command delay does not fit the twin's 64-period history
  EXPECT_THROW(VirtualCanRig{cfg}, std::invalid_argument);
}

// The simulated drives build their shoes and CCM wear from the twin's parameters, as TwinRigIo does:
// same touchdown count (initial_cycles carried over), same softening factor, the wear law on their twins.
TEST(VirtualCanRig, DrivesTakeTheirShoeAndWearFromTheTwinParameters) {
  VirtualCanRigConfig cfg;
  cfg.twin = quietRig();
  for (Joint j : kAllJoints) {
    AxisTwinParams& a = cfg.twin.axis(j);
    a.shoe.softening_loss_fraction = 0.3;
    a.shoe.softening_cycles = 4.0;
    a.shoe.initial_cycles = 9;
    a.wear.friction_rise_per_krad = 0.01;
    a.wear.initial_travel_rad = 500.0;
  }
  BuiltRig built = viaFactory(cfg);
  cia402::CanRigIo* io = built.can;
  VirtualCanRig* vr = built.virtual_rig;
  ASSERT_TRUE(vr);
  TwinRigIo twin(cfg.twin, cfg.seed, cfg.period_s);
  for (Joint j : kAllJoints) {
    EXPECT_EQ(vr->drive(j).shoe().cycles(), 9u) << jointName(j);
    EXPECT_EQ(vr->drive(j).shoe().stiffnessFactor(), twin.shoe(j).stiffnessFactor()) << jointName(j);
    EXPECT_DOUBLE_EQ(vr->drive(j).twin().wearScale(), 1.005) << jointName(j);
  }
  bringUp(*io, *vr);
  RigReading r, rt;
  for (int contact = 0; contact < 3; ++contact)
    for (int k = 0; k < 40; ++k) {
      const RigCommand c = command(true, 0.5, k < 20);
      io->read(r);
      io->write(c);
      twin.read(rt);
      twin.write(c);
    }
  for (Joint j : kAllJoints) {
    const ShoeModel& s = vr->drive(j).shoe();
    EXPECT_EQ(s.cycles(), 12u) << jointName(j);
    EXPECT_EQ(s.touchdownsThisRun(), 3u) << jointName(j);
    EXPECT_EQ(s.cycles(), twin.shoe(j).cycles()) << jointName(j);
    EXPECT_EQ(s.stiffnessFactor(), twin.shoe(j).stiffnessFactor()) << jointName(j);
    EXPECT_EQ(s.stiffnessFactor(), shoeSofteningFactor(cfg.twin.axis(j).shoe, 12.0)) << jointName(j);
    const AxisTwin& t = vr->drive(j).twin();
    EXPECT_GT(t.proximalTravelRad(), 500.0) << jointName(j);
    EXPECT_EQ(t.wearScale(), AxisTwin::wearScaleFor(cfg.twin.axis(j).wear, t.proximalTravelRad())) << jointName(j);
  }
}

}  // namespace
}  // namespace rrf::hw::simdrive
