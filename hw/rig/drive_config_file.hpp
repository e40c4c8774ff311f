#pragma once
// The per-drive configuration file (JSON, next to the rig configuration; documented in
// docs/rig-setup.md, "Per-drive configuration file"; example: resources/rig/example-drive-config.json):
// per drive node, its joint, an optional EDS/DCF (canopen/eds_file.hpp, a path relative to the file),
// the PDO numbers of the rig's layout, and extra SDO writes the bring-up applies after the standard
// configuration (canopen/extra_sdo_write.hpp). With an EDS, each extra write may name its object by
// ParameterName and is checked against the EDS (the object exists, is writable, of that size, the
// value within its limits).
//
// Nothing is silently ignored: an unknown key, a missing field, a value out of range, a name the EDS
// does not have (or has twice) is a DriveConfigError naming the file, the node and the field.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "canopen/cob_id.hpp"
#include "canopen/eds_file.hpp"
#include "canopen/extra_sdo_write.hpp"
#include "common/joint.hpp"

namespace rrf::hw {

class DriveConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The PDO numbers (1..4) that carry the rig's layout (canopen/rig_pdo_layout.hpp) on this drive.
struct DrivePdoNumbers {
  std::uint8_t command_rpdo = 1;   // controlword, target torque, max motor speed
  std::uint8_t feedback_tpdo = 1;  // statusword, position actual, torque actual
  std::uint8_t joint_tpdo = 2;     // the joint encoder, 0x60E4:1
};

struct DriveFileEntry {
  canopen::NodeId node = 0;
  Joint joint = Joint::Ankle;
  std::filesystem::path eds_path;       // resolved against the file's folder; empty: none given
  std::optional<canopen::EdsFile> eds;  // loaded when eds_path is given
  DrivePdoNumbers pdos{};
  canopen::ExtraSdoWrites extra_writes{};  // in the file's order, at most kMaxExtraSdoWrites
  // Per extra write, what the file called it ("Torque slope", or "0x6087:00"), for messages.
  std::vector<std::string> extra_write_labels;
};

struct DriveConfigFile {
  std::string source;                  // the file named in messages
  std::vector<DriveFileEntry> drives;  // in the file's order; node ids and joints unique

  const DriveFileEntry* forNode(canopen::NodeId node) const noexcept;
  const DriveFileEntry* forJoint(Joint joint) const noexcept;
};

// Throws DriveConfigError (an EDS that does not load is reported as one too, with the EDS's message).
DriveConfigFile loadDriveConfigFile(const std::filesystem::path& path);
// `base_dir` resolves relative EDS paths.
DriveConfigFile parseDriveConfig(std::string_view json_text, const std::string& source_name,
                                 const std::filesystem::path& base_dir);

}  // namespace rrf::hw
