#include "canopen/rig_pdo_layout.hpp"

#include <optional>

#include "canopen/sdo_codec.hpp"

namespace rrf::hw::canopen {

namespace {
bool plainDataFrame(const CanFrame& f) noexcept { return !f.isError() && !f.isRtr() && !f.isExtended(); }
}  // namespace

CanFrame encodeRpdo1(NodeId node, const DriveCommandPdo& p) noexcept {
  return encodeCommandPdo(cobId(FunctionCode::Rpdo1, node), p);
}

CanFrame encodeCommandPdo(std::uint32_t cob_id, const DriveCommandPdo& p) noexcept {
  CanFrame f;
  f.id = cob_id;
  f.len = kRpdo1.bytes();
  writeLe(&f.data[0], p.controlword, 2);
  writeLe(&f.data[2], static_cast<std::uint16_t>(p.target_torque_permille), 2);
  writeLe(&f.data[4], p.max_motor_speed_rpm, 4);
  return f;
}

CanFrame encodeTpdo1(NodeId node, const DriveFeedbackPdo1& p) noexcept {
  CanFrame f;
  f.id = cobId(FunctionCode::Tpdo1, node);
  f.len = kTpdo1.bytes();
  writeLe(&f.data[0], p.statusword, 2);
  writeLe(&f.data[2], static_cast<std::uint32_t>(p.position_counts), 4);
  writeLe(&f.data[6], static_cast<std::uint16_t>(p.torque_actual_permille), 2);
  return f;
}

CanFrame encodeTpdo2(NodeId node, const DriveFeedbackPdo2& p) noexcept {
  CanFrame f;
  f.id = cobId(FunctionCode::Tpdo2, node);
  f.len = kTpdo2.bytes();
  writeLe(&f.data[0], static_cast<std::uint32_t>(p.joint_position_counts), 4);
  return f;
}

std::optional<DriveCommandPdo> decodeRpdo1(const CanFrame& f, NodeId node) noexcept {
  if (!plainDataFrame(f) || f.id != cobId(FunctionCode::Rpdo1, node) || f.len != kRpdo1.bytes()) return std::nullopt;
  DriveCommandPdo p;
  p.controlword = static_cast<std::uint16_t>(readLe(&f.data[0], 2));
  p.target_torque_permille = static_cast<std::int16_t>(signExtend(readLe(&f.data[2], 2), 2));
  p.max_motor_speed_rpm = readLe(&f.data[4], 4);
  return p;
}

std::optional<DriveFeedbackPdo1> decodeTpdo1(const CanFrame& f, NodeId node) noexcept {
  return decodeFeedbackPdo1(f, cobId(FunctionCode::Tpdo1, node));
}

std::optional<DriveFeedbackPdo1> decodeFeedbackPdo1(const CanFrame& f, std::uint32_t cob_id) noexcept {
  if (!plainDataFrame(f) || f.id != cob_id || f.len != kTpdo1.bytes()) return std::nullopt;
  DriveFeedbackPdo1 p;
  p.statusword = static_cast<std::uint16_t>(readLe(&f.data[0], 2));
  p.position_counts = signExtend(readLe(&f.data[2], 4), 4);
  p.torque_actual_permille = static_cast<std::int16_t>(signExtend(readLe(&f.data[6], 2), 2));
  return p;
}

std::optional<DriveFeedbackPdo2> decodeTpdo2(const CanFrame& f, NodeId node) noexcept {
  return decodeFeedbackPdo2(f, cobId(FunctionCode::Tpdo2, node));
}

std::optional<DriveFeedbackPdo2> decodeFeedbackPdo2(const CanFrame& f, std::uint32_t cob_id) noexcept {
  if (!plainDataFrame(f) || f.id != cob_id || f.len != kTpdo2.bytes()) return std::nullopt;
  return DriveFeedbackPdo2{signExtend(readLe(&f.data[0], 4), 4)};
}

}  // namespace rrf::hw::canopen
