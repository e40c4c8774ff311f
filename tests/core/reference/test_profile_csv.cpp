#include "reference/profile_csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/units.hpp"

namespace rrf {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------------

// A CSV held as lines, so a test can break one row and know its 1-based line number (index + 1).
struct Csv {
  std::vector<std::string> lines;
  std::string text() const {
    std::string s;
    for (const std::string& l : lines) s += l + "\n";
    return s;
  }
};

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// Line 1 comment, line 2 header, data rows from line 3: pct 0, 10, .., 90 (10 points), a gentle sine
// on the ankle (10 deg amplitude) and contact in the first 40 %.
Csv pctSine(std::size_t rows = 10) {
  Csv c;
  c.lines.push_back("# test profile");
  c.lines.push_back("pct_gait_cycle,ankle_deg,contact");
  for (std::size_t i = 0; i < rows; ++i) {
    const double pct = 100.0 * static_cast<double>(i) / static_cast<double>(rows);
    c.lines.push_back(num(pct) + "," + num(10.0 * std::sin(2.0 * std::numbers::pi * pct / 100.0)) + "," +
                      (pct < 40.0 ? "1" : "0"));
  }
  return c;
}

ColumnMapping strideOnly(double stride_s) {
  ColumnMapping m;
  m.stride_period_s = stride_s;
  return m;
}

// Runs f and returns the ProfileError it throws (a test failure if it throws nothing or something else).
std::optional<ProfileError> profileError(const std::function<void()>& f) {
  try {
    f();
  } catch (const ProfileError& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than ProfileError: " << e.what();
    return std::nullopt;
  }
  ADD_FAILURE() << "no ProfileError thrown";
  return std::nullopt;
}

std::optional<ProfileError> parseError(const Csv& csv, const ColumnMapping& m, const ProfileLimits& lim = {}) {
  return profileError([&] { (void)parseGaitProfileCsv(csv.text(), "walk.csv", m, lim); });
}

#define EXPECT_MESSAGE_HAS(err, text)                                           \
  do {                                                                          \
    ASSERT_TRUE((err).has_value());                                             \
    EXPECT_NE(std::string((err)->what()).find(text), std::string::npos)         \
        << "message: " << (err)->what() << "\nexpected to contain: " << (text); \
  } while (0)

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A scratch file removed at the end of the test.
struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& name) : path(fs::temp_directory_path() / name) {}
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

const fs::path kResources = RRF_RESOURCES_DIR;
const fs::path kTestData = RRF_TEST_DATA_DIR;

// ---------------------------------------------------------------------------------------------------
// Loading and evaluation
// ---------------------------------------------------------------------------------------------------

TEST(ProfileCsv, NativePctFileLoadsWithTheStrideGiven) {
  const GaitProfile p = parseGaitProfileCsv(pctSine().text(), "walk.csv", strideOnly(0.8), {});
  EXPECT_EQ(p.sourceName(), "walk.csv");
  EXPECT_DOUBLE_EQ(p.periodS(), 0.8);
  EXPECT_EQ(p.pointCount(), 10u);
  EXPECT_TRUE(p.hasJoint(Joint::Ankle));
  EXPECT_FALSE(p.hasJoint(Joint::Mtp));
  EXPECT_THROW((void)p.joint(Joint::Mtp), std::out_of_range);
  EXPECT_TRUE(p.hasContact());
  EXPECT_NEAR(p.samples().time_s[3], 0.3 * 0.8, 1e-15);
  // At a sample the spline is the sample, in rad.
  EXPECT_NEAR(p.joint(Joint::Ankle)->at(0.3 * 0.8).angle_rad, degToRad(10.0 * std::sin(0.6 * std::numbers::pi)), 1e-12);
}

TEST(ProfileCsv, NativeTimeFileInRadiansShiftsTimeToZeroAndDerivesThePeriod) {
  Csv c;
  c.lines.push_back("time_s,mtp_rad");
  for (int i = 0; i < 12; ++i) c.lines.push_back(num(5.0 + 0.05 * i) + "," + num(0.2 * std::sin(i * 0.5236)));
  const GaitProfile p = parseGaitProfileCsv(c.text(), "t.csv", {}, {});
  ASSERT_TRUE(p.hasJoint(Joint::Mtp));
  EXPECT_FALSE(p.hasJoint(Joint::Ankle));
  EXPECT_FALSE(p.hasContact());
  EXPECT_EQ(p.samples().time_s.front(), 0.0);
  // (t_last - t_first) + (t_last - t_prev) = 0.55 + 0.05
  EXPECT_NEAR(p.periodS(), 0.6, 1e-12);
  EXPECT_NEAR(p.joint(Joint::Mtp)->at(0.05 * 3).angle_rad, 0.2 * std::sin(3 * 0.5236), 1e-12);
  EXPECT_FALSE(p.joint(Joint::Mtp)->hasContactPhases());
  EXPECT_FALSE(p.joint(Joint::Mtp)->at(0.1).in_contact);
}

TEST(ProfileCsv, ForeignFileLoadsThroughAMappingWithoutEditing) {
  const fs::path file = kTestData / "profiles" / "foreign_time_ankle_r.csv";
  const ColumnMapping m = parseColumnMapping("time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg");
  const GaitProfile p = loadGaitProfileCsv(file, m);
  EXPECT_EQ(p.sourceName(), "foreign_time_ankle_r.csv");
  EXPECT_EQ(p.pointCount(), 40u);
  EXPECT_NEAR(p.periodS(), 0.7, 1e-12);  // 40 rows 17.5 ms apart
  // Row 1 (t = 1.25 s in the file, 0 in the cycle): ankle -1.0823 deg, in contact; row 15 is swing.
  const auto ankle = p.joint(Joint::Ankle);
  EXPECT_NEAR(ankle->at(0.0).angle_rad, degToRad(-1.0823), 1e-12);
  EXPECT_TRUE(ankle->at(0.0).in_contact);
  EXPECT_TRUE(ankle->at(13.5 * 0.0175).in_contact);
  EXPECT_FALSE(ankle->at(14.5 * 0.0175).in_contact);
  EXPECT_TRUE(ankle->hasContactPhases());
  // Unmapped columns are ignored, even the empty pelvis_tx cells.
  EXPECT_EQ(p.contentHash(), fnv1a64(readFile(file)));
}

TEST(ProfileCsv, NativeHeaderDetectionNamesTheMappingWhenItFindsNoJoint) {
  const fs::path file = kTestData / "profiles" / "foreign_time_ankle_r.csv";
  const auto e = profileError([&] { (void)loadGaitProfileCsv(file, {}); });
  EXPECT_MESSAGE_HAS(e, "foreign_time_ankle_r.csv:1: no joint column");
  EXPECT_MESSAGE_HAS(e, "ankle=");
  EXPECT_MESSAGE_HAS(e, "columns are: 'time_s', 'pelvis_tx', 'knee_angle_r_deg', 'ankle_angle_r_deg', 'contact_r'");
}

