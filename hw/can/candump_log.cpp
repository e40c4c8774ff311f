#include "can/candump_log.hpp"

#include <fstream>
#include <sstream>

namespace rrf::hw {
namespace {

constexpr char kHexUpper[] = "0123456789ABCDEF";

int hexValue(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool isBlank(char c) noexcept { return c == ' ' || c == '\t'; }

// Appends into a span, never past its end.
struct Out {
  std::span<char> buf;
  std::size_t len = 0;
  void put(char c) noexcept {
    if (len < buf.size()) buf[len++] = c;
  }
  void hex(std::uint32_t v, int digits) noexcept {
    for (int d = digits - 1; d >= 0; --d) put(kHexUpper[(v >> (4 * d)) & 0xF]);
  }
  void decimal(std::uint64_t v, int min_digits) noexcept {
    char tmp[24];
    int n = 0;
    do {
      tmp[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0 && n < 24);
    while (n < min_digits && n < 24) tmp[n++] = '0';
    while (n > 0) put(tmp[--n]);
  }
};

}  // namespace

std::size_t formatCandumpLine(const CanFrame& frame, std::string_view iface, std::int64_t t_ns,
                              std::span<char> out) noexcept {
  if (out.size() < kCandumpMaxLine) return 0;
  Out o{out};
  const std::uint64_t t = t_ns < 0 ? 0u : static_cast<std::uint64_t>(t_ns);
  o.put('(');
  o.decimal(t / 1'000'000'000u, 10);
  o.put('.');
  o.decimal((t % 1'000'000'000u) / 1000u, 6);
  o.put(')');
  o.put(' ');
  std::size_t name_len = 0;
  for (const char c : iface) {
    if (name_len == 15 || c == '\0') break;
    o.put(isBlank(c) || c == '\n' ? '_' : c);
    ++name_len;
  }
  if (name_len == 0) o.put('-');
  o.put(' ');
  if (frame.isError())
    o.hex((frame.id & CanFrame::kEffMask) | kCanErrFlag, 8);
  else if (frame.isExtended())
    o.hex(frame.id & CanFrame::kEffMask, 8);
  else
    o.hex(frame.id & CanFrame::kSffMask, 3);
  o.put('#');
  const std::uint8_t len = frame.len > 8 ? 8 : frame.len;
  if (frame.isRtr() && !frame.isError()) {
    o.put('R');
    if (len > 0) o.put(kHexUpper[len]);
  } else {
    for (std::uint8_t i = 0; i < len; ++i) o.hex(frame.data[i], 2);
  }
  o.put('\n');
  const std::size_t n = o.len;
  if (n < out.size()) out[n] = '\0';
  return n;
}

std::string formatCandumpLine(const CanFrame& frame, std::string_view iface, std::int64_t t_ns) {
  std::array<char, kCandumpMaxLine> buf{};
  const std::size_t n = formatCandumpLine(frame, iface, t_ns, buf);
  return std::string(buf.data(), n);
}

bool parseCandumpLine(std::string_view line, CandumpEntry& out, std::size_t& column, const char*& reason) noexcept {
  std::size_t i = 0;
  const std::size_t n = (!line.empty() && line.back() == '\r') ? line.size() - 1 : line.size();
  auto failAt = [&](std::size_t pos, const char* why) {
    column = pos + 1;
    reason = why;
    return false;
  };
  CandumpEntry e;

  // (seconds.microseconds)
  if (i >= n || line[i] != '(') return failAt(i, "expected '(' opening the time stamp");
  ++i;
  std::uint64_t sec = 0;
  const std::size_t sec_start = i;
  while (i < n && line[i] >= '0' && line[i] <= '9') {
    if (i - sec_start >= 12) return failAt(i, "time stamp seconds have more than 12 digits");
    sec = sec * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
  }
  if (i == sec_start) return failAt(i, "expected the time stamp's seconds (digits)");
  if (sec > 9'000'000'000u) return failAt(sec_start, "time stamp beyond the year 2255 (seconds above 9000000000)");
  if (i >= n || line[i] != '.') return failAt(i, "expected '.' between seconds and microseconds");
  ++i;
  std::uint64_t usec = 0;
  const std::size_t usec_start = i;
  while (i < n && line[i] >= '0' && line[i] <= '9') {
    if (i - usec_start >= 6) return failAt(i, "time stamp fraction must have exactly 6 digits (microseconds)");
    usec = usec * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
  }
  if (i - usec_start != 6) return failAt(usec_start, "time stamp fraction must have exactly 6 digits (microseconds)");
  if (i >= n || line[i] != ')') return failAt(i, "expected ')' closing the time stamp");
  ++i;
  e.t_ns = static_cast<std::int64_t>(sec * 1'000'000'000u + usec * 1000u);

  // interface
  if (i >= n || !isBlank(line[i])) return failAt(i, "expected a space before the interface name");
  while (i < n && isBlank(line[i])) ++i;
  const std::size_t if_start = i;
  while (i < n && !isBlank(line[i])) {
    if (i - if_start >= 15) return failAt(if_start, "interface name longer than 15 characters");
    const auto uc = static_cast<unsigned char>(line[i]);
    if (uc < 0x20 || uc == 0x7F) return failAt(i, "control character in the interface name");
    e.iface[i - if_start] = line[i];
    ++i;
  }
  if (i == if_start) return failAt(i, "expected the interface name");
  if (i >= n) return failAt(i, "expected the frame (id#data) after the interface name");
  while (i < n && isBlank(line[i])) ++i;

  // id
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < n && hexValue(line[i]) >= 0) {
    if (i - id_start >= 8) return failAt(id_start, "CAN id has more than 8 hex digits");
    id = (id << 4) | static_cast<std::uint32_t>(hexValue(line[i]));
    ++i;
  }
  if (i >= n || line[i] != '#') {
    if (i == id_start) return failAt(i, "expected a hex CAN id");
    return failAt(i, "expected '#' after the CAN id");
  }
  const std::size_t id_digits = i - id_start;
  if (id_digits == 3) {
    if (id > CanFrame::kSffMask) return failAt(id_start, "11-bit CAN id above 7FF");
    e.frame.id = id;
  } else if (id_digits == 8) {
    if ((id & kCanErrFlag) != 0) {
      if ((id & kCanEffFlag) != 0) return failAt(id_start, "error frame id with the extended-frame flag set");
      e.frame.flags = CanFrame::kError;
      e.frame.id = id & CanFrame::kEffMask;
    } else {
      if ((id & ~CanFrame::kEffMask) != 0 && (id & ~CanFrame::kEffMask) != kCanEffFlag)
        return failAt(id_start, "29-bit CAN id with unknown flag bits");
      e.frame.flags = CanFrame::kExtended;
      e.frame.id = id & CanFrame::kEffMask;
    }
  } else {
    return failAt(id_start, "CAN id must have 3 (11-bit) or 8 (29-bit or error frame) hex digits");
  }
  ++i;  // '#'
  if (i < n && line[i] == '#') return failAt(i, "CAN FD frame ('##'): not supported, classic CAN only");

  // data or remote request
  if (i < n && (line[i] == 'R' || line[i] == 'r')) {
    if (e.frame.isError()) return failAt(i, "an error frame cannot be a remote request");
    e.frame.flags = static_cast<std::uint8_t>(e.frame.flags | CanFrame::kRtr);
    ++i;
    if (i < n && line[i] >= '0' && line[i] <= '9') {
      const int dlc = line[i] - '0';
      if (dlc > 8) return failAt(i, "remote request DLC above 8");
      e.frame.len = static_cast<std::uint8_t>(dlc);
      ++i;
    }
  } else {
    std::uint8_t len = 0;
    while (i < n && !isBlank(line[i])) {
      if (line[i] == '.') {
        ++i;
        continue;
      }
      if (line[i] == '_') return failAt(i, "len8_dlc ('_' DLC above 8): not supported");
      const int hi = hexValue(line[i]);
      if (hi < 0) return failAt(i, "expected a hex digit in the data");
      if (i + 1 >= n || hexValue(line[i + 1]) < 0) return failAt(i, "data byte with one hex digit (odd length)");
      if (len == 8) return failAt(i, "more than 8 data bytes");
      e.frame.data[len++] = static_cast<std::uint8_t>((hi << 4) | hexValue(line[i + 1]));
      i += 2;
    }
    e.frame.len = len;
  }

  // Optional direction token ('R' received / 'T' transmitted), then nothing but blanks.
  while (i < n && isBlank(line[i])) ++i;
  if (i < n && (line[i] == 'R' || line[i] == 'T') && (i + 1 == n || isBlank(line[i + 1]))) ++i;
  while (i < n && isBlank(line[i])) ++i;
  if (i < n) return failAt(i, "unexpected text after the frame");

  e.frame.t_ns = e.t_ns;
  out = e;
  return true;
}

// --- reader ---

CandumpReader::CandumpReader(std::istream& in, std::string source_name) : in_(in), source_(std::move(source_name)) {}

bool CandumpReader::next(CandumpEntry& out) {
  for (;;) {
    line_.clear();
    // Read one line but keep at most kMaxLineLength characters of it, so a huge binary file cannot
    // make us hold it in memory whole.
    bool got_any = false;
    bool too_long = false;
    int c;
    while ((c = in_.get()) != std::char_traits<char>::eof()) {
      got_any = true;
      if (c == '\n') break;
      if (line_.size() < kMaxLineLength)
        line_.push_back(static_cast<char>(c));
      else
        too_long = true;
    }
    if (!got_any) return false;
    ++line_no_;
    std::string_view view(line_);
    bool blank = true;
    for (const char ch : view)
      if (!isBlank(ch) && ch != '\r') blank = false;
    if (blank && !too_long) continue;
    std::size_t column = 0;
    const char* reason = nullptr;
    if (too_long) {
      column = kMaxLineLength + 1;
      reason = "line longer than 4096 characters";
    } else if (parseCandumpLine(view, out, column, reason)) {
      return true;
    }
    ++bad_lines_;
    if (errors_.size() < kMaxKeptErrors) errors_.push_back(CandumpParseError{line_no_, column, reason});
  }
}

std::string CandumpReader::message(const CandumpParseError& e) const {
  return source_ + ":" + std::to_string(e.line) + ":" + std::to_string(e.column) + ": " + e.reason;
}

namespace {

CandumpReplayResult replayStream(std::istream& in, const std::string& source, const CandumpCallback& on_frame) {
  CandumpReplayResult r;
  r.opened = true;
  CandumpReader reader(in, source);
  CandumpEntry e;
  while (reader.next(e)) {
    ++r.frames;
    if (on_frame) on_frame(e);
  }
  r.bad_lines = reader.badLines();
  for (const CandumpParseError& err : reader.errors()) r.errors.push_back(reader.message(err));
  if (in.bad()) r.errors.push_back(source + ": read error after line " + std::to_string(reader.linesRead()));
  return r;
}

}  // namespace

CandumpReplayResult replayCandumpFile(const std::string& path, const CandumpCallback& on_frame) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    CandumpReplayResult r;
    r.open_error = "cannot open CAN log '" + path + "' for reading";
    return r;
  }
  return replayStream(in, path, on_frame);
}

CandumpReplayResult replayCandumpText(std::string_view text, std::string_view source_name,
                                      const CandumpCallback& on_frame) {
  std::istringstream in{std::string(text)};
  return replayStream(in, std::string(source_name), on_frame);
}

}  // namespace rrf::hw
