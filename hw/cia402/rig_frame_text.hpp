#pragma once
// The rig's CAN frames in words with the CiA 402 meaning added: canopen::describeFrame (which knows
// CiA 301 and the rig's PDO layout) with the drive state each TPDO1 statusword shows. What
// `rrf-trial can-replay` prints. Not real-time safe (allocates).
#include "can/can_frame.hpp"
#include "canopen/frame_text.hpp"

namespace rrf::hw::cia402 {

canopen::FrameText describeRigFrame(const CanFrame& f);

}  // namespace rrf::hw::cia402
