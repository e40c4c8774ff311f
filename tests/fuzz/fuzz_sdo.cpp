// libFuzzer: arbitrary frames into the SDO decoders (client and server side) and the SDO client's
// state machine. Input: id (2 bytes), flags (1), len (1), data (8), repeated.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "canopen/sdo_client.hpp"
#include "canopen/sdo_codec.hpp"

using namespace rrf::hw;
using namespace rrf::hw::canopen;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  SdoClient client(5, 20'000'000);
  std::int64_t now = 0;
  for (std::size_t off = 0; off + 12 <= size; off += 12) {
    CanFrame f;
    f.id = static_cast<std::uint32_t>(data[off] | (data[off + 1] << 8)) & 0x7FFu;
    f.flags = data[off + 2] & 0x07u;
    f.len = data[off + 3];  // deliberately unchecked: decoders must reject len > 8
    std::memcpy(f.data.data(), data + off + 4, 8);
    (void)decodeSdoResponse(f, 5);
    (void)decodeSdoRequest(f, 5);
    if (client.status() != SdoStatus::Pending) {
      client.take();
      if (data[off] & 1u)
        client.startUpload(ObjectAddress{0x6041, 0}, 1);
      else
        client.startDownload(ObjectAddress{0x6060, 0}, SdoValue{10, 1}, 1);
    }
    if (client.request()) client.sent(now);
    (void)client.onResponse(f);
    now += 1'000'000 * static_cast<std::int64_t>(data[off + 2] >> 3);
    client.poll(now);
    (void)sdoAbortText(client.abortCode());
  }
  return 0;
}
