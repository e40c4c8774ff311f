#include "rig/virtual_can_attach.hpp"

namespace rrf::hw {

cia402::CanRigIoConfig canRigIoConfigFor(const simdrive::VirtualCanRigConfig& config) {
  cia402::CanRigIoConfig c = cia402::defaultCanRigConfig(1.0 / config.period_s);
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    const AxisTwinParams& a = config.twin.axis(j);
    c.master.drives[i].node = config.nodes[i];
    c.master.drives[i].gear_ratio = a.drive.gear_ratio;
    c.master.drives[i].max_proximal_torque_Nm = a.drive.peak_torque_Nm;
    c.drives[i].scaling.rated_torque_mNm = static_cast<double>(config.rated_torque_mNm);
    c.drives[i].scaling.gear_ratio = a.drive.gear_ratio;
    c.drives[i].scaling.position_counts_per_rev = a.encoder.proximal_counts_per_rev;
    c.drives[i].scaling.joint_counts_per_rev = a.encoder.joint_counts_per_rev;
    c.transmission_ratio[i] = rrf::transmissionRatio(a);
  }
  return c;
}

void attachVirtualCanRig(const std::shared_ptr<simdrive::VirtualCanRig>& rig, cia402::CanRigIo& io) {
  for (InProcessPeer* p : rig->peers())
    if (p != nullptr) io.addPeer(*p);
  io.addGroundContactSink(&simdrive::VirtualCanRig::groundContactSink, rig.get());
  io.keepAlive(rig);
}

}  // namespace rrf::hw
