#pragma once
// can-utils' `candump -L` log format, one frame per line:
//   (1436509052.249713) vcan0 123#11223344      11-bit id: 3 hex digits, data as hex pairs
//   (1436509052.249800) vcan0 12345678#R        29-bit id: 8 hex digits; R = remote frame (R5: DLC 5)
//   (1436509052.250000) vcan0 20000040#0000000000000000   error frame: CAN_ERR_FLAG | classes, 8 digits
// The formatter writes exactly what candump writes (upper-case hex, 6-digit microseconds), so canplayer,
// log2asc and friends read our files. The parser accepts that and cansend's '.' separators between bytes,
// and an optional trailing direction token (R/T) as newer candump versions add; it refuses CAN FD ('##')
// and len8_dlc ('_') lines with a reason. It never throws or crashes on any input and never allocates.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <istream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "can/can_error_frame.hpp"
#include "can/can_frame.hpp"

namespace rrf::hw {

// Longest line formatCandumpLine writes: "(" 20 "." 6 ") " 15 " " 8 "#" 16 "\n" plus NUL, rounded up.
inline constexpr std::size_t kCandumpMaxLine = 96;

// Writes one log line for `frame` seen at t_ns (nanoseconds; printed as seconds.microseconds, negative
// clamped to 0) on interface `iface` (at most 15 characters are used). Ends with '\n'; NUL-terminated when
// there is room. Returns the number of characters (without the NUL), or 0 if out is shorter than
// kCandumpMaxLine. Real-time safe.
std::size_t formatCandumpLine(const CanFrame& frame, std::string_view iface, std::int64_t t_ns,
                              std::span<char> out) noexcept;
std::string formatCandumpLine(const CanFrame& frame, std::string_view iface, std::int64_t t_ns);

struct CandumpEntry {
  std::int64_t t_ns = 0;         // the logged time stamp (microsecond resolution) in ns
  std::array<char, 16> iface{};  // NUL-terminated interface name
  CanFrame frame{};              // frame.t_ns == t_ns
  std::string_view ifaceName() const noexcept { return std::string_view(iface.data()); }
};

// Parses one line (without its '\n'; a trailing '\r' is accepted). On failure returns false, sets column
// (1-based, where the problem starts) and reason (a static string). Real-time safe, noexcept, no
// allocation: the fuzzer's target.
bool parseCandumpLine(std::string_view line, CandumpEntry& out, std::size_t& column, const char*& reason) noexcept;

struct CandumpParseError {
  std::size_t line = 0;    // 1-based
  std::size_t column = 0;  // 1-based
  std::string reason;
};

// Reads a log line by line from a stream. Blank lines are skipped; malformed lines are counted and the
// first kMaxKeptErrors are kept with their position; reading goes on after them (nothing already read is
// lost).
class CandumpReader {
 public:
  static constexpr std::size_t kMaxKeptErrors = 100;
  static constexpr std::size_t kMaxLineLength = 4096;  // longer lines are malformed, not read into memory whole

  CandumpReader(std::istream& in, std::string source_name);
  // The next well-formed entry; false at the end of the stream.
  bool next(CandumpEntry& out);

  std::size_t linesRead() const noexcept { return line_no_; }
  std::size_t badLines() const noexcept { return bad_lines_; }
  const std::vector<CandumpParseError>& errors() const noexcept { return errors_; }
  // "source:line:column: reason"
  std::string message(const CandumpParseError& e) const;
  const std::string& sourceName() const noexcept { return source_; }

 private:
  std::istream& in_;
  std::string source_;
  std::string line_;
  std::size_t line_no_ = 0;
  std::size_t bad_lines_ = 0;
  std::vector<CandumpParseError> errors_;
};

struct CandumpReplayResult {
  bool opened = false;
  std::string open_error;  // set when the file could not be opened
  std::size_t frames = 0;  // entries handed to the callback
  std::size_t bad_lines = 0;
  std::vector<std::string> errors;  // "file:line:column: reason", the first CandumpReader::kMaxKeptErrors
  bool ok() const noexcept { return opened && bad_lines == 0; }
};

using CandumpCallback = std::function<void(const CandumpEntry&)>;
// Reads the log at `path` and hands every well-formed entry, with its time stamp, to on_frame in file order.
CandumpReplayResult replayCandumpFile(const std::string& path, const CandumpCallback& on_frame);
CandumpReplayResult replayCandumpText(std::string_view text, std::string_view source_name,
                                      const CandumpCallback& on_frame);

}  // namespace rrf::hw
