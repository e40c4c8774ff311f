#include "canopen/eds_file.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

namespace rrf::hw::canopen {

// ---------------------------------------------------------------------------------------------------
// Names and sizes
// ---------------------------------------------------------------------------------------------------
namespace {

std::string locatedMessage(const std::string& file, std::size_t line, const std::string& detail) {
  std::string s = file;
  if (line > 0) s += ":" + std::to_string(line);
  return s + ": " + detail;
}

struct TypeInfo {
  EdsDataType type;
  const char* name;
  std::uint8_t size;
  bool integer;
  bool is_signed;
};
constexpr TypeInfo kTypes[] = {
    {EdsDataType::Boolean, "BOOLEAN", 1, true, false},
    {EdsDataType::Integer8, "INTEGER8", 1, true, true},
    {EdsDataType::Integer16, "INTEGER16", 2, true, true},
    {EdsDataType::Integer32, "INTEGER32", 4, true, true},
    {EdsDataType::Unsigned8, "UNSIGNED8", 1, true, false},
    {EdsDataType::Unsigned16, "UNSIGNED16", 2, true, false},
    {EdsDataType::Unsigned32, "UNSIGNED32", 4, true, false},
    {EdsDataType::Real32, "REAL32", 4, false, true},
    {EdsDataType::VisibleString, "VISIBLE_STRING", 0, false, false},
    {EdsDataType::OctetString, "OCTET_STRING", 0, false, false},
    {EdsDataType::UnicodeString, "UNICODE_STRING", 0, false, false},
    {EdsDataType::TimeOfDay, "TIME_OF_DAY", 6, false, false},
    {EdsDataType::TimeDifference, "TIME_DIFFERENCE", 6, false, false},
    {EdsDataType::Domain, "DOMAIN", 0, false, false},
    {EdsDataType::Integer24, "INTEGER24", 3, true, true},
    {EdsDataType::Real64, "REAL64", 8, false, true},
    {EdsDataType::Integer40, "INTEGER40", 5, true, true},
    {EdsDataType::Integer48, "INTEGER48", 6, true, true},
    {EdsDataType::Integer56, "INTEGER56", 7, true, true},
    {EdsDataType::Integer64, "INTEGER64", 8, true, true},
    {EdsDataType::Unsigned24, "UNSIGNED24", 3, true, false},
    {EdsDataType::Unsigned40, "UNSIGNED40", 5, true, false},
    {EdsDataType::Unsigned48, "UNSIGNED48", 6, true, false},
    {EdsDataType::Unsigned56, "UNSIGNED56", 7, true, false},
    {EdsDataType::Unsigned64, "UNSIGNED64", 8, true, false},
};

const TypeInfo* typeInfo(EdsDataType t) noexcept {
  for (const auto& i : kTypes)
    if (i.type == t) return &i;
  return nullptr;
}

}  // namespace

EdsError::EdsError(std::string file, std::size_t line, std::string detail)
    : std::runtime_error(locatedMessage(file, line, detail)),
      file_(std::move(file)),
      line_(line),
      detail_(std::move(detail)) {}

const char* edsDataTypeName(EdsDataType t) noexcept {
  const TypeInfo* i = typeInfo(t);
  return i ? i->name : nullptr;
}
std::optional<EdsDataType> edsDataTypeFromCode(std::uint16_t code) noexcept {
  const auto t = static_cast<EdsDataType>(code);
  if (typeInfo(t)) return t;
  return std::nullopt;
}
std::uint8_t edsDataTypeSize(EdsDataType t) noexcept {
  const TypeInfo* i = typeInfo(t);
  return i ? i->size : 0;
}
bool edsDataTypeIsInteger(EdsDataType t) noexcept {
  const TypeInfo* i = typeInfo(t);
  return i && i->integer;
}
bool edsDataTypeIsSigned(EdsDataType t) noexcept {
  const TypeInfo* i = typeInfo(t);
  return i && i->integer && i->is_signed;
}

const char* edsAccessName(EdsAccess a) noexcept {
  switch (a) {
    case EdsAccess::Ro:
      return "ro";
    case EdsAccess::Wo:
      return "wo";
    case EdsAccess::Rw:
      return "rw";
    case EdsAccess::Rwr:
      return "rwr";
    case EdsAccess::Rww:
      return "rww";
    case EdsAccess::Const:
      return "const";
  }
  return "?";
}

const char* edsObjectTypeName(EdsObjectType t) noexcept {
  switch (t) {
    case EdsObjectType::Null:
      return "NULL";
    case EdsObjectType::Domain:
      return "DOMAIN";
    case EdsObjectType::DefType:
      return "DEFTYPE";
    case EdsObjectType::DefStruct:
      return "DEFSTRUCT";
    case EdsObjectType::Var:
      return "VAR";
    case EdsObjectType::Array:
      return "ARRAY";
    case EdsObjectType::Record:
      return "RECORD";
  }
  return "?";
}

std::string formatObjectAddress(std::uint16_t index, std::uint8_t subindex) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04X:%02X", static_cast<unsigned>(index), static_cast<unsigned>(subindex));
  return b;
}

