#include "canopen/frame_text.hpp"

#include <cstdio>

#include "can/can_error_frame.hpp"
#include "canopen/emcy.hpp"
#include "canopen/nmt.hpp"
#include "canopen/rig_pdo_layout.hpp"
#include "canopen/sdo_codec.hpp"
#include "engine/io_fault.hpp"

namespace rrf::hw::canopen {

const char* frameClassName(FrameClass c) noexcept {
  switch (c) {
    case FrameClass::Nmt:
      return "NMT";
    case FrameClass::Sync:
      return "SYNC";
    case FrameClass::Emcy:
      return "EMCY";
    case FrameClass::Pdo:
      return "PDO";
    case FrameClass::Sdo:
      return "SDO";
    case FrameClass::Heartbeat:
      return "heartbeat";
    case FrameClass::Error:
      return "error frame";
    case FrameClass::Unknown:
      return "unknown";
    case FrameClass::Malformed:
      return "malformed";
  }
  return "?";
}

namespace {

// snprintf into a string; a macro so that every format stays a literal the compiler checks.
#define RRF_FORMAT(...)                            \
  ([&] {                                           \
    char buf_[256];                                \
    std::snprintf(buf_, sizeof buf_, __VA_ARGS__); \
    return std::string(buf_);                      \
  }())

const char* nmtCommandName(NmtCommand c) {
  switch (c) {
    case NmtCommand::Start:
      return "start";
    case NmtCommand::Stop:
      return "stop";
    case NmtCommand::EnterPreOperational:
      return "enter pre-operational";
    case NmtCommand::ResetNode:
      return "reset node";
    case NmtCommand::ResetCommunication:
      return "reset communication";
  }
  return "?";
}

FrameText malformed(const char* what, const CanFrame& f) {
  return {FrameClass::Malformed, RRF_FORMAT("malformed %s (id 0x%03X, %u data bytes)", what, f.id, f.len)};
}

FrameText describePdo(const CanFrame& f, FunctionCode fc, NodeId n, StatuswordText statusword_text) {
  switch (fc) {
    case FunctionCode::Rpdo1:
      if (auto p = decodeRpdo1(f, n))
        return {FrameClass::Pdo,
                RRF_FORMAT("RPDO1 to node %u: controlword 0x%04X, target torque %d per mille, max motor "
                           "speed %u rpm",
                           n, p->controlword, p->target_torque_permille, p->max_motor_speed_rpm)};
      return malformed("RPDO1", f);
    case FunctionCode::Tpdo1:
      if (auto p = decodeTpdo1(f, n)) {
        const std::string state = statusword_text ? RRF_FORMAT(" (%s)", statusword_text(p->statusword)) : "";
        return {FrameClass::Pdo,
                RRF_FORMAT("TPDO1 from node %u: statusword 0x%04X%s, position %d counts, torque %d per mille", n,
                           p->statusword, state.c_str(), p->position_counts, p->torque_actual_permille)};
      }
      return malformed("TPDO1", f);
    case FunctionCode::Tpdo2:
      if (auto p = decodeTpdo2(f, n))
        return {FrameClass::Pdo,
                RRF_FORMAT("TPDO2 from node %u: joint position %d counts", n, p->joint_position_counts)};
      return malformed("TPDO2", f);
    default:
      return {FrameClass::Pdo, RRF_FORMAT("%s %u data bytes (not in this rig's layout)",
                                          (static_cast<unsigned>(fc) & 0x80u) ? "TPDO" : "RPDO", f.len)};
  }
}

std::string objectText(ObjectAddress a) { return RRF_FORMAT("0x%04X:%02X", a.index, a.sub); }

FrameText describeSdo(const CanFrame& f, bool request, NodeId n) {
  if (request) {
    const auto r = decodeSdoRequest(f, n);
    if (!r) return malformed("SDO request", f);
    switch (r->kind) {
      case SdoRequest::Kind::Download:
        return {FrameClass::Sdo, RRF_FORMAT("SDO write to node %u: %s = 0x%X (%u bytes)", n,
                                            objectText(r->address).c_str(), r->value.raw, r->value.size)};
      case SdoRequest::Kind::Upload:
        return {FrameClass::Sdo, RRF_FORMAT("SDO read from node %u: %s", n, objectText(r->address).c_str())};
      case SdoRequest::Kind::Abort:
        return {FrameClass::Sdo,
                RRF_FORMAT("SDO abort by the client, node %u, %s: 0x%08X %s", n, objectText(r->address).c_str(),
                           r->abort_code, sdoAbortText(r->abort_code))};
    }
  }
  const auto r = decodeSdoResponse(f, n);
  if (!r) return malformed("SDO response", f);
  switch (r->kind) {
    case SdoResponse::Kind::DownloadDone:
      return {FrameClass::Sdo, RRF_FORMAT("SDO write confirmed by node %u: %s", n, objectText(r->address).c_str())};
    case SdoResponse::Kind::UploadData:
      return {FrameClass::Sdo, RRF_FORMAT("SDO read answer from node %u: %s = 0x%X (%u bytes)", n,
                                          objectText(r->address).c_str(), r->value.raw, r->value.size)};
    case SdoResponse::Kind::Abort:
      return {FrameClass::Sdo, RRF_FORMAT("SDO abort from node %u, %s: 0x%08X %s", n, objectText(r->address).c_str(),
                                          r->abort_code, sdoAbortText(r->abort_code))};
    case SdoResponse::Kind::Unsupported:
      return {FrameClass::Sdo, RRF_FORMAT("SDO segmented/block transfer from node %u (not used by this master)", n)};
  }
  return malformed("SDO", f);
}

}  // namespace

FrameText describeFrame(const CanFrame& f, StatuswordText statusword_text) {
  if (f.isError()) return {FrameClass::Error, "error frame: " + describeErrorFrame(f)};
  if (f.isExtended() || f.isRtr())
    return {FrameClass::Unknown,
            RRF_FORMAT("%s frame id 0x%X (not used on this network)", f.isRtr() ? "remote request" : "29-bit", f.id)};
  if (f.len > 8) return malformed("frame", f);
  if (f.id == kNmtCobId) {
    if (auto r = decodeNmt(f))
      return {FrameClass::Nmt, r->node == 0 ? RRF_FORMAT("NMT %s, all nodes", nmtCommandName(r->command))
                                            : RRF_FORMAT("NMT %s, node %u", nmtCommandName(r->command), r->node)};
    return malformed("NMT command", f);
  }
  if (f.id == kSyncCobId) {
    if (!isSync(f)) return malformed("SYNC", f);
    return {FrameClass::Sync, f.len == 1 ? RRF_FORMAT("SYNC (counter %u)", f.data[0]) : std::string("SYNC")};
  }
  const auto info = classifyCobId(f.id);
  if (!info) return {FrameClass::Unknown, RRF_FORMAT("id 0x%03X is no CANopen object of the predefined set", f.id)};
  const NodeId n = info->node;
  switch (info->function) {
    case FunctionCode::Emcy: {
      const auto e = decodeEmergency(f);
      if (!e) return malformed("EMCY", f);
      return {FrameClass::Emcy, RRF_FORMAT("EMCY from node %u: code 0x%04X %s, error register 0x%02X", n, e->code,
                                           emergencyCodeText(e->code), e->error_register)};
    }
    case FunctionCode::Heartbeat: {
      const auto h = decodeHeartbeat(f);
      if (!h) return malformed("heartbeat", f);
      return {FrameClass::Heartbeat, h->state == NmtState::BootUp
                                         ? RRF_FORMAT("boot-up of node %u", n)
                                         : RRF_FORMAT("heartbeat of node %u: %s", n, nmtStateName(h->state))};
    }
    case FunctionCode::SdoRx:
      return describeSdo(f, true, n);
    case FunctionCode::SdoTx:
      return describeSdo(f, false, n);
    case FunctionCode::Nmt:
      break;
    default:
      return describePdo(f, info->function, n, statusword_text);
  }
  return {FrameClass::Unknown, RRF_FORMAT("id 0x%03X", f.id)};
}

}  // namespace rrf::hw::canopen
