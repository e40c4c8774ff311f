#include "reference/profile_csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <system_error>
#include <utility>
#include <vector>

#include "common/units.hpp"
#include "reference/csv_records.hpp"

namespace rrf {

// ---------------------------------------------------------------------------------------------------
// Small text helpers (locale-independent throughout: std::from_chars / std::to_chars)
// ---------------------------------------------------------------------------------------------------
namespace {

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Short, fixed-point, no trailing zeros: "35", "-7.988", "1145.9".
std::string fmt(double v, int max_decimals) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::fixed, max_decimals);
  std::string s(buf.data(), res.ptr);
  if (s.find('.') != std::string::npos) {
    while (s.back() == '0') s.pop_back();
    if (s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

// Shortest form with at most 6 significant digits, for values that may be absurd: "0.05", "1e+300", "inf".
std::string gfmt(double v) {
  std::array<char, 64> buf{};
  const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general, 6);
  return std::string(buf.data(), res.ptr);
}

std::string hexDigits(unsigned char b) {
  constexpr std::string_view kDigits = "0123456789ABCDEF";
  return {kDigits[b >> 4u], kDigits[b & 0xFu]};
}

// Bytes a terminal would act on; tab, LF and CR are ordinary text.
bool isControlByte(unsigned char b) noexcept {
  return (b < 0x20u && b != '\t' && b != '\n' && b != '\r') || b == 0x7Fu;
}

// Length (1..4) of the well-formed UTF-8 sequence starting at s[i], or 0 when there is none there: a stray
// continuation byte, an overlong form, a surrogate, a code point beyond U+10FFFF or a sequence cut short.
std::size_t utf8Length(std::string_view s, std::size_t i) noexcept {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char b0 = byte(i);
  if (b0 < 0x80u) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80u, hi = 0xBFu;  // the range of the second byte; later ones are 0x80..0xBF
  if (b0 >= 0xC2u && b0 <= 0xDFu) {
    n = 2;
  } else if (b0 >= 0xE0u && b0 <= 0xEFu) {
    n = 3;
    if (b0 == 0xE0u) lo = 0xA0u;  // overlong
    if (b0 == 0xEDu) hi = 0x9Fu;  // surrogates
  } else if (b0 >= 0xF0u && b0 <= 0xF4u) {
    n = 4;
    if (b0 == 0xF0u) lo = 0x90u;  // overlong
    if (b0 == 0xF4u) hi = 0x8Fu;  // beyond U+10FFFF
  } else {
    return 0;
  }
  if (s.size() - i < n) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const unsigned char b = byte(i + k);
    if (b < (k == 1 ? lo : 0x80u) || b > (k == 1 ? hi : 0xBFu)) return 0;
  }
  return n;
}

// A cell or header name echoed in a message: quoted, cut to 40 bytes (not inside a UTF-8 character), and
// with control bytes and bytes that are not UTF-8 written as \xNN, so a stray binary file can neither flood
// nor drive the terminal.
std::string quoted(std::string_view cell) {
  constexpr std::size_t kMax = 40;
  std::string s = "'";
  std::size_t i = 0;
  while (i < cell.size()) {
    const std::size_t n = utf8Length(cell, i);
    if (i + std::max<std::size_t>(n, 1) > kMax) break;
    const auto b = static_cast<unsigned char>(cell[i]);
    if (n == 0 || isControlByte(b) || b == '\t') {
      s += "\\x" + hexDigits(b);
      ++i;
    } else {
      s += cell.substr(i, n);
      i += n;
    }
  }
  if (i < cell.size()) s += "...";
  return s + "'";
}

// Why the start of a file is not text, or empty. Only the first kProfileTextCheckBytes are looked at (a
// character that starts there may end beyond).
std::string nonTextProblem(std::string_view text) {
  if (text.starts_with("\xFF\xFE") || text.starts_with("\xFE\xFF"))
    return "it starts with a UTF-16 byte-order mark; save it as UTF-8";
  const std::size_t end = std::min(text.size(), kProfileTextCheckBytes);
  for (std::size_t i = 0; i < end;) {
    const auto b = static_cast<unsigned char>(text[i]);
    const std::string at = " at offset " + std::to_string(i);
    if (b == 0) return "NUL byte" + at + " (binary data, or UTF-16 text: save it as UTF-8)";
    if (isControlByte(b)) return "control byte 0x" + hexDigits(b) + at + " (binary data?)";
    const std::size_t n = utf8Length(text, i);
    if (n == 0)
      return "byte 0x" + hexDigits(b) + at +
             " is not UTF-8 (binary data, or text in another encoding: save it as UTF-8)";
    i += n;
  }
  return {};
}

enum class NumberStatus { Ok, Empty, NotANumber, NotFinite, OutOfRange };

NumberStatus parseNumber(std::string_view s, double& out) noexcept {
  if (s.empty()) return NumberStatus::Empty;
  if (s.front() == '+' && s.size() > 1 && s[1] != '-') s.remove_prefix(1);  // from_chars takes no '+'
  const auto res = std::from_chars(s.data(), s.data() + s.size(), out);
  if (res.ec == std::errc::result_out_of_range) return NumberStatus::OutOfRange;
  if (res.ec != std::errc{} || res.ptr != s.data() + s.size()) return NumberStatus::NotANumber;
  return std::isfinite(out) ? NumberStatus::Ok : NumberStatus::NotFinite;
}

bool equalsIgnoreCase(std::string_view a, std::string_view b) noexcept {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
           return lower(x) == lower(y);
         });
}