TEST(ProfileCsv, RadiansMappingGivesTheSameProfileAsDegrees) {
  Csv deg, rad;
  deg.lines.push_back("pct,a_deg");
  rad.lines.push_back("pct,a_rad");
  for (int i = 0; i < 10; ++i) {
    const double v = 20.0 * std::cos(i * 0.6283);
    deg.lines.push_back(std::to_string(i * 10) + "," + num(v));
    rad.lines.push_back(std::to_string(i * 10) + "," + num(degToRad(v)));
  }
  const GaitProfile pd =
      parseGaitProfileCsv(deg.text(), "d.csv", parseColumnMapping("pct=pct,stride=1,ankle=a_deg"), {});
  const GaitProfile pr =
      parseGaitProfileCsv(rad.text(), "r.csv", parseColumnMapping("pct=pct,stride=1,ankle=a_rad,unit=rad"), {});
  for (const double t : {0.0, 0.13, 0.5, 0.77}) {
    EXPECT_NEAR(pd.joint(Joint::Ankle)->at(t).angle_rad, pr.joint(Joint::Ankle)->at(t).angle_rad, 1e-12);
    EXPECT_NEAR(pd.joint(Joint::Ankle)->at(t).accel_rad_s2, pr.joint(Joint::Ankle)->at(t).accel_rad_s2, 1e-8);
  }
  EXPECT_NEAR(pr.joint(Joint::Ankle)->maxAngleRad(), degToRad(20.0), degToRad(0.5));
}

TEST(ProfileCsv, ContactIsHeldFromEachSampleToTheNext) {
  Csv c = pctSine();
  c.lines[2 + 5] = "50,0,true";  // words are accepted as well as 0/1
  c.lines[2 + 6] = "60,-5,FALSE";
  const GaitProfile p = parseGaitProfileCsv(c.text(), "walk.csv", strideOnly(1.0), {});
  const auto a = p.joint(Joint::Ankle);
  EXPECT_TRUE(a->hasContactPhases());
  EXPECT_TRUE(a->at(0.0).in_contact);
  EXPECT_TRUE(a->at(0.3999).in_contact);
  EXPECT_FALSE(a->at(0.40).in_contact);  // the 40 % sample says 0 and holds
  EXPECT_FALSE(a->at(0.4999).in_contact);
  EXPECT_TRUE(a->at(0.50).in_contact);
  EXPECT_TRUE(a->at(0.5999).in_contact);
  EXPECT_FALSE(a->at(0.60).in_contact);
  EXPECT_FALSE(a->at(0.9999).in_contact);  // the last sample holds to the end of the cycle
  EXPECT_TRUE(a->at(1.0).in_contact);      // and the next cycle starts in contact
  EXPECT_EQ(p.samples().contact.size(), 10u);
}

TEST(ProfileCsv, LoopsOverCycles) {
  const GaitProfile p = parseGaitProfileCsv(pctSine().text(), "walk.csv", strideOnly(0.8), {});
  const auto a = p.joint(Joint::Ankle);
  for (const double t : {0.0, 0.05, 0.33, 0.61, 0.79}) {
    for (const int k : {1, 2, 7}) {
      const ReferenceSample s0 = a->at(t), s1 = a->at(t + k * 0.8);
      EXPECT_NEAR(s1.angle_rad, s0.angle_rad, 1e-12) << "t " << t << " k " << k;
      EXPECT_NEAR(s1.velocity_rad_s, s0.velocity_rad_s, 1e-9) << "t " << t << " k " << k;
      EXPECT_NEAR(s1.accel_rad_s2, s0.accel_rad_s2, 1e-6) << "t " << t << " k " << k;
      EXPECT_EQ(s1.in_contact, s0.in_contact) << "t " << t << " k " << k;
    }
  }
}

TEST(ProfileCsv, ClosingRowAt100PercentIsCheckedAndDropped) {
  Csv c = pctSine();
  c.lines.push_back("100,0.4,0");  // 0 % is 0 deg: within 1 deg
  const GaitProfile p = parseGaitProfileCsv(c.text(), "walk.csv", strideOnly(1.0), {});
  EXPECT_EQ(p.pointCount(), 10u);
  EXPECT_LT(p.samples().time_s.back(), 1.0);
  EXPECT_NEAR(p.joint(Joint::Ankle)->at(1.0).angle_rad, 0.0, 1e-12);  // the 0 % sample, not the 100 % one
}

TEST(ProfileCsv, TimeFileWithPeriodGivenMayCarryAClosingRow) {
  Csv c;
  c.lines.push_back("time_s,ankle_deg");
  for (int i = 0; i <= 10; ++i)
    c.lines.push_back(num(0.1 * i) + "," + num(i == 10 ? 0.5 : 10.0 * std::sin(i * 0.6283)));
  ColumnMapping m;
  m.period_s = 1.0;
  const GaitProfile p = parseGaitProfileCsv(c.text(), "t.csv", m, {});
  EXPECT_EQ(p.pointCount(), 10u);
  EXPECT_DOUBLE_EQ(p.periodS(), 1.0);
  // A period= longer than the span makes the same last row a sample of its own.
  m.period_s = 1.1;
  const GaitProfile q = parseGaitProfileCsv(c.text(), "t.csv", m, {});
  EXPECT_EQ(q.pointCount(), 11u);
  EXPECT_DOUBLE_EQ(q.periodS(), 1.1);
}

// t = 0..1 s in 0.1 s steps, the 1 s row back at the first row's angles: without period= the last row is
// the closing row (as the 100 % row of a % file), not an 11th sample stretching the period to 1.1 s.
Csv closedTimeCycle() {
  Csv c;
  c.lines.push_back("time_s,ankle_deg,mtp_deg");  // line 1, t = 0 on line 2, t = 1 s on line 12
  for (int i = 0; i <= 10; ++i) {
    const double phi = 2.0 * std::numbers::pi * (i % 10) / 10.0;
    c.lines.push_back(num(2.0 + 0.1 * i) + "," + num(10.0 * std::sin(phi)) + "," + num(5.0 + 5.0 * std::cos(phi)));
  }
  return c;
}

