#include "canopen/bring_up_log.hpp"

#include <cstdio>

#include "canopen/sdo_codec.hpp"

namespace rrf::hw::canopen {

const char* bringUpStepResultName(BringUpStepResult r) noexcept {
  switch (r) {
    case BringUpStepResult::Running:
      return "running";
    case BringUpStepResult::Ok:
      return "ok";
    case BringUpStepResult::Absent:
      return "absent";
    case BringUpStepResult::Aborted:
      return "aborted";
    case BringUpStepResult::Timeout:
      return "timeout";
    case BringUpStepResult::Protocol:
      return "protocol error";
    case BringUpStepResult::Refused:
      return "refused";
  }
  return "?";
}

std::string formatBringUpLog(const NodeState& d, const std::string& indent) {
  std::string out;
  const std::size_t n = d.log_count < kBringUpLogSize ? d.log_count : kBringUpLogSize;
  const std::size_t first = d.log_count - n;
  const std::int64_t t0 = n ? d.log[first % kBringUpLogSize].start_ns : 0;
  for (std::size_t k = first; k < d.log_count; ++k) {
    const BringUpStep& s = d.log[k % kBringUpLogSize];
    char what[64];
    switch (s.kind) {
      case BringUpStepKind::ResetCommunication:
        std::snprintf(what, sizeof what, "NMT reset communication");
        break;
      case BringUpStepKind::SdoRead:
        std::snprintf(what, sizeof what, "read  0x%04X:%02X", s.object.index, s.object.sub);
        break;
      case BringUpStepKind::SdoWrite:
        std::snprintf(what, sizeof what, "write 0x%04X:%02X = 0x%X", s.object.index, s.object.sub, s.value);
        break;
      case BringUpStepKind::DisablePdo:
        std::snprintf(what, sizeof what, "disable unused PDO 0x%04X:%02X", s.object.index, s.object.sub);
        break;
      case BringUpStepKind::NmtStart: {
        // value: the COB-ID of the PDO whose first frame ends the start.
        const auto info = classifyCobId(s.value);
        const unsigned pdo = info ? pdoNumber(info->function) : 0;
        if (pdo != 0)
          std::snprintf(what, sizeof what, "NMT start -> first %s%u", isTpdo(info->function) ? "TPDO" : "RPDO", pdo);
        else
          std::snprintf(what, sizeof what, "NMT start -> first PDO");
        break;
      }
    }
    char line[256];
    const double at_ms = static_cast<double>(s.start_ns - t0) * 1e-6;
    const double took_ms = static_cast<double>(s.end_ns - s.start_ns) * 1e-6;
    int len = std::snprintf(line, sizeof line, "%snode %u %8.1f ms  %-36s %-8s %7.1f ms", indent.c_str(), d.node, at_ms,
                            what, bringUpStepResultName(s.result), took_ms);
    if (len > 0 && s.tries > 1 && static_cast<std::size_t>(len) < sizeof line)
      len += std::snprintf(line + len, sizeof line - static_cast<std::size_t>(len), "  (%u tries)", s.tries);
    if (len > 0 && s.kind == BringUpStepKind::SdoRead && s.result == BringUpStepResult::Ok &&
        static_cast<std::size_t>(len) < sizeof line)
      len += std::snprintf(line + len, sizeof line - static_cast<std::size_t>(len), "  = 0x%08X", s.value);
    if (len > 0 && s.abort_code != 0 && static_cast<std::size_t>(len) < sizeof line)
      std::snprintf(line + len, sizeof line - static_cast<std::size_t>(len), "  abort 0x%08X: %s", s.abort_code,
                    sdoAbortText(s.abort_code));
    out += line;
    out += '\n';
  }
  return out;
}

}  // namespace rrf::hw::canopen
