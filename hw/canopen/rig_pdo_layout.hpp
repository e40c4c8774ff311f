#pragma once
// The process data this rig exchanges with each drive every SYNC: layout "B" of
// docs/canopen-cia402.md section 3, chosen because the paper's speed limit (Eq. 10) changes
// every cycle and so must travel with the torque:
//   RPDO1 (0x200+n, 8 B, transmission type 1): controlword U16 | target torque I16 (per mille of
//         rated torque) | max motor speed U32 (rpm)
//   TPDO1 (0x180+n, 8 B, type 1): statusword U16 | position actual I32 | torque actual I16 (per mille)
//   TPDO2 (0x280+n, 4 B, type 1): joint position (0x60E4:1) I32
// Two drives + SYNC = 7 frames per cycle: 649 us nominal / 785 us worst case of a 1 ms cycle at
// 1 Mbit/s. Velocity is not sent: the master differentiates the position (saves 4 bytes per drive).
// Both the CiA 402 drive's driver (which configures the mapping over SDO) and the simulated drive use
// this file. The PDO numbers are the defaults: a drive configuration may carry the same mappings in
// other PDOs (rigPdoNumbered, and the ...Pdo codecs that take a COB-ID).
#include <array>
#include <cstdint>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"
#include "canopen/object_ids.hpp"

namespace rrf::hw::canopen {

// A mapping entry as written to 0x16xx/0x1Axx: index << 16 | sub << 8 | bit length.
constexpr std::uint32_t mappingEntry(ObjectAddress a, std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(a.index) << 16) | (static_cast<std::uint32_t>(a.sub) << 8) | bits;
}

struct PdoMapping {
  FunctionCode function;  // Rpdo1, Tpdo1, Tpdo2
  std::uint8_t number;    // 0-based: RPDO1 -> comm 0x1400, map 0x1600
  std::uint8_t transmission_type;
  std::uint8_t count;
  std::array<std::uint32_t, 4> entries;
  std::uint8_t bytes() const noexcept {
    unsigned bits = 0;
    for (std::uint8_t i = 0; i < count; ++i) bits += entries[i] & 0xFFu;
    return static_cast<std::uint8_t>(bits / 8);
  }
};

constexpr PdoMapping kRpdo1{
    FunctionCode::Rpdo1,
    0,
    1,
    3,
    {mappingEntry(od::kControlword, 16), mappingEntry(od::kTargetTorque, 16), mappingEntry(od::kMaxMotorSpeed, 32), 0}};
constexpr PdoMapping kTpdo1{
    FunctionCode::Tpdo1,
    0,
    1,
    3,
    {mappingEntry(od::kStatusword, 16), mappingEntry(od::kPositionActual, 32), mappingEntry(od::kTorqueActual, 16), 0}};
constexpr PdoMapping kTpdo2{FunctionCode::Tpdo2, 1, 1, 1, {mappingEntry(od::kJointPositionActual, 32), 0, 0, 0}};
constexpr std::array<PdoMapping, 3> kRigPdos{kRpdo1, kTpdo1, kTpdo2};

// m carried by PDO k (1..4) of the same direction instead: the function code and number follow.
constexpr PdoMapping rigPdoNumbered(PdoMapping m, unsigned k) noexcept {
  const bool rpdo = m.function == FunctionCode::Rpdo1 || m.function == FunctionCode::Rpdo2 ||
                    m.function == FunctionCode::Rpdo3 || m.function == FunctionCode::Rpdo4;
  m.function = rpdo ? rpdoFunction(k) : tpdoFunction(k);
  m.number = static_cast<std::uint8_t>(pdoNumber(m.function) - 1);
  return m;
}

struct DriveCommandPdo {
  std::uint16_t controlword = 0;
  std::int16_t target_torque_permille = 0;
  std::uint32_t max_motor_speed_rpm = 0;
};
struct DriveFeedbackPdo1 {
  std::uint16_t statusword = 0;
  std::int32_t position_counts = 0;
  std::int16_t torque_actual_permille = 0;
};
struct DriveFeedbackPdo2 {
  std::int32_t joint_position_counts = 0;
};

// The layout's three PDOs on any COB-ID (the drive configuration's PDO numbers); real-time safe.
CanFrame encodeCommandPdo(std::uint32_t cob_id, const DriveCommandPdo& p) noexcept;
std::optional<DriveFeedbackPdo1> decodeFeedbackPdo1(const CanFrame& f, std::uint32_t cob_id) noexcept;
std::optional<DriveFeedbackPdo2> decodeFeedbackPdo2(const CanFrame& f, std::uint32_t cob_id) noexcept;

// The default numbers: RPDO1, TPDO1, TPDO2 of node.
CanFrame encodeRpdo1(NodeId node, const DriveCommandPdo& p) noexcept;
CanFrame encodeTpdo1(NodeId node, const DriveFeedbackPdo1& p) noexcept;
CanFrame encodeTpdo2(NodeId node, const DriveFeedbackPdo2& p) noexcept;
// Each checks the COB-ID and that the length equals the mapping's (a wrong length is what a drive
// reports as EMCY 0x8210); std::nullopt otherwise.
std::optional<DriveCommandPdo> decodeRpdo1(const CanFrame& f, NodeId node) noexcept;
std::optional<DriveFeedbackPdo1> decodeTpdo1(const CanFrame& f, NodeId node) noexcept;
std::optional<DriveFeedbackPdo2> decodeTpdo2(const CanFrame& f, NodeId node) noexcept;

}  // namespace rrf::hw::canopen