TEST(ProfileCsv, TimeFileWhoseLastRowClosesTheCycleNeedsNoPeriod) {
  const Csv c = closedTimeCycle();
  const GaitProfile p = parseGaitProfileCsv(c.text(), "t.csv", {}, {});
  EXPECT_EQ(p.pointCount(), 10u);
  EXPECT_NEAR(p.periodS(), 1.0, 1e-12);
  EXPECT_NEAR(p.samples().time_s.back(), 0.9, 1e-12);
  // The same as the file without its closing row, period= 1 s, or both.
  Csv open = c;
  open.lines.pop_back();
  ColumnMapping one_s;
  one_s.period_s = 1.0;
  for (const GaitProfile& q :
       {parseGaitProfileCsv(open.text(), "t.csv", {}, {}), parseGaitProfileCsv(c.text(), "t.csv", one_s, {})}) {
    EXPECT_EQ(q.pointCount(), 10u);
    EXPECT_NEAR(q.periodS(), 1.0, 1e-12);
    for (const double t : {0.0, 0.37, 0.95})
      for (const Joint j : kAllJoints) EXPECT_NEAR(q.joint(j)->at(t).angle_rad, p.joint(j)->at(t).angle_rad, 1e-9) << t;
  }
  // Within the closing tolerance is enough, and times printed with few decimals (1/30 s steps as 0.0333,
  // 0.0667, 0.1, ...) still count as evenly spaced.
  Csv near = c;
  near.lines.back() = "3,0.9,9.5";
  EXPECT_EQ(parseGaitProfileCsv(near.text(), "t.csv", {}, {}).pointCount(), 10u);
  Csv rounded;
  rounded.lines.push_back("time_s,ankle_deg");
  for (int i = 0; i <= 30; ++i) {
    std::ostringstream t;
    t.setf(std::ios::fixed);
    t.precision(4);
    t << i / 30.0;
    rounded.lines.push_back(t.str() + "," + num(10.0 * std::sin(2.0 * std::numbers::pi * (i % 30) / 30.0)));
  }
  const GaitProfile r = parseGaitProfileCsv(rounded.text(), "r.csv", {}, {});
  EXPECT_EQ(r.pointCount(), 30u);
  EXPECT_NEAR(r.periodS(), 1.0, 1e-12);
}

TEST(ProfileCsv, TimeFileLastRowStaysASampleUnlessItClosesOnAnEvenGrid) {
  // One joint more than 1 deg off the first row: a sample (period = span + one step), as before.
  Csv off = closedTimeCycle();
  off.lines.back() = "3,0,11.5";  // ankle closes, mtp is 1.5 deg off
  const GaitProfile p = parseGaitProfileCsv(off.text(), "t.csv", {}, {});
  EXPECT_EQ(p.pointCount(), 11u);
  EXPECT_NEAR(p.periodS(), 1.1, 1e-12);
  // Uneven steps: which of "closing row" and "sample one step before the wrap" is meant cannot be told,
  // so the last row stays a sample (docs/profiles.md; give period= for the other reading).
  Csv uneven = closedTimeCycle();
  uneven.lines[1 + 5] = "2.52," + num(0.0) + ",0";  // t = 0.52 s instead of 0.5 s
  const GaitProfile q = parseGaitProfileCsv(uneven.text(), "t.csv", {}, {});
  EXPECT_EQ(q.pointCount(), 11u);
  EXPECT_NEAR(q.periodS(), 1.1, 1e-12);
  // The shipped-style foreign file does not close (its last row is 3 deg off): unchanged, 40 samples.
  const GaitProfile f = loadGaitProfileCsv(kTestData / "profiles" / "foreign_time_ankle_r.csv",
                                           parseColumnMapping("time=time_s,ankle=ankle_angle_r_deg"));
  EXPECT_EQ(f.pointCount(), 40u);
  EXPECT_NEAR(f.periodS(), 0.7, 1e-12);
}

TEST(ProfileCsv, AcceptsSemicolonTabCrlfCommentsBlankLinesQuotesAndBom) {
  std::string semicolon = "\xEF\xBB\xBF# exported\r\n\r\n\"pct_gait_cycle\";\"ankle_deg\"\r\n# units: %, deg\r\n";
  std::string tab = "pct_gait_cycle\tankle_deg\n";
  for (int i = 0; i < 10; ++i) {
    const std::string v = num(10.0 * std::sin(i * 0.6283));
    semicolon += std::to_string(i * 10) + " ; " + v + "\r\n";
    tab += std::to_string(i * 10) + "\t" + v + "\n";
    if (i == 4) tab += "\n# halfway\n";
  }
  const GaitProfile ps = parseGaitProfileCsv(semicolon, "s.csv", strideOnly(1.0), {});
  const GaitProfile pt = parseGaitProfileCsv(tab, "t.csv", strideOnly(1.0), {});
  EXPECT_EQ(ps.pointCount(), 10u);
  EXPECT_EQ(pt.pointCount(), 10u);
  EXPECT_NEAR(ps.joint(Joint::Ankle)->at(0.37).angle_rad, pt.joint(Joint::Ankle)->at(0.37).angle_rad, 1e-12);
  EXPECT_NE(ps.contentHash(), pt.contentHash());
}

TEST(ProfileCsv, ContentHashIsFnv1a64OfTheExactBytes) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);  // published FNV-1a 64 test vectors
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  const std::string text = pctSine().text();
  EXPECT_EQ(parseGaitProfileCsv(text, "walk.csv", strideOnly(1.0), {}).contentHash(), fnv1a64(text));
  // One byte more (a trailing newline) is another file.
  EXPECT_NE(parseGaitProfileCsv(text + "\n", "walk.csv", strideOnly(1.0), {}).contentHash(), fnv1a64(text));
}

// ---------------------------------------------------------------------------------------------------
// Shipped resources
// ---------------------------------------------------------------------------------------------------

TEST(ProfileCsvResources, FukuchiRightAnkleLoadsWithTheDocumentedMapping) {
  const fs::path file = kResources / "profiles" / "fukuchi2017_RBDS001_mean_cycle_ankle.csv";
  // The spec resources/profiles/README.md and docs/profiles.md give for this file.
  const ColumnMapping m =
      parseColumnMapping("pct=pct_gait_cycle,stride=0.70,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms,unit=deg");
  const GaitProfile p = loadGaitProfileCsv(file, m);
  EXPECT_EQ(p.pointCount(), 100u);  // 0..100 %, the 100 % row closes the loop
  EXPECT_DOUBLE_EQ(p.periodS(), 0.70);
  EXPECT_FALSE(p.hasJoint(Joint::Mtp));
  const auto a = p.joint(Joint::Ankle);
  EXPECT_NEAR(radToDeg(a->at(0.20 * 0.70).angle_rad), 22.2584, 1e-9);  // the 20 % row
  EXPECT_NEAR(radToDeg(a->at(0.0).angle_rad), -7.98758, 1e-9);
  EXPECT_TRUE(a->at(0.34 * 0.70).in_contact);  // GRF present 0..34 %
  EXPECT_FALSE(a->at(0.35 * 0.70).in_contact);
  EXPECT_NEAR(radToDeg(a->maxAngleRad() - a->minAngleRad()), 50.54, 0.3);  // the file's stated ROM
  EXPECT_EQ(p.contentHash(), fnv1a64(readFile(file)));
}

