#include "canopen/eds_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "canopen/interpolation_period.hpp"
#include "canopen/rig_pdo_layout.hpp"

namespace rrf::hw::canopen {

namespace {

std::string hex32(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%08llX", static_cast<unsigned long long>(v & 0xFFFFFFFFu));
  return b;
}

std::string addr(ObjectAddress a) { return formatObjectAddress(a.index, a.sub); }

// The value written on the wire (size bytes) as the EDS entry reads it, for the message.
std::string valueText(std::uint32_t raw, std::uint8_t size, bool is_signed) {
  if (!is_signed) return std::to_string(raw) + (raw > 9 ? " (" + hex32(raw) + ")" : "");
  std::int64_t v = raw;
  if (size < 4 && (raw & (1u << (8 * size - 1)))) v -= std::int64_t{1} << (8 * size);
  if (size == 4) v = static_cast<std::int32_t>(raw);
  return std::to_string(v);
}

// PDO k (1..4) of a direction: its communication and mapping parameter indices and its COB-ID for node
// (the predefined connection set, docs/canopen-cia402.md section 1.1).
std::uint16_t pdoComm(bool rpdo, unsigned k) { return static_cast<std::uint16_t>((rpdo ? 0x1400 : 0x1800) + k - 1); }
std::uint32_t pdoCobId(bool rpdo, unsigned k, NodeId node) {
  return static_cast<std::uint32_t>((rpdo ? 0x200 : 0x180) + 0x100 * (k - 1)) + node;
}

}  // namespace

std::vector<PlannedAccess> pdoMappedAccesses(bool rpdo, std::span<const std::uint32_t> entries) {
  std::vector<PlannedAccess> out;
  for (std::uint32_t e : entries) {
    if (e == 0) continue;
    PlannedAccess a;
    a.kind = rpdo ? PlannedAccess::Kind::RpdoMapped : PlannedAccess::Kind::TpdoMapped;
    a.address = {static_cast<std::uint16_t>(e >> 16), static_cast<std::uint8_t>((e >> 8) & 0xFFu)};
    a.size_bytes = static_cast<std::uint8_t>((e & 0xFFu) / 8);
    a.what = rpdo ? "mapped into the command RPDO" : "mapped into a feedback TPDO";
    out.push_back(a);
  }
  return out;
}

std::vector<PlannedAccess> extraWriteAccesses(std::span<const ExtraSdoWrite> writes) {
  std::vector<PlannedAccess> out;
  for (const ExtraSdoWrite& w : writes)
    out.push_back({PlannedAccess::Kind::Write,
                   {w.index, w.subindex},
                   w.size_bytes,
                   w.value,
                   false,
                   "extra write of the drive configuration"});
  return out;
}

std::vector<PlannedAccess> rigDriveAccesses(const RigDriveAccessParams& p, const EdsIdentityFacts& identity) {
  using K = PlannedAccess::Kind;
  std::vector<PlannedAccess> out;
  auto read = [&](ObjectAddress a, const char* what, bool optional = false) {
    out.push_back({K::Read, a, 0, 0, optional, what});
  };
  auto write = [&](ObjectAddress a, std::uint32_t v, std::uint8_t size, const char* what, bool absent_ok = false) {
    out.push_back({K::Write, a, size, v, absent_ok, what});
  };
  read(od::kDeviceType, "device type");
  read(od::kIdentityVendor, "vendor id");
  read(od::kIdentityProduct, "product code", true);
  read(od::kIdentityRevision, "revision number", true);
  read(od::kIdentitySerial, "serial number", true);
  read(od::kSupportedDriveModes, "supported drive modes");
  read(od::kRatedTorque, "motor rated torque");
  write(od::kProducerHeartbeat, p.drive_heartbeat_ms, 2, "heartbeat producer time");
  write(od::kConsumerHeartbeat1, (static_cast<std::uint32_t>(p.master_node) << 16) | p.drive_consumer_timeout_ms, 4,
        "heartbeat consumer of the master");
  write(od::kErrorBehaviourComm, p.error_behaviour, 1, "reaction to a communication error");
  write(od::kAbortConnectionOption, static_cast<std::uint16_t>(p.abort_connection_option), 2,
        "abort connection option code");
  struct Used {
    const PdoMapping& layout;
    unsigned k;
  };
  const Used used[] = {{kRpdo1, p.command_rpdo}, {kTpdo1, p.feedback_tpdo}, {kTpdo2, p.joint_tpdo}};
  for (const Used& u : used) {
    const bool rpdo = &u.layout == &kRpdo1;
    const std::uint16_t comm = pdoComm(rpdo, u.k);
    const auto map = static_cast<std::uint16_t>(comm + 0x200);
    const std::uint32_t id = pdoCobId(rpdo, u.k, p.node);
    const char* cob = rpdo ? "command RPDO COB-ID" : "feedback TPDO COB-ID";
    const char* mapping = rpdo ? "command RPDO mapping" : "feedback TPDO mapping";
    write({comm, 1}, od::kPdoCobIdInvalid | id, 4, cob);
    write({map, 0}, 0, 1, mapping);
    for (std::uint8_t e = 0; e < u.layout.count; ++e)
      write({map, static_cast<std::uint8_t>(e + 1)}, u.layout.entries[e], 4, mapping);
    write({map, 0}, u.layout.count, 1, mapping);
    write({comm, 2}, u.layout.transmission_type, 1, rpdo ? "command RPDO transmission type" : "TPDO transmission type");
    if (rpdo) write({comm, 5}, p.rpdo_timeout_ms, 2, "command RPDO event timer (deadline)");
    write({comm, 1}, id, 4, cob);
    const auto mapped = pdoMappedAccesses(rpdo, std::span(u.layout.entries.data(), u.layout.count));
    out.insert(out.end(), mapped.begin(), mapped.end());
  }
  for (int rpdo = 1; rpdo >= 0; --rpdo)
    for (unsigned k = 1; k <= 4; ++k) {
      bool in_use = false;
      for (const Used& u : used) in_use = in_use || ((&u.layout == &kRpdo1) == (rpdo == 1) && u.k == k);
      if (!in_use)
        write({pdoComm(rpdo == 1, k), 1}, od::kPdoCobIdInvalid | pdoCobId(rpdo == 1, k, p.node), 4,
              "disabling a PDO the rig does not use", true);
    }
  const InterpolationPeriod ip = interpolationPeriodFor(p.cycle_period_s).value_or(InterpolationPeriod{});
  write(od::kInterpolationPeriodValue, ip.value, 1, "interpolation period value");
  write(od::kInterpolationPeriodExponent, static_cast<std::uint8_t>(ip.exponent), 1, "interpolation period index");
  // 0x6072 and the mode as the drive's script patches them from what the drive reported.
  std::uint32_t max_torque_permille = 1000;
  if (identity.rated_torque_mNm != 0) {
    const double per_mille_Nm = static_cast<double>(identity.rated_torque_mNm) * 1e-6 * p.gear_ratio;
    max_torque_permille =
        static_cast<std::uint32_t>(std::fmin(65535.0, std::ceil(p.max_proximal_torque_Nm / per_mille_Nm)));
  }
  write(od::kMaxTorque, max_torque_permille, 2, "max torque");
  const bool cst = (identity.supported_modes & kSupportsCyclicSyncTorque) != 0;
  const bool pt = (identity.supported_modes & kSupportsProfileTorque) != 0;
  const OperationMode mode = (cst && (p.prefer_cyclic_sync_torque || !pt)) || !pt ? OperationMode::CyclicSyncTorque
                                                                                  : OperationMode::ProfileTorque;
  write(od::kModesOfOperation, static_cast<std::uint8_t>(mode), 1, "modes of operation");
  read(od::kModesOfOperationDisplay, "modes of operation display (read when enabling)");
  return out;
}

std::vector<std::string> checkIdentityAgainstEds(const EdsFile& eds, const EdsIdentityFacts& id) {
  std::vector<std::string> out;
  const EdsDeviceInfo& info = eds.deviceInfo();
  auto compare = [&](ObjectAddress a, const char* what, std::uint32_t drive_value) {
    const EdsEntry* e = eds.find(a.index, a.sub);
    if (!e || !e->default_value.given() || !edsDataTypeIsInteger(e->data_type)) return;
    const auto eds_value = static_cast<std::uint32_t>(e->default_value.bits);
    if (eds_value != drive_value)
      out.push_back(addr(a) + " " + what + ": the EDS says " + hex32(eds_value) + ", the drive reports " +
                    hex32(drive_value));
  };
  auto compareInfo = [&](ObjectAddress a, const char* what, const char* key, const std::optional<std::uint32_t>& v,
                         std::uint32_t drive_value) {
    if (v && *v != drive_value)
      out.push_back(addr(a) + " " + what + ": the EDS says " + hex32(*v) + " ([DeviceInfo] " + key +
                    "), the drive reports " + hex32(drive_value));
  };
  if ((id.device_type & 0xFFFFu) != kProfileCia402)
    out.push_back("0x1000:00 device type: the drive reports " + hex32(id.device_type) + ", profile " +
                  std::to_string(id.device_type & 0xFFFFu) + ", not CiA 402");
  if (const EdsEntry* e = eds.find(0x1000, 0); !e)
    out.push_back("0x1000:00 device type: the EDS has no such object");
  else if (e->default_value.given() && (e->default_value.bits & 0xFFFFu) != kProfileCia402)
    out.push_back("0x1000:00 device type: the EDS says " + hex32(e->default_value.bits) + ", profile " +
                  std::to_string(e->default_value.bits & 0xFFFFu) + ", not CiA 402");
  compare(od::kDeviceType, "device type", id.device_type);
  compareInfo(od::kIdentityVendor, "vendor id", "VendorNumber", info.vendor_number, id.vendor);
  compareInfo(od::kIdentityProduct, "product code", "ProductNumber", info.product_number, id.product);
  compareInfo(od::kIdentityRevision, "revision number", "RevisionNumber", info.revision_number, id.revision);
  // The 0x1018 defaults only where [DeviceInfo] does not give the value (else the message would repeat).
  if (!info.vendor_number) compare(od::kIdentityVendor, "vendor id", id.vendor);
  if (!info.product_number) compare(od::kIdentityProduct, "product code", id.product);
  if (!info.revision_number) compare(od::kIdentityRevision, "revision number", id.revision);
  compare(od::kSupportedDriveModes, "supported drive modes", id.supported_modes);
  compare(od::kRatedTorque, "motor rated torque (mN m)", id.rated_torque_mNm);
  return out;
}

std::vector<std::string> checkAccessesAgainstEds(const EdsFile& eds, NodeId node,
                                                 std::span<const PlannedAccess> accesses) {
  using K = PlannedAccess::Kind;
  std::vector<std::string> out;
  // The remap writes an object more than once (COB-ID disabled, then enabled): one message each.
  auto push = [&out](std::string m) {
    if (std::find(out.begin(), out.end(), m) == out.end()) out.push_back(std::move(m));
  };
  for (const PlannedAccess& a : accesses) {
    const EdsEntry* e = eds.find(a.address.index, a.address.sub);
    const std::string head = addr(a.address) + " " + a.what + ": ";
    if (!e) {
      if (a.may_be_absent) continue;
      const char* verb = a.kind == K::Read ? "reads" : (a.kind == K::Write ? "writes" : "maps");
      push(head + "the master " + verb + " it, the EDS has no such object");
      continue;
    }
    const std::string type = edsDataTypeName(e->data_type);
    if ((a.kind == K::Read || a.kind == K::TpdoMapped) && !edsReadable(e->access))
      push(head + "the master reads it, the EDS says access " + edsAccessName(e->access));
    if ((a.kind == K::Write || a.kind == K::RpdoMapped) && !edsWritable(e->access))
      push(head + "the master writes it, the EDS says access " + edsAccessName(e->access));
    if (a.kind == K::RpdoMapped || a.kind == K::TpdoMapped) {
      if (!e->pdo_mapping) push(head + "the rig maps it into a PDO, the EDS says PDOMapping=0");
    }
    if (a.kind != K::Read && e->size() != 0 && a.size_bytes != e->size())
      push(head + "the master " + (a.kind == K::Write ? "writes " : "maps ") + std::to_string(a.size_bytes) +
           " byte(s), the EDS gives " + type + " (" + std::to_string(e->size()) + " byte(s))");
    else if (a.kind == K::Write && !e->withinLimits(a.value, node))
      push(head + "the master writes " + valueText(a.value, a.size_bytes, e->isSigned()) +
           ", outside the EDS's limits " + (e->low_limit.given() ? e->low_limit.text : "(none)") + " .. " +
           (e->high_limit.given() ? e->high_limit.text : "(none)"));
  }
  return out;
}

std::vector<std::string> checkDriveAgainstEds(const EdsFile& eds, const EdsIdentityFacts& identity,
                                              const RigDriveAccessParams& params,
                                              std::span<const ExtraSdoWrite> extra_writes) {
  std::vector<std::string> out = checkIdentityAgainstEds(eds, identity);
  std::vector<PlannedAccess> accesses = rigDriveAccesses(params, identity);
  const auto extra = extraWriteAccesses(extra_writes);
  accesses.insert(accesses.end(), extra.begin(), extra.end());
  const auto more = checkAccessesAgainstEds(eds, params.node, accesses);
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

}  // namespace rrf::hw::canopen
