#pragma once
// One CiA 402 drive as an axis of the rig, on the master side: decodes the drive's process data
// (TPDO1: statusword, proximal position, torque actual; TPDO2: joint position) into an AxisReading,
// steps the controlword toward "operation enabled" while the engine wants power and down otherwise,
// and sends torque only when the drive reports operation enabled AND its mode display (0x6061, read
// over SDO once after each enable) equals the mode chosen at bring-up. Freshness is measured in time:
// a TPDO missing for stale_feedback_s (in the master's nominal clock, cycles x period) latches
// StaleFeedback, so the limit does not shrink with a faster loop (canopen/comm_deadlines.hpp).
// Real-time safe throughout.
#include <cstdint>

#include "canopen/canopen_master.hpp"
#include "cia402/cia402_state.hpp"
#include "cia402/drive_scaling.hpp"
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

class Cia402Drive {
 public:
  Cia402Drive() = default;
  Cia402Drive(const Cia402DriveConfig& config, double period_s) noexcept;

  // A new bring-up: forget the feedback and the mode check. fault_reset: reset a drive found in Fault.
  void reset(bool fault_reset) noexcept;
  // After the master's receive(): takes this cycle's TPDOs of drive i, checks freshness and the drive's
  // state, latches faults into the master. Real-time safe.
  void update(canopen::CanopenMaster& master, std::size_t i) noexcept;
  // The engine's view of this cycle (speed_limited: the statusword's internal-limit bit). ok/fault_detail
  // are left to the caller.
  void fill(AxisReading& r) const noexcept;
  // This cycle's RPDO1. allowed: no fault is latched for this drive or the bus. Real-time safe.
  canopen::DriveCommandPdo command(const AxisDrive& cmd, canopen::CanopenMaster& master, std::size_t i,
                                   bool allowed) noexcept;

  State state() const noexcept { return state_; }
  std::uint16_t statusword() const noexcept { return statusword_; }
  bool haveFeedback() const noexcept { return have_feedback_; }
  std::int8_t modeDisplay() const noexcept { return mode_display_; }
  bool modeVerified() const noexcept { return mode_verified_; }
  bool torquePermitted() const noexcept { return torque_permitted_; }
  const canopen::DriveCommandPdo& lastCommand() const noexcept { return last_cmd_; }
  const DriveScaling& scaling() const noexcept { return config_.scaling; }
  std::uint64_t staleCycles() const noexcept { return stale_total_; }

 private:
  Cia402DriveConfig config_{};
  double period_s_ = 1e-3;
  std::uint32_t stale_after_cycles_ = 110;  // the first whole cycle count beyond stale_feedback_s
  State state_ = State::Unknown;
  std::uint16_t statusword_ = 0;
  bool have_feedback_ = false;
  bool have_joint_ = false;
  std::int32_t position_counts_ = 0;
  std::int32_t joint_counts_ = 0;
  std::int16_t torque_permille_ = 0;
  double velocity_rad_s_ = 0.0;
  std::uint32_t cycles_since_tpdo1_ = 0;
  std::uint32_t cycles_since_tpdo2_ = 0;
  double joint_interval_s_ = 0.0;
  std::uint32_t missing1_ = 0, missing2_ = 0;
  std::uint64_t stale_total_ = 0;
  bool fault_reset_requested_ = false;
  std::uint32_t fault_reset_age_ = 0;
  bool reset_phase_ = false;
  bool mode_verified_ = false;
  std::int8_t mode_display_ = 0;
  std::uint32_t mode_read_wait_ = 0;
  bool torque_permitted_ = false;
  canopen::DriveCommandPdo last_cmd_{};
};

}  // namespace rrf::hw::cia402