TEST(ProfileCsvResources, SyntheticMtpLoadsNativelyAndIsLabelledSynthetic) {
  const fs::path file = kResources / "profiles" / "synthetic_mtp_running_3p5ms.csv";
  EXPECT_NE(readFile(file).find("# SYNTHETIC"), std::string::npos);
  const GaitProfile p = loadGaitProfileCsv(file, parseColumnMapping("stride=0.70"));  // native columns
  const GaitProfile q =
      loadGaitProfileCsv(file, parseColumnMapping("pct=pct_gait_cycle,stride=0.70,mtp=mtp_deg,contact=contact"));
  EXPECT_EQ(q.pointCount(), p.pointCount());
  EXPECT_EQ(q.contentHash(), p.contentHash());
  EXPECT_EQ(p.pointCount(), 100u);
  EXPECT_FALSE(p.hasJoint(Joint::Ankle));
  const auto mtp = p.joint(Joint::Mtp);
  EXPECT_NEAR(radToDeg(mtp->maxAngleRad() - mtp->minAngleRad()), 31.7, 0.2);
  EXPECT_GT(radToDeg(mtp->maxAngleRad()), 29.0);
  // Peak extension just before toe-off, near 0 in swing, same stance as the Fukuchi 3.5 m/s leg.
  EXPECT_GT(radToDeg(mtp->at(0.31 * 0.70).angle_rad), 29.0);
  EXPECT_NEAR(radToDeg(mtp->at(0.70 * 0.70).angle_rad), 0.0, 0.01);
  EXPECT_TRUE(mtp->at(0.34 * 0.70).in_contact);
  EXPECT_FALSE(mtp->at(0.35 * 0.70).in_contact);
}

// The README offers the reference paper's 0.864 s stride as the alternative.
TEST(ProfileCsvResources, BothLoadAtThePapersStrideToo) {
  const GaitProfile ankle = loadGaitProfileCsv(
      kResources / "profiles" / "fukuchi2017_RBDS001_mean_cycle_ankle.csv",
      parseColumnMapping("pct=pct_gait_cycle,stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms"));
  const GaitProfile mtp = loadGaitProfileCsv(kResources / "profiles" / "synthetic_mtp_running_3p5ms.csv",
                                             parseColumnMapping("stride=0.864"));
  EXPECT_DOUBLE_EQ(ankle.periodS(), 0.864);
  EXPECT_DOUBLE_EQ(mtp.periodS(), 0.864);
}

// ---------------------------------------------------------------------------------------------------
// ColumnMapping
// ---------------------------------------------------------------------------------------------------

TEST(ColumnMappingSpec, ParsesTheDocumentedExamples) {
  const ColumnMapping a = parseColumnMapping("time=time_s,ankle=ankle_angle_r_deg,contact=contact_r,unit=deg");
  EXPECT_EQ(a.time_column, "time_s");
  EXPECT_EQ(a.ankle_column, "ankle_angle_r_deg");
  EXPECT_EQ(a.contact_column, "contact_r");
  EXPECT_EQ(a.unit, AngleUnit::Degrees);
  EXPECT_TRUE(a.namesColumns());
  const ColumnMapping b =
      parseColumnMapping(" pct = pct_gait_cycle, stride=0.864,ankle=R_ankle_deg_3p5ms,contact=R_contact_3p5ms ");
  EXPECT_EQ(b.pct_cycle_column, "pct_gait_cycle");
  EXPECT_DOUBLE_EQ(b.stride_period_s, 0.864);
  EXPECT_EQ(b.ankle_column, "R_ankle_deg_3p5ms");
  const ColumnMapping c = parseColumnMapping("time=t,mtp=toe,unit=rad,period=1.25");
  EXPECT_EQ(c.unit, AngleUnit::Radians);
  EXPECT_DOUBLE_EQ(c.period_s, 1.25);
  EXPECT_FALSE(parseColumnMapping("").namesColumns());
  EXPECT_DOUBLE_EQ(parseColumnMapping("stride=0.7").stride_period_s, 0.7);
}

TEST(ColumnMappingSpec, FormatsBackToAnEquivalentSpec) {
  const ColumnMapping m = parseColumnMapping("pct=p,stride=0.864,ankle=a,mtp=m,contact=c,unit=rad");
  const std::string spec = formatColumnMapping(m);
  EXPECT_EQ(spec, "pct=p,stride=0.864,ankle=a,mtp=m,contact=c,unit=rad");
  const ColumnMapping back = parseColumnMapping(spec);
  EXPECT_EQ(back.pct_cycle_column, m.pct_cycle_column);
  EXPECT_EQ(back.stride_period_s, m.stride_period_s);
  EXPECT_EQ(back.unit, m.unit);
}

TEST(ColumnMappingSpec, IgnoresZeroWidthSpacesAsCopiedFromAWrappedLabel) {
  const std::string zw = "\xE2\x80\x8B";
  const ColumnMapping m =
      parseColumnMapping("pct=pct_gait_cycle," + zw + "stride=0.70," + zw + "ankle=R_ankle" + zw + "_deg_3p5ms");
  EXPECT_EQ(m.pct_cycle_column, "pct_gait_cycle");
  EXPECT_DOUBLE_EQ(m.stride_period_s, 0.70);
  EXPECT_EQ(m.ankle_column, "R_ankle_deg_3p5ms");
}

TEST(ProfileTimeAxisOfAHeader, IsReadFromTheHeaderAndTheMappingAlone) {
  const std::string pct = pctSine().text();
  // No stride is needed to ask (loading this file without one is refused).
  EXPECT_EQ(profileTimeAxis(pct, "walk.csv", {}), ProfileTimeAxis::PctOfCycle);
  EXPECT_EQ(profileTimeAxis("time_s,ankle_deg\n0,1\n", "walk.csv", {}), ProfileTimeAxis::Seconds);
  EXPECT_EQ(profileTimeAxis("t,a\n", "walk.csv", parseColumnMapping("time=t,ankle=a")), ProfileTimeAxis::Seconds);
  EXPECT_EQ(profileTimeAxis("p;a\n", "walk.csv", parseColumnMapping("pct=p,ankle=a")), ProfileTimeAxis::PctOfCycle);
  // The header's own errors, as the loader gives them.
  EXPECT_MESSAGE_HAS(
      profileError([] { (void)profileTimeAxis("t,a\n", "walk.csv", parseColumnMapping("time=x,ankle=a")); }),
      "walk.csv:1: no column 'x' (mapped by time=)");
  EXPECT_MESSAGE_HAS(profileError([] { (void)profileTimeAxis("", "walk.csv", {}); }), "walk.csv: no header line");
}

TEST(ProfileFileBytes, AreReadWithTheLoadersChecks) {
  const fs::path file = kTestData / "profiles" / "foreign_time_ankle_r.csv";
  EXPECT_EQ(readProfileFile(file), readFile(file));
  EXPECT_MESSAGE_HAS(profileError([] { (void)readProfileFile(kTestData / "profiles" / "no_such_profile.csv"); }),
                     "no_such_profile.csv: cannot open: no such file");
  EXPECT_MESSAGE_HAS(profileError([] { (void)readProfileFile(kTestData / "profiles"); }),
                     "cannot open: not a regular file");
}

void expectSpecError(const std::string& spec, const std::string& needle) {
  try {
    (void)parseColumnMapping(spec);
    ADD_FAILURE() << "accepted: " << spec;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << spec << " -> " << e.what();
  }
}

