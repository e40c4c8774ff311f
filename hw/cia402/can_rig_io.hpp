#pragma once
// The rig's two axes through CiA 402 drives on a CAN bus: the engine's RigIo over the generic
// CanopenMaster with one Cia402Drive as the driver of each drive's node (ankle = drive 0, MTP = drive 1).
// The master runs NMT, SYNC, heartbeats, EMCY and each node's configuration script; the drivers say
// what the script is and what the process data mean (canopen/node_driver.hpp, cia402_drive.hpp).
//
// Cycle k (master clock now = k x period: nominal time, like the engine's, so runs under the engine's
// simulated clock are deterministic and independent of the machine's speed):
//   read():  drain the bus (the TPDOs that answered SYNC k-1, SDO answers, heartbeats, EMCYs, error
//            frames), run the bring-up and the timeouts, update the drives (the master calls each
//            driver's per-cycle update at the end of its receive()), fill the reading;
//            an axis reads ok = false with fault_detail = packIoFault(kind, code) on a latched fault
//            (heartbeat loss, EMCY, bus-off, SDO timeout, reboot, no drive, stale feedback, Fault state),
//            or DriveNotReady while its bring-up runs; publish the status snapshot.
//   write(): the command RPDO per drive, SYNC, the master's heartbeat when due, pending NMT/SDO frames, then service
//            every in-process peer (simulated drives, the virtual hub's clock) at now.
// Faults are latched until a re-bring-up (requestBringUp()), which is honoured only while the engine
// asks no axis for power (idle or faulted).
#include <array>
#include <atomic>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "can/can_bus.hpp"
#include "can/in_process_peer.hpp"
#include "can/virtual_can_bus.hpp"
#include "canopen/canopen_master.hpp"
#include "canopen/comm_deadlines.hpp"
#include "cia402/cia402_drive.hpp"
#include "cia402/rig_status.hpp"
#include "cia402/seqlock.hpp"
#include "engine/rig_io.hpp"

namespace rrf::hw::cia402 {

// The master's settings and the drive nodes it runs (drive 0 = ankle, drive 1 = MTP).
struct CanRigMasterConfig : canopen::CanopenMasterConfig {
  std::size_t drive_count = 2;
  std::array<DriveNodeConfig, kMaxDrives> drives{DriveNodeConfig{2}, DriveNodeConfig{3}};
};

struct CanRigIoConfig {
  CanRigMasterConfig master;  // cycle_period_s = the engine's
  std::array<Cia402DriveConfig, kJointCount> drives{};
  std::array<double, kJointCount> transmission_ratio{3.0, 1.5};  // proximal turns per joint turn
  double bitrate_bps = 1'000'000.0;                              // for the bus-load figure
  canopen::CommDeadlines deadlines{};  // what applyCommDeadlines() set (shown in the Rig dock)
};

// Sets every deadline of the master and the drives (RPDO event timer, stale feedback, heartbeats)
// from d, and keeps d for display.
void applyCommDeadlines(CanRigIoConfig& c, const canopen::CommDeadlines& d) noexcept;

// The default rig: drives on nodes 2 (ankle) and 3 (MTP), master node 1, the twin's gear ratios and
// encoder resolutions, CST at the engine's rate.
CanRigIoConfig defaultCanRigConfig(double rate_hz = 1000.0);

class CanRigIo final : public RigIo {
 public:
  static constexpr std::size_t kMaxPeers = 8;

  // bus must outlive this object (or be handed over with keepAlive()).
  CanRigIo(CanBus& bus, const CanRigIoConfig& config);

  // Set-up (not real-time, before the engine runs): in-process nodes serviced at the end of write(),
  // in the order added; objects this rig must keep alive (the hub, the simulated drives).
  void addPeer(InProcessPeer& peer);
  void keepAlive(std::shared_ptr<void> object) { keep_alive_.push_back(std::move(object)); }
  // The engine's ground-contact flag goes to fn(context, in_contact) every write() (a simulated rig's
  // drives apply the ground load; a real rig's leg mechanism needs nothing). fn must be real-time safe.
  using GroundContactFn = void (*)(void* context, bool in_contact) noexcept;
  void addGroundContactSink(GroundContactFn fn, void* context);

