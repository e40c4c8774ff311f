#pragma once
// One CAN frame of this rig's CANopen network in words, for offline diagnosis of a recorded traffic
// log (`rrf-trial can-replay FILE`): which object it is, for which node, and its decoded content
// (NMT command, heartbeat state, SDO request/response with the object and value or the abort text,
// EMCY with the code's meaning, the rig's PDOs field by field). Frames that are not what their
// identifier promises say so ("malformed") instead of being guessed at. What a device profile's words
// mean is the profile's business: a hook names the state a statusword shows (the CiA 402 one is
// cia402/rig_frame_text.hpp, which is what the tools call), so this layer needs no profile.
#include <cstdint>
#include <string>

#include "can/can_frame.hpp"

namespace rrf::hw::canopen {

enum class FrameClass : std::uint8_t { Nmt, Sync, Emcy, Pdo, Sdo, Heartbeat, Error, Unknown, Malformed };
const char* frameClassName(FrameClass c) noexcept;

struct FrameText {
  FrameClass cls = FrameClass::Unknown;
  std::string text;
};

// The words for a TPDO1 statusword (e.g. "operation enabled"); nullptr leaves the state unnamed.
using StatuswordText = const char* (*)(std::uint16_t statusword) noexcept;

// Not real-time safe (allocates): for logs and tools.
FrameText describeFrame(const CanFrame& f, StatuswordText statusword_text = nullptr);

}  // namespace rrf::hw::canopen
