#pragma once
// Small helpers shared by the CAN tests.
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "can/can_bus.hpp"
#include "can/can_frame.hpp"

namespace rrf::hw::test {

inline CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> data,
                      std::uint8_t flags = CanFrame::kNone) {
  CanFrame f;
  f.id = id;
  f.flags = flags;
  std::uint8_t n = 0;
  for (const std::uint8_t b : data) {
    if (n == 8) break;
    f.data[n++] = b;
  }
  f.len = n;
  return f;
}

inline std::vector<CanFrame> drain(CanBus& bus, std::size_t max = 4096) {
  std::vector<CanFrame> out(max);
  std::size_t total = 0;
  for (;;) {
    const std::size_t n = bus.receive(std::span<CanFrame>(out).subspan(total));
    total += n;
    if (n == 0 || total == max) break;
  }
  out.resize(total);
  return out;
}

}  // namespace rrf::hw::test
