#include "rig/drive_config_file.hpp"

#include <cctype>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

namespace rrf::hw {

using json = nlohmann::json;

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw DriveConfigError(where + ": " + what);
}

void onlyKeys(const json& j, const std::string& where, std::initializer_list<const char*> allowed) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    std::string list;
    for (const char* a : allowed) {
      ok = ok || it.key() == a;
      list += (list.empty() ? "" : ", ") + std::string(a);
    }
    if (!ok) fail(where, "unknown key '" + it.key() + "' (expected " + list + ")");
  }
}

// A whole number from a JSON number or a string ("0x6087", "-3", "500000").
std::int64_t wholeNumber(const json& j, const std::string& where) {
  if (j.is_number_integer()) {
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(INT64_MAX))
      fail(where, "too large");
    return j.get<std::int64_t>();
  }
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    std::size_t pos = 0;
    long long v = 0;
    try {
      const bool neg = !s.empty() && s[0] == '-';
      const std::string body = neg ? s.substr(1) : s;
      const bool hex = body.size() > 2 && body[0] == '0' && (body[1] == 'x' || body[1] == 'X');
      if (body.empty() || body[0] == '+' || body[0] == '-' || std::isspace(static_cast<unsigned char>(body[0])))
        throw std::invalid_argument("sign");
      const unsigned long long u = std::stoull(body, &pos, hex ? 16 : 10);
      if (pos != body.size() || u > static_cast<unsigned long long>(INT64_MAX)) throw std::invalid_argument("rest");
      v = neg ? -static_cast<long long>(u) : static_cast<long long>(u);
    } catch (const std::exception&) {
      fail(where, "'" + s + "' is not a whole number (decimal or 0x hex)");
    }
    return v;
  }
  if (j.is_number()) fail(where, "expected a whole number, got " + j.dump());
  fail(where, "expected a number or a string such as \"0x6087\", got " + j.dump());
}

std::int64_t wholeIn(const json& j, const std::string& where, std::int64_t lo, std::int64_t hi) {
  const std::int64_t v = wholeNumber(j, where);
  if (v < lo || v > hi)
    fail(where, std::to_string(v) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi));
  return v;
}

std::string addressText(std::uint16_t index, std::uint8_t sub) { return canopen::formatObjectAddress(index, sub); }

// The raw bytes of `v` as an object of `size` bytes and signedness `is_signed` holds it (two's
// complement for a negative), or an error naming `where`.
std::uint32_t encodeValue(std::int64_t v, std::uint8_t size, bool is_signed, bool sign_known,
                          const std::string& where) {
  const unsigned bits = 8u * size;
  const std::int64_t umax = (std::int64_t{1} << bits) - 1;
  const std::int64_t smin = -(std::int64_t{1} << (bits - 1));
  const std::int64_t smax = (std::int64_t{1} << (bits - 1)) - 1;
  if (sign_known) {
    if (is_signed && (v < smin || v > umax))
      fail(where, std::to_string(v) + " does not fit a signed " + std::to_string(bits) + "-bit object");
    if (!is_signed && (v < 0 || v > umax))
      fail(where, std::to_string(v) + " does not fit an unsigned " + std::to_string(bits) + "-bit object");
    if (is_signed && v > smax && v <= umax) return static_cast<std::uint32_t>(v);  // a bit pattern, as written
  } else if (v < smin || v > umax) {
    fail(where, std::to_string(v) + " does not fit " + std::to_string(size) + " byte(s)");
  }
  const std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(v) & mask);
}

