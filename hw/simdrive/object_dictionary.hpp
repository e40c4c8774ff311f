#pragma once
// The simulated node's object dictionary: a fixed table of entries, each with its type, access, PDO
// mappability, default and optional range. It knows no profile: the CANopen slave (canopen_slave.hpp)
// adds the CiA 301 communication area (docs/canopen-cia402.md section 1.2) and its profile adds its own
// objects (cia402_profile.hpp: section 2.4), then the table is sealed. The entries live in fixed storage
// filled at construction; lookups, reads and writes never allocate, so the node can serve SDOs and PDOs
// from the engine's cycle.
//
// write() implements the SDO server's checks (abort codes of section 1.3), including the PDO rules:
// a mapping (0x16xx/0x1Axx) is writable only while its PDO is disabled (COB-ID bit 31) and, for the
// entries, while its sub0 is 0; entries must name mappable objects of the right direction and full
// size, and sub0 may not map more than 64 bits. setInternal() is the node's own write path (sensor
// values, statusword, RPDO data) and skips the access checks.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <utility>

#include "canopen/cob_id.hpp"
#include "canopen/object_ids.hpp"
#include "canopen/sdo_codec.hpp"

namespace rrf::hw::simdrive {

using canopen::NodeId;
using canopen::ObjectAddress;

enum class OdType : std::uint8_t { U8, I8, U16, I16, U32, I32 };
constexpr std::uint8_t odTypeSize(OdType t) noexcept {
  switch (t) {
    case OdType::U8:
    case OdType::I8:
      return 1;
    case OdType::U16:
    case OdType::I16:
      return 2;
    case OdType::U32:
    case OdType::I32:
      return 4;
  }
  return 4;
}
constexpr bool odTypeSigned(OdType t) noexcept { return t == OdType::I8 || t == OdType::I16 || t == OdType::I32; }

enum class OdAccess : std::uint8_t { Ro, Rw, Wo };

struct OdEntry {
  ObjectAddress address;
  OdType type = OdType::U32;
  OdAccess access = OdAccess::Ro;
  bool pdo_mappable = false;
  std::uint32_t value = 0;  // raw bits, the low odTypeSize() bytes are meaningful
  std::uint32_t default_value = 0;
  bool has_range = false;
  std::int64_t min = 0;  // inclusive, in the type's signedness
  std::int64_t max = 0;

  std::uint8_t size() const noexcept { return odTypeSize(type); }
  // The value as a signed or unsigned integer according to the type.
  std::int64_t asInt() const noexcept;
};

class ObjectDictionary {
 public:
  static constexpr std::size_t kCapacity = 192;
  static constexpr std::size_t kPdoCount = 4;   // RPDO1..4 and TPDO1..4
  static constexpr std::size_t kMaxMapped = 8;  // mapping entries per PDO
  static constexpr unsigned kMaxPdoBits = 64;
  using Range = std::pair<std::int64_t, std::int64_t>;

  explicit ObjectDictionary(NodeId node) noexcept : node_(node) {}

  // Building, before seal(): one entry per call. Throws std::out_of_range past kCapacity and
  // std::logic_error after seal().
  void add(ObjectAddress a, OdType t, OdAccess acc, bool mappable, std::uint32_t def,
           std::optional<Range> range = std::nullopt);
  // Sorts the table for the lookups; throws std::logic_error when two entries share an address (the
  // slave and its profile both claiming an object).
  void seal();
  bool sealed() const noexcept { return sealed_; }

  // Entry lookup; nullptr when absent. Real-time safe (binary search over the sorted table).
  const OdEntry* find(ObjectAddress a) const noexcept;
  bool hasIndex(std::uint16_t index) const noexcept;

  // SDO server paths. Both return 0 on success or the abort code. Real-time safe.
  std::uint32_t read(ObjectAddress a, canopen::SdoValue& out) const noexcept;
  // size_indicated: the request carried its size (a length that differs from the object's is
  // 0x06070010); without it the object's own size is taken from the 4 data bytes.
  std::uint32_t write(ObjectAddress a, canopen::SdoValue v, bool size_indicated = true) noexcept;

  // The node's own access (no access/range checks). Missing entries read as 0 and ignore writes.
  std::uint32_t raw(ObjectAddress a) const noexcept;
  std::int64_t value(ObjectAddress a) const noexcept;
  void setInternal(ObjectAddress a, std::uint32_t raw_value) noexcept;
  void setInternalSigned(ObjectAddress a, std::int64_t v) noexcept;

  // Back to the defaults: everything (reset node) or only the communication area 0x1000-0x1FFF
  // (reset communication). Real-time safe.
  void resetAll() noexcept;
  void resetCommunication() noexcept;

  NodeId node() const noexcept { return node_; }
  std::size_t size() const noexcept { return count_; }
  const OdEntry& entry(std::size_t i) const noexcept { return entries_[i]; }

  // Incremented by every successful write() to a PDO parameter (0x1400-0x1BFF), so the slave
  // rebuilds its packed PDO tables only when they changed.
  std::uint32_t pdoConfigGeneration() const noexcept { return pdo_generation_; }

 private:
  OdEntry* findMutable(ObjectAddress a) noexcept;
  std::uint32_t checkPdoWrite(const OdEntry& e, std::uint32_t v) const noexcept;
  std::uint32_t checkMappingEntry(bool rpdo, std::uint32_t entry) const noexcept;

  NodeId node_;
  std::array<OdEntry, kCapacity> entries_{};
  std::size_t count_ = 0;
  bool sealed_ = false;
  std::uint32_t pdo_generation_ = 0;
};

// Helpers for the PDO parameter areas.
constexpr bool isRpdoComm(std::uint16_t i) noexcept { return i >= 0x1400 && i < 0x1400 + ObjectDictionary::kPdoCount; }
constexpr bool isRpdoMap(std::uint16_t i) noexcept { return i >= 0x1600 && i < 0x1600 + ObjectDictionary::kPdoCount; }
constexpr bool isTpdoComm(std::uint16_t i) noexcept { return i >= 0x1800 && i < 0x1800 + ObjectDictionary::kPdoCount; }
constexpr bool isTpdoMap(std::uint16_t i) noexcept { return i >= 0x1A00 && i < 0x1A00 + ObjectDictionary::kPdoCount; }

}  // namespace rrf::hw::simdrive
