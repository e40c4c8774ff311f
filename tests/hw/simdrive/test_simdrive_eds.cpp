// The shipped EDS of the simulated drive (resources/eds/rrf-simdrive.eds) against a live simulated
// drive, object by object, over SDO on the in-process virtual bus, so the file cannot drift from the
// code: every object the drive answers for is in the EDS with the same size, access, PDO mappability
// and default, and every object of the EDS is on the drive. The drive is reached only through the
// bus (VirtualCanRig's endpoints and peers), not through its classes' internals.
//
// Over SDO a drive shows an object's size, not its signedness: the EDS's INTEGERn / UNSIGNEDn choice
// is checked by size here and by the values (a negative default such as 0x60C2:02 = -3 reads back as
// its two's complement).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <string>

#include "canopen/eds_check.hpp"
#include "canopen/eds_file.hpp"
#include "canopen/sdo_codec.hpp"
#include "simdrive/virtual_can_rig.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::EdsEntry;
using canopen::EdsFile;
using canopen::formatObjectAddress;
using canopen::ObjectAddress;

constexpr std::uint32_t kNoObject = 0x06020000u;
constexpr std::uint32_t kReadOnly = 0x06010002u;

// An SDO client on the master's endpoint of a virtual rig whose master is not running.
class SdoProbe {
 public:
  explicit SdoProbe(VirtualCanRig& rig) : rig_(rig), node_(rig.nodeId(Joint::Ankle)) { serviceAll(); }

  struct Answer {
    bool ok = false;
    std::uint32_t value = 0;
    std::uint8_t size = 0;
    std::uint32_t abort = 0;
  };
  Answer read(ObjectAddress a) { return exchange(canopen::encodeSdoUpload(node_, a)); }
  Answer write(ObjectAddress a, std::uint32_t v, std::uint8_t size) {
    return exchange(canopen::encodeSdoDownload(node_, a, {v, size}));
  }
  canopen::NodeId node() const { return node_; }

 private:
  void serviceAll() {
    now_ns_ += 1'000'000;
    for (InProcessPeer* p : rig_.peers()) p->service(now_ns_);
  }
  Answer exchange(const CanFrame& request) {
    EXPECT_EQ(rig_.masterBus().send(request), TxResult::Ok);
    serviceAll();
    Answer out;
    std::array<CanFrame, 64> buf{};
    for (;;) {
      const std::size_t n = rig_.masterBus().receive(buf);
      for (std::size_t k = 0; k < n; ++k) {
        const auto r = canopen::decodeSdoResponse(buf[k], node_);
        if (!r) continue;
        if (r->kind == canopen::SdoResponse::Kind::Abort) {
          out.abort = r->abort_code;
        } else {
          out.ok = true;
          out.value = r->value.raw;
          out.size = r->value.size;
        }
      }
      if (n < buf.size()) break;
    }
    return out;
  }

  VirtualCanRig& rig_;
  canopen::NodeId node_;
  std::int64_t now_ns_ = 0;
};

struct DriveObject {
  std::uint8_t size = 0;
  std::uint32_t value = 0;  // as read right after boot-up
};

// Every object of the drive in the communication, manufacturer and first device-profile areas
// (0x1000-0x67FF), found by reading sub-index 0 of each index ("no object" means absent) and then every
// sub-index of the indices that exist.
std::map<std::pair<std::uint16_t, std::uint8_t>, DriveObject> scanDrive(SdoProbe& sdo) {
  std::map<std::pair<std::uint16_t, std::uint8_t>, DriveObject> found;
  for (unsigned index = 0x1000; index < 0x6800; ++index) {
    const auto i = static_cast<std::uint16_t>(index);
    if (sdo.read({i, 0}).abort == kNoObject) continue;
    for (unsigned sub = 0; sub <= 0xFF; ++sub) {
      const auto s = static_cast<std::uint8_t>(sub);
      const auto a = sdo.read({i, s});
      if (a.ok) found[{i, s}] = DriveObject{a.size, a.value};
    }
  }
  return found;
}

