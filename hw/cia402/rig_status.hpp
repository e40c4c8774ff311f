#pragma once
// A snapshot of the CAN rig for the status panel, the CLI and tests: per drive the NMT and CiA 402
// states, mode, identity, last emergency, bring-up phase and failure reason; the bus state, counters,
// frames per cycle and the computed bus load of the PDO layout. Plain data (trivially copyable) so the
// cycle can publish it through a seqlock (CanRigIo::status()) without any lock.
#include <array>
#include <cstdint>

#include "can/bus_timing.hpp"
#include "can/can_bus.hpp"
#include "canopen/canopen_master.hpp"
#include "canopen/comm_deadlines.hpp"
#include "cia402/cia402_state.hpp"
#include "cia402/drive_node_config.hpp"

namespace rrf::hw::cia402 {

struct DriveStatus {
  std::uint8_t node = 0;
  canopen::BringUpPhase phase = canopen::BringUpPhase::NotStarted;
  bool nmt_known = false;
  canopen::NmtState nmt = canopen::NmtState::BootUp;
  State state = State::Unknown;
  std::uint16_t statusword = 0;
  std::int8_t mode_requested = 0;  // 0x6060 chosen at bring-up (10 CST, 4 PT)
  std::int8_t mode_display = 0;    // 0x6061 as last read
  bool mode_verified = false;
  bool torque_permitted = false;
  std::int16_t torque_cmd_permille = 0;  // last command RPDO
  std::uint32_t speed_limit_rpm = 0;
  std::uint16_t controlword = 0;
  DriveIdentity identity{};
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_emcy_register = 0;
  std::uint64_t emcy_count = 0;
  std::uint64_t tpdo_frames = 0;
  std::uint64_t stale_cycles = 0;
  std::uint32_t fault_detail = 0;  // packIoFault; 0 = none
  std::array<char, 160> reason{};  // why it failed or faulted, in words; empty when fine
};

struct RigStatus {
  std::uint64_t cycle = 0;
  std::int64_t now_ns = 0;  // the master clock (cycle x period)
  bool ready = false;       // every drive operational, no fault: the engine may arm
  bool bring_up_requested = false;
  std::array<DriveStatus, kMaxDrives> drives{};
  std::uint8_t drive_count = 0;
  BusState bus_state = BusState::Active;
  std::uint32_t bus_fault_detail = 0;
  BusCounters bus{};
  canopen::MasterCounters master{};
  std::uint32_t tx_frames_last_cycle = 0;
  std::uint32_t rx_frames_last_cycle = 0;
  // What the drives are configured to send every cycle: the rig's PDO layout + SYNC, plus every PDO a
  // drive refused to disable (counted as an 8-byte frame per cycle), at the configured bitrate and rate.
  BusLoad layout_load{};
  std::uint8_t undisabled_pdos = 0;                  // PDOs of the drives that may still send besides the layout's
  canopen::CommDeadlines deadlines{};                // the rig's deadlines, in ms (comm_deadlines.hpp)
  std::array<canopen::EmcyRecord, 8> recent_emcy{};  // oldest first
  std::uint8_t recent_emcy_count = 0;
};

}  // namespace rrf::hw::cia402
