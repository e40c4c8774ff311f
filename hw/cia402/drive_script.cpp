#include "cia402/drive_script.hpp"

#include <cmath>
#include <cstdio>

#include "canopen/interpolation_period.hpp"
#include "engine/io_fault.hpp"

namespace rrf::hw::cia402 {

namespace od = canopen::od;
using canopen::FunctionCode;
using canopen::ObjectAddress;
using canopen::PdoMapping;

namespace {

// "PP, PV, CSP" for a 0x6502 mask.
void describeModes(std::uint32_t mask, char* out, std::size_t cap) noexcept {
  static constexpr struct {
    std::uint32_t bit;
    const char* name;
  } kNames[] = {{1u << 0, "PP"}, {1u << 1, "VL"},  {1u << 2, "PV"},  {1u << 3, "PT"}, {1u << 5, "HM"},
                {1u << 6, "IP"}, {1u << 7, "CSP"}, {1u << 8, "CSV"}, {1u << 9, "CST"}};
  std::size_t n = 0;
  out[0] = '\0';
  for (const auto& m : kNames) {
    if (!(mask & m.bit)) continue;
    const int w = std::snprintf(out + n, cap - n, "%s%s", n ? ", " : "", m.name);
    if (w < 0 || static_cast<std::size_t>(w) >= cap - n) return;
    n += static_cast<std::size_t>(w);
  }
  if (n == 0) std::snprintf(out, cap, "none");
}

bool refuse(canopen::ScriptRefusal& why, canopen::NodeId node) noexcept {
  why.fault_detail = packIoFault(IoFaultKind::BringUpFailed, node);
  return false;
}

}  // namespace

std::array<PdoMapping, 3> drivePdos(const DriveNodeConfig& d) noexcept {
  return {canopen::rigPdoNumbered(canopen::kRpdo1, d.command_rpdo),
          canopen::rigPdoNumbered(canopen::kTpdo1, d.feedback_tpdo),
          canopen::rigPdoNumbered(canopen::kTpdo2, d.joint_tpdo)};
}

void buildDriveScript(canopen::ConfigScript& s, const DriveNodeConfig& d,
                      const canopen::CanopenMasterConfig& master) noexcept {
  s.read(od::kDeviceType);
  s.read(od::kIdentityVendor);
  s.read(od::kIdentityProduct, true);  // identity sub-entries 2..4 are optional
  s.read(od::kIdentityRevision, true);
  s.read(od::kIdentitySerial, true);
  s.read(od::kSupportedDriveModes);
  s.read(od::kRatedTorque);

  s.write(od::kProducerHeartbeat, master.drive_heartbeat_ms, 2);
  s.write(od::kConsumerHeartbeat1,
          (static_cast<std::uint32_t>(master.master_node) << 16) | master.drive_consumer_timeout_ms, 4);
  s.write(od::kErrorBehaviourComm, master.error_behaviour, 1);
  s.write(od::kAbortConnectionOption, static_cast<std::uint16_t>(d.abort_connection_option), 2);
  const std::array<PdoMapping, 3> pdos = drivePdos(d);
  for (const PdoMapping& m : pdos) {
    const bool rpdo = canopen::isRpdo(m.function);
    const auto comm = static_cast<std::uint16_t>((rpdo ? od::kRpdoCommBase : od::kTpdoCommBase) + m.number);
    const auto map = static_cast<std::uint16_t>((rpdo ? od::kRpdoMapBase : od::kTpdoMapBase) + m.number);
    const std::uint32_t id = canopen::cobId(m.function, d.node);
    s.write({comm, 1}, od::kPdoCobIdInvalid | id, 4);
    s.write({map, 0}, 0, 1);
    for (std::uint8_t k = 0; k < m.count; ++k) s.write({map, static_cast<std::uint8_t>(k + 1)}, m.entries[k], 4);
    s.write({map, 0}, m.count, 1);
    s.write({comm, 2}, m.transmission_type, 1);
    if (rpdo) s.write({comm, 5}, d.rpdo_timeout_ms, 2);
    s.write({comm, 1}, id, 4);
  }
  // Every other PDO of the drive is disabled (COB-ID bit 31): a vendor drive's factory PDOs would
  // otherwise answer every SYNC and load the bus beyond the layout's budget. RPDOs first, then TPDOs.
  for (int rpdo = 1; rpdo >= 0; --rpdo) {
    for (unsigned k = 1; k <= 4; ++k) {
      const FunctionCode fn = rpdo ? canopen::rpdoFunction(k) : canopen::tpdoFunction(k);
      bool used = false;
      for (const PdoMapping& m : pdos) used = used || m.function == fn;
      if (used) continue;
      const auto comm = static_cast<std::uint16_t>((rpdo ? od::kRpdoCommBase : od::kTpdoCommBase) + k - 1);
      s.disablePdo({comm, 1}, od::kPdoCobIdInvalid | canopen::cobId(fn, d.node));
    }
  }
  const canopen::InterpolationPeriod ip =
      canopen::interpolationPeriodFor(master.cycle_period_s).value_or(canopen::InterpolationPeriod{});
  s.write(od::kInterpolationPeriodValue, ip.value, 1);
  s.write(od::kInterpolationPeriodExponent, static_cast<std::uint8_t>(ip.exponent), 1);
  s.write(od::kMaxTorque, 1000, 2);  // patched from the rated torque
  s.write(od::kModesOfOperation, static_cast<std::uint8_t>(canopen::OperationMode::CyclicSyncTorque),
          1);  // patched from the supported modes
  for (std::size_t k = 0; k < d.extra_writes.count && k < d.extra_writes.writes.size(); ++k) {
    const canopen::ExtraSdoWrite& w = d.extra_writes.writes[k];
    s.write({w.index, w.subindex}, w.value, w.size_bytes, true);
  }
}

bool applyDriveRead(canopen::ConfigScript& s, std::size_t step, std::uint32_t v, const DriveNodeConfig& d,
                    DriveBringUp& out, canopen::ScriptRefusal& why) noexcept {
  const ObjectAddress a = s[step].address;
  const canopen::NodeId node = d.node;
  DriveIdentity& id = out.identity;
  if (a == od::kDeviceType) {
    id.device_type = v;
    if ((v & 0xFFFFu) != canopen::kProfileCia402) {
      std::snprintf(why.reason.data(), why.reason.size(),
                    "drive node %u is no CiA 402 drive: device type 0x%08X names profile %u", node, v, v & 0xFFFFu);
      return refuse(why, node);
    }
  } else if (a == od::kIdentityVendor) {
    id.vendor = v;
  } else if (a == od::kIdentityProduct) {
    id.product = v;
  } else if (a == od::kIdentityRevision) {
    id.revision = v;
  } else if (a == od::kIdentitySerial) {
    id.serial = v;
  } else if (a == od::kSupportedDriveModes) {
    id.supported_modes = v;
    const bool cst = (v & canopen::kSupportsCyclicSyncTorque) != 0;
    const bool pt = (v & canopen::kSupportsProfileTorque) != 0;
    if (cst && (d.prefer_cyclic_sync_torque || !pt))
      out.mode = canopen::OperationMode::CyclicSyncTorque;
    else if (pt)
      out.mode = canopen::OperationMode::ProfileTorque;
    else {
      char modes[64];
      describeModes(v, modes, sizeof modes);
      std::snprintf(why.reason.data(), why.reason.size(),
                    "drive node %u cannot run torque mode: 0x6502 = 0x%08X offers %s (needs CST, bit 9, or PT, bit 3)",
                    node, v, modes);
      return refuse(why, node);
    }
    const std::size_t k = s.find(od::kModesOfOperation, step);
    if (k < s.size()) s[k].value = canopen::SdoValue{static_cast<std::uint8_t>(out.mode), 1};
  } else if (a == od::kRatedTorque) {
    id.rated_torque_mNm = v;
    if (v == 0) {
      std::snprintf(why.reason.data(), why.reason.size(), "drive node %u reports a rated torque (0x6076) of 0", node);
      return refuse(why, node);
    }
    const double per_mille_Nm = static_cast<double>(v) * 1e-6 * d.gear_ratio;
    const double pm = std::ceil(d.max_proximal_torque_Nm / per_mille_Nm);
    const std::size_t k = s.find(od::kMaxTorque, step);
    if (k < s.size()) s[k].value = canopen::SdoValue{static_cast<std::uint32_t>(std::fmin(65535.0, pm)), 2};
  }
  return true;
}

}  // namespace rrf::hw::cia402
