// Profile files with RFC 4180 quoting, as spreadsheets and motion-capture tools export them: quoted
// separators, line breaks and doubled quotes in any column, and the errors of a broken quote, each with
// its file, line and column.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/units.hpp"
#include "reference/profile_csv.hpp"

namespace rrf {
namespace {

namespace fs = std::filesystem;

const fs::path kTestData = RRF_TEST_DATA_DIR;

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// Line 1 header "pct_gait_cycle,ankle_deg,contact,note", data from line 2: pct 0, 10, .., 90, a 10 deg
// sine, contact below 40 %; note[i] is written verbatim as row i's last cell.
std::string withNotes(const std::vector<std::string>& note, const std::string& eol = "\n") {
  std::string s = "pct_gait_cycle,ankle_deg,contact,note" + eol;
  for (int i = 0; i < 10; ++i) {
    const double pct = 10.0 * i;
    s += num(pct) + "," + num(10.0 * std::sin(2.0 * std::numbers::pi * pct / 100.0)) + "," + (pct < 40.0 ? "1" : "0") +
         "," + (static_cast<std::size_t>(i) < note.size() ? note[static_cast<std::size_t>(i)] : std::string()) + eol;
  }
  return s;
}

ColumnMapping stride(double s) {
  ColumnMapping m;
  m.stride_period_s = s;
  return m;
}

GaitProfile parse(const std::string& text) { return parseGaitProfileCsv(text, "walk.csv", stride(1.0)); }

std::string errorOf(const std::string& text, const ColumnMapping& m = stride(1.0)) {
  try {
    (void)parseGaitProfileCsv(text, "walk.csv", m);
  } catch (const ProfileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "loaded, but should have been refused:\n" << text;
  return {};
}

// The same profile with every note empty: what a file with quoted notes must load as.
double ankleAt(const GaitProfile& p, double t_s) { return p.joint(Joint::Ankle)->at(t_s).angle_rad; }

void expectSameAsWithoutNotes(const GaitProfile& p) {
  const GaitProfile plain = parse(withNotes({}));
  ASSERT_EQ(p.pointCount(), plain.pointCount());
  for (double t = 0.0; t < 1.0; t += 0.037) EXPECT_DOUBLE_EQ(ankleAt(p, t), ankleAt(plain, t)) << "t = " << t;
  EXPECT_EQ(p.samples().contact, plain.samples().contact);
}

TEST(ProfileCsvQuoting, AQuotedSeparatorInAnUnmappedColumnLoads) {
  expectSameAsWithoutNotes(parse(withNotes({"\"heel strike, left\"", "", "\"a, b, c\""})));
}

TEST(ProfileCsvQuoting, AMotionCaptureExportWithQuotedNotesLoadsThroughAMapping) {
  // CR LF line ends; notes with a comma, doubled quotes, a CR LF and an LF line break, an empty quoted
  // cell; a quoted header name.
  const fs::path file = kTestData / "profiles" / "quoted_notes_crlf.csv";
  const GaitProfile p =
      loadGaitProfileCsv(file, parseColumnMapping("pct=pct,stride=0.8,ankle=R_ankle_deg,contact=contact_R"));
  EXPECT_EQ(p.pointCount(), 20u);
  EXPECT_DOUBLE_EQ(p.periodS(), 0.8);
  EXPECT_NEAR(p.joint(Joint::Ankle)->at(0.2).angle_rad, degToRad(10.0), 1e-6);  // 25 % of the cycle
  EXPECT_TRUE(p.joint(Joint::Ankle)->at(0.0).in_contact);
  EXPECT_FALSE(p.joint(Joint::Ankle)->at(0.4).in_contact);
  // The knee column's header name is quoted.
  const GaitProfile knee = loadGaitProfileCsv(file, parseColumnMapping("pct=pct,stride=0.8,ankle=R_knee_deg"));
  EXPECT_NEAR(radToDeg(knee.joint(Joint::Ankle)->at(0.2).angle_rad), -35.0, 1e-6);
}

TEST(ProfileCsvQuoting, LineNumbersAfterAQuotedLineBreakAreThePhysicalLines) {
  // In the export, the note of the row on line 8 runs onto line 9 (CR LF) and the one on line 16 onto
  // line 17 (LF): the rows after them start on lines 10 and 18.
  std::string text = readFile(kTestData / "profiles" / "quoted_notes_crlf.csv");
  const std::string row = "7,30,9.5106,-34.2658,1,\r\n";  // line 10
  ASSERT_NE(text.find(row), std::string::npos);
  text.replace(text.find(row), row.size(), "7,30,abc,-34.2658,1,\r\n");
  const ColumnMapping m = parseColumnMapping("pct=pct,stride=0.8,ankle=R_ankle_deg,contact=contact_R");
  EXPECT_NE(errorOf(text, m).find("walk.csv:10: column 3 'R_ankle_deg': 'abc' is not a number"), std::string::npos)
      << errorOf(text, m);

  text = readFile(kTestData / "profiles" / "quoted_notes_crlf.csv");
  const std::string later = "14,65,-8.0902,-7.8647,0,\r\n";  // line 18
  ASSERT_NE(text.find(later), std::string::npos);
  text.replace(text.find(later), later.size(), "14,65,-8.0902,-7.8647,0,extra,\r\n");
  EXPECT_NE(errorOf(text, m).find("walk.csv:18: row has 7 cells but the header has 6"), std::string::npos)
      << errorOf(text, m);
}

TEST(ProfileCsvQuoting, QuotedLineBreaksLfAndCrLfInACell) {
  expectSameAsWithoutNotes(parse(withNotes({"\"first\nsecond\"", "\"one\r\ntwo\r\nthree\""})));
  expectSameAsWithoutNotes(parse(withNotes({"\"first\r\nsecond\""}, "\r\n")));
  // The row after a two-line note starts on line 4, so its error says line 4 (header 1, row 2-3).
  std::string text = withNotes({"\"first\nsecond\""});
  text.replace(text.find("\n10,"), 4, "\n1O,");
  EXPECT_NE(errorOf(text).find("walk.csv:4: column 1 'pct_gait_cycle': '1O' is not a number"), std::string::npos)
      << errorOf(text);
}

TEST(ProfileCsvQuoting, ACellErrorAfterAQuotedLineBreakInTheSameRowNamesTheCellsLine) {
  // Row 1 starts on line 2; its first cell is quoted over two lines, so the angle cell is on line 3.
  const std::string text = "note,pct_gait_cycle,ankle_deg\n\"a\nb\",0,abc\n";
  EXPECT_NE(errorOf(text).find("walk.csv:3: column 3 'ankle_deg': 'abc' is not a number"), std::string::npos)
      << errorOf(text);
}

TEST(ProfileCsvQuoting, DoubledQuotesAndEmptyQuotedCells) {
  expectSameAsWithoutNotes(parse(withNotes({"\"marker \"\"RHEE\"\" occluded\"", "\"\"", "\"\"\"\""})));
  // An empty quoted cell in a mapped column is an empty cell.
  std::string text = withNotes({});
  text.replace(text.find("\n20,"), 4, "\n\"\",");  // line 4
  EXPECT_NE(errorOf(text).find("walk.csv:4: column 1 'pct_gait_cycle': empty cell, expected a number"),
            std::string::npos)
      << errorOf(text);
}

TEST(ProfileCsvQuoting, QuotedNumbersAndQuotedHeaderNames) {
  std::string text = "\"pct_gait_cycle\",\" ankle_deg \",\"contact\",\"note, free text\"\n";
  for (int i = 0; i < 10; ++i) {
    const double pct = 10.0 * i;
    text += "\"" + num(pct) + "\",\"" + num(10.0 * std::sin(2.0 * std::numbers::pi * pct / 100.0)) + "\",\"" +
            (pct < 40.0 ? "1" : "0") + "\",\"\"\n";
  }
  expectSameAsWithoutNotes(parse(text));
}

TEST(ProfileCsvQuoting, AnUnterminatedQuoteIsRefusedWithFileLineAndColumn) {
  // Row on line 6 (header line 1) opens a quote in its note (column 4) that nothing closes.
  const std::string text = withNotes({"", "", "", "", "\"heel strike, left"});
  const std::string e = errorOf(text);
  EXPECT_NE(e.find("walk.csv:6: column 4 'note': the quote at character "), std::string::npos) << e;
  EXPECT_NE(e.find("never closed"), std::string::npos) << e;
  EXPECT_NE(e.find("end of the file, line 11"), std::string::npos) << e;
  // In the header, a cell has no name yet.
  const std::string h = errorOf("pct_gait_cycle,\"ankle_deg\n0,1\n");
  EXPECT_NE(h.find("walk.csv:1: column 2: the quote at character 16 opens a quoted cell that is never closed"),
            std::string::npos)
      << h;
}

TEST(ProfileCsvQuoting, TextAfterAClosingQuoteIsRefusedWithFileLineAndColumn) {
  const std::string text = withNotes({"", "", "\"heel\" strike"});  // line 4
  const std::string e = errorOf(text);
  EXPECT_NE(e.find("walk.csv:4: column 4 'note': text after the closing quote of a quoted cell"), std::string::npos)
      << e;
}

TEST(ProfileCsvQuoting, AQuoteInsideAnUnquotedCellIsKeptAsACharacter) {
  // As spreadsheets read it: an unmapped note may hold an inch mark; a mapped number may not.
  expectSameAsWithoutNotes(parse(withNotes({"5\" heel", "ab\"c"})));
  std::string text = withNotes({});
  text.replace(text.find("\n30,"), 4, "\n30\",");  // line 5
  EXPECT_NE(errorOf(text).find("walk.csv:5: column 1 'pct_gait_cycle': '30\"' is not a number"), std::string::npos)
      << errorOf(text);
}

TEST(ProfileCsvQuoting, SemicolonAndTabFilesQuoteTheirSeparatorToo) {
  std::string semi = withNotes({"\"a;b\"", "\"x, y; z\""});
  std::string tab = withNotes({"\"a\tb\""});
  for (std::string* t : {&semi, &tab}) {
    const char sep = t == &semi ? ';' : '\t';
    std::string out;
    bool in_quotes = false;
    for (const char c : *t) {
      if (c == '"') in_quotes = !in_quotes;
      out += (c == ',' && !in_quotes) ? sep : c;
    }
    *t = out;
  }
  expectSameAsWithoutNotes(parse(semi));
  expectSameAsWithoutNotes(parse(tab));
}

TEST(ProfileCsvQuoting, TheSeparatorIsDetectedOutsideQuotes) {
  // A ';' file whose quoted header names hold commas: more commas than ';' in the line, but the
  // commas are inside quotes.
  std::string text = "\"pct, of cycle\";\"ankle, deg\";\"contact, 0/1\"\n";
  for (int i = 0; i < 10; ++i) {
    const double pct = 10.0 * i;
    text += num(pct) + ";" + num(10.0 * std::sin(2.0 * std::numbers::pi * pct / 100.0)) + ";" +
            (pct < 40.0 ? "1" : "0") + "\n";
  }
  // Column names cannot hold ',' in a mapping spec, so the mapping is built in code.
  ColumnMapping m;
  m.pct_cycle_column = "pct, of cycle";
  m.ankle_column = "ankle, deg";
  m.contact_column = "contact, 0/1";
  m.stride_period_s = 1.0;
  const GaitProfile p = parseGaitProfileCsv(text, "semi.csv", m);
  expectSameAsWithoutNotes(p);
}

TEST(ProfileCsvQuoting, TrailingBlankLinesBomAndCrLf) {
  expectSameAsWithoutNotes(parse("\xEF\xBB\xBF" + withNotes({"\"a, b\""}, "\r\n") + "\r\n\r\n   \r\n"));
}

}  // namespace
}  // namespace rrf
