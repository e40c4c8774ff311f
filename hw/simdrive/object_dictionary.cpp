#include "simdrive/object_dictionary.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace rrf::hw::simdrive {

namespace abort = canopen::sdo_abort;

std::int64_t OdEntry::asInt() const noexcept {
  const unsigned n = size();
  if (odTypeSigned(type)) return canopen::signExtend(value, n);
  if (n >= 4) return static_cast<std::int64_t>(value);
  return static_cast<std::int64_t>(value & ((1u << (8 * n)) - 1u));
}

namespace {

std::uint32_t maskToSize(std::uint32_t v, unsigned n) noexcept { return n >= 4 ? v : (v & ((1u << (8 * n)) - 1u)); }

}  // namespace

void ObjectDictionary::add(ObjectAddress a, OdType t, OdAccess acc, bool mappable, std::uint32_t def,
                           std::optional<Range> range) {
  if (sealed_) throw std::logic_error("object dictionary: add() after seal()");
  OdEntry& e = entries_.at(count_++);
  e.address = a;
  e.type = t;
  e.access = acc;
  e.pdo_mappable = mappable;
  e.default_value = maskToSize(def, odTypeSize(t));
  e.value = e.default_value;
  if (range) {
    e.has_range = true;
    e.min = range->first;
    e.max = range->second;
  }
}

void ObjectDictionary::seal() {
  if (sealed_) return;
  auto less = [](const OdEntry& a, const OdEntry& b) {
    return a.address.index != b.address.index ? a.address.index < b.address.index : a.address.sub < b.address.sub;
  };
  std::sort(entries_.begin(), entries_.begin() + static_cast<std::ptrdiff_t>(count_), less);
  for (std::size_t i = 1; i < count_; ++i)
    if (entries_[i - 1].address == entries_[i].address) {
      char name[24];
      std::snprintf(name, sizeof name, "0x%04X:%u", static_cast<unsigned>(entries_[i].address.index),
                    static_cast<unsigned>(entries_[i].address.sub));
      throw std::logic_error(std::string("object dictionary: object ") + name + " added twice");
    }
  sealed_ = true;
}

const OdEntry* ObjectDictionary::find(ObjectAddress a) const noexcept {
  const auto* begin = entries_.data();
  const auto* end = begin + count_;
  const auto* it = std::lower_bound(begin, end, a, [](const OdEntry& e, ObjectAddress x) {
    return e.address.index != x.index ? e.address.index < x.index : e.address.sub < x.sub;
  });
  return (it != end && it->address == a) ? it : nullptr;
}

OdEntry* ObjectDictionary::findMutable(ObjectAddress a) noexcept {
  return const_cast<OdEntry*>(static_cast<const ObjectDictionary*>(this)->find(a));
}

bool ObjectDictionary::hasIndex(std::uint16_t index) const noexcept {
  const auto* begin = entries_.data();
  const auto* end = begin + count_;
  const auto* it =
      std::lower_bound(begin, end, index, [](const OdEntry& e, std::uint16_t x) { return e.address.index < x; });
  return it != end && it->address.index == index;
}

std::uint32_t ObjectDictionary::read(ObjectAddress a, canopen::SdoValue& out) const noexcept {
  const OdEntry* e = find(a);
  if (!e) return hasIndex(a.index) ? abort::kNoSubIndex : abort::kNoObject;
  if (e->access == OdAccess::Wo) return abort::kWriteOnly;
  out = canopen::SdoValue{e->value, e->size()};
  return 0;
}

std::uint32_t ObjectDictionary::checkMappingEntry(bool rpdo, std::uint32_t entry) const noexcept {
  if (entry == 0) return 0;  // an empty entry may always be written (it is checked again by sub0)
  const ObjectAddress target{static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>((entry >> 8) & 0xFFu)};
  const unsigned bits = entry & 0xFFu;
  const OdEntry* t = find(target);
  if (!t) return hasIndex(target.index) ? abort::kNotMappable : abort::kNoObject;
  if (!t->pdo_mappable) return abort::kNotMappable;
  // An RPDO writes the object, a TPDO reads it.
  if (rpdo && t->access == OdAccess::Ro) return abort::kNotMappable;
  if (!rpdo && t->access == OdAccess::Wo) return abort::kNotMappable;
  // Whole objects only (a drive that packs bit fields is not what this rig needs).
  if (bits != 8u * t->size()) return abort::kNotMappable;
  return 0;
}

