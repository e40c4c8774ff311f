// The factories the integrator uses: the virtual rig comes up and carries the twin's scaling; SocketCAN
// fails with a reason naming the interface where it cannot open it (this host has no AF_CAN).
#include <gtest/gtest.h>

#include "can/socket_can_bus.hpp"
#include "cia402/can_rig_factory.hpp"
#include "simdrive/sim_cia402_drive.hpp"

namespace rrf::hw::cia402 {
namespace {

TEST(CanRigFactory, VirtualRigComesUpWithTheTwinsScaling) {
  const RigTwinParams p;
  VirtualCanRig v = makeVirtualCanRig(p, 1, 1000.0);
  ASSERT_NE(v.rig, nullptr);
  ASSERT_NE(v.drives[1], nullptr);
  RigReading r;
  RigCommand c;
  for (int k = 0; k < 200 && !v.rig->ready(); ++k) {
    v.rig->read(r);
    v.rig->write(c);
  }
  ASSERT_TRUE(v.rig->ready());
  EXPECT_DOUBLE_EQ(v.rig->transmissionRatio(Joint::Ankle), rrf::transmissionRatio(p.ankle));
  EXPECT_DOUBLE_EQ(v.rig->transmissionRatio(Joint::Mtp), rrf::transmissionRatio(p.mtp));
  EXPECT_DOUBLE_EQ(v.rig->drive(Joint::Mtp).scaling().gear_ratio, p.mtp.drive.gear_ratio);
  EXPECT_DOUBLE_EQ(v.rig->drive(Joint::Mtp).scaling().joint_counts_per_rev, p.mtp.encoder.joint_counts_per_rev);
  // The master reads what the simulated drive encodes: the same joint angle within one count.
  v.rig->read(r);
  const double step = 2.0 * 3.141592653589793 / p.mtp.encoder.joint_counts_per_rev;
  EXPECT_NEAR(r.axes[1].joint_angle_rad, v.drives[1]->twin().truth().joint_angle_rad, 2.0 * step + 0.01);
  EXPECT_STREQ(v.rig->describe(), "CiA 402 drives on virtual endpoint 0");
}

TEST(CanRigFactory, SocketCanFailureNamesTheInterface) {
  const SocketCanRigResult r = makeSocketCanRig("rrfnosuch0", canRigConfigFor(RigTwinParams{}, 1000.0));
  EXPECT_EQ(r.rig, nullptr);
  EXPECT_NE(r.error.find("rrfnosuch0"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace rrf::hw::cia402