std::optional<bool> parseContact(std::string_view s) noexcept {
  if (equalsIgnoreCase(s, "true")) return true;
  if (equalsIgnoreCase(s, "false")) return false;
  double v = 0.0;
  if (parseNumber(s, v) == NumberStatus::Ok && (v == 0.0 || v == 1.0)) return v == 1.0;  // "1", "1.0"
  return std::nullopt;
}

std::string secondsText(double s) { return fmt(s, 4) + " s"; }

// The sanity bounds are compared with a little slack, so a period computed from rounded times (0.005 s
// steps summing to 0.049999999999999996 s) is not refused for its last bit.
constexpr double kBoundSlack = 1e-9;

// Empty when one gait cycle may last period_s, else how it is out of bounds.
std::string periodBoundProblem(double period_s) {
  if (period_s < kMinProfilePeriodS * (1.0 - kBoundSlack))
    return "shorter than the shortest gait cycle allowed, " + gfmt(kMinProfilePeriodS) + " s";
  if (!(period_s <= kMaxProfilePeriodS * (1.0 + kBoundSlack)))
    return "longer than the longest gait cycle allowed, " + gfmt(kMaxProfilePeriodS) + " s";
  return {};
}

// Times in ms read as s are the likely cause of a too-long step or cycle.
constexpr std::string_view kMillisecondsHint = " (is the time in ms? it must be in s)";

}  // namespace

// ---------------------------------------------------------------------------------------------------
// ProfileError
// ---------------------------------------------------------------------------------------------------
namespace {

std::string locatedMessage(const std::string& file, std::size_t line, std::size_t column,
                           const std::string& column_name, const std::string& detail) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  // A cell of the header, or beyond the header's cells, has no name to show.
  if (column > 0)
    s += "column " + std::to_string(column) + (column_name.empty() ? "" : " '" + column_name + "'") + ": ";
  return s + detail;
}

}  // namespace

ProfileError::ProfileError(std::string file, std::size_t line, std::size_t column, std::string column_name,
                           std::string detail)
    : std::runtime_error(locatedMessage(file, line, column, column_name, detail)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      column_name_(std::move(column_name)),
      detail_(std::move(detail)) {}

// ---------------------------------------------------------------------------------------------------
// ColumnMapping
// ---------------------------------------------------------------------------------------------------
namespace {

// Problems of a mapping as a whole, shared by the spec parser (std::invalid_argument) and the loader
// (ProfileError, for a mapping built in code). Empty when the mapping is usable.
std::string mappingProblem(const ColumnMapping& m) {
  const bool has_time = !m.time_column.empty();
  const bool has_pct = !m.pct_cycle_column.empty();
  const bool has_joint = !m.ankle_column.empty() || !m.mtp_column.empty();
  if (!(std::isfinite(m.stride_period_s) && m.stride_period_s >= 0.0))
    return "mapping key 'stride': must be a positive number of seconds";
  if (!(std::isfinite(m.period_s) && m.period_s >= 0.0))
    return "mapping key 'period': must be a positive number of seconds";
  for (const auto& [key, value] : {std::pair<std::string_view, double>{"stride", m.stride_period_s},
                                   std::pair<std::string_view, double>{"period", m.period_s}}) {
    if (value == 0.0) continue;  // not given
    if (const std::string problem = periodBoundProblem(value); !problem.empty())
      return "mapping key '" + std::string(key) + "': " + gfmt(value) + " s is " + problem;
  }
  if (has_time && has_pct) return "mapping keys 'time' and 'pct': a file has one time axis, give one of them";
  if (m.namesColumns() && !has_time && !has_pct)
    return "mapping names columns but no time axis: add time=<column> or pct=<column>";
  if (m.namesColumns() && !has_joint) return "mapping names no joint column: add ankle=<column> and/or mtp=<column>";
  if (m.stride_period_s > 0.0 && m.period_s > 0.0)
    return "mapping keys 'stride' and 'period': stride is for a % file, period for a time file; give one";
  if (has_time && m.stride_period_s > 0.0)
    return "mapping key 'stride': is for a % file (pct=); a time file takes period= (optional)";
  if (has_pct && m.period_s > 0.0) return "mapping key 'period': is for a time file (time=); a % file takes stride=";
  return {};
}

constexpr std::string_view kZeroWidthSpace = "\xE2\x80\x8B";

constexpr std::string_view kKnownKeys = "time, pct, stride, period, ankle, mtp, contact, unit";

double parseSeconds(std::string_view key, std::string_view value) {
  double v = 0.0;
  if (parseNumber(value, v) != NumberStatus::Ok)
    throw std::invalid_argument("mapping key '" + std::string(key) + "': '" + std::string(value) +
                                "' is not a number of seconds");
  if (!(v > 0.0))
    throw std::invalid_argument("mapping key '" + std::string(key) + "': must be > 0 s, got " + std::string(value));
  return v;
}

}  // namespace

bool ColumnMapping::namesColumns() const noexcept {
  return !time_column.empty() || !pct_cycle_column.empty() || !ankle_column.empty() || !mtp_column.empty() ||
         !contact_column.empty();
}

ColumnMapping parseColumnMapping(std::string_view spec_text) {
  // Zero-width spaces (U+200B) are dropped: a wrapped label that shows a spec breaks its long lines with
  // them, and a spec copied from there must still mean what it shows.
  std::string cleaned(spec_text);
  for (std::size_t p; (p = cleaned.find(kZeroWidthSpace)) != std::string::npos;)
    cleaned.erase(p, kZeroWidthSpace.size());
  std::string_view spec = cleaned;
  ColumnMapping m;
  std::vector<std::string> seen;
  bool unit_given = false;
  while (!spec.empty()) {
    const std::size_t comma = spec.find(',');
    const std::string_view item = trim(spec.substr(0, comma));
    spec = comma == std::string_view::npos ? std::string_view{} : spec.substr(comma + 1);
    if (item.empty()) continue;  // tolerate "a=b,,c=d" and a trailing comma
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos)
      throw std::invalid_argument("mapping entry '" + std::string(item) + "' has no '=': expected key=value");
    const std::string key(trim(item.substr(0, eq)));
    const std::string_view value = trim(item.substr(eq + 1));
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      throw std::invalid_argument("mapping key '" + key + "' is given twice");
    seen.push_back(key);
    const bool is_known = key == "time" || key == "pct" || key == "stride" || key == "period" || key == "ankle" ||
                          key == "mtp" || key == "contact" || key == "unit";
    if (!is_known)
      throw std::invalid_argument("unknown mapping key '" + key + "' (keys: " + std::string(kKnownKeys) + ")");
    if (value.empty()) throw std::invalid_argument("mapping key '" + key + "' has no value");

    if (key == "time")
      m.time_column = value;
    else if (key == "pct")
      m.pct_cycle_column = value;
    else if (key == "stride")
      m.stride_period_s = parseSeconds(key, value);
    else if (key == "period")
      m.period_s = parseSeconds(key, value);
    else if (key == "ankle")
      m.ankle_column = value;
    else if (key == "mtp")
      m.mtp_column = value;
    else if (key == "contact")
      m.contact_column = value;
    else {  // unit
      if (value == "deg" || value == "degrees")
        m.unit = AngleUnit::Degrees;
      else if (value == "rad" || value == "radians")
        m.unit = AngleUnit::Radians;
      else
        throw std::invalid_argument("mapping key 'unit': '" + std::string(value) + "' is not deg or rad");
      unit_given = true;
    }
  }
  if (const std::string problem = mappingProblem(m); !problem.empty()) throw std::invalid_argument(problem);
  if (unit_given && m.ankle_column.empty() && m.mtp_column.empty())
    throw std::invalid_argument(
        "mapping key 'unit': applies to mapped joint columns; native columns (ankle_deg, mtp_rad, ...) carry their "
        "unit in the name");
  return m;
}

