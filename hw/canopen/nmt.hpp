#pragma once
// NMT commands, heartbeat/boot-up and SYNC frames (CiA 301). Pure encode/decode; malformed frames
// decode to std::nullopt (the caller counts them).
#include <cstdint>
#include <optional>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"

namespace rrf::hw::canopen {

enum class NmtCommand : std::uint8_t {
  Start = 0x01,
  Stop = 0x02,
  EnterPreOperational = 0x80,
  ResetNode = 0x81,
  ResetCommunication = 0x82,
};

enum class NmtState : std::uint8_t { BootUp = 0x00, Stopped = 0x04, Operational = 0x05, PreOperational = 0x7F };
const char* nmtStateName(NmtState s) noexcept;

// node 0 addresses every node.
CanFrame encodeNmt(NmtCommand cmd, NodeId node) noexcept;
struct NmtRequest {
  NmtCommand command;
  NodeId node;  // 0 = all
};
std::optional<NmtRequest> decodeNmt(const CanFrame& f) noexcept;

CanFrame encodeHeartbeat(NodeId node, NmtState state) noexcept;
struct Heartbeat {
  NodeId node;
  NmtState state;  // BootUp = the boot-up message
};
std::optional<Heartbeat> decodeHeartbeat(const CanFrame& f) noexcept;

// DLC 0 (0x1019 = 0), or with a counter byte 1..240 when counter is set.
CanFrame encodeSync(std::optional<std::uint8_t> counter = std::nullopt) noexcept;
bool isSync(const CanFrame& f) noexcept;

}  // namespace rrf::hw::canopen
