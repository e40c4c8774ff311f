#pragma once
// A write the rig configuration adds to a drive's bring-up, after the standard configuration: a
// vendor object (a current-loop gain, a brake delay, a limit switch polarity) that the master knows
// nothing about but the drive needs. Read from the per-drive configuration file (rig/drive_config_file.hpp),
// checked against the drive's EDS where one is given, executed by the master as expedited SDO downloads.
#include <array>
#include <cstddef>
#include <cstdint>

namespace rrf::hw::canopen {

struct ExtraSdoWrite {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size_bytes = 4;  // 1, 2 or 4 (expedited)
  std::uint32_t value = 0;
};

// Fixed capacity so the bring-up stays a state machine over fixed arrays (real-time safe).
inline constexpr std::size_t kMaxExtraSdoWrites = 16;

struct ExtraSdoWrites {
  std::array<ExtraSdoWrite, kMaxExtraSdoWrites> writes{};
  std::size_t count = 0;
};

}  // namespace rrf::hw::canopen
