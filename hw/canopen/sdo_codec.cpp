#include "canopen/sdo_codec.hpp"

namespace rrf::hw::canopen {

const char* sdoAbortText(std::uint32_t code) noexcept {
  switch (code) {
    case 0x05030000u: return "toggle bit not alternated";
    case 0x05040000u: return "SDO protocol timed out";
    case 0x05040001u: return "command specifier not valid or unknown";
    case 0x05040005u: return "out of memory";
    case 0x06010000u: return "unsupported access to an object";
    case 0x06010001u: return "attempt to read a write-only object";
    case 0x06010002u: return "attempt to write a read-only object";
    case 0x06020000u: return "object does not exist in the object dictionary";
    case 0x06040041u: return "object cannot be mapped to the PDO";
    case 0x06040042u: return "the number and length of the objects to be mapped would exceed the PDO length";
    case 0x06040043u: return "general parameter incompatibility";
    case 0x06040047u: return "general internal incompatibility in the device";
    case 0x06060000u: return "access failed due to a hardware error";
    case 0x06070010u: return "data type does not match, length of service parameter does not match";
    case 0x06070012u: return "data type does not match, length of service parameter too high";
    case 0x06070013u: return "data type does not match, length of service parameter too low";
    case 0x06090011u: return "sub-index does not exist";
    case 0x06090030u: return "value range of parameter exceeded";
    case 0x06090031u: return "value of parameter written too high";
    case 0x06090032u: return "value of parameter written too low";
    case 0x060A0023u: return "resource not available";
    case 0x08000000u: return "general error";
    case 0x08000020u: return "data cannot be transferred or stored to the application";
    case 0x08000021u: return "data cannot be transferred or stored because of local control";
    case 0x08000022u: return "data cannot be transferred or stored because of the present device state";
    case 0x08000023u: return "object dictionary dynamic generation fails or no object dictionary is present";
    default: return "unknown abort code";
  }
}

namespace {

CanFrame sdoFrame(std::uint32_t id, std::uint8_t cmd, ObjectAddress a) noexcept {
  CanFrame f;
  f.id = id;
  f.len = 8;
  f.data[0] = cmd;
  f.data[1] = static_cast<std::uint8_t>(a.index & 0xFFu);
  f.data[2] = static_cast<std::uint8_t>(a.index >> 8);
  f.data[3] = a.sub;
  return f;
}

ObjectAddress addressOf(const CanFrame& f) noexcept {
  return ObjectAddress{static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8)), f.data[3]};
}

bool plainFrame(const CanFrame& f) noexcept { return !f.isError() && !f.isRtr() && !f.isExtended(); }

std::uint8_t clampSize(std::uint8_t s) noexcept { return s < 1 ? 1 : (s > 4 ? 4 : s); }

}  // namespace

CanFrame encodeSdoDownload(NodeId node, ObjectAddress a, SdoValue v) noexcept {
  const std::uint8_t size = clampSize(v.size);
  // ccs = 1 (001xxxxx), n = 4 - size unused bytes in bits 3..2, e = 1, s = 1.
  const auto cmd = static_cast<std::uint8_t>(0x23u | ((4u - size) << 2));
  CanFrame f = sdoFrame(cobId(FunctionCode::SdoRx, node), cmd, a);
  writeLe(&f.data[4], v.raw, size);
  return f;
}

CanFrame encodeSdoUpload(NodeId node, ObjectAddress a) noexcept {
  return sdoFrame(cobId(FunctionCode::SdoRx, node), 0x40, a);
}

CanFrame encodeSdoAbort(std::uint32_t cob_id, ObjectAddress a, std::uint32_t code) noexcept {
  CanFrame f = sdoFrame(cob_id, 0x80, a);
  writeLe(&f.data[4], code, 4);
  return f;
}

CanFrame encodeSdoDownloadResponse(NodeId node, ObjectAddress a) noexcept {
  return sdoFrame(cobId(FunctionCode::SdoTx, node), 0x60, a);
}

CanFrame encodeSdoUploadResponse(NodeId node, ObjectAddress a, SdoValue v) noexcept {
  const std::uint8_t size = clampSize(v.size);
  // scs = 2 (010xxxxx), n, e = 1, s = 1: 0x43 / 0x47 / 0x4B / 0x4F.
  const auto cmd = static_cast<std::uint8_t>(0x43u | ((4u - size) << 2));
  CanFrame f = sdoFrame(cobId(FunctionCode::SdoTx, node), cmd, a);
  writeLe(&f.data[4], v.raw, size);
  return f;
}

std::optional<SdoRequest> decodeSdoRequest(const CanFrame& f, NodeId node) noexcept {
  if (!plainFrame(f) || f.id != cobId(FunctionCode::SdoRx, node) || f.len != 8) return std::nullopt;
  SdoRequest r{};
  r.address = addressOf(f);
  const std::uint8_t cmd = f.data[0];
  const unsigned ccs = cmd >> 5;
  if (ccs == 1 && (cmd & 0x02u)) {  // expedited download
    const std::uint8_t size = (cmd & 0x01u) ? static_cast<std::uint8_t>(4u - ((cmd >> 2) & 0x03u)) : 4;
    r.kind = SdoRequest::Kind::Download;
    r.value = SdoValue{readLe(&f.data[4], size), size};
    return r;
  }
  if (ccs == 2) {
    r.kind = SdoRequest::Kind::Upload;
    return r;
  }
  if (ccs == 4) {
    r.kind = SdoRequest::Kind::Abort;
    r.abort_code = readLe(&f.data[4], 4);
    return r;
  }
  // Segmented/block requests and unknown specifiers: the server answers with an abort.
  r.kind = SdoRequest::Kind::Abort;
  r.abort_code = sdo_abort::kCommandSpecifier;
  return r;
}

std::optional<SdoResponse> decodeSdoResponse(const CanFrame& f, NodeId node) noexcept {
  if (!plainFrame(f) || f.id != cobId(FunctionCode::SdoTx, node) || f.len != 8) return std::nullopt;
  SdoResponse r{};
  r.address = addressOf(f);
  const std::uint8_t cmd = f.data[0];
  const unsigned scs = cmd >> 5;
  if (cmd == 0x60) {
    r.kind = SdoResponse::Kind::DownloadDone;
    return r;
  }
  if (scs == 2 && (cmd & 0x02u)) {  // expedited upload
    const std::uint8_t size = (cmd & 0x01u) ? static_cast<std::uint8_t>(4u - ((cmd >> 2) & 0x03u)) : 4;
    r.kind = SdoResponse::Kind::UploadData;
    r.value = SdoValue{readLe(&f.data[4], size), size};
    return r;
  }
  if (scs == 4) {
    r.kind = SdoResponse::Kind::Abort;
    r.abort_code = readLe(&f.data[4], 4);
    return r;
  }
  r.kind = SdoResponse::Kind::Unsupported;
  return r;
}

}  // namespace rrf::hw::canopen
