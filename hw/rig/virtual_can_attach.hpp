#pragma once
// The wiring between the in-process virtual CAN rig (simdrive/virtual_can_rig.hpp: a hub and two
// simulated drives) and the master's rig I/O (cia402::CanRigIo). It lives here, outside hw/simdrive,
// so that the simulated drives, the master's test oracle, depend on none of the master's code.
#include <memory>

#include "cia402/can_rig_io.hpp"
#include "simdrive/virtual_can_rig.hpp"

namespace rrf::hw {

// The CanRigIo configuration matching a virtual rig: the master at the config's rate, drives on its
// nodes, gear ratios, peak torques, encoder resolutions and transmission ratios from the twin params.
cia402::CanRigIoConfig canRigIoConfigFor(const simdrive::VirtualCanRigConfig& config);

// Registers the rig's peers (both drives, then the hub's clock) and its ground-contact sink with a
// CanRigIo built on rig->masterBus(), and hands the rig to it (keepAlive), so `rig` may be the only
// other owner.
void attachVirtualCanRig(const std::shared_ptr<simdrive::VirtualCanRig>& rig, cia402::CanRigIo& io);

}  // namespace rrf::hw
