#include "canopen/nmt.hpp"

namespace rrf::hw::canopen {

const char* nmtStateName(NmtState s) noexcept {
  switch (s) {
    case NmtState::BootUp: return "boot-up";
    case NmtState::Stopped: return "stopped";
    case NmtState::Operational: return "operational";
    case NmtState::PreOperational: return "pre-operational";
  }
  return "unknown";
}

CanFrame encodeNmt(NmtCommand cmd, NodeId node) noexcept {
  CanFrame f;
  f.id = kNmtCobId;
  f.len = 2;
  f.data[0] = static_cast<std::uint8_t>(cmd);
  f.data[1] = node;
  return f;
}

std::optional<NmtRequest> decodeNmt(const CanFrame& f) noexcept {
  if (f.id != kNmtCobId || f.len != 2 || f.isError() || f.isRtr() || f.isExtended()) return std::nullopt;
  switch (f.data[0]) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82: break;
    default: return std::nullopt;
  }
  if (f.data[1] > kMaxNodeId) return std::nullopt;
  return NmtRequest{static_cast<NmtCommand>(f.data[0]), f.data[1]};
}

CanFrame encodeHeartbeat(NodeId node, NmtState state) noexcept {
  CanFrame f;
  f.id = cobId(FunctionCode::Heartbeat, node);
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(state);
  return f;
}

std::optional<Heartbeat> decodeHeartbeat(const CanFrame& f) noexcept {
  if (f.isError() || f.isRtr() || f.isExtended() || f.len != 1) return std::nullopt;
  const auto info = classifyCobId(f.id);
  if (!info || info->function != FunctionCode::Heartbeat) return std::nullopt;
  const std::uint8_t s = f.data[0] & 0x7Fu;  // bit 7 is the node-guarding toggle bit
  switch (s) {
    case 0x00: case 0x04: case 0x05: case 0x7F: break;
    default: return std::nullopt;
  }
  return Heartbeat{info->node, static_cast<NmtState>(s)};
}

CanFrame encodeSync(std::optional<std::uint8_t> counter) noexcept {
  CanFrame f;
  f.id = kSyncCobId;
  if (counter) {
    f.len = 1;
    f.data[0] = *counter;
  }
  return f;
}

bool isSync(const CanFrame& f) noexcept {
  return f.id == kSyncCobId && !f.isError() && !f.isRtr() && !f.isExtended() && f.len <= 1;
}

}  // namespace rrf::hw::canopen