std::string formatColumnMapping(const ColumnMapping& m) {
  std::string s;
  const auto add = [&s](std::string_view key, const std::string& value) {
    if (value.empty()) return;
    if (!s.empty()) s += ',';
    s += std::string(key) + "=" + value;
  };
  const auto seconds = [](double v) {
    if (v <= 0.0) return std::string{};
    std::array<char, 32> buf{};
    const auto res = std::to_chars(buf.data(), buf.data() + buf.size(), v);  // shortest round-trip form
    return std::string(buf.data(), res.ptr);
  };
  add("time", m.time_column);
  add("pct", m.pct_cycle_column);
  add("stride", seconds(m.stride_period_s));
  add("period", seconds(m.period_s));
  add("ankle", m.ankle_column);
  add("mtp", m.mtp_column);
  add("contact", m.contact_column);
  if (!m.ankle_column.empty() || !m.mtp_column.empty()) add("unit", m.unit == AngleUnit::Degrees ? "deg" : "rad");
  return s;
}

// ---------------------------------------------------------------------------------------------------
// The CSV table
// ---------------------------------------------------------------------------------------------------
namespace {

std::string separatorName(char sep) {
  if (sep == '\t') return "tab";
  return std::string("'") + sep + "'";
}

// A header column the loader reads.
struct Column {
  std::size_t index = 0;  // 0-based position in the row
  std::string name;
  AngleUnit unit = AngleUnit::Degrees;  // joint columns only
  std::size_t number() const noexcept { return index + 1; }
};

struct ResolvedColumns {
  Column time;
  bool is_pct = false;
  std::array<std::optional<Column>, kJointCount> joint;
  std::optional<Column> contact;
};

class HeaderResolver {
 public:
  HeaderResolver(const std::string& file, std::size_t header_line, const std::vector<std::string_view>& cells)
      : file_(file), line_(header_line), cells_(cells) {}

  // The column called name, or nothing; two columns of that name are an error (which one is meant?).
  std::optional<Column> find(std::string_view name, std::string_view what) const {
    std::optional<Column> found;
    for (std::size_t i = 0; i < cells_.size(); ++i) {
      if (cells_[i] != name) continue;
      if (found)
        fail("column '" + std::string(name) + "' (" + std::string(what) + ") appears twice in the header, as column " +
             std::to_string(found->number()) + " and column " + std::to_string(i + 1));
      found = Column{i, std::string(name), AngleUnit::Degrees};
    }
    return found;
  }