// ---------------------------------------------------------------------------------------------------
// Integer comparisons in an entry's signedness
// ---------------------------------------------------------------------------------------------------
namespace {

// -1, 0, 1; signed values are sign-extended to 64 bits already.
int compareBits(std::uint64_t a, std::uint64_t b, bool is_signed) noexcept {
  if (is_signed) {
    const auto sa = static_cast<std::int64_t>(a), sb = static_cast<std::int64_t>(b);
    return sa < sb ? -1 : (sa > sb ? 1 : 0);
  }
  return a < b ? -1 : (a > b ? 1 : 0);
}

std::uint64_t signExtend(std::uint64_t v, unsigned bytes) noexcept {
  if (bytes >= 8 || bytes == 0) return v;
  const unsigned bits = 8 * bytes;
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
  v &= mask;
  if (v & (std::uint64_t{1} << (bits - 1))) v |= ~mask;
  return v;
}

}  // namespace

bool EdsEntry::withinLimits(std::uint64_t raw_value, std::uint8_t node) const noexcept {
  if (!edsDataTypeIsInteger(data_type)) return true;
  const bool s = isSigned();
  const std::uint64_t v = s ? signExtend(raw_value, size()) : raw_value;
  if (low_limit.given() && compareBits(v, low_limit.resolved(node), s) < 0) return false;
  if (high_limit.given() && compareBits(v, high_limit.resolved(node), s) > 0) return false;
  return true;
}

