// libFuzzer: arbitrary frames into the EMCY, heartbeat and NMT decoders and the code texts.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "canopen/emcy.hpp"
#include "canopen/nmt.hpp"
#include "engine/io_fault.hpp"

using namespace rrf;
using namespace rrf::hw;
using namespace rrf::hw::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (std::size_t off = 0; off + 12 <= size; off += 12) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(data[off] | (data[off + 1] << 8)) & 0x7FFu;
    f.flags = data[off + 2] & 0x07u;
    f.len = data[off + 3];
    std::memcpy(f.data.data(), data + off + 4, 8);
    if (const auto e = decodeEmergency(f)) {
      if (!sameContent(encodeEmergency(*e), f)) std::abort();
      if (!emergencyCodeText(e->code)) std::abort();
    }
    (void)decodeHeartbeat(f);
    (void)decodeNmt(f);
    (void)isSync(f);
    (void)describeIoFault(static_cast<std::uint32_t>(data[off] | (data[off + 1] << 8) | (data[off + 4] << 16) |
                                                     (static_cast<std::uint32_t>(data[off + 5]) << 24)));
  }
  return 0;
}
