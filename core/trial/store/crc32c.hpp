#pragma once
// CRC-32C (Castagnoli: reflected polynomial 0x82F63B78, initial value and final XOR 0xFFFFFFFF), the
// checksum each sample batch of a workspace carries (sample_batches.data_crc32c). Chosen over CRC-32
// (zlib's) for its better error detection on long messages; "123456789" checks to 0xE3069283.
// Table-driven (slicing by 8), portable C++: no CPU instructions assumed, the same result everywhere.
#include <cstddef>
#include <cstdint>
#include <span>

namespace rrf {

// The CRC-32C of the bytes.
std::uint32_t crc32c(std::span<const std::uint8_t> bytes) noexcept;

// Continues a CRC over more bytes: crc32cExtend(crc32c(a), b) == crc32c(a followed by b).
std::uint32_t crc32cExtend(std::uint32_t crc, std::span<const std::uint8_t> bytes) noexcept;

}  // namespace rrf