TEST(ColumnMappingSpec, RejectsBadSpecsNamingTheKey) {
  expectSpecError("time=t,anke=a", "unknown mapping key 'anke'");
  expectSpecError("pct=p,stride=0.7s,ankle=a", "mapping key 'stride': '0.7s' is not a number");
  expectSpecError("pct=p,stride=-1,ankle=a", "mapping key 'stride': must be > 0 s");
  expectSpecError("time=t,ankle=a,period=0", "mapping key 'period': must be > 0 s");
  expectSpecError("time=t,ankle=a,unit=grad", "mapping key 'unit': 'grad' is not deg or rad");
  expectSpecError("time=t,ankle", "mapping entry 'ankle' has no '='");
  expectSpecError("time=t,ankle=", "mapping key 'ankle' has no value");
  expectSpecError("time=t,ankle=a,ankle=b", "mapping key 'ankle' is given twice");
  expectSpecError("time=t,pct=p,ankle=a", "mapping keys 'time' and 'pct'");
  expectSpecError("ankle=a", "no time axis");
  expectSpecError("time=t,contact=c", "no joint column");
  expectSpecError("time=t,ankle=a,stride=0.7", "mapping key 'stride': is for a % file");
  expectSpecError("pct=p,ankle=a,period=0.7", "mapping key 'period': is for a time file");
  expectSpecError("unit=rad", "mapping key 'unit': applies to mapped joint columns");
}

// ---------------------------------------------------------------------------------------------------
// Errors: each names the file, line and column
// ---------------------------------------------------------------------------------------------------

TEST(ProfileCsvErrors, FileCannotBeOpened) {
  const fs::path missing = kTestData / "profiles" / "no_such_profile.csv";
  const auto e = profileError([&] { (void)loadGaitProfileCsv(missing, {}); });
  EXPECT_MESSAGE_HAS(e, "no_such_profile.csv: cannot open: no such file");
  const auto d = profileError([&] { (void)loadGaitProfileCsv(kTestData / "profiles", {}); });
  EXPECT_MESSAGE_HAS(d, "not a regular file");
}

TEST(ProfileCsvErrors, EmptyFileOrNoHeader) {
  const auto empty = profileError([] { (void)parseGaitProfileCsv("", "walk.csv", {}, {}); });
  EXPECT_MESSAGE_HAS(empty, "walk.csv: no header line: the file is empty");
  const auto comments = profileError([] { (void)parseGaitProfileCsv("# a\n\n# b\r\n", "walk.csv", {}, {}); });
  EXPECT_MESSAGE_HAS(comments, "walk.csv: no header line: the file holds only comments");
  const auto no_rows = profileError([] { (void)parseGaitProfileCsv("# a\ntime_s,ankle_deg\n", "walk.csv", {}, {}); });
  EXPECT_MESSAGE_HAS(no_rows, "walk.csv:2: no data rows after the header");
}

TEST(ProfileCsvErrors, OversizedTextAndFile) {
  const std::string big(static_cast<std::size_t>(kMaxProfileFileBytes) + 1, '#');
  const auto text = profileError([&] { (void)parseGaitProfileCsv(big, "big.csv", {}, {}); });
  EXPECT_MESSAGE_HAS(text, "big.csv: file too large: 67108865 bytes, the limit is 64 MiB (67108864 bytes)");
  // A sparse file: refused from its size, before a byte is read.
  TempFile f("rrf_test_oversized_profile.csv");
  { std::ofstream(f.path) << "time_s,ankle_deg\n"; }
  fs::resize_file(f.path, 100u * 1024u * 1024u);
  const auto file = profileError([&] { (void)loadGaitProfileCsv(f.path, {}); });
  EXPECT_MESSAGE_HAS(file, "rrf_test_oversized_profile.csv: file too large: 104857600 bytes, the limit is 64 MiB");
}

TEST(ProfileCsvErrors, TooManyRows) {
  std::string text = "time_s,ankle_deg\n";
  text.reserve(kMaxProfileDataRows * 10);
  for (std::size_t i = 0; i <= kMaxProfileDataRows; ++i) text += std::to_string(i) + ",0\n";
  const auto e = profileError([&] { (void)parseGaitProfileCsv(text, "long.csv", {}, {}); });
  // Row 1,000,001 is on line 1,000,002 (after the header).
  EXPECT_MESSAGE_HAS(e, "long.csv:1000002: more than 1000000 data rows");
}

TEST(ProfileCsvErrors, MissingMappedColumnListsTheColumns) {
  const auto e = parseError(pctSine(), parseColumnMapping("pct=pct_gait_cycle,stride=1,ankle=R_ankle_deg"));
  EXPECT_MESSAGE_HAS(
      e,
      "walk.csv:2: no column 'R_ankle_deg' (mapped by ankle=); columns are: 'pct_gait_cycle', 'ankle_deg', 'contact'");
}

TEST(ProfileCsvErrors, ColumnListInMessagesIsBoundedAndQuoted) {
  // 5000 columns: the first 20 are listed, the rest counted.
  Csv wide = pctSine();
  for (int i = 0; i < 4997; ++i) wide.lines[1] += ",extra_" + std::to_string(i);
  const auto e = parseError(wide, parseColumnMapping("pct=pct_gait_cycle,stride=1,ankle=R_ankle_deg"));
  EXPECT_MESSAGE_HAS(e, "columns are: 'pct_gait_cycle', 'ankle_deg', 'contact', 'extra_0', 'extra_1', ");
  EXPECT_MESSAGE_HAS(e, "'extra_16', ... (4980 more)");
  EXPECT_EQ(std::string(e->what()).find("extra_17"), std::string::npos);
  EXPECT_LT(std::string(e->what()).size(), 1000u);
  // A 5 MB header name is cut to 40 characters, and a UTF-8 character is not cut in half.
  Csv huge = pctSine();
  huge.lines[1] = "pct_gait_cycle," + std::string(39, 'x') + "\xC3\xA9" + std::string(5'000'000, 'x') + ",contact";
  const auto h = parseError(huge, strideOnly(1.0));
  EXPECT_MESSAGE_HAS(h, "walk.csv:2: no joint column");
  EXPECT_MESSAGE_HAS(h, "columns are: 'pct_gait_cycle', '" + std::string(39, 'x') + "...', 'contact'");
  EXPECT_LT(std::string(h->what()).size(), 1000u);
  // Empty names are shown as such; bytes that would upset a terminal (past the first KB, where the text
  // check does not look) are escaped.
  Csv odd = pctSine();
  odd.lines[0] = "#" + std::string(2000, '-');
  odd.lines[1] = "pct_gait_cycle,,a\x1b[2Jb,\xFF,contact";
  const auto o = parseError(odd, parseColumnMapping("pct=pct_gait_cycle,stride=1,ankle=ankle_deg"));
  EXPECT_MESSAGE_HAS(o, "columns are: 'pct_gait_cycle', (unnamed), 'a\\x1B[2Jb', '\\xFF', 'contact'");
  EXPECT_EQ(std::string(o->what()).find('\x1b'), std::string::npos);
}

