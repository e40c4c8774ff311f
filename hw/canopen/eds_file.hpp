#pragma once
// A CiA 306 electronic data sheet (EDS) or device configuration file (DCF): the INI-style file in which
// a CANopen device declares its identity and every object of its dictionary (type, access, default,
// limits, PDO mappability). A DCF is an EDS with the values of one configured device: ParameterValue
// per object and [DeviceComissioning] (spelt so by CiA 306) with the node id.
//
// What is read: [FileInfo], [DeviceInfo], [Comments], [MandatoryObjects] / [OptionalObjects] /
// [ManufacturerObjects] (SupportedObjects=n, 1=0x1000, ...), object sections [1018] and sub-index
// sections [1018sub1] (the index and the sub-index in hex, without 0x), CompactSubObj arrays with their
// [xxxxName] / [xxxxValue] sections, and [DeviceComissioning]. Comments (';' first on a line), CRLF,
// blank lines and whitespace around keys and values are tolerated; section names and keys are
// case-insensitive. Other sections ([DummyUsage], tool-specific ones) are kept as text only.
//
// Anything that cannot be an EDS is an EdsError naming the file, the line and what is wrong, so that a
// vendor file with a typo is rejected at load, not when the rig is brought up: a line that is neither
// a section, a key=value nor a comment; a key given twice; an object listed but without its section;
// an unknown data type or access type; a value that does not parse or does not fit its type; a low
// limit above the high limit; a default outside the limits. Tolerable oddities (an object section no
// list names) are collected in warnings().
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rrf::hw::canopen {

class EdsError : public std::runtime_error {
 public:
  EdsError(std::string file, std::size_t line, std::string detail);

  const std::string& file() const noexcept { return file_; }
  std::size_t line() const noexcept { return line_; }  // 0: the file as a whole
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string file_;
  std::size_t line_;
  std::string detail_;
};

// CiA 301 static data types (the DataType key), as numbered in the standard.
enum class EdsDataType : std::uint16_t {
  Boolean = 0x0001,
  Integer8 = 0x0002,
  Integer16 = 0x0003,
  Integer32 = 0x0004,
  Unsigned8 = 0x0005,
  Unsigned16 = 0x0006,
  Unsigned32 = 0x0007,
  Real32 = 0x0008,
  VisibleString = 0x0009,
  OctetString = 0x000A,
  UnicodeString = 0x000B,
  TimeOfDay = 0x000C,
  TimeDifference = 0x000D,
  Domain = 0x000F,
  Integer24 = 0x0010,
  Real64 = 0x0011,
  Integer40 = 0x0012,
  Integer48 = 0x0013,
  Integer56 = 0x0014,
  Integer64 = 0x0015,
  Unsigned24 = 0x0016,
  Unsigned40 = 0x0018,
  Unsigned48 = 0x0019,
  Unsigned56 = 0x001A,
  Unsigned64 = 0x001B,
};
// "UNSIGNED32", ...; nullptr for a number that is no known type.
const char* edsDataTypeName(EdsDataType t) noexcept;
std::optional<EdsDataType> edsDataTypeFromCode(std::uint16_t code) noexcept;
// Bytes on the wire; 0 for the variable-length types (strings, domain).
std::uint8_t edsDataTypeSize(EdsDataType t) noexcept;
bool edsDataTypeIsInteger(EdsDataType t) noexcept;  // BOOLEAN and the INTEGERn / UNSIGNEDn types
bool edsDataTypeIsSigned(EdsDataType t) noexcept;   // the INTEGERn types

// The AccessType key. rwr / rww are read-write objects the device maps to TPDOs / RPDOs by preference.
enum class EdsAccess : std::uint8_t { Ro, Wo, Rw, Rwr, Rww, Const };
const char* edsAccessName(EdsAccess a) noexcept;  // "ro", ...
constexpr bool edsReadable(EdsAccess a) noexcept { return a != EdsAccess::Wo; }
constexpr bool edsWritable(EdsAccess a) noexcept {
  return a == EdsAccess::Wo || a == EdsAccess::Rw || a == EdsAccess::Rwr || a == EdsAccess::Rww;
}

// The ObjectType key.
enum class EdsObjectType : std::uint8_t {
  Null = 0x0,
  Domain = 0x2,
  DefType = 0x5,
  DefStruct = 0x6,
  Var = 0x7,
  Array = 0x8,
  Record = 0x9
};
const char* edsObjectTypeName(EdsObjectType t) noexcept;  // "VAR", ...

// A value as the file gives it (DefaultValue, LowLimit, HighLimit, ParameterValue).
struct EdsValue {
  std::string text;            // trimmed, as written; empty: the file gives none
  bool node_relative = false;  // "$NODEID+0x180": `bits` is the offset added to the node id
  // Integer types: the value in two's complement, sign-extended to 64 bits for the INTEGERn types.
  std::uint64_t bits = 0;
  double real = 0.0;  // REAL32 / REAL64

  bool given() const noexcept { return !text.empty(); }
  // The integer for a device on `node` (adds the node id when node-relative).
  std::uint64_t resolved(std::uint8_t node) const noexcept { return node_relative ? bits + node : bits; }
};

// Which list of the file names the object.
enum class EdsObjectList : std::uint8_t { None, Mandatory, Optional, Manufacturer };

// One object (index): a VAR, or an ARRAY / RECORD with its sub-indices.
struct EdsObject {
  std::uint16_t index = 0;
  std::string name;  // ParameterName
  EdsObjectType object_type = EdsObjectType::Var;
  EdsObjectList list = EdsObjectList::None;
  std::uint8_t sub_number = 0;  // SubNumber (ARRAY / RECORD): how many sub-indices the file defines
  std::size_t line = 0;         // of the section header
};

// One entry that holds data: a VAR object (sub-index 0) or one sub-index of an ARRAY / RECORD.
struct EdsEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::string name;  // ParameterName of the sub-index (of the object for a VAR)
  EdsDataType data_type = EdsDataType::Unsigned32;
  EdsAccess access = EdsAccess::Ro;
  EdsValue default_value;
  EdsValue low_limit;
  EdsValue high_limit;
  bool pdo_mapping = false;
  EdsValue parameter_value;  // DCF only: the configured value
  std::size_t line = 0;      // of the section header (or of the compact array's object)

  std::uint8_t size() const noexcept { return edsDataTypeSize(data_type); }
  bool isSigned() const noexcept { return edsDataTypeIsSigned(data_type); }
  // Whether an integer value (two's complement bits as written on the wire, size() bytes) lies within
  // Low/HighLimit for a device on `node`; true when the entry gives no limits. Compared in the
  // entry's signedness.
  bool withinLimits(std::uint64_t raw_value, std::uint8_t node) const noexcept;
};