  Column require(std::string_view name, std::string_view key) const {
    std::optional<Column> c = find(name, "mapped by " + std::string(key) + "=");
    if (!c) fail("no column '" + std::string(name) + "' (mapped by " + std::string(key) + "=); columns are: " + list());
    return *c;
  }

  // One of two alternative native names (e.g. ankle_deg / ankle_rad); both present is ambiguous.
  std::optional<Column> eitherOf(std::string_view a, std::string_view b, std::string_view what) const {
    std::optional<Column> ca = find(a, what), cb = find(b, what);
    if (ca && cb)
      fail("both '" + std::string(a) + "' and '" + std::string(b) + "' are in the header; map the one to use (" +
           std::string(what) + ")");
    return ca ? ca : cb;
  }

  [[noreturn]] void fail(const std::string& detail) const { throw ProfileError(file_, line_, detail); }

  // The header's names for a message: the first kMaxNames, each quoted and cut short, then how many more.
  std::string list() const {
    constexpr std::size_t kMaxNames = 20;
    const std::size_t shown = std::min(cells_.size(), kMaxNames);
    std::string s;
    for (std::size_t i = 0; i < shown; ++i)
      s += (i == 0 ? "" : ", ") + (cells_[i].empty() ? std::string("(unnamed)") : quoted(cells_[i]));
    if (cells_.size() > shown) s += ", ... (" + std::to_string(cells_.size() - shown) + " more)";
    return s;
  }

 private:
  const std::string& file_;
  std::size_t line_;
  const std::vector<std::string_view>& cells_;
};

ResolvedColumns resolveNative(const HeaderResolver& h) {
  ResolvedColumns r;
  const std::optional<Column> time = h.eitherOf("time_s", "pct_gait_cycle", "time= or pct=");
  if (!time)
    h.fail(
        "no time column: the native format needs 'time_s' or 'pct_gait_cycle' (or give a mapping with time= or "
        "pct=); columns are: " +
        h.list());
  r.time = *time;
  r.is_pct = time->name == "pct_gait_cycle";
  const std::array<std::array<std::string_view, 3>, kJointCount> names{
      {{"ankle_deg", "ankle_rad", "ankle="}, {"mtp_deg", "mtp_rad", "mtp="}}};
  for (const Joint j : kAllJoints) {
    const auto& n = names[jointIndex(j)];
    std::optional<Column> c = h.eitherOf(n[0], n[1], n[2]);
    if (c) c->unit = c->name == n[1] ? AngleUnit::Radians : AngleUnit::Degrees;
    r.joint[jointIndex(j)] = c;
  }
  if (!r.joint[0] && !r.joint[1])
    h.fail(
        "no joint column: the native format needs ankle_deg, ankle_rad, mtp_deg or mtp_rad (or give a mapping "
        "with ankle= / mtp=); columns are: " +
        h.list());
  r.contact = h.find("contact", "contact=");
  return r;
}

ResolvedColumns resolveMapped(const HeaderResolver& h, const ColumnMapping& m) {
  ResolvedColumns r;
  r.is_pct = !m.pct_cycle_column.empty();
  r.time = r.is_pct ? h.require(m.pct_cycle_column, "pct") : h.require(m.time_column, "time");
  const std::array<const std::string*, kJointCount> names{&m.ankle_column, &m.mtp_column};
  for (const Joint j : kAllJoints) {
    const std::string& name = *names[jointIndex(j)];
    if (name.empty()) continue;
    Column c = h.require(name, jointName(j));
    c.unit = m.unit;
    r.joint[jointIndex(j)] = c;
  }
  if (!m.contact_column.empty()) r.contact = h.require(m.contact_column, "contact");
  return r;
}

// The data rows as read, in file order (angles already in rad).
struct Table {
  std::vector<double> axis;  // time in s, or % of cycle
  std::array<std::vector<double>, kJointCount> angle_rad;
  std::vector<bool> contact;
  std::vector<std::size_t> line;
};

class RowParser {
 public:
  // stride_s: of a % file (the length of its time steps in s), unused for a time file.
  RowParser(const std::string& file, const ResolvedColumns& cols, const ProfileLimits& limits, std::size_t n_cells,
            char sep, double stride_s)
      : file_(file), cols_(cols), limits_(limits), n_cells_(n_cells), sep_(sep), stride_s_(stride_s) {}

