#pragma once
// Emergency messages (CiA 301 EMCY, COB-ID 0x080 + node): error code, error register, 5
// manufacturer bytes. The code texts live in core (engine/io_fault.hpp emergencyCodeText) because
// trip records stored with a trial carry the code and must be described after reloading.
#include <array>
#include <cstdint>
#include <optional>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"

namespace rrf::hw::canopen {

struct Emergency {
  NodeId node = 0;
  std::uint16_t code = 0;  // 0x0000 = error reset
  std::uint8_t error_register = 0;
  std::array<std::uint8_t, 5> manufacturer{};
};

CanFrame encodeEmergency(const Emergency& e) noexcept;
// std::nullopt unless an 8-byte data frame on 0x081..0x0FF.
std::optional<Emergency> decodeEmergency(const CanFrame& f) noexcept;

}  // namespace rrf::hw::canopen
