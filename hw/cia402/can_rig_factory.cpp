#include "cia402/can_rig_factory.hpp"

#include "can/socket_can_bus.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/axis_twin.hpp"

namespace rrf::hw::cia402 {

CanRigIoConfig canRigConfigFor(const RigTwinParams& twin, double rate_hz) {
  CanRigIoConfig c = defaultCanRigConfig(rate_hz);
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    const AxisTwinParams& a = twin.axis(j);
    c.master.drives[i].gear_ratio = a.drive.gear_ratio;
    c.master.drives[i].max_proximal_torque_Nm = a.drive.peak_torque_Nm;
    c.drives[i].scaling.gear_ratio = a.drive.gear_ratio;
    c.drives[i].scaling.position_counts_per_rev = a.encoder.proximal_counts_per_rev;
    c.drives[i].scaling.joint_counts_per_rev = a.encoder.joint_counts_per_rev;
    c.transmission_ratio[i] = rrf::transmissionRatio(a);
  }
  return c;
}

namespace {
void forwardGroundContact(void* ctx, bool on) noexcept {
  for (simdrive::SimCia402Drive* d : *static_cast<std::array<simdrive::SimCia402Drive*, kJointCount>*>(ctx))
    if (d) d->setGroundContact(on);
}
}  // namespace

VirtualCanRig makeVirtualCanRig(const RigTwinParams& twin, std::uint64_t seed, double rate_hz,
                                const VirtualCanRigOptions& options) {
  VirtualCanHubConfig hc;
  hc.endpoints = 3 + options.extra_endpoints;
  hc.rx_capacity = options.rx_capacity;
  hc.tick_period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  auto hub = std::make_shared<VirtualCanHub>(hc);
  const CanRigIoConfig cfg = canRigConfigFor(twin, rate_hz);
  VirtualCanRig v;
  v.rig = std::make_unique<CanRigIo>(hub->endpoint(0), cfg);
  v.hub = hub.get();
  v.rig->keepAlive(hub);
  if (options.with_drives) {
    for (Joint j : kAllJoints) {
      const std::size_t i = jointIndex(j);
      simdrive::SimDriveConfig dc;
      dc.node_id = cfg.master.drives[i].node;
      dc.identity.supported_modes = options.supported_modes;
      dc.identity.serial = static_cast<std::uint32_t>(i + 1);
      auto d = std::make_shared<simdrive::SimCia402Drive>(hub->endpoint(1 + i), dc,
                                                          std::make_unique<AxisTwin>(twin.axis(j), axisSeed(seed, j)));
      v.drives[i] = d.get();
      v.rig->addPeer(*d);
      v.rig->keepAlive(d);
    }
    auto sinks = std::make_shared<std::array<simdrive::SimCia402Drive*, kJointCount>>(v.drives);
    v.rig->addGroundContactSink(&forwardGroundContact, sinks.get());
    v.rig->keepAlive(sinks);
  }
  auto clock = std::make_shared<VirtualHubClock>(*hub);
  v.rig->addPeer(*clock);
  v.rig->keepAlive(clock);
  return v;
}

SocketCanRigResult makeSocketCanRig(const std::string& iface, const CanRigIoConfig& config) {
  SocketCanRigResult out;
  auto opened = SocketCanBus::open(SocketCanOptions(iface));
  if (!opened.bus) {
    out.error = opened.error;
    return out;
  }
  std::shared_ptr<SocketCanBus> bus(std::move(opened.bus));
  out.rig = std::make_unique<CanRigIo>(*bus, config);
  out.rig->keepAlive(bus);
  return out;
}

}  // namespace rrf::hw::cia402