  // One data record; its line is where it starts (a quoted cell before may have spanned lines).
  void parse(const csv::Record& row, Table& t) {
    line_ = row.line;
    if (t.line.size() >= kMaxProfileDataRows)
      throw ProfileError(file_, line_, "more than " + std::to_string(kMaxProfileDataRows) + " data rows (the limit)");
    if (row.cells.size() != n_cells_)
      throw ProfileError(file_, line_,
                         "row has " + std::to_string(row.cells.size()) + " cells but the header has " +
                             std::to_string(n_cells_) + " (separator " + separatorName(sep_) + ")");
    row_ = &row;

    const double axis = number(cols_.time);
    if (cols_.is_pct && !(axis >= 0.0 && axis <= 100.0))
      fail(cols_.time, fmt(axis, 6) + " % is outside 0..100 % of the gait cycle");
    if (!t.axis.empty() && !(axis > t.axis.back())) {
      const std::string unit = cols_.is_pct ? " %" : " s";
      fail(cols_.time, fmt(axis, 6) + unit + " is not after the previous row's " + fmt(t.axis.back(), 6) + unit +
                           " (line " + std::to_string(t.line.back()) + "): the " +
                           (cols_.is_pct ? "% of cycle" : "time") + " must strictly increase");
    }
    if (!t.axis.empty()) checkStep(axis, t);
    t.axis.push_back(axis);

    for (const Joint j : kAllJoints) {
      const std::optional<Column>& c = cols_.joint[jointIndex(j)];
      if (!c) continue;
      const double v = number(*c);
      const double rad = c->unit == AngleUnit::Degrees ? degToRad(v) : v;
      checkAngle(j, *c, rad);
      t.angle_rad[jointIndex(j)].push_back(rad);
    }
    if (cols_.contact) {
      const std::string_view cell = row.cells[cols_.contact->index].text;
      const std::optional<bool> flag = parseContact(cell);
      if (!flag) fail(*cols_.contact, quoted(cell) + " is not a contact flag (0, 1, true or false)");
      t.contact.push_back(*flag);
    }
    t.line.push_back(line_);
  }

 private:
  // At the line where the cell starts (the row's line unless a quoted cell before it spans lines).
  [[noreturn]] void fail(const Column& c, const std::string& detail) const {
    throw ProfileError(file_, row_->cells[c.index].line, c.number(), c.name, detail);
  }

  // The step from the previous row in s: at least kMinProfileTimeStepS (steps of 1e-300 s would make the
  // spline's acceleration overflow) and, in a time file, finite and no longer than the longest cycle.
  void checkStep(double axis, const Table& t) const {
    const double prev = t.axis.back();
    const double step = axis - prev;  // may overflow to inf: -1.7e308 then 1.7e308
    const double step_s = cols_.is_pct ? step / 100.0 * stride_s_ : step;
    const bool too_short = !(step_s >= kMinProfileTimeStepS * (1.0 - kBoundSlack));
    const bool too_long = !cols_.is_pct && !(step <= kMaxProfilePeriodS * (1.0 + kBoundSlack));
    if (!too_short && !too_long) return;  // the message is only built for a row that fails
    const std::string unit = cols_.is_pct ? " %" : " s";
    std::string detail = (cols_.is_pct ? "" : "time ") + gfmt(axis) + unit + " is " + gfmt(step) + unit +
                         " after the previous row's " + gfmt(prev) + unit + " (line " + std::to_string(t.line.back()) +
                         "): ";
    if (too_long)
      detail += "a time step cannot be longer than the longest cycle, " + gfmt(kMaxProfilePeriodS) + " s" +
                std::string(kMillisecondsHint);
    else if (cols_.is_pct)
      detail += "at the stride of " + gfmt(stride_s_) + " s that is a time step of " + gfmt(step_s) +
                " s, and a time step must be at least " + gfmt(kMinProfileTimeStepS) + " s";
    else
      detail += "a time step must be at least " + gfmt(kMinProfileTimeStepS) + " s";
    fail(cols_.time, detail);
  }

  double number(const Column& c) const {
    const std::string_view cell = row_->cells[c.index].text;
    double v = 0.0;
    switch (parseNumber(cell, v)) {
      case NumberStatus::Ok:
        return v;
      case NumberStatus::Empty:
        fail(c, "empty cell, expected a number");
      case NumberStatus::NotFinite:
        fail(c, quoted(cell) + " is not a finite number");
      case NumberStatus::OutOfRange:
        fail(c, quoted(cell) + " is out of the range of a double");
      case NumberStatus::NotANumber:
        break;
    }
    // A ';' or tab file from a locale with decimal commas is the likely cause.
    const bool decimal_comma = sep_ != ',' && cell.find(',') != std::string_view::npos;
    fail(c, quoted(cell) + " is not a number" + (decimal_comma ? " (decimals are written with '.')" : ""));
  }

  void checkAngle(Joint j, const Column& c, double rad) const {
    const JointLimits& lim = limits_.of(j);
    const std::string what = std::string(jointName(j)) + " angle " + fmt(radToDeg(rad), 3) + " deg is ";
    if (rad < lim.min_angle_rad) fail(c, what + "below the limit " + fmt(radToDeg(lim.min_angle_rad), 3) + " deg");
    if (rad > lim.max_angle_rad) fail(c, what + "above the limit " + fmt(radToDeg(lim.max_angle_rad), 3) + " deg");
  }