canopen::ExtraSdoWrite parseExtraWrite(const json& w, const std::string& where, const DriveFileEntry& d,
                                       std::string& label) {
  if (!w.is_object())
    fail(where,
         "expected an object {\"index\", \"subindex\", \"size_bytes\", \"value\"} or {\"parameter\", \"value\"}");
  onlyKeys(w, where, {"parameter", "index", "subindex", "size_bytes", "value", "comment"});
  const bool by_name = w.contains("parameter");
  const bool by_index = w.contains("index");
  if (by_name && by_index) fail(where, "give \"parameter\" or \"index\", not both");
  if (!by_name && !by_index) fail(where, "no \"index\" (or \"parameter\", with an EDS)");
  if (by_name && w.contains("subindex")) fail(where + ".subindex", "not with \"parameter\" (the EDS gives it)");
  if (!w.contains("value")) fail(where, "no \"value\"");
  canopen::ExtraSdoWrite out;
  const canopen::EdsEntry* entry = nullptr;
  if (by_name) {
    if (!d.eds) fail(where + ".parameter", "a name needs an EDS (\"eds\" of this drive); give \"index\" instead");
    if (!w["parameter"].is_string()) fail(where + ".parameter", "expected the EDS's ParameterName as a string");
    const std::string name = w["parameter"].get<std::string>();
    const auto found = d.eds->findByName(name);
    if (found.empty()) fail(where + ".parameter", "'" + name + "' is not a ParameterName of " + d.eds_path.string());
    if (found.size() > 1) {
      std::string list;
      for (const auto* e : found) list += (list.empty() ? "" : ", ") + addressText(e->index, e->subindex);
      fail(where + ".parameter", "'" + name + "' names " + std::to_string(found.size()) + " objects of the EDS (" +
                                     list + "): write \"object name/sub-index name\" or give \"index\"");
    }
    entry = found.front();
    out.index = entry->index;
    out.subindex = entry->subindex;
    label = name;
  } else {
    out.index = static_cast<std::uint16_t>(wholeIn(w["index"], where + ".index", 1, 0xFFFF));
    out.subindex =
        w.contains("subindex") ? static_cast<std::uint8_t>(wholeIn(w["subindex"], where + ".subindex", 0, 255)) : 0;
    label = addressText(out.index, out.subindex);
    if (d.eds) {
      entry = d.eds->find(out.index, out.subindex);
      if (!entry) fail(where + ".index", label + " is not in the EDS " + d.eds_path.string());
    }
  }
  const std::string obj = " (" + label + (by_name ? ", " + addressText(out.index, out.subindex) : "") + ")";
  if (entry) {
    if (!canopen::edsWritable(entry->access))
      fail(where, "the EDS says access " + std::string(canopen::edsAccessName(entry->access)) + obj +
                      ": the drive would refuse the write");
    const std::uint8_t sz = entry->size();
    if (!canopen::edsDataTypeIsInteger(entry->data_type) || (sz != 1 && sz != 2 && sz != 4))
      fail(where, std::string("the EDS gives ") + canopen::edsDataTypeName(entry->data_type) + obj +
                      ": only integer objects of 1, 2 or 4 bytes can be written expedited");
    out.size_bytes = sz;
    if (w.contains("size_bytes")) {
      const auto given = wholeIn(w["size_bytes"], where + ".size_bytes", 1, 4);
      if (given != sz)
        fail(where + ".size_bytes", std::to_string(given) + ", but the EDS gives " +
                                        canopen::edsDataTypeName(entry->data_type) + " (" + std::to_string(sz) +
                                        " byte(s))" + obj);
    }
    const std::int64_t v = wholeNumber(w["value"], where + ".value");
    out.value = encodeValue(v, sz, entry->isSigned(), true, where + ".value");
    if (!entry->withinLimits(out.value, d.node))
      fail(where + ".value", std::to_string(v) + " lies outside the EDS's limits " +
                                 (entry->low_limit.given() ? entry->low_limit.text : "(none)") + " .. " +
                                 (entry->high_limit.given() ? entry->high_limit.text : "(none)") + obj);
  } else {
    if (!w.contains("size_bytes")) fail(where, "no \"size_bytes\" (1, 2 or 4; needed without an EDS)" + obj);
    const auto sz = wholeIn(w["size_bytes"], where + ".size_bytes", 1, 4);
    if (sz == 3) fail(where + ".size_bytes", "3: objects are 1, 2 or 4 bytes");
    out.size_bytes = static_cast<std::uint8_t>(sz);
    out.value = encodeValue(wholeNumber(w["value"], where + ".value"), out.size_bytes, false, false, where + ".value");
  }
  return out;
}

