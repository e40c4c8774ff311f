#pragma once
// One CiA 402 drive as an axis of the rig: the master's driver for the drive's node
// (canopen::NodeDriver). It gives the master the drive's configuration script (drive_script.hpp: the
// reads, the PDO remap, the mode, the rig configuration's extra writes) and decides from its reads; it
// takes the drive's process data (the feedback TPDO: statusword, proximal position, torque actual; the
// joint TPDO: joint position) and its EMCYs, turns them into an AxisReading, steps the controlword
// toward "operation enabled" while the engine wants power and down otherwise, and sends torque only
// when the drive reports operation enabled AND its mode display (0x6061, read over SDO once after each
// enable) equals the mode chosen at bring-up. Freshness is measured in time: a TPDO missing for
// stale_feedback_s (in the master's nominal clock, cycles x period) latches StaleFeedback, so the limit
// does not shrink with a faster loop (canopen/comm_deadlines.hpp).
// Real-time safe throughout, except construction.
#include <array>
#include <cstdint>
#include <span>

#include "canopen/canopen_master.hpp"
#include "canopen/node_driver.hpp"
#include "canopen/rig_pdo_layout.hpp"
#include "cia402/cia402_state.hpp"
#include "cia402/drive_node_config.hpp"
#include "cia402/drive_scaling.hpp"
#include "cia402/drive_script.hpp"
#include "engine/rig_io.hpp"

namespace rrf::hw::cia402 {

struct Cia402DriveConfig {
  DriveScaling scaling;  // rated_torque_mNm is replaced by the drive's 0x6076 once it has been read
  // Motor velocity = gear ratio x d(proximal angle)/dt through a first-order low-pass with this time constant
  // (the position is quantised and vibrates; the engine's standstill and speed checks want a calm signal).
  double velocity_filter_tau_s = 0.005;
  double stale_feedback_s = 0.110;         // the rig sets it from the period (commDeadlinesFor)
  std::uint32_t mode_recheck_cycles = 10;  // 0x6061 read again this often while it differs from 0x6060
  std::uint32_t fault_reset_cycles = 50;   // a requested fault reset gets this long before Fault latches
};

class Cia402Drive final : public canopen::NodeDriver {
 public:
  Cia402Drive() = default;
  Cia402Drive(const DriveNodeConfig& node, const Cia402DriveConfig& config, double period_s) noexcept;

  // canopen::NodeDriver, called by the master on the cycle (real-time safe).
  canopen::NodeId nodeId() const noexcept override { return node_.node; }
  const char* nodeKind() const noexcept override { return "drive"; }
  void buildScript(canopen::ConfigScript& script) noexcept override;
  bool onScriptRead(canopen::ConfigScript& script, std::size_t step, std::uint32_t value,
                    canopen::ScriptRefusal& why) noexcept override;
  std::span<const std::uint32_t> tpdoCobIds() const noexcept override { return tpdo_cob_ids_; }
  bool onTpdo(const CanFrame& f, std::int64_t now_ns) noexcept override;
  void onEmcy(const canopen::Emergency& e, std::int64_t now_ns) noexcept override;
  // This cycle's TPDOs: freshness, the drive's state; latches faults into the master.
  void onCycle(std::int64_t now_ns) noexcept override;

  // The rig's side. A new bring-up: forget the feedback, the mode check and what the last bring-up read.
  // fault_reset: reset a drive found in Fault. Real-time safe.
  void reset(bool fault_reset) noexcept;
  // The engine's view of this cycle (speed_limited: the statusword's internal-limit bit). ok/fault_detail
  // are left to the caller. Real-time safe.
  void fill(AxisReading& r) const noexcept;
  // Computes this cycle's command PDO and queues it with the master (sent if the node is operational).
  // allowed: no fault is latched for this drive or the bus. Real-time safe.
  void command(const AxisDrive& cmd, bool allowed) noexcept;

  const DriveNodeConfig& nodeConfig() const noexcept { return node_; }
  const DriveIdentity& identity() const noexcept { return bring_up_.identity; }
  canopen::OperationMode mode() const noexcept { return bring_up_.mode; }  // chosen at bring-up
  std::uint32_t commandCobId() const noexcept { return command_cob_id_; }
  State state() const noexcept { return rt_.state; }
  std::uint16_t statusword() const noexcept { return rt_.statusword; }
  bool haveFeedback() const noexcept { return rt_.have_feedback; }
  std::int8_t modeDisplay() const noexcept { return rt_.mode_display; }
  bool modeVerified() const noexcept { return rt_.mode_verified; }
  bool torquePermitted() const noexcept { return rt_.torque_permitted; }
  const canopen::DriveCommandPdo& lastCommand() const noexcept { return rt_.last_cmd; }
  const DriveScaling& scaling() const noexcept { return config_.scaling; }
  std::uint64_t staleCycles() const noexcept { return rt_.stale_total; }

 private:
  // Everything a new bring-up forgets.
  struct Runtime {
    State state = State::Unknown;
    std::uint16_t statusword = 0;
    bool have_feedback = false;
    bool have_joint = false;
    std::int32_t position_counts = 0;
    std::int32_t joint_counts = 0;
    std::int16_t torque_permille = 0;
    double velocity_rad_s = 0.0;
    std::uint32_t cycles_since_tpdo1 = 0;
    std::uint32_t cycles_since_tpdo2 = 0;
    double joint_interval_s = 0.0;
    std::uint32_t missing1 = 0, missing2 = 0;
    std::uint64_t stale_total = 0;
    bool fault_reset_requested = false;
    std::uint32_t fault_reset_age = 0;
    bool reset_phase = false;
    bool mode_verified = false;
    std::int8_t mode_display = 0;
    std::uint32_t mode_read_wait = 0;
    bool torque_permitted = false;
    canopen::DriveCommandPdo last_cmd{};
    // This cycle's process data, as the master handed it over (onTpdo), consumed by onCycle().
    bool feedback_new = false, joint_new = false;
    canopen::DriveFeedbackPdo1 feedback{};
    canopen::DriveFeedbackPdo2 joint{};
  };

  DriveNodeConfig node_{};
  Cia402DriveConfig config_{};
  double period_s_ = 1e-3;
  std::uint32_t stale_after_cycles_ = 110;       // the first whole cycle count beyond stale_feedback_s
  std::array<std::uint32_t, 2> tpdo_cob_ids_{};  // the feedback TPDO (ends the start), the joint TPDO
  std::uint32_t command_cob_id_ = 0;
  DriveBringUp bring_up_{};
  Runtime rt_{};
};

}  // namespace rrf::hw::cia402
