#pragma once
// One classic CAN 2.0 frame as every layer of hw/ sees it: plain, fixed size, no allocation. The
// SocketCAN backend converts to and from struct can_frame; the virtual bus copies these as they are.
#include <array>
#include <cstdint>

namespace rrf::hw {

struct CanFrame {
  static constexpr std::uint32_t kSffMask = 0x7FFu;       // 11-bit identifier
  static constexpr std::uint32_t kEffMask = 0x1FFFFFFFu;  // 29-bit identifier

  enum Flags : std::uint8_t {
    kNone = 0,
    kExtended = 1u << 0,  // 29-bit identifier
    kRtr = 1u << 1,       // remote request
    kError = 1u << 2,     // an error frame from the controller (id = CAN_ERR_* class bits)
  };

  std::uint32_t id = 0;  // identifier without flag bits
  std::uint8_t len = 0;  // 0..8 data bytes
  std::uint8_t flags = kNone;
  std::array<std::uint8_t, 8> data{};
  std::int64_t t_ns = 0;  // CLOCK_MONOTONIC receive (or send) time; 0 when unknown

  bool isError() const noexcept { return (flags & kError) != 0; }
  bool isRtr() const noexcept { return (flags & kRtr) != 0; }
  bool isExtended() const noexcept { return (flags & kExtended) != 0; }
};

inline bool sameContent(const CanFrame& a, const CanFrame& b) noexcept {
  if (a.id != b.id || a.len != b.len || a.flags != b.flags) return false;
  for (std::uint8_t i = 0; i < a.len && i < 8; ++i)
    if (a.data[i] != b.data[i]) return false;
  return true;
}

}  // namespace rrf::hw