std::uint32_t ObjectDictionary::checkPdoWrite(const OdEntry& e, std::uint32_t v) const noexcept {
  const std::uint16_t idx = e.address.index;
  const bool comm = isRpdoComm(idx) || isTpdoComm(idx);
  const bool rpdo = isRpdoComm(idx) || isRpdoMap(idx);
  const std::uint16_t base = rpdo ? canopen::od::kRpdoCommBase : canopen::od::kTpdoCommBase;
  const auto k = static_cast<std::uint16_t>(idx & 0x00FFu);
  const std::uint16_t comm_idx = static_cast<std::uint16_t>(base + k);
  const std::uint16_t map_idx = static_cast<std::uint16_t>(comm_idx + 0x200u);
  const std::uint32_t cob = raw({comm_idx, 1});
  const bool pdo_valid = (cob & canopen::od::kPdoCobIdInvalid) == 0;
  if (comm) {
    if (e.address.sub == 1) {
      if (v & (1u << 29)) return abort::kValueRange;  // 29-bit identifiers are not supported
      const bool new_valid = (v & canopen::od::kPdoCobIdInvalid) == 0;
      // The identifier may change only while the PDO is disabled (CiA 301).
      if (pdo_valid && new_valid && (v & 0x7FFu) != (cob & 0x7FFu)) return abort::kValueRange;
      if (new_valid && (v & 0x7FFu) == 0) return abort::kValueRange;
      // Enabling a PDO with an invalid mapping (an entry that does not exist any more) is refused.
      if (new_valid) {
        const auto count = static_cast<std::uint8_t>(raw({map_idx, 0}));
        for (std::uint8_t s = 1; s <= count; ++s)
          if (checkMappingEntry(rpdo, raw({map_idx, s})) != 0 || raw({map_idx, s}) == 0) return abort::kIncompatible;
      }
    } else if (e.address.sub == 2) {
      if (v > 240 && v < 252) return abort::kValueRange;
      if (rpdo && (v == 252 || v == 253)) return abort::kValueRange;  // RTR-only makes no sense for an RPDO
    }
    return 0;
  }
  // Mapping parameter.
  if (pdo_valid) return abort::kUnsupportedAccess;
  if (e.address.sub == 0) {
    if (v > kMaxMapped) return abort::kValueRange;
    unsigned bits = 0;
    for (std::uint8_t s = 1; s <= v; ++s) {
      const std::uint32_t entry = raw({map_idx, s});
      if (entry == 0) return abort::kNotMappable;
      if (const std::uint32_t a = checkMappingEntry(rpdo, entry)) return a;
      bits += entry & 0xFFu;
    }
    if (bits > kMaxPdoBits) return abort::kPdoLength;
    return 0;
  }
  if (raw({map_idx, 0}) != 0) return abort::kUnsupportedAccess;  // entries only while sub0 = 0
  return checkMappingEntry(rpdo, v);
}

std::uint32_t ObjectDictionary::write(ObjectAddress a, canopen::SdoValue v, bool size_indicated) noexcept {
  OdEntry* e = findMutable(a);
  if (!e) return hasIndex(a.index) ? abort::kNoSubIndex : abort::kNoObject;
  if (e->access == OdAccess::Ro) return abort::kReadOnly;
  if (size_indicated && v.size != e->size()) return abort::kLengthMismatch;
  const std::uint32_t raw_value = maskToSize(v.raw, e->size());
  if (e->has_range) {
    OdEntry probe = *e;
    probe.value = raw_value;
    const std::int64_t x = probe.asInt();
    if (x < e->min || x > e->max) return abort::kValueRange;
  }
  const std::uint16_t idx = a.index;
  const bool pdo_param = isRpdoComm(idx) || isRpdoMap(idx) || isTpdoComm(idx) || isTpdoMap(idx);
  if (pdo_param) {
    if (const std::uint32_t c = checkPdoWrite(*e, raw_value)) return c;
  }
  if (idx == 0x1016 && raw_value != 0) {
    // bits 31-24 must be 0; one entry per producer node.
    if (raw_value & 0xFF000000u) return abort::kValueRange;
    const std::uint32_t producer = (raw_value >> 16) & 0xFFu;
    if (producer == 0 || producer > canopen::kMaxNodeId) return abort::kValueRange;
    const std::uint8_t other = a.sub == 1 ? 2 : 1;
    const std::uint32_t o = raw({0x1016, other});
    if ((o & 0xFFFFu) != 0 && ((o >> 16) & 0xFFu) == producer) return abort::kIncompatible;
  }
  if (idx == 0x1003) {
    // Writing 0 to sub0 clears the error history.
    for (std::uint8_t s = 1; s <= 8; ++s) setInternal({0x1003, s}, 0);
  }
  e->value = raw_value;
  if (pdo_param) ++pdo_generation_;
  return 0;
}

std::uint32_t ObjectDictionary::raw(ObjectAddress a) const noexcept {
  const OdEntry* e = find(a);
  return e ? e->value : 0;
}

std::int64_t ObjectDictionary::value(ObjectAddress a) const noexcept {
  const OdEntry* e = find(a);
  return e ? e->asInt() : 0;
}

void ObjectDictionary::setInternal(ObjectAddress a, std::uint32_t raw_value) noexcept {
  if (OdEntry* e = findMutable(a)) e->value = maskToSize(raw_value, e->size());
}

void ObjectDictionary::setInternalSigned(ObjectAddress a, std::int64_t v) noexcept {
  setInternal(a,
              static_cast<std::uint32_t>(static_cast<std::int32_t>(std::clamp<std::int64_t>(v, INT32_MIN, INT32_MAX))));
}

void ObjectDictionary::resetAll() noexcept {
  for (std::size_t i = 0; i < count_; ++i) entries_[i].value = entries_[i].default_value;
  ++pdo_generation_;
}

void ObjectDictionary::resetCommunication() noexcept {
  for (std::size_t i = 0; i < count_; ++i)
    if (entries_[i].address.index >= 0x1000 && entries_[i].address.index < 0x2000)
      entries_[i].value = entries_[i].default_value;
  ++pdo_generation_;
}

}  // namespace rrf::hw::simdrive
