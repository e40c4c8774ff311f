#pragma once
// The digital twin over CAN, in process: a VirtualCanHub with the master's endpoint (0), one
// SimCia402Drive per joint (endpoints 1 = ankle, 2 = MTP; nodes 2 and 3 by default, as
// cia402::defaultCanRigConfig expects, the master being node 1) and optional extra endpoints (a sniffer,
// a traffic logger, a fault-injecting test). Each drive runs an AxisTwin built exactly as TwinRigIo
// builds its axes (same RigTwinParams, same per-axis seed axisSeed(seed, joint)), so the CAN path and
// the in-process twin see the same plant and the same noise; the ground/shoe contact is forwarded to
// both drives, whose shoes are each axis's AxisTwinParams::shoe.
//
// The one place that builds a rig from it is hw::makeRig (rig/rig_factory.hpp, RigKind::VirtualCan);
// the wiring to the master's CanRigIo lives beside it (rig/virtual_can_attach.hpp), so the simulated
// drives stay independent of the master's code:
//   auto vr = std::make_shared<VirtualCanRig>(cfg);
//   cia402::CanRigIo io(master bus, hw::canRigIoConfigFor(cfg));
//   hw::attachVirtualCanRig(vr, io);  // addPeer(ankle), addPeer(MTP), addPeer(hub clock), ground sink, keepAlive
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "can/in_process_peer.hpp"
#include "can/virtual_can_bus.hpp"
#include "simdrive/sim_cia402_drive.hpp"
#include "twin/twin_params.hpp"

namespace rrf::hw::simdrive {

struct VirtualCanRigConfig {
  RigTwinParams twin{};
  std::uint64_t seed = 1;
  double period_s = 1e-3;                       // the engine's cycle; the drives' default 0x60C2 and the hub's tick
  std::array<NodeId, kJointCount> nodes{2, 3};  // ankle, MTP
  // 0x6502 of both drives (tests clear the torque bits to get a drive that cannot do torque mode).
  std::uint32_t supported_modes = canopen::kSupportsCyclicSyncTorque | canopen::kSupportsProfileTorque;
  std::uint32_t rated_torque_mNm = 2500;
  bool factory_pdos_enabled = false;  // DriveIdentity::factory_pdos_enabled of both drives
  SimDriveQuirks quirks{};            // of both drives (each draws its own jitter from its seed)
  bool with_drives = true;            // false: the hub alone, nobody answers (the "no drive" case)
  std::size_t extra_endpoints = 0;    // endpoints 3, 4, ... for observers
  std::size_t rx_capacity = 1024;     // frames per endpoint ring
};

class VirtualCanRig {
 public:
  static constexpr std::size_t kMasterEndpoint = 0;
  static constexpr std::size_t kFirstExtraEndpoint = 1 + kJointCount;

  explicit VirtualCanRig(const VirtualCanRigConfig& config);
  VirtualCanRig(const VirtualCanRig&) = delete;
  VirtualCanRig& operator=(const VirtualCanRig&) = delete;

  VirtualCanHub& hub() noexcept { return *hub_; }
  CanBus& masterBus() noexcept { return hub_->endpoint(kMasterEndpoint); }
  CanBus& extraEndpoint(std::size_t i) { return hub_->endpoint(kFirstExtraEndpoint + i); }
  // Only with drives (VirtualCanRigConfig::with_drives); drivePtr() is null without.
  SimCia402Drive& drive(Joint j) noexcept { return *drives_[jointIndex(j)]; }
  const SimCia402Drive& drive(Joint j) const noexcept { return *drives_[jointIndex(j)]; }
  SimCia402Drive* drivePtr(Joint j) noexcept { return drives_[jointIndex(j)].get(); }
  NodeId nodeId(Joint j) const noexcept { return config_.nodes[jointIndex(j)]; }
  const VirtualCanRigConfig& config() const noexcept { return config_; }

  // The peers a master must service after its frames each cycle, in this order: the two drives, then
  // the hub's clock (ticks the hub so its delay faults and time stamps follow the master's cycle).
  std::array<InProcessPeer*, kJointCount + 1> peers() noexcept;

  // Any thread. The leg mechanism holds the foot on the ground: both drives apply the ground/shoe load.
  void setGroundContact(bool in_contact) noexcept;
  // A ground-contact sink for the master's rig I/O (context = this VirtualCanRig). Real-time safe.
  static void groundContactSink(void* context, bool in_contact) noexcept;

 private:
  class HubClock final : public InProcessPeer {
   public:
    explicit HubClock(VirtualCanHub& hub) noexcept : hub_(hub) {}
    void service(std::int64_t) noexcept override { hub_.tick(); }

   private:
    VirtualCanHub& hub_;
  };

  VirtualCanRigConfig config_;
  std::unique_ptr<VirtualCanHub> hub_;
  std::array<std::unique_ptr<SimCia402Drive>, kJointCount> drives_;
  std::unique_ptr<HubClock> clock_;
};

}  // namespace rrf::hw::simdrive