// ---------------------------------------------------------------------------------------------------
// Parser
// ---------------------------------------------------------------------------------------------------
namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Lower case, runs of whitespace as one space: how names are compared.
std::string normalName(std::string_view s) {
  std::string out;
  bool space = false;
  for (char c : trim(s)) {
    if (std::isspace(static_cast<unsigned char>(c))) {
      space = true;
      continue;
    }
    if (space && !out.empty()) out += ' ';
    space = false;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

bool allHex(std::string_view s) {
  return !s.empty() &&
         std::all_of(s.begin(), s.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
}

struct KeyValue {
  std::string key;  // as written
  std::string value;
  std::size_t line = 0;
};

struct Section {
  std::string name;  // as written
  std::size_t line = 0;
  std::map<std::string, KeyValue> keys;  // by lower-case key
  const KeyValue* get(std::string_view lower_key) const {
    auto it = keys.find(std::string(lower_key));
    return it == keys.end() ? nullptr : &it->second;
  }
};

// An unsigned number in decimal, 0x hex or (leading 0) octal, as CiA 306 allows. nullopt when the text
// is not such a number or exceeds 64 bits.
std::optional<std::uint64_t> parseMagnitude(std::string_view s) {
  if (s.empty()) return std::nullopt;
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s.remove_prefix(2);
  } else if (s.size() > 1 && s[0] == '0') {
    base = 8;
    s.remove_prefix(1);
  }
  std::uint64_t v = 0;
  for (char c : s) {
    int d;
    if (c >= '0' && c <= '9')
      d = c - '0';
    else if (c >= 'a' && c <= 'f')
      d = c - 'a' + 10;
    else if (c >= 'A' && c <= 'F')
      d = c - 'A' + 10;
    else
      return std::nullopt;
    if (d >= base) return std::nullopt;
    const auto ub = static_cast<std::uint64_t>(base);
    if (v > (std::numeric_limits<std::uint64_t>::max() - static_cast<std::uint64_t>(d)) / ub) return std::nullopt;
    v = v * ub + static_cast<std::uint64_t>(d);
  }
  return v;
}

}  // namespace

// The parser, a friend of EdsFile (it fills the private members).
class EdsParser {
 public:
  EdsParser(std::string_view text, std::string source) : text_(text), source_(std::move(source)) {}

  EdsFile run() {
    EdsFile f;
    f.source_ = source_;
    readSections();
    const Section* file_info = section("fileinfo");
    if (!file_info)
      f.warnings_.push_back("the file has no [FileInfo] section");
    else
      for (const auto& [k, kv] : file_info->keys) f.file_info_[k] = kv.value;
    readDeviceInfo(f);
    readComments(f);
    readCommissioning(f);
    readObjects(f);
    return f;
  }

 private:
  [[noreturn]] void fail(std::size_t line, const std::string& detail) const { throw EdsError(source_, line, detail); }

  void readSections() {
    std::size_t line_no = 0;
    std::size_t pos = 0;
    Section* current = nullptr;
    while (pos <= text_.size()) {
      const std::size_t nl = text_.find('\n', pos);
      std::string_view raw = text_.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
      pos = nl == std::string_view::npos ? text_.size() + 1 : nl + 1;
      ++line_no;
      const std::string line = trim(raw);  // also drops the CR of a CRLF file
      if (line.empty() || line[0] == ';') continue;
      if (line[0] == '[') {
        const std::size_t close = line.find(']');
        if (close == std::string::npos) fail(line_no, "malformed section header '" + line + "': no closing ']'");
        if (!trim(std::string_view(line).substr(close + 1)).empty() &&
            trim(std::string_view(line).substr(close + 1))[0] != ';')
          fail(line_no, "malformed section header '" + line + "': text after ']'");
        const std::string name = trim(std::string_view(line).substr(1, close - 1));
        if (name.empty()) fail(line_no, "malformed section header '" + line + "': empty name");
        const std::string key = lower(name);
        if (auto it = sections_.find(key); it != sections_.end())
          fail(line_no, "section [" + name + "] appears twice (first on line " + std::to_string(it->second.line) + ")");
        Section& s = sections_[key];
        s.name = name;
        s.line = line_no;
        current = &s;
        continue;
      }
      const std::size_t eq = line.find('=');
      if (eq == std::string::npos)
        fail(line_no, "malformed line '" + line + "': expected [section], key=value or a ; comment");
      const std::string key = trim(std::string_view(line).substr(0, eq));
      if (key.empty()) fail(line_no, "malformed line '" + line + "': no key before '='");
      if (!current) fail(line_no, "'" + key + "' appears before any [section]");
      const std::string lkey = lower(key);
      if (auto it = current->keys.find(lkey); it != current->keys.end())
        fail(line_no, "[" + current->name + "] gives '" + key + "' twice (first on line " +
                          std::to_string(it->second.line) + ")");
      current->keys[lkey] = KeyValue{key, trim(std::string_view(line).substr(eq + 1)), line_no};
    }
  }

  const Section* section(std::string_view lower_name) const {
    auto it = sections_.find(std::string(lower_name));
    return it == sections_.end() ? nullptr : &it->second;
  }

  // An unsigned key of a non-object section (VendorNumber, NodeId, ...) that must fit `max`.
  std::uint64_t unsignedKey(const Section& s, const KeyValue& kv, std::uint64_t max) const {
    const auto v = parseMagnitude(kv.value);
    if (!v) fail(kv.line, "[" + s.name + "] " + kv.key + ": '" + kv.value + "' is not a number");
    if (*v > max) fail(kv.line, "[" + s.name + "] " + kv.key + ": " + kv.value + " is above " + std::to_string(max));
    return *v;
  }
  bool flagKey(const Section& s, const KeyValue& kv) const {
    const auto v = parseMagnitude(kv.value);
    if (!v || *v > 1) fail(kv.line, "[" + s.name + "] " + kv.key + ": '" + kv.value + "' is not 0 or 1");
    return *v == 1;
  }

  void readDeviceInfo(EdsFile& f) const {
    const Section* s = section("deviceinfo");
    if (!s) fail(0, "the file has no [DeviceInfo] section (is it an EDS?)");
    EdsDeviceInfo& d = f.device_info_;
    for (const auto& [k, kv] : s->keys) {
      if (k == "vendorname")
        d.vendor_name = kv.value;
      else if (k == "productname")
        d.product_name = kv.value;
      else if (k == "ordercode")
        d.order_code = kv.value;
      else if (k == "vendornumber")
        d.vendor_number = static_cast<std::uint32_t>(unsignedKey(*s, kv, 0xFFFFFFFFu));
      else if (k == "productnumber")
        d.product_number = static_cast<std::uint32_t>(unsignedKey(*s, kv, 0xFFFFFFFFu));
      else if (k == "revisionnumber")
        d.revision_number = static_cast<std::uint32_t>(unsignedKey(*s, kv, 0xFFFFFFFFu));
      else if (k == "granularity")
        d.granularity = static_cast<std::uint8_t>(unsignedKey(*s, kv, 64));
      else if (k == "nrofrxpdo")
        d.nr_of_rx_pdo = static_cast<std::uint16_t>(unsignedKey(*s, kv, 512));
      else if (k == "nroftxpdo")
        d.nr_of_tx_pdo = static_cast<std::uint16_t>(unsignedKey(*s, kv, 512));
      else if (k == "simplebootupslave")
        d.simple_boot_up_slave = flagKey(*s, kv);
      else if (k == "simplebootupmaster")
        d.simple_boot_up_master = flagKey(*s, kv);
      else if (k == "lss_supported")
        d.lss_supported = flagKey(*s, kv);
      else if (k == "dynamicchannelssupported")
        d.dynamic_channels_supported = flagKey(*s, kv);
      else if (k == "groupmessaging")
        d.group_messaging = flagKey(*s, kv);
      else if (k.rfind("baudrate_", 0) == 0) {
        const auto rate = parseMagnitude(k.substr(9));
        if (!rate || *rate == 0 || *rate > 1000)
          fail(kv.line, "[DeviceInfo] " + kv.key + ": not a bit rate in kbit/s (BaudRate_10 ... BaudRate_1000)");
        if (flagKey(*s, kv)) d.baud_rates_kbit.push_back(static_cast<unsigned>(*rate));
      }
      // Other keys (CANopenSafetySupported, vendor additions) are not needed here.
    }
    std::sort(d.baud_rates_kbit.begin(), d.baud_rates_kbit.end());
  }

  void readComments(EdsFile& f) const {
    const Section* s = section("comments");
    if (!s) return;
    const KeyValue* lines = s->get("lines");
    if (!lines) fail(s->line, "[Comments] has no Lines=n");
    const auto n = unsignedKey(*s, *lines, 0xFFFF);
    for (std::uint64_t k = 1; k <= n; ++k) {
      const KeyValue* kv = s->get("line" + std::to_string(k));
      if (!kv) fail(lines->line, "[Comments] says Lines=" + lines->value + " but has no Line" + std::to_string(k));
      f.comments_.push_back(kv->value);
    }
  }

  void readCommissioning(EdsFile& f) const {
    const Section* s = section("devicecomissioning");
    if (!s) s = section("devicecommissioning");  // the usual English spelling, seen in some tools' output
    if (!s) return;
    f.is_dcf_ = true;
    if (const KeyValue* kv = s->get("nodeid")) {
      const auto n = unsignedKey(*s, *kv, 127);
      if (n == 0) fail(kv->line, "[" + s->name + "] NodeId: 0 is not a node id (1..127)");
      f.dcf_node_id_ = static_cast<std::uint8_t>(n);
    }
  }

  // A value of `entry`'s type from `kv` (DefaultValue, LowLimit, HighLimit, ParameterValue).
  EdsValue parseValue(const EdsEntry& entry, const KeyValue& kv, const std::string& where) const {
    EdsValue v;
    v.text = kv.value;
    if (v.text.empty()) return v;
    const EdsDataType t = entry.data_type;
    const std::string what = where + " " + kv.key + " '" + kv.value + "'";
    if (t == EdsDataType::Real32 || t == EdsDataType::Real64) {
      char* end = nullptr;
      errno = 0;
      v.real = std::strtod(v.text.c_str(), &end);
      if (end == v.text.c_str() || *end != '\0' || errno == ERANGE)
        fail(kv.line, what + ": not a number for " + edsDataTypeName(t));
      return v;
    }
    if (!edsDataTypeIsInteger(t)) return v;  // strings and domains: kept as text
    std::string s = v.text;
    // "$NODEID+0x180", "0x180+$NODEID", "$NODEID": the node id is added when the device is known.
    std::string ls = lower(s);
    if (const std::size_t at = ls.find("$nodeid"); at != std::string::npos) {
      v.node_relative = true;
      std::string rest = trim(ls.substr(0, at)) + "#" + trim(ls.substr(at + 7));
      // rest is "<before>#<after>": exactly one side may be "<number>+" / "+<number>".
      std::string number;
      if (rest == "#")
        number = "0";
      else if (rest.front() == '#' && rest.size() > 1 && rest[1] == '+')
        number = trim(rest.substr(2));
      else if (rest.back() == '#' && rest.size() > 1 && rest[rest.size() - 2] == '+')
        number = trim(rest.substr(0, rest.size() - 2));
      else
        fail(kv.line, what + ": expected $NODEID, $NODEID+<number> or <number>+$NODEID");
      s = number;
    }
    bool negative = false;
    if (!s.empty() && (s[0] == '-' || s[0] == '+')) {
      negative = s[0] == '-';
      s = trim(std::string_view(s).substr(1));
    }
    const auto mag = parseMagnitude(s);
    if (!mag)
      fail(kv.line, what + ": not a number (decimal, 0x hex or octal with a leading 0) for " + edsDataTypeName(t));
    const unsigned bytes = edsDataTypeSize(t);
    const unsigned bits = 8 * bytes;
    const bool hex_or_octal = s.size() > 1 && s[0] == '0';
    const std::uint64_t umax = bits >= 64 ? std::numeric_limits<std::uint64_t>::max() : (std::uint64_t{1} << bits) - 1;
    if (t == EdsDataType::Boolean) {
      if (negative || *mag > 1) fail(kv.line, what + ": a BOOLEAN is 0 or 1");
      v.bits = *mag;
      return v;
    }
    if (!edsDataTypeIsSigned(t)) {
      if (negative && *mag != 0) fail(kv.line, what + ": negative, but " + edsDataTypeName(t) + " has no sign");
      if (*mag > umax) fail(kv.line, what + ": does not fit " + edsDataTypeName(t));
      v.bits = *mag;
      return v;
    }
    // Signed: a decimal is the value; a hex or octal number without '-' may be the two's complement
    // pattern (0xFFFA for -6 in an INTEGER16), which vendors' tools write.
    const std::uint64_t smax = (std::uint64_t{1} << (bits - 1)) - 1;  // bits <= 64
    if (negative) {
      if (*mag > smax + 1) fail(kv.line, what + ": does not fit " + edsDataTypeName(t));
      v.bits = ~*mag + 1;  // two's complement of the magnitude, in 64 bits
    } else if (hex_or_octal) {
      if (*mag > umax) fail(kv.line, what + ": does not fit " + edsDataTypeName(t));
      v.bits = signExtend(*mag, bytes);
    } else {
      if (*mag > smax) fail(kv.line, what + ": does not fit " + edsDataTypeName(t));
      v.bits = *mag;
    }
    return v;
  }

  EdsAccess parseAccess(const KeyValue& kv, const std::string& where) const {
    const std::string a = lower(kv.value);
    if (a == "ro") return EdsAccess::Ro;
    if (a == "wo") return EdsAccess::Wo;
    if (a == "rw") return EdsAccess::Rw;
    if (a == "rwr") return EdsAccess::Rwr;
    if (a == "rww") return EdsAccess::Rww;
    if (a == "const") return EdsAccess::Const;
    fail(kv.line, where + " AccessType '" + kv.value + "': unknown (ro, wo, rw, rwr, rww, const)");
  }

  EdsDataType parseDataType(const KeyValue& kv, const std::string& where) const {
    const auto code = parseMagnitude(kv.value);
    if (!code || *code > 0xFFFF) fail(kv.line, where + " DataType '" + kv.value + "': not a number");
    const auto t = edsDataTypeFromCode(static_cast<std::uint16_t>(*code));
    if (!t) {
      char b[96];
      std::snprintf(b, sizeof b, " DataType 0x%04X: unknown data type", static_cast<unsigned>(*code));
      fail(kv.line, where + b);
    }
    return *t;
  }

  // Fills the data keys of an entry from its section (a VAR object or a sub-index section); `fallback`
  // (the compact array's object section) provides what the entry's own section does not.
  void readEntryKeys(EdsEntry& e, const Section& s, const std::string& where, bool need_type) const {
    const KeyValue* name = s.get("parametername");
    if (!name) fail(s.line, where + " has no ParameterName");
    e.name = name->value;
    const KeyValue* dt = s.get("datatype");
    if (dt)
      e.data_type = parseDataType(*dt, where);
    else if (need_type)
      fail(s.line, where + " has no DataType");
    const KeyValue* acc = s.get("accesstype");
    if (acc)
      e.access = parseAccess(*acc, where);
    else if (need_type)
      fail(s.line, where + " has no AccessType");
    if (const KeyValue* pm = s.get("pdomapping")) {
      const auto v = parseMagnitude(pm->value);
      if (!v || *v > 1) fail(pm->line, where + " PDOMapping '" + pm->value + "': not 0 or 1");
      e.pdo_mapping = *v == 1;
    }
    if (const KeyValue* kv = s.get("defaultvalue")) e.default_value = parseValue(e, *kv, where);
    if (const KeyValue* kv = s.get("lowlimit")) e.low_limit = parseValue(e, *kv, where);
    if (const KeyValue* kv = s.get("highlimit")) e.high_limit = parseValue(e, *kv, where);
    if (const KeyValue* kv = s.get("parametervalue")) e.parameter_value = parseValue(e, *kv, where);
    checkLimits(e, s, where);
  }

  void checkLimits(const EdsEntry& e, const Section& s, const std::string& where) const {
    if (!edsDataTypeIsInteger(e.data_type)) return;
    const bool sg = e.isSigned();
    const std::uint8_t node = 1;  // node-relative limits and defaults shift together; any valid node id will do
    const KeyValue* lo = s.get("lowlimit");
    const KeyValue* hi = s.get("highlimit");
    if (e.low_limit.given() && e.high_limit.given() &&
        compareBits(e.low_limit.resolved(node), e.high_limit.resolved(node), sg) > 0)
      fail(lo->line, where + " limits out of order: LowLimit " + e.low_limit.text + " is above HighLimit " +
                         e.high_limit.text + " (line " + std::to_string(hi->line) + ")");
    auto check = [&](const EdsValue& v, const char* key) {
      if (!v.given()) return;
      if (v.node_relative != e.low_limit.node_relative && e.low_limit.given()) return;
      if (v.node_relative != e.high_limit.node_relative && e.high_limit.given()) return;
      const std::uint64_t x = v.resolved(node);
      if ((e.low_limit.given() && compareBits(x, e.low_limit.resolved(node), sg) < 0) ||
          (e.high_limit.given() && compareBits(x, e.high_limit.resolved(node), sg) > 0))
        fail(s.get(lower(key))->line, where + " " + key + " " + v.text + " lies outside LowLimit " +
                                          (e.low_limit.given() ? e.low_limit.text : "(none)") + " .. HighLimit " +
                                          (e.high_limit.given() ? e.high_limit.text : "(none)"));
    };
    check(e.default_value, "DefaultValue");
    check(e.parameter_value, "ParameterValue");
  }

  void readObjects(EdsFile& f) {
    // The object lists: which indices the file declares, and in which list.
    std::map<std::uint16_t, std::pair<EdsObjectList, std::size_t>> listed;  // index -> list, line
    struct ListName {
      const char* key;
      const char* name;
      EdsObjectList list;
    };
    constexpr ListName kLists[] = {{"mandatoryobjects", "MandatoryObjects", EdsObjectList::Mandatory},
                                   {"optionalobjects", "OptionalObjects", EdsObjectList::Optional},
                                   {"manufacturerobjects", "ManufacturerObjects", EdsObjectList::Manufacturer}};
    for (const auto& l : kLists) {
      const Section* s = section(l.key);
      if (!s) {
        if (l.list == EdsObjectList::Mandatory) fail(0, "the file has no [MandatoryObjects] section (is it an EDS?)");
        continue;
      }
      const KeyValue* count = s->get("supportedobjects");
      if (!count) fail(s->line, std::string("[") + l.name + "] has no SupportedObjects=n");
      const auto n = unsignedKey(*s, *count, 0xFFFF);
      for (const auto& [k, kv] : s->keys) {
        if (k == "supportedobjects") continue;
        const auto pos = parseMagnitude(k);
        if (!pos || *pos == 0 || *pos > n || k[0] == '0')
          fail(kv.line, std::string("[") + l.name + "] entry '" + kv.key + "': expected 1.." + std::to_string(n) +
                            " (SupportedObjects=" + count->value + ")");
      }
      for (std::uint64_t k = 1; k <= n; ++k) {
        const KeyValue* kv = s->get(std::to_string(k));
        if (!kv)
          fail(count->line, std::string("[") + l.name + "] says SupportedObjects=" + count->value +
                                " but has no entry " + std::to_string(k));
        const auto idx = parseMagnitude(kv->value);
        if (!idx || *idx == 0 || *idx > 0xFFFF)
          fail(kv->line, std::string("[") + l.name + "] entry " + kv->key + ": '" + kv->value + "' is not an index");
        const auto index = static_cast<std::uint16_t>(*idx);
        if (auto it = listed.find(index); it != listed.end())
          fail(kv->line, std::string("[") + l.name + "] lists " + hex4(index) + " again (first on line " +
                             std::to_string(it->second.second) + ")");
        listed[index] = {l.list, kv->line};
        if (!section(lower(hexName(index))))
          fail(kv->line, std::string("[") + l.name + "] lists " + hex4(index) + " (entry " + kv->key +
                             "), but the file has no section [" + hexName(index) + "]");
      }
    }
    for (std::uint16_t must : {std::uint16_t{0x1000}, std::uint16_t{0x1001}, std::uint16_t{0x1018}})
      if (!listed.count(must)) f.warnings_.push_back("the mandatory object " + hex4(must) + " is not listed");

    // Object sections, then their sub-indices.
    std::map<std::uint16_t, std::map<std::uint8_t, const Section*>> subs;
    for (const auto& [key, s] : sections_) {
      const std::size_t p = key.find("sub");
      if (p != std::string::npos && p > 0 && allHex(key.substr(0, p)) && p <= 4 && allHex(key.substr(p + 3)) &&
          key.size() - p - 3 <= 2) {
        const auto index = static_cast<std::uint16_t>(*parseMagnitude("0x" + key.substr(0, p)));
        const auto sub = static_cast<std::uint8_t>(*parseMagnitude("0x" + key.substr(p + 3)));
        subs[index][sub] = &s;
      }
    }
    for (const auto& [key, s] : sections_) {
      if (!allHex(key) || key.size() > 4) continue;
      const auto index = static_cast<std::uint16_t>(*parseMagnitude("0x" + key));
      EdsObject o;
      o.index = index;
      o.line = s.line;
      if (auto it = listed.find(index); it != listed.end())
        o.list = it->second.first;
      else
        f.warnings_.push_back("section [" + s.name + "] is in no object list");
      readObject(f, o, s, subs[index]);
      subs.erase(index);
    }
    for (const auto& [index, m] : subs)
      if (!m.empty())
        fail(m.begin()->second->line,
             "section [" + m.begin()->second->name + "] has no object section [" + hexName(index) + "]");
    std::sort(f.objects_.begin(), f.objects_.end(),
              [](const EdsObject& a, const EdsObject& b) { return a.index < b.index; });
    std::sort(f.entries_.begin(), f.entries_.end(), [](const EdsEntry& a, const EdsEntry& b) {
      return a.index != b.index ? a.index < b.index : a.subindex < b.subindex;
    });
  }

  void readObject(EdsFile& f, EdsObject& o, const Section& s, const std::map<std::uint8_t, const Section*>& subs) {
    const std::string where = "[" + s.name + "]";
    const KeyValue* name = s.get("parametername");
    if (!name) fail(s.line, where + " has no ParameterName");
    o.name = name->value;
    if (const KeyValue* ot = s.get("objecttype")) {
      const auto v = parseMagnitude(ot->value);
      const bool known = v && (*v == 0x0 || *v == 0x2 || *v == 0x5 || *v == 0x6 || *v == 0x7 || *v == 0x8 || *v == 0x9);
      if (!known)
        fail(ot->line, where + " ObjectType '" + ot->value + "': unknown (0x7 VAR, 0x8 ARRAY, 0x9 RECORD, ...)");
      o.object_type = static_cast<EdsObjectType>(*v);
    }
    const bool compound = o.object_type == EdsObjectType::Array || o.object_type == EdsObjectType::Record ||
                          o.object_type == EdsObjectType::DefStruct;
    if (!compound) {
      if (!subs.empty())
        fail(subs.begin()->second->line, "section [" + subs.begin()->second->name + "] is a sub-index of " + where +
                                             ", which is a " + edsObjectTypeName(o.object_type) +
                                             ", not an ARRAY or RECORD");
      EdsEntry e;
      e.index = o.index;
      e.line = s.line;
      if (o.object_type == EdsObjectType::Domain) {
        e.data_type = EdsDataType::Domain;
        e.access = EdsAccess::Rw;
      }
      readEntryKeys(e, s, where, o.object_type == EdsObjectType::Var || o.object_type == EdsObjectType::DefType);
      f.entries_.push_back(std::move(e));
      f.objects_.push_back(o);
      return;
    }
    if (const KeyValue* compact = s.get("compactsubobj"); compact && compact->value != "0") {
      readCompact(f, o, s, *compact, where);
      return;
    }
    const KeyValue* sn = s.get("subnumber");
    if (!sn) fail(s.line, where + " is an " + edsObjectTypeName(o.object_type) + " without SubNumber");
    o.sub_number = static_cast<std::uint8_t>(unsignedKey(s, *sn, 255));
    if (subs.size() != o.sub_number)
      fail(sn->line, where + " SubNumber=" + sn->value + ", but the file has " + std::to_string(subs.size()) +
                         " sub-index sections [" + s.name + "subN]");
    for (const auto& [sub, ss] : subs) {
      EdsEntry e;
      e.index = o.index;
      e.subindex = sub;
      e.line = ss->line;
      readEntryKeys(e, *ss, "[" + ss->name + "]", true);
      f.entries_.push_back(std::move(e));
    }
    f.objects_.push_back(o);
  }

  // CompactSubObj=n: sub 0 (UNSIGNED8, ro, = n) and subs 1..n of the object's type, named and valued by
  // the optional [xxxxName] / [xxxxValue] sections.
  void readCompact(EdsFile& f, EdsObject& o, const Section& s, const KeyValue& compact, const std::string& where) {
    const auto n = unsignedKey(s, compact, 254);
    o.sub_number = static_cast<std::uint8_t>(n + 1);
    EdsEntry sub0;
    sub0.index = o.index;
    sub0.name = "Number of entries";
    sub0.data_type = EdsDataType::Unsigned8;
    sub0.access = EdsAccess::Ro;
    sub0.default_value.text = std::to_string(n);
    sub0.default_value.bits = n;
    sub0.line = s.line;
    f.entries_.push_back(sub0);
    EdsEntry proto;
    proto.index = o.index;
    proto.line = s.line;
    readEntryKeys(proto, s, where, true);
    const Section* names = section(lower(s.name) + "name");
    const Section* values = section(lower(s.name) + "value");
    for (std::uint64_t k = 1; k <= n; ++k) {
      EdsEntry e = proto;
      e.subindex = static_cast<std::uint8_t>(k);
      e.name = o.name + std::to_string(k);
      if (names)
        if (const KeyValue* kv = names->get(std::to_string(k))) e.name = kv->value;
      if (values)
        if (const KeyValue* kv = values->get(std::to_string(k))) {
          e.parameter_value = parseValue(e, *kv, "[" + values->name + "]");
          checkLimits(e, *values, "[" + values->name + "]");
        }
      f.entries_.push_back(std::move(e));
    }
    f.objects_.push_back(o);
  }

  static std::string hexName(std::uint16_t index) {
    char b[8];
    std::snprintf(b, sizeof b, "%04X", static_cast<unsigned>(index));
    return b;
  }
  static std::string hex4(std::uint16_t index) { return "0x" + hexName(index); }

  std::string_view text_;
  std::string source_;
  std::map<std::string, Section> sections_;  // by lower-case name
};

EdsFile EdsFile::parse(std::string_view text, const std::string& source_name) {
  return EdsParser(text, source_name).run();
}

EdsFile EdsFile::load(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw EdsError(path.string(), 0, "cannot open the EDS/DCF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), path.string());
}

const EdsObject* EdsFile::findObject(std::uint16_t index) const noexcept {
  auto it = std::lower_bound(objects_.begin(), objects_.end(), index,
                             [](const EdsObject& o, std::uint16_t i) { return o.index < i; });
  return it != objects_.end() && it->index == index ? &*it : nullptr;
}

const EdsEntry* EdsFile::find(std::uint16_t index, std::uint8_t subindex) const noexcept {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), std::pair{index, subindex},
                             [](const EdsEntry& e, std::pair<std::uint16_t, std::uint8_t> k) {
                               return e.index != k.first ? e.index < k.first : e.subindex < k.second;
                             });
  return it != entries_.end() && it->index == index && it->subindex == subindex ? &*it : nullptr;
}

std::vector<const EdsEntry*> EdsFile::findByName(std::string_view name) const {
  const std::string want = normalName(name);
  std::vector<const EdsEntry*> out;
  for (const EdsEntry& e : entries_) {
    bool match = normalName(e.name) == want;
    const EdsObject* o = findObject(e.index);
    if (!match && o && o->object_type != EdsObjectType::Var) match = normalName(o->name + "/" + e.name) == want;
    if (match) out.push_back(&e);
  }
  return out;
}

}  // namespace rrf::hw::canopen