TEST(SimDriveEds, ShippedEdsDescribesTheSimulatedDriveObjectByObject) {
  const EdsFile eds = EdsFile::load(std::string(RRF_RESOURCES_DIR) + "/eds/rrf-simdrive.eds");
  VirtualCanRig rig(VirtualCanRigConfig{});
  SdoProbe sdo(rig);
  const auto drive = scanDrive(sdo);
  ASSERT_GT(drive.size(), 100u);

  for (const auto& [key, obj] : drive) {
    const auto [index, sub] = key;
    const std::string where = formatObjectAddress(index, sub);
    const EdsEntry* e = eds.find(index, sub);
    if (!e) {
      ADD_FAILURE() << where << ": the drive has it, the EDS does not";
      continue;
    }
    EXPECT_EQ(e->size(), obj.size) << where << " " << e->name << ": size in the EDS vs on the drive";
    // Access: writing the value back is refused with "read-only" exactly when the object is read-only
    // (other refusals, e.g. a mapping of an enabled PDO, are about state, not access).
    const auto w = sdo.write({index, sub}, obj.value, obj.size);
    const bool drive_writable = w.ok || w.abort != kReadOnly;
    EXPECT_EQ(canopen::edsWritable(e->access), drive_writable)
        << where << " " << e->name << ": the EDS says " << canopen::edsAccessName(e->access);
    EXPECT_TRUE(canopen::edsReadable(e->access)) << where;
    // PDO mappability, tried on the disabled, empty TPDO4 and RPDO4 mappings.
    const std::uint32_t entry = (std::uint32_t{index} << 16) | (std::uint32_t{sub} << 8) | (8u * obj.size);
    const bool tpdo_ok = sdo.write({0x1A03, 1}, entry, 4).ok;
    const bool rpdo_ok = sdo.write({0x1603, 1}, entry, 4).ok;
    if (index != 0x1A03 && index != 0x1603) {
      EXPECT_EQ(e->pdo_mapping, tpdo_ok || rpdo_ok) << where << " " << e->name << ": PDOMapping";
      ASSERT_TRUE(sdo.write({0x1A03, 1}, 0, 4).ok);
      ASSERT_TRUE(sdo.write({0x1603, 1}, 0, 4).ok);
    }
    // Default: the value after boot-up, except the process values the drive updates by itself (its
    // read-only, mappable objects: statusword, positions, torques).
    const bool process_value = e->pdo_mapping && !canopen::edsWritable(e->access);
    if (!process_value) {
      ASSERT_TRUE(e->default_value.given()) << where << " " << e->name << ": no DefaultValue";
      const std::uint64_t mask = obj.size >= 4 ? 0xFFFFFFFFu : ((std::uint64_t{1} << (8 * obj.size)) - 1);
      EXPECT_EQ(e->default_value.resolved(sdo.node()) & mask, obj.value)
          << where << " " << e->name << ": DefaultValue " << e->default_value.text;
    }
  }
  for (const EdsEntry& e : eds.entries())
    EXPECT_TRUE(drive.count({e.index, e.subindex}))
        << formatObjectAddress(e.index, e.subindex) << " " << e.name << ": in the EDS, not on the drive";
}

TEST(SimDriveEds, TheIdentityTheDriveReportsMatchesTheShippedEds) {
  const EdsFile eds = EdsFile::load(std::string(RRF_RESOURCES_DIR) + "/eds/rrf-simdrive.eds");
  VirtualCanRig rig(VirtualCanRigConfig{});
  SdoProbe sdo(rig);
  canopen::EdsIdentityFacts id;
  id.device_type = sdo.read(canopen::od::kDeviceType).value;
  id.vendor = sdo.read(canopen::od::kIdentityVendor).value;
  id.product = sdo.read(canopen::od::kIdentityProduct).value;
  id.revision = sdo.read(canopen::od::kIdentityRevision).value;
  id.serial = sdo.read(canopen::od::kIdentitySerial).value;
  id.supported_modes = sdo.read(canopen::od::kSupportedDriveModes).value;
  id.rated_torque_mNm = sdo.read(canopen::od::kRatedTorque).value;
  EXPECT_THAT(canopen::checkDriveAgainstEds(eds, id), ::testing::IsEmpty());
}

}  // namespace
}  // namespace rrf::hw::simdrive
