#pragma once
// What the rig configuration says about one CiA 402 drive node, and what its bring-up learns from it.
// The drive's driver (cia402_drive.hpp) turns the configuration into the node's configuration script
// (drive_script.hpp); the generic master (canopen/canopen_master.hpp) runs it.
#include <array>
#include <cstddef>
#include <cstdint>

#include "canopen/cob_id.hpp"
#include "canopen/extra_sdo_write.hpp"

namespace rrf::hw::cia402 {

inline constexpr std::size_t kMaxDrives = 2;

struct DriveNodeConfig {
  canopen::NodeId node = 2;
  bool prefer_cyclic_sync_torque = true;  // CST (10); PT (4) when the drive has no CST
  // 0x6072, computed from the rated torque the drive reports: this much torque at the proximal pulley.
  double max_proximal_torque_Nm = 40.0;
  double gear_ratio = 8.0;                   // motor turns per proximal turn (for 0x6072)
  std::uint16_t rpdo_timeout_ms = 10;        // the command RPDO's event timer: the drive stops when commands stop
  std::int16_t abort_connection_option = 1;  // 0x6007 on a communication loss: 1 = fault signal
  // Which PDOs (1..4) carry the rig's layout (canopen/rig_pdo_layout.hpp): the command RPDO, the
  // feedback TPDO (statusword, position, torque; its first frame ends the start) and the joint TPDO.
  // Every other PDO of the drive is disabled. Two TPDO numbers must differ.
  std::uint8_t command_rpdo = 1;
  std::uint8_t feedback_tpdo = 1;
  std::uint8_t joint_tpdo = 2;
  // Vendor objects the rig configuration adds, written after the standard configuration, in order.
  canopen::ExtraSdoWrites extra_writes{};
};

// What the drive's bring-up read: 0x1000, 0x1018:1..4, 0x6502, 0x6076.
struct DriveIdentity {
  std::uint32_t device_type = 0;
  std::uint32_t vendor = 0, product = 0, revision = 0, serial = 0;
  std::uint32_t supported_modes = 0;
  std::uint32_t rated_torque_mNm = 0;
};

}  // namespace rrf::hw::cia402
