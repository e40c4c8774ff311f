#include "simdrive/virtual_can_rig.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rrf::hw::simdrive {

VirtualCanRig::VirtualCanRig(const VirtualCanRigConfig& config) : config_(config) {
  if (!(config.period_s > 0.0)) throw std::invalid_argument("virtual CAN rig: period must be > 0 s");
  if (config.nodes[0] == config.nodes[1])
    throw std::invalid_argument("virtual CAN rig: both drives on node " + std::to_string(config.nodes[0]));
  VirtualCanHubConfig hc;
  hc.endpoints = kFirstExtraEndpoint + config.extra_endpoints;
  hc.rx_capacity = config.rx_capacity;
  hc.tick_period_ns = static_cast<std::int64_t>(std::llround(config.period_s * 1e9));
  hub_ = std::make_unique<VirtualCanHub>(hc);
  for (Joint j : kAllJoints) {
    const std::size_t i = jointIndex(j);
    const AxisTwinParams& p = config.twin.axis(j);
    if (auto why = validateForRate(p, 1.0 / config.period_s))
      throw std::invalid_argument(std::string(jointName(j)) + ": " + *why);
    if (!config.with_drives) continue;
    SimDriveConfig dc;
    dc.node_id = config.nodes[i];
    dc.identity.supported_modes = config.supported_modes;
    dc.identity.rated_torque_mNm = config.rated_torque_mNm;
    dc.identity.factory_pdos_enabled = config.factory_pdos_enabled;
    dc.quirks = config.quirks;
    dc.quirks.jitter_seed = config.quirks.jitter_seed + i;
    dc.identity.serial = static_cast<std::uint32_t>(1 + i);
    dc.identity.cycle_period_us = static_cast<std::uint32_t>(std::llround(config.period_s * 1e6));
    // The same twin TwinRigIo would build for this axis: same parameters, same per-axis seed.
    drives_[i] = std::make_unique<SimCia402Drive>(hub_->endpoint(1 + i), dc,
                                                  std::make_unique<AxisTwin>(p, axisSeed(config.seed, j)));
  }
  clock_ = std::make_unique<HubClock>(*hub_);
}

std::array<InProcessPeer*, kJointCount + 1> VirtualCanRig::peers() noexcept {
  return {drives_[0].get(), drives_[1].get(), clock_.get()};  // null entries without drives
}

void VirtualCanRig::setGroundContact(bool in_contact) noexcept {
  for (auto& d : drives_)
    if (d) d->setGroundContact(in_contact);
}

void VirtualCanRig::groundContactSink(void* context, bool in_contact) noexcept {
  static_cast<VirtualCanRig*>(context)->setGroundContact(in_contact);
}

}  // namespace rrf::hw::simdrive
