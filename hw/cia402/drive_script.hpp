#pragma once
// The configuration script of a CiA 402 drive node (docs/canopen-cia402.md sections 1.2 and 2.6),
// what the generic master runs between the drive's boot-up and its NMT start:
//   reads: 0x1000 (must name profile 402), 0x1018:1..4 identity (2..4 optional), 0x6502 supported
//          modes (CST bit 9, else PT bit 3, else refused naming the modes offered), 0x6076 rated torque
//          (must be > 0);
//   writes: 0x1017 producer heartbeat, 0x1016:1 consumer of the master's heartbeat, 0x1029:1, 0x6007,
//          the remap of the command RPDO and the two feedback TPDOs (COB-ID invalid, map sub0 = 0,
//          entries, sub0 = count, transmission type 1, the RPDO's event timer, COB-ID valid), every other
//          PDO disabled, 0x60C2 = {1, -3} (from the cycle period), 0x6072 max torque (from 0x6076),
//          0x6060 = 10 (or 4, from 0x6502);
//   then the rig configuration's extra writes (DriveNodeConfig::extra_writes), in order.
// Real-time safe (fixed arrays, arithmetic and snprintf into fixed buffers).
#include <array>
#include <cstddef>
#include <cstdint>

#include "canopen/canopen_master.hpp"
#include "canopen/config_script.hpp"
#include "canopen/node_driver.hpp"
#include "canopen/object_ids.hpp"
#include "canopen/rig_pdo_layout.hpp"
#include "cia402/drive_node_config.hpp"

namespace rrf::hw::cia402 {

// The rig layout's PDOs as the drive configuration numbers them: command RPDO, feedback TPDO, joint TPDO.
std::array<canopen::PdoMapping, 3> drivePdos(const DriveNodeConfig& d) noexcept;

// What the reads decided.
struct DriveBringUp {
  DriveIdentity identity{};
  canopen::OperationMode mode = canopen::OperationMode::None;
};

void buildDriveScript(canopen::ConfigScript& script, const DriveNodeConfig& d,
                      const canopen::CanopenMasterConfig& master) noexcept;
// Step step of script, a read, answered value: keeps it in out and patches the writes that depend on it
// (0x6060 from 0x6502, 0x6072 from 0x6076); false with why filled in refuses the drive.
bool applyDriveRead(canopen::ConfigScript& script, std::size_t step, std::uint32_t value, const DriveNodeConfig& d,
                    DriveBringUp& out, canopen::ScriptRefusal& why) noexcept;

}  // namespace rrf::hw::cia402