  const std::string& file_;
  const ResolvedColumns& cols_;
  const ProfileLimits& limits_;
  std::size_t n_cells_;
  char sep_;
  double stride_s_;
  std::size_t line_ = 0;
  const csv::Record* row_ = nullptr;  // the record being parsed
};

// ---------------------------------------------------------------------------------------------------
// One cycle from the table: the closing row, the time base, the period
// ---------------------------------------------------------------------------------------------------

// The last row repeats the first one's phase: every joint must agree within the tolerance, then the row
// goes (the spline closes the loop itself; keeping it would give two knots at the same phase).
void dropClosingRow(const std::string& file, const ResolvedColumns& cols, Table& t, const std::string& where) {
  const std::size_t last = t.line.size() - 1;
  for (const Joint j : kAllJoints) {
    const std::optional<Column>& c = cols.joint[jointIndex(j)];
    if (!c) continue;
    const std::vector<double>& a = t.angle_rad[jointIndex(j)];
    const double gap = std::abs(a[last] - a[0]);
    if (gap > kProfileClosingToleranceRad)
      throw ProfileError(file, t.line[last], c->number(), c->name,
                         "profile does not close: " + where + " " + std::string(jointName(j)) + " is " +
                             fmt(radToDeg(a[last]), 3) + " deg but the first row (line " + std::to_string(t.line[0]) +
                             ") is " + fmt(radToDeg(a[0]), 3) + " deg, " + fmt(radToDeg(gap), 3) +
                             " deg apart (at most " + fmt(radToDeg(kProfileClosingToleranceRad), 3) + " deg)");
  }
  t.axis.pop_back();
  for (std::vector<double>& a : t.angle_rad)
    if (!a.empty()) a.pop_back();
  if (!t.contact.empty()) t.contact.pop_back();
  t.line.pop_back();
}

struct Cycle {
  std::vector<double> time_s;
  double period_s = 0.0;
};

// Which of stride= / period= the file's time axis takes; known once the header is read (a native file
// decides between time and % only there), so checked before any row is.
void checkCycleKeys(const std::string& file, const ResolvedColumns& cols, const ColumnMapping& m,
                    std::size_t header_line) {
  const auto fail = [&](const std::string& detail) {
    throw ProfileError(file, header_line, cols.time.number(), cols.time.name, detail);
  };
  if (cols.is_pct && m.period_s > 0.0) fail("a % file takes stride=<seconds>, not period=");
  if (cols.is_pct && !(m.stride_period_s > 0.0))
    fail("gives % of the gait cycle, so the stride period is needed: add stride=<seconds> to the mapping");
  if (!cols.is_pct && m.stride_period_s > 0.0) fail("a time file takes period=<seconds> (optional), not stride=");
}

Cycle pctCycle(const std::string& file, const ResolvedColumns& cols, const ColumnMapping& m, Table& t) {
  if (t.axis.back() == 100.0) {
    if (t.axis.front() != 0.0)
      throw ProfileError(
          file, t.line.back(), cols.time.number(), cols.time.name,
          "the 100 % row closes the cycle onto 0 %, but the first row is at " + fmt(t.axis.front(), 6) + " %");
    dropClosingRow(file, cols, t, "at 100 %");
  }
  Cycle c;
  c.period_s = m.stride_period_s;
  c.time_s.reserve(t.axis.size());
  for (const double pct : t.axis) c.time_s.push_back(pct / 100.0 * m.stride_period_s);
  return c;
}

// Whether a time file read without period= ends on a closing row: the last row is back at the first row's
// angles (every joint within kProfileClosingToleranceRad) and the rows are evenly spaced, so the last one
// sits exactly one cycle after the first. On an uneven grid a last row near the first row's angles may as
// well be a sample one step before the wrap; it stays a sample there (period= tells the closing row apart).
bool lastRowClosesTheCycle(const ResolvedColumns& cols, const Table& t) {
  const std::size_t n = t.axis.size();
  if (n < 3) return false;
  for (const Joint j : kAllJoints) {
    if (!cols.joint[jointIndex(j)]) continue;
    const std::vector<double>& a = t.angle_rad[jointIndex(j)];
    if (std::abs(a[n - 1] - a[0]) > kProfileClosingToleranceRad) return false;
  }
  const double mean_step = (t.axis[n - 1] - t.axis[0]) / static_cast<double>(n - 1);
  for (std::size_t i = 1; i < n; ++i)
    if (std::abs((t.axis[i] - t.axis[i - 1]) - mean_step) > kProfileUniformStepTolerance * mean_step) return false;
  return true;
}

// A cycle length derived from a time file's rows, reported at the last row (whose time decides it).
void checkDerivedPeriod(const std::string& file, const ResolvedColumns& cols, const Table& t, double period_s,
                        const std::string& how) {
  const std::string problem = periodBoundProblem(period_s);
  if (problem.empty()) return;
  const bool too_long = period_s > kMaxProfilePeriodS;
  throw ProfileError(file, t.line.back(), cols.time.number(), cols.time.name,
                     "the cycle would last " + gfmt(period_s) + " s (" + how + "), " + problem +
                         (too_long ? std::string(kMillisecondsHint) : std::string()));
}

Cycle timeCycle(const std::string& file, const ResolvedColumns& cols, const ColumnMapping& m, Table& t) {
  const double t0 = t.axis.front();
  Cycle c;
  if (m.period_s > 0.0) {
    const double span = t.axis.back() - t0;
    // A last row one period after the first is the closing point, as the 100 % row of a % file.
    if (t.axis.size() > 1 && std::abs(span - m.period_s) <= 1e-9 * m.period_s) {
      dropClosingRow(file, cols, t, "one period after the first row,");
    } else if (span > m.period_s) {
      throw ProfileError(file, t.line.back(), cols.time.number(), cols.time.name,
                         "time " + secondsText(t.axis.back()) + " is " + secondsText(span) +
                             " after the first row, beyond the period " + secondsText(m.period_s) +
                             " given by period=");
    }
    c.period_s = m.period_s;
  } else if (t.axis.size() >= 2) {
    const std::size_t n = t.axis.size();
    const double span = t.axis[n - 1] - t0;
    if (lastRowClosesTheCycle(cols, t)) {
      c.period_s = span;
      checkDerivedPeriod(file, cols, t, c.period_s, "from the first row to this closing row");
      dropClosingRow(file, cols, t, "closing the cycle,");  // cannot refuse: the angles were compared above
    } else {
      // The file is one cycle; its last sample is followed by the first one after one more step.
      c.period_s = span + (t.axis[n - 1] - t.axis[n - 2]);
      checkDerivedPeriod(file, cols, t, c.period_s, "from the first row to this one plus one more step");
    }
  }
  c.time_s.reserve(t.axis.size());
  for (const double ts : t.axis) c.time_s.push_back(ts - t0);
  return c;
}

// ---------------------------------------------------------------------------------------------------
// Limits of the interpolated motion (the samples' angles were checked row by row)
// ---------------------------------------------------------------------------------------------------

class MotionChecker {
 public:
  MotionChecker(const std::string& file, const Table& t, double period_s, bool is_pct)
      : file_(file), t_(t), period_s_(period_s), is_pct_(is_pct) {}