struct EdsDeviceInfo {
  std::string vendor_name, product_name, order_code;
  std::optional<std::uint32_t> vendor_number, product_number, revision_number;
  // Supported bit rates in kbit/s (BaudRate_10 ... BaudRate_1000 set to 1).
  std::vector<unsigned> baud_rates_kbit;
  std::uint8_t granularity = 0;  // PDO mapping granularity in bits (8: whole bytes only, 0: mapping fixed)
  std::optional<std::uint16_t> nr_of_rx_pdo, nr_of_tx_pdo;
  bool simple_boot_up_slave = false, simple_boot_up_master = false, lss_supported = false;
  bool dynamic_channels_supported = false, group_messaging = false;
};

class EdsFile {
 public:
  // Throws EdsError. `source_name` is the file named in the errors.
  static EdsFile parse(std::string_view text, const std::string& source_name);
  static EdsFile load(const std::filesystem::path& path);

  const std::string& sourceName() const noexcept { return source_; }
  // [FileInfo] key -> value (keys lower-case), e.g. "fileversion", "description", "createdby".
  const std::map<std::string, std::string>& fileInfo() const noexcept { return file_info_; }
  const EdsDeviceInfo& deviceInfo() const noexcept { return device_info_; }
  // [Comments] Line1..LineN, in order.
  const std::vector<std::string>& comments() const noexcept { return comments_; }
  // A DCF's [DeviceComissioning] NodeId; nullopt in a plain EDS.
  std::optional<std::uint8_t> dcfNodeId() const noexcept { return dcf_node_id_; }
  bool isDcf() const noexcept { return is_dcf_; }

  // Sorted by index; entries sorted by (index, sub-index).
  const std::vector<EdsObject>& objects() const noexcept { return objects_; }
  const std::vector<EdsEntry>& entries() const noexcept { return entries_; }
  const EdsObject* findObject(std::uint16_t index) const noexcept;
  // The VAR object itself is sub-index 0. nullptr when the file has no such entry.
  const EdsEntry* find(std::uint16_t index, std::uint8_t subindex) const noexcept;
  // Every entry whose ParameterName equals `name` (case-insensitive, spaces collapsed), and, for the
  // sub-indices of an ARRAY / RECORD, whose "object name/sub-index name" does.
  std::vector<const EdsEntry*> findByName(std::string_view name) const;

  // Oddities that do not stop the file being used ("section [2100] is in no object list").
  const std::vector<std::string>& warnings() const noexcept { return warnings_; }

 private:
  friend class EdsParser;
  std::string source_;
  std::map<std::string, std::string> file_info_;
  EdsDeviceInfo device_info_;
  std::vector<std::string> comments_;
  std::optional<std::uint8_t> dcf_node_id_;
  bool is_dcf_ = false;
  std::vector<EdsObject> objects_;
  std::vector<EdsEntry> entries_;
  std::vector<std::string> warnings_;
};

// "0x1018:02"
std::string formatObjectAddress(std::uint16_t index, std::uint8_t subindex);

}  // namespace rrf::hw::canopen
