// The per-drive configuration file: a good file (with and without an EDS, by name and by index), the
// shipped example, and each kind of bad input, whose message names the file, the node and the field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "rig/drive_config_file.hpp"

namespace rrf::hw {
namespace {

using ::testing::HasSubstr;

const std::filesystem::path kData = std::filesystem::path(RRF_TEST_DATA_DIR) / "eds";

// One drive of node 2 (ankle) with the invented test EDS and `extra` as its remaining keys.
std::string oneDrive(const std::string& extra, bool with_eds = true) {
  return R"({"format": "rrf-drive-config", "version": 1, "drives": [{"node": 2, "joint": "ankle")" +
         std::string(with_eds ? R"(, "eds": "test-drive.eds")" : "") + (extra.empty() ? "" : ", " + extra) + "}]}";
}

std::string errorOf(const std::string& text) {
  try {
    parseDriveConfig(text, "drives.json", kData);
  } catch (const DriveConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DriveConfigFile, ReadsAGoodFile) {
  const DriveConfigFile f = loadDriveConfigFile(kData / "drive-config-good.json");
  ASSERT_EQ(f.drives.size(), 2u);
  const DriveFileEntry* a = f.forJoint(Joint::Ankle);
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->node, 2);
  EXPECT_EQ(a->eds_path, kData / "test-drive.eds");
  ASSERT_TRUE(a->eds.has_value());
  EXPECT_EQ(a->eds->deviceInfo().product_number, 0x402u);
  EXPECT_EQ(a->pdos.command_rpdo, 2);
  EXPECT_EQ(a->pdos.feedback_tpdo, 2);
  EXPECT_EQ(a->pdos.joint_tpdo, 1);
  ASSERT_EQ(a->extra_writes.count, 4u);
  const auto& w = a->extra_writes.writes;
  EXPECT_EQ(w[0].index, 0x2000);
  EXPECT_EQ(w[0].subindex, 0);
  EXPECT_EQ(w[0].size_bytes, 2);  // UNSIGNED16, from the EDS
  EXPECT_EQ(w[0].value, 250u);
  EXPECT_EQ(w[1].index, 0x2001);
  EXPECT_EQ(w[1].value, 0xFFCEu);  // -50 as an INTEGER16
  EXPECT_EQ(w[2].value, 0xFFCEu);  // the same as a hex pattern
  EXPECT_EQ(w[3].index, 0x1401);
  EXPECT_EQ(w[3].subindex, 5);
  EXPECT_EQ(a->extra_write_labels[1], "brake delay");
  EXPECT_EQ(a->extra_write_labels[2], "0x2001:00");

  const DriveFileEntry* m = f.forNode(3);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->joint, Joint::Mtp);
  EXPECT_FALSE(m->eds.has_value());
  EXPECT_EQ(m->pdos.command_rpdo, 1);  // the defaults: RPDO1, TPDO1, TPDO2
  EXPECT_EQ(m->pdos.feedback_tpdo, 1);
  EXPECT_EQ(m->pdos.joint_tpdo, 2);
  ASSERT_EQ(m->extra_writes.count, 2u);
  EXPECT_EQ(m->extra_writes.writes[0].index, 0x3000);
  EXPECT_EQ(m->extra_writes.writes[0].subindex, 2);
  EXPECT_EQ(m->extra_writes.writes[0].size_bytes, 2);
  EXPECT_EQ(m->extra_writes.writes[0].value, 0x1234u);
  EXPECT_EQ(m->extra_writes.writes[1].value, 0xFFu);  // -1 in one byte
  EXPECT_EQ(f.forNode(4), nullptr);
}

TEST(DriveConfigFile, TheShippedExampleLoadsWithTheSimulatedDrivesEds) {
  const DriveConfigFile f =
      loadDriveConfigFile(std::filesystem::path(RRF_RESOURCES_DIR) / "rig" / "example-drive-config.json");
  ASSERT_EQ(f.drives.size(), 2u);
  ASSERT_TRUE(f.drives[0].eds.has_value());
  EXPECT_THAT(f.drives[0].eds->deviceInfo().product_name, HasSubstr("simulated"));
  ASSERT_EQ(f.drives[0].extra_writes.count, 2u);
  EXPECT_EQ(f.drives[0].extra_writes.writes[0].index, 0x605A);
  EXPECT_EQ(f.drives[0].extra_writes.writes[0].size_bytes, 2);
  EXPECT_EQ(f.drives[1].extra_writes.count, 0u);
}

TEST(DriveConfigFile, BadFilesAreRefusedNamingFileNodeAndField) {
  EXPECT_THAT(errorOf("{"), HasSubstr("drives.json: not valid JSON"));
  EXPECT_THAT(errorOf(R"({"format": "rrf-twin-params", "version": 1})"), HasSubstr("not a drive configuration file"));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 2, "drives": []})"),
              HasSubstr("unsupported version"));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": []})"), HasSubstr("no \"drives\""));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": [{"joint": "ankle"}]})"),
              HasSubstr("drives.json: drives[0]: no \"node\""));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": [{"node": 128, "joint": "ankle"}]})"),
              HasSubstr("drives.json: drives[0].node: 128 is outside 1..127"));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": [{"node": 2, "joint": "knee"}]})"),
              HasSubstr("drives.json: node 2 (drives[0]).joint: 'knee' is not ankle or mtp"));
  EXPECT_THAT(errorOf(oneDrive(R"("speed": 3)")), HasSubstr("node 2 (drives[0]): unknown key 'speed'"));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": [{"node": 2, "joint": "ankle"},
               {"node": 2, "joint": "mtp"}]})"),
              HasSubstr("node 2 (drives[1]).node: node 2 is described twice"));
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": [{"node": 2, "joint": "ankle"},
               {"node": 3, "joint": "ankle"}]})"),
              HasSubstr("node 3 (drives[1]).joint: ankle is already driven by node 2"));
  // The EDS.
  EXPECT_THAT(errorOf(R"({"format": "rrf-drive-config", "version": 1, "drives": [{"node": 2, "joint": "ankle",
               "eds": "missing.eds"}]})"),
              HasSubstr("node 2 (drives[0]).eds: " + (kData / "missing.eds").string() + ": cannot open"));
  // PDO numbers.
  EXPECT_THAT(errorOf(oneDrive(R"("pdos": {"command_rpdo": 5})")),
              HasSubstr("node 2 (drives[0]).pdos.command_rpdo: 5 is outside 1..4"));
  EXPECT_THAT(errorOf(oneDrive(R"("pdos": {"feedback_tpdo": 2, "joint_tpdo": 2})")),
              HasSubstr("pdos: feedback_tpdo and joint_tpdo are both TPDO2"));
  EXPECT_THAT(errorOf(oneDrive(R"("pdos": {"command_rpdo": 3})")),
              HasSubstr("pdos.command_rpdo: RPDO3 is not in the EDS (no 0x1402 and its mapping)"));
  // Extra writes.
  const std::string w = R"("extra_sdo_writes": [)";
  EXPECT_THAT(errorOf(oneDrive(w + R"({"parameter": "Warp factor", "value": 1}])")),
              HasSubstr("extra_sdo_writes[0].parameter: 'Warp factor' is not a ParameterName of"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"parameter": "COB-ID", "value": 1}])")),
              HasSubstr("'COB-ID' names 4 objects of the EDS (0x1400:01, 0x1401:01, 0x1800:01, 0x1801:01)"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"parameter": "Statusword", "value": 1}])")),
              HasSubstr("extra_sdo_writes[0]: the EDS says access ro (Statusword, 0x6041:00)"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"parameter": "Current loop gain", "value": 5000}])")),
              HasSubstr("extra_sdo_writes[0].value: 5000 lies outside the EDS's limits 10 .. 1000"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"parameter": "Current loop gain", "value": -1}])")),
              HasSubstr("-1 does not fit an unsigned 16-bit object"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2000", "size_bytes": 4, "value": 100}])")),
              HasSubstr("extra_sdo_writes[0].size_bytes: 4, but the EDS gives UNSIGNED16 (2 byte(s)) (0x2000:00)"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2002", "value": 1}])")),
              HasSubstr("extra_sdo_writes[0].index: 0x2002:00 is not in the EDS"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2002", "value": 1}])", false)),
              HasSubstr("node 2 (drives[0]).extra_sdo_writes[0]: no \"size_bytes\""));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"parameter": "x", "value": 1}])", false)),
              HasSubstr("extra_sdo_writes[0].parameter: a name needs an EDS"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2002", "size_bytes": 3, "value": 1}])", false)),
              HasSubstr("size_bytes: 3: objects are 1, 2 or 4 bytes"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2002", "size_bytes": 1, "value": 256}])", false)),
              HasSubstr("extra_sdo_writes[0].value: 256 does not fit 1 byte(s)"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x20G2", "size_bytes": 1, "value": 1}])", false)),
              HasSubstr("extra_sdo_writes[0].index: '0x20G2' is not a whole number"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2002", "size_bytes": 1, "value": 1.5}])", false)),
              HasSubstr("extra_sdo_writes[0].value: expected a whole number, got 1.5"));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": "0x2002", "size_bytes": 1}])", false)), HasSubstr("no \"value\""));
  EXPECT_THAT(errorOf(oneDrive(w + R"({"index": 1, "parameter": "x", "value": 1}])")),
              HasSubstr("give \"parameter\" or \"index\", not both"));
  std::string many = w;
  for (int k = 0; k < 17; ++k) many += std::string(k ? "," : "") + R"({"index": "0x2000", "value": 100})";
  EXPECT_THAT(errorOf(oneDrive(many + "]")), HasSubstr("extra_sdo_writes: 17 writes, at most 16"));
  EXPECT_THAT(errorOf(oneDrive(R"("extra_sdo_writes": {})")), HasSubstr("extra_sdo_writes: expected an array"));
}

TEST(DriveConfigFile, AMissingFileIsNamed) {
  try {
    loadDriveConfigFile("/nonexistent/drives.json");
    FAIL();
  } catch (const DriveConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/drives.json: cannot open"));
  }
}

}  // namespace
}  // namespace rrf::hw
