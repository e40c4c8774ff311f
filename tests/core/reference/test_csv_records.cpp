// The record reader under the profile loader: RFC 4180 quoting, physical line numbers, comments and
// blank lines between records, separator detection outside quotes.
#include "reference/csv_records.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

namespace rrf::csv {
namespace {

std::vector<Record> readAll(std::string_view text, char sep) {
  RecordReader r(text);
  std::vector<Record> out;
  for (Record rec; r.next(sep, rec);) out.push_back(rec);
  return out;
}

std::vector<std::string> texts(const Record& r) {
  std::vector<std::string> v;
  for (const Cell& c : r.cells) v.push_back(c.text);
  return v;
}

std::optional<SyntaxError> syntaxError(std::string_view text, char sep) {
  try {
    (void)readAll(text, sep);
  } catch (const SyntaxError& e) {
    return e;
  }
  ADD_FAILURE() << "no SyntaxError for: " << text;
  return std::nullopt;
}

using Cells = std::vector<std::string>;

TEST(CsvRecords, PlainCellsAreTrimmedAndAnEmptyLastCellCounts) {
  const auto recs = readAll("a, b ,c\n1,,3,\n", ',');
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(texts(recs[0]), (Cells{"a", "b", "c"}));
  EXPECT_EQ(texts(recs[1]), (Cells{"1", "", "3", ""}));
  EXPECT_EQ(recs[0].line, 1u);
  EXPECT_EQ(recs[1].line, 2u);
}

TEST(CsvRecords, AQuotedCellHoldsTheSeparator) {
  const auto recs = readAll("1,\"heel strike, left\",2\n", ',');
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(texts(recs[0]), (Cells{"1", "heel strike, left", "2"}));
  EXPECT_TRUE(recs[0].cells[1].quoted);
  EXPECT_FALSE(recs[0].cells[0].quoted);
  // The same for ';' and tab files.
  EXPECT_EQ(texts(readAll("1;\"a;b\";2\n", ';')[0]), (Cells{"1", "a;b", "2"}));
  EXPECT_EQ(texts(readAll("1\t\"a\tb\"\t2\n", '\t')[0]), (Cells{"1", "a\tb", "2"}));
}

TEST(CsvRecords, AQuotedCellHoldsLineBreaksAndLaterLinesKeepTheirNumbers) {
  // Line 1: record 1 starting; its second cell runs over lines 2 and 3 (CR LF, then LF).
  const std::string text = "1,\"first\r\nsecond\nthird\",x\r\n2,y,z\r\n# comment\r\n3,\"\",w\r\n";
  const auto recs = readAll(text, ',');
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(texts(recs[0]), (Cells{"1", "first\r\nsecond\nthird", "x"}));
  EXPECT_EQ(recs[0].line, 1u);
  EXPECT_EQ(recs[0].cells[2].line, 3u);  // the cell after the line breaks starts on line 3
  EXPECT_EQ(recs[1].line, 4u);
  EXPECT_EQ(recs[2].line, 6u);
  EXPECT_EQ(texts(recs[2]), (Cells{"3", "", "w"}));
}

TEST(CsvRecords, ABlankLineOrHashInsideQuotesIsContentNotSkipped) {
  const auto recs = readAll("1,\"a\n\n# not a comment\",b\n", ',');
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].cells[1].text, "a\n\n# not a comment");
}

TEST(CsvRecords, ADoubledQuoteIsOneQuote) {
  const auto recs = readAll("\"marker \"\"RHEE\"\" occluded\",\"\"\"\",\"\"\n", ',');
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(texts(recs[0]), (Cells{"marker \"RHEE\" occluded", "\"", ""}));
}

TEST(CsvRecords, BlanksAroundQuotesAreIgnored) {
  EXPECT_EQ(texts(readAll("  \"a\"  , \" b \" \n", ',')[0]), (Cells{"a", "b"}));
}

TEST(CsvRecords, AQuoteInTheMiddleOfAnUnquotedCellIsAnOrdinaryCharacter) {
  const auto recs = readAll("5\" heel,ab\"c\"d,x\n", ',');
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(texts(recs[0]), (Cells{"5\" heel", "ab\"c\"d", "x"}));
  EXPECT_FALSE(recs[0].cells[0].quoted);
}

TEST(CsvRecords, AnUnterminatedQuoteIsReportedWhereItOpens) {
  const auto e = syntaxError("a,b\n1,2\n3,\"never\nclosed\n", ',');
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->line(), 3u);
  EXPECT_EQ(e->character(), 3u);
  EXPECT_EQ(e->cell(), 2u);
  EXPECT_NE(e->detail().find("never closed"), std::string::npos) << e->detail();
  EXPECT_NE(e->detail().find("line 4)"), std::string::npos) << e->detail();  // the file ends on line 4
}

TEST(CsvRecords, TextAfterAClosingQuoteIsRefused) {
  const auto e = syntaxError("a,b\n1,\"ab\"c\n", ',');
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->line(), 2u);
  EXPECT_EQ(e->character(), 7u);
  EXPECT_EQ(e->cell(), 2u);
  EXPECT_NE(e->detail().find("written twice"), std::string::npos) << e->detail();
}

TEST(CsvRecords, CharacterPositionsCountUtf8Characters) {
  // "°" is two bytes, one character: the quote after "x°," is character 4.
  const auto e = syntaxError("x\xC2\xB0,\"open\n", ',');
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->character(), 4u);
}

TEST(CsvRecords, CrLfBomTrailingBlankLinesAndALastLineWithoutNewline) {
  const auto recs = readAll("\xEF\xBB\xBF\"h1\",h2\r\n1,2\r\n\r\n   \r\n3,4", ',');
  ASSERT_EQ(recs.size(), 3u);
  EXPECT_EQ(texts(recs[0]), (Cells{"h1", "h2"}));
  EXPECT_EQ(texts(recs[1]), (Cells{"1", "2"}));
  EXPECT_EQ(texts(recs[2]), (Cells{"3", "4"}));
  EXPECT_EQ(recs[2].line, 5u);
  // A quoted last cell followed by a lone CR at the end of the file.
  EXPECT_EQ(texts(readAll("1,\"x\"\r", ',')[0]), (Cells{"1", "x"}));
}

TEST(CsvRecords, SeparatorDetectionIgnoresSeparatorsInsideQuotes) {
  EXPECT_EQ(RecordReader("a,b,c\n").detectSeparator(), ',');
  EXPECT_EQ(RecordReader("a;b;c\n").detectSeparator(), ';');
  EXPECT_EQ(RecordReader("a\tb\tc\n").detectSeparator(), '\t');
  // Two ';' outside quotes beat three ',' inside them.
  EXPECT_EQ(RecordReader("\"x, y, z, w\";b;c\n").detectSeparator(), ';');
  // Comment and blank lines before the header are skipped, a tie is ','.
  EXPECT_EQ(RecordReader("# a;b;c;d\n\na,b;c\n").detectSeparator(), ',');
  EXPECT_EQ(RecordReader("").detectSeparator(), ',');
  // Detection consumes nothing.
  RecordReader r("a;b\n1;2\n");
  EXPECT_EQ(r.detectSeparator(), ';');
  Record rec;
  ASSERT_TRUE(r.next(';', rec));
  EXPECT_EQ(texts(rec), (Cells{"a", "b"}));
}

}  // namespace
}  // namespace rrf::csv
