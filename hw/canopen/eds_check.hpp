#pragma once
// A drive's EDS (eds_file.hpp) against what the master read from the drive at bring-up
// (DriveIdentity) and against what the master will do to it: every difference in words, so an
// operator sees at bring-up that the EDS on disk is not the drive on the bus, or that the drive
// lacks an object the rig needs, before a write fails half-way through the configuration.
//
//   std::vector<std::string> why = checkDriveAgainstEds(eds, identity);           // master defaults
//   why = checkDriveAgainstEds(eds, identityFacts(identity), params, extra_writes);  // a given rig
//   // or, with the exact script the master ran: checkAccessesAgainstEds(eds, node, accesses)
//   // empty: the EDS describes this drive and has every object the rig uses, writable where written,
//   // each written value within the EDS's LowLimit / HighLimit.
//
// Checked:
//   - identity: 0x1000 (device type) and 0x6502 / 0x6076 against the EDS's DefaultValue, 0x1018:01-03
//     against [DeviceInfo] VendorNumber / ProductNumber / RevisionNumber and the 0x1018 defaults; the
//     serial number (0x1018:04) is per unit and is not compared;
//   - the profile: 0x1000's low word is 402 in the EDS and on the drive;
//   - every object the master reads at bring-up is in the EDS and readable;
//   - every object it writes is in the EDS, writable, of the size the master writes, and the value
//     written lies within Low/HighLimit;
//   - every object of the rig's PDO layout (canopen/rig_pdo_layout.hpp) is PDO-mappable, RPDO
//     objects writable, TPDO objects readable.
// A PDO the master only disables (it does not use it) may be absent from the EDS: the master accepts
// "no such object" for those.
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "canopen/cob_id.hpp"
#include "canopen/eds_file.hpp"
#include "canopen/extra_sdo_write.hpp"
#include "canopen/object_ids.hpp"

namespace rrf::hw::canopen {

// What the master read from the drive at bring-up (0x1000, 0x1018:1..4, 0x6502, 0x6076): the fields of
// the master's DriveIdentity. The check takes any struct with these members (DriveIdentityLike below),
// so it does not depend on where the master keeps its own.
struct EdsIdentityFacts {
  std::uint32_t device_type = 0;
  std::uint32_t vendor = 0, product = 0, revision = 0, serial = 0;
  std::uint32_t supported_modes = 0;
  std::uint32_t rated_torque_mNm = 0;
};
template <class T>
concept DriveIdentityLike = requires(const T& t) {
  { t.device_type } -> std::convertible_to<std::uint32_t>;
  { t.vendor } -> std::convertible_to<std::uint32_t>;
  { t.product } -> std::convertible_to<std::uint32_t>;
  { t.revision } -> std::convertible_to<std::uint32_t>;
  { t.serial } -> std::convertible_to<std::uint32_t>;
  { t.supported_modes } -> std::convertible_to<std::uint32_t>;
  { t.rated_torque_mNm } -> std::convertible_to<std::uint32_t>;
};
template <DriveIdentityLike T>
EdsIdentityFacts identityFacts(const T& t) {
  return {t.device_type, t.vendor, t.product, t.revision, t.serial, t.supported_modes, t.rated_torque_mNm};
}

// One thing the master does to an object of a drive.
struct PlannedAccess {
  enum class Kind : std::uint8_t {
    Read,        // SDO upload at bring-up (or while running: 0x6061)
    Write,       // SDO download at bring-up
    RpdoMapped,  // mapped into an RPDO: written every cycle
    TpdoMapped,  // mapped into a TPDO: read every cycle
  };
  Kind kind = Kind::Read;
  ObjectAddress address{};
  std::uint8_t size_bytes = 0;  // Write, *Mapped: bytes on the wire
  std::uint32_t value = 0;      // Write
  // Read: an optional read (0x1018:2..4); Write: disabling a PDO the rig does not use. Either may be
  // absent from the EDS, since the master tolerates "no such object" for them.
  bool may_be_absent = false;
  const char* what = "";  // for the message: "heartbeat producer time"
};

// The parameters of the rig's standard configuration of one CiA 402 drive, with the master's defaults
// (CanopenMasterConfig, the drive's node configuration): what rigDriveAccesses() needs to rebuild the
// reads, writes and PDO objects of a bring-up.
struct RigDriveAccessParams {
  NodeId node = 2;
  NodeId master_node = 1;
  double cycle_period_s = 1e-3;
  std::uint16_t drive_heartbeat_ms = 20;
  std::uint16_t drive_consumer_timeout_ms = 100;
  std::uint8_t error_behaviour = 0;
  std::int16_t abort_connection_option = 1;
  std::uint16_t rpdo_timeout_ms = 10;
  bool prefer_cyclic_sync_torque = true;
  double max_proximal_torque_Nm = 40.0;
  double gear_ratio = 8.0;
  std::uint8_t command_rpdo = 1, feedback_tpdo = 1, joint_tpdo = 2;  // PDO numbers 1..4
};

// The reads, writes and PDO-mapped objects of the rig's standard bring-up of a drive (the CiA 402
// drive's configuration script: identity reads; 0x1017, 0x1016:1, 0x1029:1, 0x6007; the PDO remap of
// canopen/rig_pdo_layout.hpp; the other PDOs disabled; 0x60C2, 0x6072, 0x6060; 0x6061 read when enabling),
// with the values it derives from the identity it read: the mode from 0x6502 and 0x6072 from 0x6076.
std::vector<PlannedAccess> rigDriveAccesses(const RigDriveAccessParams& p, const EdsIdentityFacts& identity);

// The objects one PDO mapping carries (entries as written to 0x16xx / 0x1Axx: index << 16 | sub << 8 |
// bits), as RpdoMapped or TpdoMapped accesses.
std::vector<PlannedAccess> pdoMappedAccesses(bool rpdo, std::span<const std::uint32_t> entries);

// Extra writes of the drive configuration file (rig/drive_config_file.hpp), as the master applies them
// after its own list.
std::vector<PlannedAccess> extraWriteAccesses(std::span<const ExtraSdoWrite> writes);

// The identity differences only (0x1000 and its profile, 0x1018:01-03, 0x6502, 0x6076).
std::vector<std::string> checkIdentityAgainstEds(const EdsFile& eds, const EdsIdentityFacts& identity);

// The accesses against the EDS, for node `node` (resolves $NODEID in limits).
std::vector<std::string> checkAccessesAgainstEds(const EdsFile& eds, NodeId node,
                                                 std::span<const PlannedAccess> accesses);

// Identity, then the rig's standard accesses with `params`, then the extra writes.
std::vector<std::string> checkDriveAgainstEds(const EdsFile& eds, const EdsIdentityFacts& identity,
                                              const RigDriveAccessParams& params,
                                              std::span<const ExtraSdoWrite> extra_writes = {});
// The same with the master's defaults (node 2, 1 kHz), for any DriveIdentity.
template <DriveIdentityLike T>
std::vector<std::string> checkDriveAgainstEds(const EdsFile& eds, const T& identity) {
  return checkDriveAgainstEds(eds, identityFacts(identity), RigDriveAccessParams{});
}

}  // namespace rrf::hw::canopen
