#pragma once
// A rig of CiA 402 drives on a CAN bus, as the engine's RigIo with a lifecycle. It owns, as typed
// members, everything the rig is made of: the bus (a SocketCAN socket, or the in-process virtual hub
// with its simulated drives), the traffic tap between bus and master, and the CanRigIo (the CANopen
// master and one CiA 402 driver per joint). Members are destroyed master first, bus last.
//
// The lifecycle (engine/rig_io.hpp) outside the engine's cycle:
//   configure():  the bring-up. Runs the master's cycles itself, with nothing asked of the axes, until
//                 every drive sends process data (NMT reset communication, boot-up, SDO reads and the
//                 configuration, PDO mapping, NMT start), a drive is refused or fails, or the time is
//                 up; the reason names each drive's phase and carries the bring-up log. On a real bus
//                 the cycles are paced at the control period (the drives' deadlines are in time); on the
//                 virtual bus they run as fast as the machine allows (the drives run in lockstep).
//                 Configuring again (after a fault, a lost bus) resets the drives' communication and
//                 their faults.
//   activate():   the drives are still up and nothing is latched: the engine may arm.
//   deactivate(): the axes are asked for no power, and the master keeps cycling until no drive is in
//                 operation enabled (or a timeout): the drives are left disabled.
// Between configure() and the engine's first cycle the master is silent: the engine must start cycling
// at once (Engine::bringUpRig restarts its thread right after), well within the drives' RPDO deadline.
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "can/socket_can_bus.hpp"
#include "cia402/can_rig_io.hpp"
#include "engine/cycle_clock.hpp"
#include "engine/rig_io.hpp"
#include "rig/drive_config_file.hpp"
#include "rig/traffic_tap.hpp"

namespace rrf::hw {

namespace simdrive {
class VirtualCanRig;
}

struct CanRigLifecycleOptions {
  double bring_up_timeout_s = 20.0;   // configure() gives up after this long (in the master's clock)
  double power_down_timeout_s = 0.2;  // deactivate() waits this long for the drives to disable
  bool paced = false;                 // true on a real bus: configure's cycles keep the control period
};

class CanRig final : public RigIo {
 public:
  // The parts, built by makeRig (rig_factory.cpp) in this order: bus, tap on the bus, master on the tap.
  // socket_bus or virtual_rig is set (the one the tap reads from).
  CanRig(std::unique_ptr<SocketCanBus> socket_bus, std::shared_ptr<simdrive::VirtualCanRig> virtual_rig,
         std::unique_ptr<TrafficTap> tap, std::unique_ptr<cia402::CanRigIo> io, std::string description,
         const CanRigLifecycleOptions& options, std::optional<DriveConfigFile> drive_config = std::nullopt);
  ~CanRig() override;

  // Real-time safe: the CanRigIo's cycle.
  void read(RigReading& out) noexcept override { io_->read(out); }
  void write(const RigCommand& cmd) noexcept override { io_->write(cmd); }
  double transmissionRatio(Joint j) const noexcept override { return io_->transmissionRatio(j); }
  double motorTurnsPerJointTurn(Joint j) const noexcept override { return io_->motorTurnsPerJointTurn(j); }
  const char* describe() const noexcept override { return description_.c_str(); }
  bool ready() const noexcept override { return io_->ready(); }
  bool torqueApplied() const noexcept override { return io_->torqueApplied(); }
  // The drives that are not ready and why; after a failed configure(), also why it failed.
  std::string notReadyReason() const override;

  cia402::CanRigIo& canIo() noexcept { return *io_; }
  const cia402::CanRigIo& canIo() const noexcept { return *io_; }
  TrafficTap& tap() noexcept { return *tap_; }
  simdrive::VirtualCanRig* virtualRig() noexcept { return virtual_rig_.get(); }

  // Not while a loop cycles the rig. The latest bring-up of every drive, a step per line.
  std::string bringUpLog() const;
  // The drives as they identified themselves at bring-up (vendor, product, revision, serial per node).
  std::string identityText() const;
  // How long the latest bring-up took, in the master's clock.
  double bringUpS() const noexcept { return bring_up_s_; }
  // After a bring-up, for each drive the drive configuration gives an EDS for: what differs between
  // the EDS and the drive (identity, objects the rig reads and writes, limits), one line each, or one
  // line saying it matches. Said, not refused: a vendor's EDS is often a revision behind its firmware.
  const std::vector<std::string>& edsReport() const noexcept { return eds_report_; }

 protected:
  std::optional<std::string> onConfigure() override;
  std::optional<std::string> onActivate() override;
  std::optional<std::string> onDeactivate() override;

 private:
  // One cycle of the master with nothing asked of the axes, paced when the bus is real.
  void idleCycle();
  bool anyDriveFailed() const noexcept;
  bool anyDriveEnabled() const noexcept;
  void checkEds();

  // Declaration order is destruction order reversed: io_ (uses tap_) goes first, the bus last.
  std::unique_ptr<SocketCanBus> socket_bus_;
  std::shared_ptr<simdrive::VirtualCanRig> virtual_rig_;
  std::unique_ptr<TrafficTap> tap_;
  std::unique_ptr<cia402::CanRigIo> io_;
  std::string description_;
  CanRigLifecycleOptions options_;
  std::optional<DriveConfigFile> drive_config_;
  std::vector<std::string> eds_report_;
  RealTimeClock pace_clock_;
  std::int64_t next_pace_ns_ = 0;
  double bring_up_s_ = 0.0;
  mutable std::mutex failure_mutex_;  // non-real-time callers only
  std::string last_failure_;
};

}  // namespace rrf::hw
