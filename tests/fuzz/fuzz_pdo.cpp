// libFuzzer: arbitrary frames into the rig's PDO decoders, checking that what decodes re-encodes to the
// same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "canopen/rig_pdo_layout.hpp"

using namespace rrf::hw;
using namespace rrf::hw::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (std::size_t off = 0; off + 12 <= size; off += 12) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(data[off] | (data[off + 1] << 8)) & 0x7FFu;
    f.flags = data[off + 2] & 0x07u;
    f.len = data[off + 3];
    std::memcpy(f.data.data(), data + off + 4, 8);
    const auto node = static_cast<NodeId>(f.id & 0x7Fu);
    if (const auto p = decodeTpdo1(f, node); p && !sameContent(encodeTpdo1(node, *p), f)) std::abort();
    if (const auto p = decodeTpdo2(f, node); p && !sameContent(encodeTpdo2(node, *p), f)) std::abort();
    if (const auto p = decodeRpdo1(f, node); p && !sameContent(encodeRpdo1(node, *p), f)) std::abort();
  }
  return 0;
}
