#include "canopen/emcy.hpp"

namespace rrf::hw::canopen {

CanFrame encodeEmergency(const Emergency& e) noexcept {
  CanFrame f;
  f.id = cobId(FunctionCode::Emcy, e.node);
  f.len = 8;
  f.data[0] = static_cast<std::uint8_t>(e.code & 0xFFu);
  f.data[1] = static_cast<std::uint8_t>(e.code >> 8);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < 5; ++i) f.data[3 + i] = e.manufacturer[i];
  return f;
}

std::optional<Emergency> decodeEmergency(const CanFrame& f) noexcept {
  if (f.isError() || f.isRtr() || f.isExtended() || f.len != 8) return std::nullopt;
  if (f.id <= 0x080 || f.id > 0x0FF) return std::nullopt;
  Emergency e;
  e.node = static_cast<NodeId>(f.id - 0x080);
  e.code = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i) e.manufacturer[i] = f.data[3 + i];
  return e;
}

}  // namespace rrf::hw::canopen