TEST(ProfileCsvErrors, NonTextFileIsRefusedEarly) {
  // A PNG renamed to .csv, through the file loader: named, and refused before its bytes are parsed.
  TempFile png("rrf_test_not_a_profile.csv");
  {
    std::ofstream out(png.path, std::ios::binary);
    const char bytes[] = "\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x01\0";
    out.write(bytes, sizeof bytes - 1);
  }
  const auto p = profileError([&] { (void)loadGaitProfileCsv(png.path, {}); });
  EXPECT_MESSAGE_HAS(p, "rrf_test_not_a_profile.csv: not a text CSV file: byte 0x89 at offset 0 is not UTF-8");
  EXPECT_EQ(p->line(), 0u);
  using namespace std::string_literals;
  const auto text = [](const std::string& bytes) {
    return profileError([&] { (void)parseGaitProfileCsv(bytes, "blob.csv", {}, {}); });
  };
  EXPECT_MESSAGE_HAS(text("time_s,ankle_deg\n0,\0\0"s), "blob.csv: not a text CSV file: NUL byte at offset 19");
  EXPECT_MESSAGE_HAS(text("time_s,ankle_deg\n0\x01,0\n"s),
                     "blob.csv: not a text CSV file: control byte 0x01 at offset 18");
  EXPECT_MESSAGE_HAS(text("\xFF\xFEt\0i\0m\0e\0"s), "blob.csv: not a text CSV file: it starts with a UTF-16");
  EXPECT_MESSAGE_HAS(text("t\0i\0m\0e\0"s), "blob.csv: not a text CSV file: NUL byte at offset 1");
  // Text in another 8-bit encoding (Latin-1 degree sign) gets the hint to save it as UTF-8.
  const auto latin1 = text("# ankle in \xB0\ntime_s,ankle_deg\n");
  EXPECT_MESSAGE_HAS(latin1, "blob.csv: not a text CSV file: byte 0xB0 at offset 11 is not UTF-8");
  EXPECT_MESSAGE_HAS(latin1, "save it as UTF-8");
  // Overlong forms and surrogates are not UTF-8 either.
  EXPECT_MESSAGE_HAS(text("time_s,\xC0\xAF\n"), "byte 0xC0 at offset 7 is not UTF-8");
  EXPECT_MESSAGE_HAS(text("time_s,\xED\xA0\x80\n"), "byte 0xED at offset 7 is not UTF-8");
  // Only the first KB is checked, so a multi-byte character cut by that boundary is fine.
  Csv ok = pctSine();
  ok.lines[0] =
      "# Kn\xC3\xB6"
      "chel in \xC2\xB0, tab\there, CRLF next\r";
  const std::size_t pad = 1023 - (ok.lines[0].size() + 1) - 2;
  ok.lines.insert(ok.lines.begin() + 1, "# " + std::string(pad, '-') + "\xE2\x82\xAC");  // bytes 1023..1025
  EXPECT_EQ(parseGaitProfileCsv(ok.text(), "ok.csv", strideOnly(1.0), {}).pointCount(), 10u);
}

TEST(ProfileCsvErrors, DuplicateOrAmbiguousColumns) {
  Csv dup = pctSine();
  dup.lines[1] = "pct_gait_cycle,ankle_deg,ankle_deg";
  EXPECT_MESSAGE_HAS(parseError(dup, strideOnly(1.0)),
                     "walk.csv:2: column 'ankle_deg' (ankle=) appears twice in the header, as column 2 and column 3");
  Csv both = pctSine();
  both.lines[1] = "pct_gait_cycle,ankle_deg,ankle_rad";
  EXPECT_MESSAGE_HAS(parseError(both, strideOnly(1.0)),
                     "walk.csv:2: both 'ankle_deg' and 'ankle_rad' are in the header");
}

TEST(ProfileCsvErrors, NonNumericCell) {
  Csv c = pctSine();
  c.lines[2 + 3] = "30,abc,1";  // line 6
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:6: column 2 'ankle_deg': 'abc' is not a number");
  c.lines[2 + 3] = "30,1.5x,1";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:6: column 2 'ankle_deg': '1.5x' is not a number");
  c.lines[2 + 3] = "30,,1";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:6: column 2 'ankle_deg': empty cell, expected a number");
  c.lines[2 + 3] = "3O,1,1";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:6: column 1 'pct_gait_cycle': '3O' is not a number");
}

TEST(ProfileCsvErrors, DecimalCommaGetsAHint) {
  Csv c = pctSine();
  for (std::string& l : c.lines)
    for (char& ch : l)
      if (ch == ',') ch = ';';
  c.lines[2 + 2] = "20;5,5;1";  // line 5
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:5: column 2 'ankle_deg': '5,5' is not a number (decimals are written with '.')");
}

TEST(ProfileCsvErrors, NanAndInfinity) {
  Csv c = pctSine();
  c.lines[2 + 4] = "40,nan,0";  // line 7
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:7: column 2 'ankle_deg': 'nan' is not a finite number");
  c.lines[2 + 4] = "40,-inf,0";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:7: column 2 'ankle_deg': '-inf' is not a finite number");
  c.lines[2 + 4] = "40,1e999,0";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:7: column 2 'ankle_deg': '1e999' is out of the range of a double");
}

TEST(ProfileCsvErrors, WrongNumberOfCells) {
  Csv c = pctSine();
  c.lines[2 + 1] = "10,5";  // line 4
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:4: row has 2 cells but the header has 3 (separator ',')");
  c.lines[2 + 1] = "10,5,1,";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)), "walk.csv:4: row has 4 cells but the header has 3");
}

TEST(ProfileCsvErrors, BadContactCell) {
  Csv c = pctSine();
  c.lines[2 + 2] = "20,5,yes";  // line 5
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:5: column 3 'contact': 'yes' is not a contact flag (0, 1, true or false)");
}

TEST(ProfileCsvErrors, TimeNotStrictlyIncreasing) {
  Csv c;
  c.lines.push_back("time_s,ankle_deg");
  for (int i = 0; i < 10; ++i) c.lines.push_back(num(0.1 * i) + ",0");
  c.lines[1 + 6] = "0.5,0";  // line 8 repeats line 7's time
  EXPECT_MESSAGE_HAS(parseError(c, {}),
                     "walk.csv:8: column 1 'time_s': 0.5 s is not after the previous row's 0.5 s (line 7)");
  Csv p = pctSine();
  p.lines[2 + 5] = "35,0,0";  // line 8: 35 after 40
  EXPECT_MESSAGE_HAS(parseError(p, strideOnly(1.0)),
                     "walk.csv:8: column 1 'pct_gait_cycle': 35 % is not after the previous row's 40 % (line 7)");
}

TEST(ProfileCsvErrors, PctOutsideTheCycle) {
  Csv c = pctSine();
  c.lines.push_back("100.5,0,0");  // line 13
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:13: column 1 'pct_gait_cycle': 100.5 % is outside 0..100 %");
  Csv n = pctSine();
  n.lines[2] = "-1,0,1";
  EXPECT_MESSAGE_HAS(parseError(n, strideOnly(1.0)), "walk.csv:3: column 1 'pct_gait_cycle': -1 % is outside 0..100 %");
}