  // Exact extrema of the spline (PeriodicSpline finds them analytically, which is both tighter and
  // cheaper than sampling each interval densely).
  void check(Joint j, const Column& c, const PeriodicSpline& s, const JointLimits& lim) const {
    const std::string name(jointName(j));
    const PeriodicSpline::Extremum lo = s.minValue(), hi = s.maxValue();
    if (lo.value < lim.min_angle_rad)
      fail(c, s, lo,
           "between samples the interpolated " + name + " angle reaches " + fmt(radToDeg(lo.value), 3) +
               " deg, below the limit " + fmt(radToDeg(lim.min_angle_rad), 3) + " deg");
    if (hi.value > lim.max_angle_rad)
      fail(c, s, hi,
           "between samples the interpolated " + name + " angle reaches " + fmt(radToDeg(hi.value), 3) +
               " deg, above the limit " + fmt(radToDeg(lim.max_angle_rad), 3) + " deg");
    const std::string hint = is_pct_ ? "; a longer stride= lowers it" : "";
    const PeriodicSpline::Extremum v = s.maxAbsD1();
    if (std::abs(v.value) > lim.max_velocity_rad_s)
      fail(c, s, v,
           name + " velocity reaches " + fmt(radToDeg(v.value), 1) + " deg/s (" + fmt(v.value, 3) +
               " rad/s), beyond the limit " + fmt(radToDeg(lim.max_velocity_rad_s), 1) + " deg/s (" +
               fmt(lim.max_velocity_rad_s, 3) + " rad/s)" + hint);
    const PeriodicSpline::Extremum a = s.maxAbsD2();
    if (std::abs(a.value) > lim.max_accel_rad_s2)
      fail(c, s, a,
           name + " acceleration reaches " + fmt(radToDeg(a.value), 0) + " deg/s^2 (" + fmt(a.value, 1) +
               " rad/s^2), beyond the limit " + fmt(radToDeg(lim.max_accel_rad_s2), 0) + " deg/s^2 (" +
               fmt(lim.max_accel_rad_s2, 1) + " rad/s^2)" + hint);
  }

 private:
  // Reported at the data line nearest the violation, with where in the cycle it happens.
  [[noreturn]] void fail(const Column& c, const PeriodicSpline& s, const PeriodicSpline::Extremum& e,
                         const std::string& what) const {
    const std::size_t k = s.nearestKnot(e.interval, e.dx);
    // Knots are times in the cycle (a % file that starts after 0 % keeps its phase), e.x in [x_0, x_0 + period).
    const double t_in_cycle = e.x >= period_s_ ? e.x - period_s_ : e.x;
    const double pct = 100.0 * t_in_cycle / period_s_;
    throw ProfileError(file_, t_.line[k], c.number(), c.name,
                       what + " (at " + fmt(pct, 1) + " % of the cycle, t = " + secondsText(t_in_cycle) +
                           "; nearest data line " + std::to_string(t_.line[k]) + ")");
  }

