// candump -L: formatting, parsing, the round trip, malformed lines with their position, replay.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "can/can_error_frame.hpp"
#include "can/candump_log.hpp"
#include "can_test_util.hpp"

namespace rrf::hw {
namespace {

using test::frame;

constexpr std::int64_t kT = 1436509052'249713'000;  // 1436509052.249713 s

TEST(CandumpLog, FormatsLikeCandump) {
  EXPECT_EQ(formatCandumpLine(frame(0x123, {0x11, 0x22, 0x33, 0x44}), "vcan0", kT),
            "(1436509052.249713) vcan0 123#11223344\n");
  EXPECT_EQ(formatCandumpLine(frame(0x080, {}), "can0", 5'000), "(0000000000.000005) can0 080#\n");
  EXPECT_EQ(formatCandumpLine(frame(0x701, {}, CanFrame::kRtr), "can0", 0), "(0000000000.000000) can0 701#R\n");
  CanFrame rtr5 = frame(0x12345678, {}, CanFrame::kExtended | CanFrame::kRtr);
  rtr5.len = 5;
  EXPECT_EQ(formatCandumpLine(rtr5, "can1", 0), "(0000000000.000000) can1 12345678#R5\n");
  EXPECT_EQ(formatCandumpLine(frame(0x5, {0xAB}, CanFrame::kExtended), "can0", 0),
            "(0000000000.000000) can0 00000005#AB\n");
  EXPECT_EQ(formatCandumpLine(makeErrorFrame(can_err::kBusOff), "can0", 0),
            "(0000000000.000000) can0 20000040#0000000000000000\n");
  EXPECT_EQ(formatCandumpLine(frame(0x1, {}), "", -7), "(0000000000.000000) - 001#\n");
}

TEST(CandumpLog, FormatRefusesAShortBuffer) {
  std::array<char, 10> small{};
  EXPECT_EQ(formatCandumpLine(frame(0x123, {1}), "can0", 0, small), 0u);
}

TEST(CandumpLog, ParsesEveryKindOfFrame) {
  CandumpEntry e;
  std::size_t col = 0;
  const char* why = nullptr;
  ASSERT_TRUE(parseCandumpLine("(1436509052.249713) vcan0 123#11223344", e, col, why)) << why;
  EXPECT_EQ(e.t_ns, kT);
  EXPECT_EQ(e.frame.t_ns, kT);
  EXPECT_EQ(e.ifaceName(), "vcan0");
  EXPECT_TRUE(sameContent(e.frame, frame(0x123, {0x11, 0x22, 0x33, 0x44})));

  ASSERT_TRUE(parseCandumpLine("(1.000001) can0 12345678#R5", e, col, why)) << why;
  EXPECT_EQ(e.frame.id, 0x12345678u);
  EXPECT_TRUE(e.frame.isExtended());
  EXPECT_TRUE(e.frame.isRtr());
  EXPECT_EQ(e.frame.len, 5);

  ASSERT_TRUE(parseCandumpLine("(1.000001) can0 20000044#0004000000000000", e, col, why)) << why;
  EXPECT_TRUE(e.frame.isError());
  EXPECT_FALSE(e.frame.isExtended());
  EXPECT_EQ(e.frame.id, can_err::kBusOff | can_err::kCrtl);
  EXPECT_EQ(e.frame.data[1], 0x04);

  ASSERT_TRUE(parseCandumpLine("(1.000001) can0 080#", e, col, why)) << why;
  EXPECT_EQ(e.frame.len, 0);
  // cansend-style separators, lower-case hex, CRLF, a trailing direction token.
  ASSERT_TRUE(parseCandumpLine("(1.000001)  can0  1ab#de.ad.be.ef R\r", e, col, why)) << why;
  EXPECT_TRUE(sameContent(e.frame, frame(0x1AB, {0xDE, 0xAD, 0xBE, 0xEF})));
}

TEST(CandumpLog, RoundTripsEveryFrameKind) {
  CanFrame rtr = frame(0x605, {}, CanFrame::kRtr);
  rtr.len = 8;
  CanFrame err = makeErrorFrame(can_err::kCrtl | can_err::kAck, can_err::kCrtlTxPassive);
  err.data[6] = 128;
  const std::vector<CanFrame> frames{frame(0x000, {0x01, 0x05}),
                                     frame(0x080, {}),
                                     frame(0x7FF, {0xFF, 0, 0xFF, 0, 0xFF, 0, 0xFF, 0}),
                                     frame(0x1FFFFFFF, {1, 2, 3}, CanFrame::kExtended),
                                     frame(0x0, {}, CanFrame::kExtended),
                                     rtr,
                                     err};
  std::int64_t t = kT;
  for (const CanFrame& f : frames) {
    const std::string line = formatCandumpLine(f, "vcan0", t);
    ASSERT_FALSE(line.empty());
    ASSERT_EQ(line.back(), '\n');
    CandumpEntry e;
    std::size_t col = 0;
    const char* why = nullptr;
    ASSERT_TRUE(parseCandumpLine(std::string_view(line).substr(0, line.size() - 1), e, col, why))
        << line << " -> col " << col << ": " << why;
    EXPECT_TRUE(sameContent(e.frame, f)) << line;
    EXPECT_EQ(e.t_ns, t);
    t += 1'234'000;  // whole microseconds survive exactly
  }
}

struct BadLine {
  const char* line;
  std::size_t column;
  const char* reason_part;
};

TEST(CandumpLog, MalformedLinesReportColumnAndReason) {
  const std::vector<BadLine> cases{
      {"", 1, "expected '('"},
      {"1436509052.249713) vcan0 123#11", 1, "expected '('"},
      {"(x.249713) vcan0 123#11", 2, "seconds"},
      {"(1436509052) vcan0 123#11", 12, "'.'"},
      {"(1436509052.2497) vcan0 123#11", 13, "exactly 6 digits"},
      {"(1436509052.2497131) vcan0 123#11", 19, "exactly 6 digits"},
      {"(1436509052.249713 vcan0 123#11", 19, "')'"},
      {"(1436509052.249713)vcan0 123#11", 20, "space before the interface"},
      {"(1436509052.249713) vcan0", 26, "expected the frame"},
      {"(1436509052.249713) vcan0 ", 27, "hex CAN id"},
      {"(1436509052.249713) vcan0 12#11", 27, "3 (11-bit) or 8"},
      {"(1436509052.249713) vcan0 123456789#11", 27, "more than 8 hex digits"},
      {"(1436509052.249713) vcan0 800#11", 27, "above 7FF"},
      {"(1436509052.249713) vcan0 123:11", 30, "'#'"},
      {"(1436509052.249713) vcan0 123##011", 31, "CAN FD"},
      {"(1436509052.249713) vcan0 123#1", 31, "odd length"},
      {"(1436509052.249713) vcan0 123#1G", 31, "odd length"},
      {"(1436509052.249713) vcan0 123#GG", 31, "hex digit"},
      {"(1436509052.249713) vcan0 123#001122334455667788", 47, "more than 8 data bytes"},
      {"(1436509052.249713) vcan0 123#0011223344556677_9", 47, "len8_dlc"},
      {"(1436509052.249713) vcan0 123#R9", 32, "DLC above 8"},
      {"(1436509052.249713) vcan0 20000040#R", 36, "remote request"},
      {"(1436509052.249713) vcan0 A0000040#00", 27, "extended-frame flag"},
      {"(1436509052.249713) vcan0 40000001#00", 27, "unknown flag bits"},
      {"(1436509052.249713) vcan0 123#11 junk", 34, "unexpected text"},
      {"(1436509052.249713) averyveryverylongname 123#11", 21, "longer than 15"},
      {"(99999999999.000000) vcan0 123#11", 2, "beyond the year"},
  };
  for (const BadLine& c : cases) {
    CandumpEntry e;
    std::size_t col = 0;
    const char* why = nullptr;
    EXPECT_FALSE(parseCandumpLine(c.line, e, col, why)) << c.line;
    ASSERT_NE(why, nullptr) << c.line;
    EXPECT_EQ(col, c.column) << c.line << ": " << why;
    EXPECT_NE(std::string(why).find(c.reason_part), std::string::npos) << c.line << ": " << why;
  }
}

TEST(CandumpLog, ReaderCountsBadLinesAndKeepsGoing) {
  const std::string text =
      "(0000000001.000000) can0 181#0102\n"
      "\n"
      "garbage here\n"
      "(0000000001.001000) can0 281#03\r\n"
      "(0000000001.002000) can0 281#0\n"
      "(0000000001.003000) can0 080#";  // no final newline
  std::vector<CandumpEntry> got;
  const CandumpReplayResult r = replayCandumpText(text, "test.log", [&](const CandumpEntry& e) { got.push_back(e); });
  EXPECT_TRUE(r.opened);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.frames, 3u);
  EXPECT_EQ(r.bad_lines, 2u);
  ASSERT_EQ(r.errors.size(), 2u);
  EXPECT_EQ(r.errors[0], "test.log:3:1: expected '(' opening the time stamp");
  EXPECT_EQ(r.errors[1], "test.log:5:30: data byte with one hex digit (odd length)");
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].frame.id, 0x181u);
  EXPECT_EQ(got[1].t_ns, 1'001'000'000);
  EXPECT_EQ(got[2].frame.id, 0x080u);
}

TEST(CandumpLog, ReaderBoundsLineLengthAndKeptErrors) {
  std::string text(10000, 'x');
  text += "\n";
  for (int i = 0; i < 150; ++i) text += "bad\n";
  text += "(0000000001.000000) can0 181#01\n";
  const CandumpReplayResult r = replayCandumpText(text, "big.log", nullptr);
  EXPECT_EQ(r.frames, 1u);
  EXPECT_EQ(r.bad_lines, 151u);
  EXPECT_EQ(r.errors.size(), CandumpReader::kMaxKeptErrors);
  EXPECT_EQ(r.errors[0], "big.log:1:4097: line longer than 4096 characters");
}

TEST(CandumpLog, ReplayFileFeedsEveryFrameWithItsTimestamp) {
  const auto path = std::filesystem::temp_directory_path() / ("rrf_replay_" + std::to_string(::getpid()) + ".log");
  {
    std::ofstream out(path);
    for (int i = 0; i < 100; ++i)
      out << formatCandumpLine(frame(0x181, {static_cast<std::uint8_t>(i)}), "vcan0", kT + i * 1'000'000);
  }
  std::vector<CandumpEntry> got;
  const CandumpReplayResult r = replayCandumpFile(path.string(), [&](const CandumpEntry& e) { got.push_back(e); });
  std::filesystem::remove(path);
  EXPECT_TRUE(r.ok());
  ASSERT_EQ(got.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(got[static_cast<std::size_t>(i)].frame.data[0], i);
    EXPECT_EQ(got[static_cast<std::size_t>(i)].t_ns, kT + i * 1'000'000);
  }
}

TEST(CandumpLog, ReplayOfAMissingFileSaysSo) {
  const CandumpReplayResult r = replayCandumpFile("/nonexistent/dir/x.log", nullptr);
  EXPECT_FALSE(r.opened);
  EXPECT_NE(r.open_error.find("/nonexistent/dir/x.log"), std::string::npos);
}

}  // namespace
}  // namespace rrf::hw