TEST(ProfileCsvErrors, TooFewPoints) {
  EXPECT_MESSAGE_HAS(parseError(pctSine(7), strideOnly(1.0)), "walk.csv: too few points: 7 in the cycle, at least 8");
  // The closing row does not count: 0..87.5 % in 8 rows is enough, adding 100 % keeps it at 8.
  Csv c = pctSine(8);
  c.lines.push_back("100,0,1");
  EXPECT_NO_THROW((void)parseGaitProfileCsv(c.text(), "walk.csv", strideOnly(1.0), {}));
  Csv seven = pctSine(7);
  seven.lines.push_back("100,0,1");
  EXPECT_MESSAGE_HAS(parseError(seven, strideOnly(1.0)), "too few points: 7 in the cycle");
}

TEST(ProfileCsvErrors, MissingStrideForAPctFile) {
  EXPECT_MESSAGE_HAS(
      parseError(pctSine(), {}),
      "walk.csv:2: column 1 'pct_gait_cycle': gives % of the gait cycle, so the stride period is needed: add stride=");
  // Reported from the header, before a bad row further down could hide it.
  Csv c = pctSine();
  c.lines[2 + 3] = "30,abc,1";
  EXPECT_MESSAGE_HAS(parseError(c, {}), "walk.csv:2: column 1 'pct_gait_cycle': gives % of the gait cycle");
}

TEST(ProfileCsvErrors, PeriodAndStrideOnTheWrongKindOfFile) {
  ColumnMapping period;
  period.period_s = 1.0;
  EXPECT_MESSAGE_HAS(parseError(pctSine(), period), "walk.csv:2: column 1 'pct_gait_cycle': a % file takes stride=");
  Csv t;
  t.lines.push_back("time_s,ankle_deg");
  for (int i = 0; i < 10; ++i) t.lines.push_back(num(0.1 * i) + ",0");
  EXPECT_MESSAGE_HAS(parseError(t, strideOnly(1.0)), "walk.csv:1: column 1 'time_s': a time file takes period=");
  ColumnMapping short_period;
  short_period.period_s = 0.5;
  EXPECT_MESSAGE_HAS(
      parseError(t, short_period),
      "walk.csv:11: column 1 'time_s': time 0.9 s is 0.9 s after the first row, beyond the period 0.5 s");
  ColumnMapping both;  // built in code, so only the loader can catch it
  both.time_column = "time_s";
  both.pct_cycle_column = "pct";
  both.ankle_column = "ankle_deg";
  EXPECT_MESSAGE_HAS(parseError(t, both), "walk.csv: mapping keys 'time' and 'pct'");
}

// Times 1e300 s apart or 1e-300 s apart: refused at the row that breaks the bounds, with its value.
TEST(ProfileCsvErrors, AbsurdTimeSteps) {
  const auto timeFile = [](double step) {
    Csv c;
    c.lines.push_back("time_s,ankle_deg");  // t = 0 on line 2
    for (int i = 0; i < 12; ++i) c.lines.push_back(num(step * i) + "," + num(5.0 * std::sin(i * 0.5236)));
    return c;
  };
  EXPECT_MESSAGE_HAS(parseError(timeFile(1e300), {}),
                     "walk.csv:3: column 1 'time_s': time 1e+300 s is 1e+300 s after the previous row's 0 s (line 2): "
                     "a time step cannot be longer than the longest cycle, 60 s");
  EXPECT_MESSAGE_HAS(parseError(timeFile(1e-300), {}),
                     "walk.csv:3: column 1 'time_s': time 1e-300 s is 1e-300 s after the previous row's 0 s (line 2): "
                     "a time step must be at least 1e-06 s");
  // One bad step among good ones, e.g. a duplicated timestamp with float noise.
  Csv noisy = timeFile(0.05);
  noisy.lines[1 + 6] = "0.25000000001,0";  // line 8, after 0.25 s on line 7
  EXPECT_MESSAGE_HAS(parseError(noisy, {}), "walk.csv:8: column 1 'time_s': time 0.25 s is 1e-11 s after the previous");
  // Two finite times whose difference overflows.
  Csv far = timeFile(0.05);
  far.lines[1] = "-1.7e308,0";
  far.lines[2] = "1.7e308,0";
  EXPECT_MESSAGE_HAS(parseError(far, {}), "walk.csv:3: column 1 'time_s': time 1.7e+308 s is inf s after");
  // Milliseconds for seconds get a hint.
  EXPECT_MESSAGE_HAS(parseError(timeFile(17.5), {}), "walk.csv:13: column 1 'time_s': the cycle would last 210 s");
  EXPECT_MESSAGE_HAS(parseError(timeFile(17.5), {}), "(is the time in ms? it must be in s)");
  // A % file whose steps are too fine at its stride.
  Csv pct = pctSine();
  pct.lines[2 + 1] = "1e-300,0,1";  // line 4
  EXPECT_MESSAGE_HAS(
      parseError(pct, strideOnly(1.0)),
      "walk.csv:4: column 1 'pct_gait_cycle': 1e-300 % is 1e-300 % after the previous row's 0 % (line 3): "
      "at the stride of 1 s that is a time step of 1e-302 s, and a time step must be at least "
      "1e-06 s");
}

TEST(ProfileCsvErrors, CyclePeriodOutsideTheSanityBounds) {
  // rows samples of a 3 deg sine with cycle_rows rows per cycle (rows = cycle_rows + 1: a closing row).
  const auto timeFile = [](double step, int rows, int cycle_rows) {
    Csv c;
    c.lines.push_back("time_s,ankle_deg");
    for (int i = 0; i < rows; ++i)
      c.lines.push_back(num(step * i) + "," +
                        num(3.0 * std::sin(2.0 * std::numbers::pi * (i % cycle_rows) / cycle_rows)));
    return c;
  };
  // Derived: 8 rows 5 ms apart make a 40 ms cycle; 10 rows 7 s apart a 70 s one.
  EXPECT_MESSAGE_HAS(parseError(timeFile(0.005, 8, 8), {}),
                     "walk.csv:9: column 1 'time_s': the cycle would last 0.04 s (from the first row to this one plus "
                     "one more step), shorter than the shortest gait cycle allowed, 0.05 s");
  EXPECT_MESSAGE_HAS(parseError(timeFile(7.0, 10, 10), {}),
                     "walk.csv:11: column 1 'time_s': the cycle would last 70 s (from the first row to this one plus "
                     "one more step), longer than the longest gait cycle allowed, 60 s");
  // From a closing row: 0..70 s in 7 s steps, back at the first angle.
  EXPECT_MESSAGE_HAS(parseError(timeFile(7.0, 11, 10), {}),
                     "walk.csv:12: column 1 'time_s': the cycle would last 70 s (from the first row to this closing "
                     "row), longer than the longest");
  // The bounds themselves are fine.
  EXPECT_NEAR(parseGaitProfileCsv(timeFile(6.0, 10, 10).text(), "w.csv", {}, {}).periodS(), 60.0, 1e-12);
  EXPECT_NEAR(parseGaitProfileCsv(timeFile(0.00625, 8, 8).text(), "w.csv", {}, {}).periodS(), 0.05, 1e-15);
  EXPECT_DOUBLE_EQ(parseGaitProfileCsv(pctSine().text(), "w.csv", strideOnly(60.0), {}).periodS(), 60.0);
  // stride= and period= in a spec, and in a mapping built in code.
  expectSpecError("pct=p,stride=100,ankle=a",
                  "mapping key 'stride': 100 s is longer than the longest gait cycle allowed, 60 s");
  expectSpecError("pct=p,stride=0.01,ankle=a",
                  "mapping key 'stride': 0.01 s is shorter than the shortest gait cycle allowed, 0.05 s");
  expectSpecError("period=1e300", "mapping key 'period': 1e+300 s is longer than the longest");
  EXPECT_MESSAGE_HAS(parseError(pctSine(), strideOnly(1e-300)), "walk.csv: mapping key 'stride': 1e-300 s is shorter");
  ColumnMapping period;
  period.period_s = 61.0;
  EXPECT_MESSAGE_HAS(parseError(timeFile(0.1, 10, 10), period), "walk.csv: mapping key 'period': 61 s is longer");
}

