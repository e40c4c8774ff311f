// The CiA 306 EDS/DCF reader: a vendor-style file with CRLF, comments, odd case and spacing, octal and
// $NODEID values; a DCF; and every kind of bad input, each naming the file, the line and the problem.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "canopen/eds_file.hpp"

namespace rrf::hw::canopen {
namespace {

using ::testing::HasSubstr;

const std::string kTestEds = std::string(RRF_TEST_DATA_DIR) + "/eds/test-drive.eds";
const std::string kShippedEds = std::string(RRF_RESOURCES_DIR) + "/eds/rrf-simdrive.eds";

// The smallest EDS the reader accepts: [DeviceInfo], [MandatoryObjects] and 0x1000 (lines 1-10), then
// `more` from line 11 on.
std::string minimal(const std::string& more = "", const std::string& extra_listed = "") {
  std::string s =
      "[DeviceInfo]\n"        // 1
      "VendorNumber=1\n"      // 2
      "[MandatoryObjects]\n"  // 3
      "SupportedObjects=" +
      std::string(extra_listed.empty() ? "1" : "2") +
      "\n"                                                                          // 4
      "1=0x1000\n"                                                                  // 5
      + (extra_listed.empty() ? std::string(";\n") : "2=" + extra_listed + "\n") +  // 6
      "[1000]\n"                                                                    // 7
      "ParameterName=Device type\n"                                                 // 8
      "DataType=0x0007\nAccessType=ro\n";                                           // 9, 10
  return s + more;
}

std::string errorOf(const std::string& text) {
  try {
    EdsFile::parse(text, "bad.eds");
  } catch (const EdsError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(EdsFile, ReadsAVendorStyleFile) {
  const EdsFile f = EdsFile::load(kTestEds);
  const EdsDeviceInfo& d = f.deviceInfo();
  EXPECT_EQ(d.vendor_name, "Example Motion (invented)");
  EXPECT_EQ(d.vendor_number, 0xABu);  // a lower-case key with spaces around '='
  EXPECT_EQ(d.product_number, 0x402u);
  EXPECT_EQ(d.revision_number, 0x00020001u);
  EXPECT_EQ(d.baud_rates_kbit, (std::vector<unsigned>{500, 1000}));
  EXPECT_EQ(d.granularity, 8);
  EXPECT_EQ(d.nr_of_rx_pdo, 2);
  EXPECT_TRUE(d.simple_boot_up_slave);
  EXPECT_EQ(f.fileInfo().at("filename"), "test-drive.eds");
  EXPECT_FALSE(f.isDcf());
  EXPECT_TRUE(f.warnings().empty()) << f.warnings().front();

  const EdsEntry* dt = f.find(0x1000, 0);
  ASSERT_NE(dt, nullptr);
  EXPECT_EQ(dt->name, "Device type");
  EXPECT_EQ(dt->data_type, EdsDataType::Unsigned32);
  EXPECT_EQ(dt->access, EdsAccess::Ro);
  EXPECT_EQ(dt->default_value.bits, 0x00020192u);
  EXPECT_EQ(f.findObject(0x1000)->list, EdsObjectList::Mandatory);
  EXPECT_EQ(f.findObject(0x2000)->list, EdsObjectList::Manufacturer);
  EXPECT_EQ(f.findObject(0x1018)->object_type, EdsObjectType::Record);
  EXPECT_EQ(f.findObject(0x1018)->sub_number, 4);
  EXPECT_EQ(f.find(0x1018, 0)->access, EdsAccess::Const);
  EXPECT_EQ(f.find(0x1018, 2)->default_value.bits, 0x402u);
  EXPECT_EQ(f.find(0x1018, 4), nullptr);
  EXPECT_EQ(f.find(0x6040, 0)->access, EdsAccess::Rww);
  EXPECT_TRUE(edsWritable(EdsAccess::Rww));
  EXPECT_FALSE(edsWritable(EdsAccess::Const));
  EXPECT_TRUE(f.find(0x6040, 0)->pdo_mapping);
  EXPECT_FALSE(f.find(0x6076, 0)->pdo_mapping);
  // Octal per CiA 306: 0377 = 255.
  EXPECT_EQ(f.find(0x1400, 2)->default_value.bits, 255u);
  // $NODEID forms.
  const EdsValue& rpdo1 = f.find(0x1400, 1)->default_value;
  EXPECT_TRUE(rpdo1.node_relative);
  EXPECT_EQ(rpdo1.resolved(5), 0x205u);
  EXPECT_EQ(f.find(0x1401, 1)->default_value.resolved(2), 0x80000302u);  // "0x80000300 + $NODEID"
  EXPECT_EQ(f.find(0x1801, 1)->default_value.resolved(3), 0x80000283u);
  // Signed values and limits.
  const EdsEntry* brake = f.find(0x2001, 0);
  EXPECT_EQ(brake->data_type, EdsDataType::Integer16);
  EXPECT_EQ(static_cast<std::int64_t>(brake->default_value.bits), -20);
  EXPECT_TRUE(brake->withinLimits(0xFF9Cu, 2));   // -100 as 16 bits on the wire
  EXPECT_FALSE(brake->withinLimits(0xFF9Bu, 2));  // -101
  EXPECT_FALSE(brake->withinLimits(101, 2));
  EXPECT_TRUE(f.find(0x1017, 0)->withinLimits(10000, 2));
  EXPECT_FALSE(f.find(0x1017, 0)->withinLimits(10001, 2));
  // A CompactSubObj array: sub 0 and subs 1..4 of the object's type, named by [1003Name].
  EXPECT_EQ(f.find(0x1003, 0)->default_value.bits, 4u);
  EXPECT_EQ(f.find(0x1003, 4)->data_type, EdsDataType::Unsigned32);
  EXPECT_EQ(f.find(0x1003, 1)->name, "Newest error");
  EXPECT_EQ(f.find(0x1003, 5), nullptr);
  // Names, case-insensitive; sub-indices also as "object/sub-index".
  ASSERT_EQ(f.findByName("current LOOP gain").size(), 1u);
  EXPECT_EQ(f.findByName("Current loop gain").front()->index, 0x2000);
  EXPECT_EQ(f.findByName("COB-ID").size(), 4u);
  ASSERT_EQ(f.findByName("RPDO2 communication parameter/COB-ID").size(), 1u);
  EXPECT_EQ(f.findByName("RPDO2 communication parameter/COB-ID").front()->index, 0x1401);
}

TEST(EdsFile, ShippedSimulatedDriveEdsLoadsWithoutWarnings) {
  const EdsFile f = EdsFile::load(kShippedEds);
  EXPECT_TRUE(f.warnings().empty()) << f.warnings().front();
  EXPECT_THAT(f.deviceInfo().product_name, HasSubstr("simulated"));
  EXPECT_EQ(f.find(0x60C2, 2)->default_value.bits, static_cast<std::uint64_t>(-3));
  EXPECT_EQ(f.find(0x1014, 0)->default_value.resolved(2), 0x82u);
}

TEST(EdsFile, ReadsADcf) {
  const EdsFile f = EdsFile::parse(minimal("DefaultValue=0x192\nParameterValue=0x00020192\n"
                                           "[DeviceComissioning]\nNodeId=5\nBaudrate=1000\n"),
                                   "drive.dcf");
  EXPECT_TRUE(f.isDcf());
  EXPECT_EQ(f.dcfNodeId(), 5);
  EXPECT_EQ(f.find(0x1000, 0)->parameter_value.bits, 0x00020192u);
  EXPECT_FALSE(f.warnings().empty());  // 0x1001 and 0x1018 are not listed: tolerated, said
}

TEST(EdsFile, ToleratesCommentsBlankLinesAndWhitespace) {
  const EdsFile f = EdsFile::parse(
      ";c\r\n\r\n  [deviceinfo]  \r\n  VendorNumber =  7 \r\n[MANDATORYOBJECTS]\r\n"
      "supportedobjects=1\r\n1=0x1000\r\n[1000]\r\n; a comment\r\n"
      "parametername=Device type\r\ndatatype=0x7\r\naccesstype=RO\r\n",
      "spaced.eds");
  EXPECT_EQ(f.deviceInfo().vendor_number, 7u);
  EXPECT_EQ(f.find(0x1000, 0)->access, EdsAccess::Ro);
}

TEST(EdsFile, ErrorsNameTheFileTheLineAndTheProblem) {
  EXPECT_THAT(errorOf(minimal("this is not a key\n")), HasSubstr("bad.eds:11: malformed line 'this is not a key'"));
  EXPECT_THAT(errorOf(minimal("[2000\n")), HasSubstr("bad.eds:11: malformed section header"));
  EXPECT_THAT(errorOf(minimal("", "0x6040")),
              HasSubstr("bad.eds:6: [MandatoryObjects] lists 0x6040 (entry 2), but the file has no section [6040]"));
  EXPECT_THAT(errorOf(minimal("DefaultValue=0\n").replace(minimal().find("0x0007"), 6, "0x0042")),
              HasSubstr("bad.eds:9: [1000] DataType 0x0042: unknown data type"));
  EXPECT_THAT(errorOf(minimal("LowLimit=10\nHighLimit=5\n")),
              HasSubstr("bad.eds:11: [1000] limits out of order: LowLimit 10 is above HighLimit 5"));
  EXPECT_THAT(errorOf(minimal("DefaultValue=0x12G\n")),
              HasSubstr("bad.eds:11: [1000] DefaultValue '0x12G': not a number"));
  EXPECT_THAT(errorOf(minimal("DefaultValue=$NODEID*2\n")), HasSubstr("bad.eds:11: [1000] DefaultValue '$NODEID*2'"));
  EXPECT_THAT(errorOf(minimal("DefaultValue=0x100000000\n")), HasSubstr("does not fit UNSIGNED32"));
  EXPECT_THAT(errorOf(minimal("DefaultValue=-1\n")), HasSubstr("negative, but UNSIGNED32 has no sign"));
  EXPECT_THAT(errorOf(minimal("DefaultValue=20\nLowLimit=0\nHighLimit=10\n")),
              HasSubstr("bad.eds:11: [1000] DefaultValue 20 lies outside LowLimit 0 .. HighLimit 10"));
  EXPECT_THAT(errorOf(minimal("AccessType=rx\n")), HasSubstr("gives 'AccessType' twice"));
  EXPECT_THAT(errorOf(minimal().replace(minimal().find("ro"), 2, "rx")),
              HasSubstr("bad.eds:10: [1000] AccessType 'rx': unknown"));
  EXPECT_THAT(errorOf(minimal("[1000]\n")), HasSubstr("bad.eds:11: section [1000] appears twice (first on line 7)"));
  EXPECT_THAT(errorOf("x=1\n"), HasSubstr("bad.eds:1: 'x' appears before any [section]"));
  EXPECT_THAT(errorOf("[MandatoryObjects]\nSupportedObjects=0\n"), HasSubstr("bad.eds: the file has no [DeviceInfo]"));
  EXPECT_THAT(errorOf(minimal("[1000sub1]\nParameterName=x\n")),
              HasSubstr("bad.eds:11: section [1000sub1] is a sub-index of [1000], which is a VAR"));
  EXPECT_THAT(errorOf(minimal("[2000sub1]\nParameterName=x\n")),
              HasSubstr("bad.eds:11: section [2000sub1] has no object section [2000]"));
  EXPECT_THAT(errorOf(minimal("[2000]\nParameterName=R\nObjectType=0x9\nSubNumber=2\n[2000sub0]\nParameterName=n\n"
                              "DataType=0x5\nAccessType=ro\n",
                              "0x2000")),
              HasSubstr("bad.eds:14: [2000] SubNumber=2, but the file has 1 sub-index sections"));
  std::string short_list = minimal();
  short_list.replace(short_list.find("SupportedObjects=1"), 18, "SupportedObjects=2");
  EXPECT_THAT(errorOf(short_list),
              HasSubstr("bad.eds:4: [MandatoryObjects] says SupportedObjects=2 but has no entry 2"));
  try {
    EdsFile::load("/nonexistent/x.eds");
    FAIL();
  } catch (const EdsError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/x.eds");
    EXPECT_EQ(e.line(), 0u);
  }
}

TEST(EdsFile, SignedValuesInDecimalHexAndTheirRange) {
  auto value = [](const std::string& type, const std::string& v) {
    std::string t = minimal();
    t.replace(t.find("0x0007"), 6, type);
    return EdsFile::parse(t + "DefaultValue=" + v + "\n", "v.eds").find(0x1000, 0)->default_value.bits;
  };
  EXPECT_EQ(static_cast<std::int64_t>(value("0x0003", "-32768")), -32768);
  EXPECT_EQ(static_cast<std::int64_t>(value("0x0003", "0xFFFA")), -6);  // a two's complement pattern
  EXPECT_EQ(value("0x0005", "010"), 8u);                                // octal
  EXPECT_EQ(value("0x0001", "1"), 1u);
  std::string t = minimal();
  t.replace(t.find("0x0007"), 6, "0x0003");
  EXPECT_THAT(errorOf(t + "DefaultValue=32768\n"), HasSubstr("does not fit INTEGER16"));
  EXPECT_THAT(errorOf(t + "DefaultValue=-32769\n"), HasSubstr("does not fit INTEGER16"));
}

}  // namespace
}  // namespace rrf::hw::canopen