  void read(RigReading& out) noexcept override;
  void write(const RigCommand& cmd) noexcept override;
  double transmissionRatio(Joint j) const noexcept override { return config_.transmission_ratio[jointIndex(j)]; }
  // The drive's gear ratio (its scaling, the rig configuration) x the transmission ratio.
  double motorTurnsPerJointTurn(Joint j) const noexcept override {
    return config_.drives[jointIndex(j)].scaling.gear_ratio * config_.transmission_ratio[jointIndex(j)];
  }
  const char* describe() const noexcept override { return description_.data(); }
  const CanRigIoConfig& config() const noexcept { return config_; }

  // Any thread. A consistent snapshot, published every cycle.
  RigStatus status() const noexcept { return status_.load(); }
  // Any thread. Every drive operational and no fault latched (the engine may arm).
  bool ready() const noexcept override { return ready_.load(std::memory_order_acquire); }
  // Any thread. Every drive asked for power takes torque (operation enabled, mode display confirmed),
  // and at least one is asked.
  bool torqueApplied() const noexcept override { return torque_applied_.load(std::memory_order_acquire); }
  // Any thread, not real-time: each drive that is not ready, with its phase and reason.
  std::string notReadyReason() const override;
  // Any thread. Restart the bring-up of every drive (reset communication, reconfigure, fault reset) at
  // the next cycle in which no axis is asked for power.
  void requestBringUp() noexcept { bring_up_request_.store(true, std::memory_order_release); }

  // Loop thread only (tests, diagnostics). master().node(i) is drive i's node (bring-up log, SDO client).
  const canopen::CanopenMaster& master() const noexcept { return master_; }
  const Cia402Drive& drive(Joint j) const noexcept { return drives_[jointIndex(j)]; }
  std::int64_t nowNs() const noexcept { return static_cast<std::int64_t>(cycle_) * period_ns_; }
  std::uint64_t cycle() const noexcept { return cycle_; }

 private:
  void publish() noexcept;
  void computeLoad(std::size_t extra_pdos) noexcept;
  static std::array<Cia402Drive, kJointCount> makeDrives(const CanRigIoConfig& config);

  CanRigIoConfig config_;
  std::array<Cia402Drive, kJointCount> drives_;  // before the master, which holds pointers to them
  std::array<canopen::NodeDriver*, kJointCount> driver_ptrs_;
  canopen::CanopenMaster master_;
  std::array<InProcessPeer*, kMaxPeers> peers_{};
  std::size_t peer_count_ = 0;
  std::array<std::pair<GroundContactFn, void*>, kMaxPeers> ground_sinks_{};
  std::size_t ground_sink_count_ = 0;
  std::vector<std::shared_ptr<void>> keep_alive_;
  std::array<char, 64> description_{};
  std::int64_t period_ns_;
  std::uint64_t cycle_ = 0;
  bool started_ = false;
  bool power_requested_ = false;
  std::array<bool, kJointCount> last_power_{};
  BusLoad layout_load_{};
  std::size_t extra_pdos_ = 0;
  RigStatus scratch_{};
  Seqlock<RigStatus> status_;
  std::atomic<bool> ready_{false};
  std::atomic<bool> torque_applied_{false};
  std::atomic<bool> bring_up_request_{false};
};

// Ticks a virtual hub once per cycle (its delay faults and time stamps follow the master clock). Add it
// as the last peer.
class VirtualHubClock final : public InProcessPeer {
 public:
  explicit VirtualHubClock(VirtualCanHub& hub) noexcept : hub_(hub) {}
  void service(std::int64_t) noexcept override { hub_.tick(); }

 private:
  VirtualCanHub& hub_;
};

}  // namespace rrf::hw::cia402
