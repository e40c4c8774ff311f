#pragma once
// CiA 301 predefined connection set: the 11-bit identifiers of each communication object for node n
// (1..127). See docs/canopen-cia402.md section 1.1.
#include <cstdint>
#include <optional>

namespace rrf::hw::canopen {

using NodeId = std::uint8_t;
constexpr NodeId kMaxNodeId = 127;
constexpr bool validNodeId(unsigned n) noexcept { return n >= 1 && n <= kMaxNodeId; }

enum class FunctionCode : std::uint16_t {
  Nmt = 0x000,
  Sync = 0x080,  // node 0 only; 0x080 + n is EMCY
  Emcy = 0x080,
  Tpdo1 = 0x180,
  Rpdo1 = 0x200,
  Tpdo2 = 0x280,
  Rpdo2 = 0x300,
  Tpdo3 = 0x380,
  Rpdo3 = 0x400,
  Tpdo4 = 0x480,
  Rpdo4 = 0x500,
  SdoTx = 0x580,  // server -> client (responses)
  SdoRx = 0x600,  // client -> server (requests)
  Heartbeat = 0x700,
};

constexpr std::uint32_t cobId(FunctionCode f, NodeId n) noexcept { return static_cast<std::uint32_t>(f) + n; }

// The PDOs by number (1..4; anything else clamps into range): TPDO k and RPDO k.
constexpr FunctionCode tpdoFunction(unsigned k) noexcept {
  constexpr FunctionCode kFns[4] = {FunctionCode::Tpdo1, FunctionCode::Tpdo2, FunctionCode::Tpdo3, FunctionCode::Tpdo4};
  return kFns[(k < 1 ? 1 : k > 4 ? 4 : k) - 1];
}
constexpr FunctionCode rpdoFunction(unsigned k) noexcept {
  constexpr FunctionCode kFns[4] = {FunctionCode::Rpdo1, FunctionCode::Rpdo2, FunctionCode::Rpdo3, FunctionCode::Rpdo4};
  return kFns[(k < 1 ? 1 : k > 4 ? 4 : k) - 1];
}
constexpr bool isTpdo(FunctionCode f) noexcept {
  return f == FunctionCode::Tpdo1 || f == FunctionCode::Tpdo2 || f == FunctionCode::Tpdo3 || f == FunctionCode::Tpdo4;
}
constexpr bool isRpdo(FunctionCode f) noexcept {
  return f == FunctionCode::Rpdo1 || f == FunctionCode::Rpdo2 || f == FunctionCode::Rpdo3 || f == FunctionCode::Rpdo4;
}
// 1..4 for a PDO's function code, 0 for anything else.
constexpr unsigned pdoNumber(FunctionCode f) noexcept {
  switch (f) {
    case FunctionCode::Tpdo1:
    case FunctionCode::Rpdo1:
      return 1;
    case FunctionCode::Tpdo2:
    case FunctionCode::Rpdo2:
      return 2;
    case FunctionCode::Tpdo3:
    case FunctionCode::Rpdo3:
      return 3;
    case FunctionCode::Tpdo4:
    case FunctionCode::Rpdo4:
      return 4;
    default:
      return 0;
  }
}
constexpr std::uint32_t kNmtCobId = 0x000;
constexpr std::uint32_t kSyncCobId = 0x080;

// What an 11-bit identifier is, and for which node (0 for NMT and SYNC).
struct CobIdInfo {
  FunctionCode function;
  NodeId node;
};
constexpr std::optional<CobIdInfo> classifyCobId(std::uint32_t id) noexcept {
  if (id == kNmtCobId) return CobIdInfo{FunctionCode::Nmt, 0};
  if (id == kSyncCobId) return CobIdInfo{FunctionCode::Sync, 0};
  if (id > 0x7FF) return std::nullopt;
  const auto node = static_cast<NodeId>(id & 0x7Fu);
  const auto base = static_cast<std::uint16_t>(id & 0x780u);
  if (node == 0) return std::nullopt;
  switch (base) {
    case 0x080:
    case 0x180:
    case 0x200:
    case 0x280:
    case 0x300:
    case 0x380:
    case 0x400:
    case 0x480:
    case 0x500:
    case 0x580:
    case 0x600:
    case 0x700:
      return CobIdInfo{static_cast<FunctionCode>(base), node};
    default:
      return std::nullopt;
  }
}

}  // namespace rrf::hw::canopen
