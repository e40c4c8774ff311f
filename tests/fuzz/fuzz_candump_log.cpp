// Fuzzes the candump -L parser: no input may crash it, read out of bounds or trip UBSan; and whatever it
// accepts must survive format -> parse unchanged (the property the traffic recorder and replay rely on).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "can/can_error_frame.hpp"
#include "can/candump_log.hpp"

namespace {

void check(bool ok) {
  if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rrf::hw;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // One line, as the reader hands it over.
  CandumpEntry e;
  std::size_t column = 0;
  const char* reason = nullptr;
  if (parseCandumpLine(text, e, column, reason)) {
    check(e.frame.len <= 8);
    const std::string line = formatCandumpLine(e.frame, e.ifaceName(), e.t_ns);
    check(!line.empty() && line.back() == '\n');
    CandumpEntry again;
    check(parseCandumpLine(std::string_view(line).substr(0, line.size() - 1), again, column, reason));
    check(sameContent(again.frame, e.frame));
    check(again.t_ns == e.t_ns);
    check(again.ifaceName() == e.ifaceName());
    if (e.frame.isError()) {
      char buf[128];
      check(describeErrorFrame(e.frame, buf, sizeof buf) < sizeof buf);
    }
  } else {
    check(reason != nullptr);
    check(column >= 1 && column <= size + 1);
  }

  // The whole input as a file: every line is either a frame or a counted bad line.
  std::size_t frames = 0;
  const CandumpReplayResult r = replayCandumpText(text, "fuzz.log", [&](const CandumpEntry&) { ++frames; });
  check(r.frames == frames);
  check(r.errors.size() <= CandumpReader::kMaxKeptErrors + 1);
  return 0;
}