TEST(ProfileCsvErrors, AngleOutsideTheJointLimits) {
  Csv c = pctSine();
  c.lines[2 + 2] = "20,41,1";  // line 5; ankle limit +35 deg
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:5: column 2 'ankle_deg': ankle angle 41 deg is above the limit 35 deg");
  c.lines[2 + 2] = "20,-40.5,1";
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:5: column 2 'ankle_deg': ankle angle -40.5 deg is below the limit -40 deg");
  Csv r;  // radians are reported in degrees too
  r.lines.push_back("time_s,mtp_rad");
  for (int i = 0; i < 10; ++i) r.lines.push_back(num(0.1 * i) + "," + (i == 3 ? "1.0" : "0"));
  EXPECT_MESSAGE_HAS(parseError(r, {}),
                     "walk.csv:5: column 2 'mtp_rad': mtp angle 57.296 deg is above the limit 50 deg");
}

TEST(ProfileCsvErrors, InterpolatedAngleOvershootingTheLimitBetweenSamples) {
  // A sample at the limit with a steep rise before it: the spline bulges above 10 deg after it.
  Csv c;
  c.lines.push_back("pct_gait_cycle,ankle_deg");  // line 1; 0 % on line 2, 30 % on line 5
  const std::vector<double> v{0, 0, 0, 10, 8, 0, 0, 0, 0, 0};
  for (std::size_t i = 0; i < v.size(); ++i) c.lines.push_back(std::to_string(i * 10) + "," + num(v[i]));
  ProfileLimits lim;
  lim.ankle.max_angle_rad = degToRad(10.0);
  const auto e = parseError(c, strideOnly(1.0), lim);
  // The bulge peaks at 33.3 %, nearer the 30 % row (line 5) than the 40 % row (line 6).
  EXPECT_MESSAGE_HAS(
      e, "walk.csv:5: column 2 'ankle_deg': between samples the interpolated ankle angle reaches 11.03 deg");
  EXPECT_MESSAGE_HAS(e, "above the limit 10 deg (at 33.3 % of the cycle");
}

TEST(ProfileCsvErrors, VelocityBeyondTheLimit) {
  // 30 sin(phi) + 5 sin(2 phi) deg over a 0.05 s stride: the only peak of |velocity| is at 0 % (the row
  // on line 2), 40 deg * 2 pi / 0.05 s = 5027 deg/s.
  Csv c;
  c.lines.push_back("pct_gait_cycle,ankle_deg");
  for (int i = 0; i < 16; ++i) {
    const double phi = i * std::numbers::pi / 8;
    c.lines.push_back(num(6.25 * i) + "," + num(30.0 * std::sin(phi) + 5.0 * std::sin(2 * phi)));
  }
  const auto e = parseError(c, strideOnly(0.05));
  EXPECT_MESSAGE_HAS(e, "walk.csv:2: column 2 'ankle_deg': ankle velocity reaches 50");
  EXPECT_MESSAGE_HAS(e, "beyond the limit 1145.9 deg/s (20 rad/s); a longer stride= lowers it");
  EXPECT_MESSAGE_HAS(e, "(at 0 % of the cycle, t = 0 s; nearest data line 2)");
}

TEST(ProfileCsvErrors, AccelerationBeyondTheLimit) {
  // 30 sin(phi) + 5 cos(2 phi) deg, velocity allowed: |accel| has its only peak at 75 % (row 12, line
  // 14), 50 deg * (2 pi / 0.05 s)^2 = 7.9e5 deg/s^2.
  Csv c;
  c.lines.push_back("pct_gait_cycle,ankle_deg");
  for (int i = 0; i < 16; ++i) {
    const double phi = i * std::numbers::pi / 8;
    c.lines.push_back(num(6.25 * i) + "," + num(30.0 * std::sin(phi) + 5.0 * std::cos(2 * phi)));
  }
  ProfileLimits lim;
  lim.ankle.max_velocity_rad_s = 1000.0;
  const auto e = parseError(c, strideOnly(0.05), lim);
  EXPECT_MESSAGE_HAS(e, "walk.csv:14: column 2 'ankle_deg': ankle acceleration reaches 8");
  EXPECT_MESSAGE_HAS(e, "beyond the limit 114592 deg/s^2 (2000 rad/s^2)");
  EXPECT_MESSAGE_HAS(e, "(at 75 % of the cycle, t = 0.0375 s; nearest data line 14)");
}

TEST(ProfileCsvErrors, ProfileDoesNotClose) {
  Csv c = pctSine();
  c.lines.push_back("100,3,0");  // line 13; 0 % is 0 deg
  EXPECT_MESSAGE_HAS(parseError(c, strideOnly(1.0)),
                     "walk.csv:13: column 2 'ankle_deg': profile does not close: at 100 % ankle is 3 deg but the first "
                     "row (line 3) is 0 deg, 3 deg apart (at most 1 deg)");
  Csv late = pctSine();
  late.lines.erase(late.lines.begin() + 2);  // now starts at 10 %
  late.lines.push_back("100,0,0");           // line 12
  EXPECT_MESSAGE_HAS(
      parseError(late, strideOnly(1.0)),
      "walk.csv:12: column 1 'pct_gait_cycle': the 100 % row closes the cycle onto 0 %, but the first row is at 10 %");
}

TEST(ProfileCsvErrors, ErrorCarriesItsPartsSeparately) {
  Csv c = pctSine();
  c.lines[2 + 3] = "30,abc,1";
  const auto e = parseError(c, strideOnly(1.0));
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->file(), "walk.csv");
  EXPECT_EQ(e->line(), 6u);
  EXPECT_EQ(e->column(), 2u);
  EXPECT_EQ(e->columnName(), "ankle_deg");
  EXPECT_EQ(e->detail(), "'abc' is not a number");
  EXPECT_STREQ(e->what(), "walk.csv:6: column 2 'ankle_deg': 'abc' is not a number");
}

}  // namespace
}  // namespace rrf
