#include "cia402/rig_frame_text.hpp"

#include "cia402/cia402_state.hpp"

namespace rrf::hw::cia402 {

namespace {
const char* statuswordState(std::uint16_t statusword) noexcept { return stateName(decodeState(statusword)); }
}  // namespace

canopen::FrameText describeRigFrame(const CanFrame& f) { return canopen::describeFrame(f, &statuswordState); }

}  // namespace rrf::hw::cia402
