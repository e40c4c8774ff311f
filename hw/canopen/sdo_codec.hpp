#pragma once
// SDO expedited transfers (CiA 301): the client's requests and the server's responses as frames.
// Every object this project moves over SDO fits 4 bytes, so segmented transfers are not implemented:
// a server answering "segmented follows" (0x41) is treated as a protocol error (the client aborts it
// with 0x05040001). Pure functions; malformed frames decode to std::nullopt.
#include <cstdint>
#include <optional>

#include "can/can_frame.hpp"
#include "canopen/cob_id.hpp"
#include "canopen/object_ids.hpp"

namespace rrf::hw::canopen {

// Abort codes used by the master and the simulated drive.
namespace sdo_abort {
constexpr std::uint32_t kTimeout = 0x05040000u;
constexpr std::uint32_t kCommandSpecifier = 0x05040001u;
constexpr std::uint32_t kUnsupportedAccess = 0x06010000u;
constexpr std::uint32_t kWriteOnly = 0x06010001u;
constexpr std::uint32_t kReadOnly = 0x06010002u;
constexpr std::uint32_t kNoObject = 0x06020000u;
constexpr std::uint32_t kNotMappable = 0x06040041u;
constexpr std::uint32_t kPdoLength = 0x06040042u;
constexpr std::uint32_t kIncompatible = 0x06040043u;
constexpr std::uint32_t kLengthMismatch = 0x06070010u;
constexpr std::uint32_t kNoSubIndex = 0x06090011u;
constexpr std::uint32_t kValueRange = 0x06090030u;
constexpr std::uint32_t kValueTooHigh = 0x06090031u;
constexpr std::uint32_t kValueTooLow = 0x06090032u;
constexpr std::uint32_t kGeneral = 0x08000000u;
constexpr std::uint32_t kDeviceState = 0x08000022u;
}  // namespace sdo_abort
// "SDO protocol timed out", ... ; "unknown abort code" otherwise. Static storage.
const char* sdoAbortText(std::uint32_t code) noexcept;

// A value of 1..4 bytes, little-endian on the wire.
struct SdoValue {
  std::uint32_t raw = 0;
  std::uint8_t size = 4;
};

// Client -> server (COB-ID 0x600 + node).
CanFrame encodeSdoDownload(NodeId node, ObjectAddress a, SdoValue v) noexcept;
CanFrame encodeSdoUpload(NodeId node, ObjectAddress a) noexcept;
// Either side may abort (client: 0x600 + node, server: 0x580 + node).
CanFrame encodeSdoAbort(std::uint32_t cob_id, ObjectAddress a, std::uint32_t code) noexcept;

// Server side: what a request frame asks.
struct SdoRequest {
  enum class Kind : std::uint8_t { Download, Upload, Abort } kind;
  ObjectAddress address;
  SdoValue value;            // Download: the data (size 1..4; 4 if the size was not indicated)
  std::uint32_t abort_code;  // Abort
};
// std::nullopt: not an SDO request to `node` at all (wrong id or length). A request with an unknown
// command specifier decodes with kind Abort and abort_code kCommandSpecifier, so the server can answer.
std::optional<SdoRequest> decodeSdoRequest(const CanFrame& f, NodeId node) noexcept;

// Server -> client (COB-ID 0x580 + node).
CanFrame encodeSdoDownloadResponse(NodeId node, ObjectAddress a) noexcept;
CanFrame encodeSdoUploadResponse(NodeId node, ObjectAddress a, SdoValue v) noexcept;

// Client side: what a response frame says.
struct SdoResponse {
  enum class Kind : std::uint8_t { DownloadDone, UploadData, Abort, Unsupported } kind;
  ObjectAddress address;
  SdoValue value;            // UploadData
  std::uint32_t abort_code;  // Abort
};
// std::nullopt: not an SDO response from `node` (wrong id or length). Unsupported: a valid SDO frame
// this client does not implement (segmented/block transfer).
std::optional<SdoResponse> decodeSdoResponse(const CanFrame& f, NodeId node) noexcept;

// Little-endian helpers shared by the SDO and PDO code.
inline std::uint32_t readLe(const std::uint8_t* p, unsigned size) noexcept {
  std::uint32_t v = 0;
  for (unsigned i = 0; i < size; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return v;
}
inline void writeLe(std::uint8_t* p, std::uint32_t v, unsigned size) noexcept {
  for (unsigned i = 0; i < size; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu);
}
// Sign-extends a size-byte value.
inline std::int32_t signExtend(std::uint32_t raw, unsigned size) noexcept {
  if (size >= 4) return static_cast<std::int32_t>(raw);
  const std::uint32_t sign = 1u << (8 * size - 1);
  const std::uint32_t mask = (1u << (8 * size)) - 1u;
  raw &= mask;
  return static_cast<std::int32_t>((raw ^ sign)) - static_cast<std::int32_t>(sign);
}

}  // namespace rrf::hw::canopen