  const std::string& file_;
  const Table& t_;
  double period_s_;
  bool is_pct_;
};

// The next record, or false at the end; a record that cannot be split is refused at the line and cell
// where the problem is, with the header's name for that cell when there is one (none for the header).
bool nextRecord(const std::string& file, csv::RecordReader& records, char sep,
                const std::vector<std::string_view>* header, csv::Record& out) {
  try {
    return records.next(sep, out);
  } catch (const csv::SyntaxError& e) {
    const bool named = header != nullptr && e.cell() <= header->size();
    throw ProfileError(file, e.line(), e.cell(), named ? std::string((*header)[e.cell() - 1]) : std::string(),
                       e.detail());
  }
}

// Exact bytes: a file just over the limit must not read "64 MiB, over the 64 MiB limit".
[[noreturn]] void failTooLarge(const std::string& file, std::uintmax_t bytes) {
  throw ProfileError(file, 0,
                     "file too large: " + std::to_string(bytes) + " bytes, the limit is 64 MiB (" +
                         std::to_string(kMaxProfileFileBytes) + " bytes)");
}

// The header record, its names and the columns the mapping (or the native format) picks from it.
struct Header {
  Header() = default;
  Header(const Header&) = delete;  // names view into record
  Header& operator=(const Header&) = delete;
  char sep = ',';
  csv::Record record;
  std::vector<std::string_view> names;
  ResolvedColumns cols;
};

void readHeader(const std::string& file, std::string_view text, const ColumnMapping& mapping,
                csv::RecordReader& records, Header& h) {
  h.sep = records.detectSeparator();
  if (!nextRecord(file, records, h.sep, nullptr, h.record))
    throw ProfileError(file, 0,
                       text.empty() ? "no header line: the file is empty"
                                    : "no header line: the file holds only comments or blank lines");
  h.names.clear();
  h.names.reserve(h.record.cells.size());
  for (const csv::Cell& c : h.record.cells) h.names.emplace_back(c.text);
  const HeaderResolver resolver(file, h.record.line, h.names);
  h.cols = mapping.namesColumns() ? resolveMapped(resolver, mapping) : resolveNative(resolver);
}

// What is checked before the header is read: the size, that the file is text, the mapping as a whole.
void checkTextAndMapping(const std::string& file, std::string_view text, const ColumnMapping& mapping) {
  if (text.size() > kMaxProfileFileBytes) failTooLarge(file, text.size());
  // Before anything is parsed, so a binary file is named as such rather than as a bad header.
  if (const std::string problem = nonTextProblem(text); !problem.empty())
    throw ProfileError(file, 0, "not a text CSV file: " + problem);
  if (const std::string problem = mappingProblem(mapping); !problem.empty()) throw ProfileError(file, 0, problem);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Entry points
// ---------------------------------------------------------------------------------------------------

ProfileTimeAxis profileTimeAxis(std::string_view text, const std::string& source_name, const ColumnMapping& mapping) {
  checkTextAndMapping(source_name, text, mapping);
  csv::RecordReader records(text);
  Header header;
  readHeader(source_name, text, mapping, records, header);
  return header.cols.is_pct ? ProfileTimeAxis::PctOfCycle : ProfileTimeAxis::Seconds;
}

GaitProfile parseGaitProfileCsv(std::string_view text, std::string source_name, const ColumnMapping& mapping,
                                const ProfileLimits& limits) {
  const std::string& file = source_name;
  checkTextAndMapping(file, text, mapping);
  csv::RecordReader records(text);
  Header header;
  readHeader(file, text, mapping, records, header);
  const ResolvedColumns& cols = header.cols;
  checkCycleKeys(file, cols, mapping, header.record.line);

  Table table;
  RowParser rows(file, cols, limits, header.names.size(), header.sep, mapping.stride_period_s);
  for (csv::Record r; nextRecord(file, records, header.sep, &header.names, r);) rows.parse(r, table);
  if (table.line.empty()) throw ProfileError(file, header.record.line, "no data rows after the header");

  Cycle cycle = cols.is_pct ? pctCycle(file, cols, mapping, table) : timeCycle(file, cols, mapping, table);
  if (table.line.size() < kMinProfilePoints)
    throw ProfileError(file, 0,
                       "too few points: " + std::to_string(table.line.size()) + " in the cycle, at least " +
                           std::to_string(kMinProfilePoints) + " are needed");

  GaitSamples samples;
  samples.time_s = std::move(cycle.time_s);
  samples.angle_rad = std::move(table.angle_rad);
  samples.contact = std::move(table.contact);
  std::optional<GaitProfile> profile;
  try {
    profile.emplace(std::move(samples), cycle.period_s, source_name, fnv1a64(text));
  } catch (const std::invalid_argument& e) {
    // The checks above should leave nothing for the profile to reject; if they did not, still say which file.
    throw ProfileError(file, 0, e.what());
  }

  const MotionChecker motion(file, table, cycle.period_s, cols.is_pct);
  for (const Joint j : kAllJoints)
    if (const std::optional<Column>& c = cols.joint[jointIndex(j)])
      motion.check(j, *c, profile->joint(j)->spline(), limits.of(j));
  return std::move(*profile);
}

std::string readProfileFile(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) throw ProfileError(path.string(), 0, "cannot open: no such file");
  if (!std::filesystem::is_regular_file(st)) throw ProfileError(path.string(), 0, "cannot open: not a regular file");
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw ProfileError(path.string(), 0, "cannot open: " + ec.message());
  // Refused before reading, so a wrong path to a huge file costs nothing.
  if (size > kMaxProfileFileBytes) failTooLarge(name, size);

  std::ifstream in(path, std::ios::binary);
  if (!in) throw ProfileError(path.string(), 0, "cannot open for reading (permissions?)");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (in.bad()) throw ProfileError(path.string(), 0, "read error");
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  return bytes;
}

GaitProfile loadGaitProfileCsv(const std::filesystem::path& path, const ColumnMapping& mapping,
                               const ProfileLimits& limits) {
  return parseGaitProfileCsv(readProfileFile(path), path.filename().string(), mapping, limits);
}

}  // namespace rrf