DriveFileEntry parseDrive(const json& j, const std::string& source, std::size_t k, const std::filesystem::path& base) {
  std::string where = source + ": drives[" + std::to_string(k) + "]";
  if (!j.is_object()) fail(where, "expected an object with \"node\" and \"joint\"");
  DriveFileEntry d;
  if (!j.contains("node")) fail(where, "no \"node\" (the drive's node id, 1..127)");
  d.node = static_cast<canopen::NodeId>(wholeIn(j["node"], where + ".node", 1, canopen::kMaxNodeId));
  where = source + ": node " + std::to_string(d.node) + " (drives[" + std::to_string(k) + "])";
  onlyKeys(j, where, {"node", "joint", "eds", "pdos", "extra_sdo_writes", "comment"});
  if (!j.contains("joint")) fail(where, "no \"joint\" (ankle or mtp)");
  const std::string joint = j["joint"].is_string() ? j["joint"].get<std::string>() : j["joint"].dump();
  if (joint == "ankle")
    d.joint = Joint::Ankle;
  else if (joint == "mtp")
    d.joint = Joint::Mtp;
  else
    fail(where + ".joint", "'" + joint + "' is not ankle or mtp");
  if (j.contains("eds")) {
    if (!j["eds"].is_string() || j["eds"].get<std::string>().empty())
      fail(where + ".eds", "expected the path of the drive's EDS or DCF, relative to this file");
    const std::filesystem::path p = j["eds"].get<std::string>();
    d.eds_path = p.is_absolute() ? p : base / p;
    try {
      d.eds = canopen::EdsFile::load(d.eds_path);
    } catch (const canopen::EdsError& e) {
      fail(where + ".eds", e.what());
    }
  }
  if (j.contains("pdos")) {
    const json& p = j["pdos"];
    const std::string pw = where + ".pdos";
    if (!p.is_object()) fail(pw, "expected {\"command_rpdo\": 1, \"feedback_tpdo\": 1, \"joint_tpdo\": 2}");
    onlyKeys(p, pw, {"command_rpdo", "feedback_tpdo", "joint_tpdo", "comment"});
    auto num = [&](const char* key, std::uint8_t& out) {
      if (p.contains(key)) out = static_cast<std::uint8_t>(wholeIn(p[key], pw + "." + key, 1, 4));
    };
    num("command_rpdo", d.pdos.command_rpdo);
    num("feedback_tpdo", d.pdos.feedback_tpdo);
    num("joint_tpdo", d.pdos.joint_tpdo);
    if (d.pdos.feedback_tpdo == d.pdos.joint_tpdo)
      fail(pw, "feedback_tpdo and joint_tpdo are both TPDO" + std::to_string(d.pdos.joint_tpdo) +
                   ": the layout needs two TPDOs");
  }
  if (d.eds) {
    auto needPdo = [&](bool rpdo, std::uint8_t n, const char* key) {
      const auto comm = static_cast<std::uint16_t>((rpdo ? 0x1400 : 0x1800) + n - 1);
      if (!d.eds->findObject(comm) || !d.eds->findObject(static_cast<std::uint16_t>(comm + 0x200)))
        fail(
            where + ".pdos." + key, std::string(rpdo ? "RPDO" : "TPDO") + std::to_string(n) +
                                        " is not in the EDS (no 0x" +
                                        [&] {
                                          char b[8];
                                          std::snprintf(b, sizeof b, "%04X", static_cast<unsigned>(comm));
                                          return std::string(b);
                                        }() +
                                        " and its mapping)");
    };
    needPdo(true, d.pdos.command_rpdo, "command_rpdo");
    needPdo(false, d.pdos.feedback_tpdo, "feedback_tpdo");
    needPdo(false, d.pdos.joint_tpdo, "joint_tpdo");
  }
  if (j.contains("extra_sdo_writes")) {
    const json& ws = j["extra_sdo_writes"];
    const std::string ww = where + ".extra_sdo_writes";
    if (!ws.is_array()) fail(ww, "expected an array of writes");
    if (ws.size() > canopen::kMaxExtraSdoWrites)
      fail(ww, std::to_string(ws.size()) + " writes, at most " + std::to_string(canopen::kMaxExtraSdoWrites));
    for (std::size_t i = 0; i < ws.size(); ++i) {
      std::string label;
      d.extra_writes.writes[i] = parseExtraWrite(ws[i], ww + "[" + std::to_string(i) + "]", d, label);
      d.extra_writes.count = i + 1;
      d.extra_write_labels.push_back(label);
    }
  }
  return d;
}

}  // namespace

const DriveFileEntry* DriveConfigFile::forNode(canopen::NodeId node) const noexcept {
  for (const auto& d : drives)
    if (d.node == node) return &d;
  return nullptr;
}

const DriveFileEntry* DriveConfigFile::forJoint(Joint joint) const noexcept {
  for (const auto& d : drives)
    if (d.joint == joint) return &d;
  return nullptr;
}

DriveConfigFile parseDriveConfig(std::string_view text, const std::string& source, const std::filesystem::path& base) {
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    throw DriveConfigError(source + ": not valid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != "rrf-drive-config")
    fail(source, "not a drive configuration file (\"format\": \"rrf-drive-config\" missing)");
  if (!j.contains("version") || j["version"] != 1) fail(source, "unsupported version (this build reads version 1)");
  onlyKeys(j, source, {"format", "version", "comment", "drives"});
  if (!j.contains("drives") || !j["drives"].is_array() || j["drives"].empty())
    fail(source, "no \"drives\" (an array with one object per drive node)");
  DriveConfigFile f;
  f.source = source;
  for (std::size_t k = 0; k < j["drives"].size(); ++k) {
    DriveFileEntry d = parseDrive(j["drives"][k], source, k, base);
    const std::string where = source + ": node " + std::to_string(d.node) + " (drives[" + std::to_string(k) + "])";
    if (f.forNode(d.node)) fail(where + ".node", "node " + std::to_string(d.node) + " is described twice");
    if (const DriveFileEntry* other = f.forJoint(d.joint))
      fail(where + ".joint",
           std::string(jointName(d.joint)) + " is already driven by node " + std::to_string(other->node));
    f.drives.push_back(std::move(d));
  }
  return f;
}

DriveConfigFile loadDriveConfigFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DriveConfigError(path.string() + ": cannot open the drive configuration file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseDriveConfig(ss.str(), path.string(), path.parent_path());
}

}  // namespace rrf::hw
