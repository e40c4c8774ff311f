// Our candump -L files against can-utils itself: log2asc on the host (skipped when can-utils is missing),
// and, where a CAN interface exists (the qemu stage), canplayer replaying our log onto vcan0 while
// candump -L records it: the recording must hold exactly our frames.
#include <gtest/gtest.h>
#include <net/if.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "can/candump_log.hpp"
#include "can/socket_can_bus.hpp"
#include "can_test_util.hpp"

namespace rrf::hw {
namespace {

using test::frame;

bool haveTool(const char* name) {
  const std::string cmd = std::string("command -v ") + name + " >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

std::vector<CanFrame> sampleFrames() {
  CanFrame rtr = frame(0x705, {}, CanFrame::kRtr);
  rtr.len = 1;
  return {frame(0x000, {0x01, 0x05}),
          frame(0x080, {}),
          frame(0x201, {0x0F, 0x00, 0xE8, 0x03, 0x10, 0x27, 0x00, 0x00}),
          frame(0x181, {0x37, 0x02, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66}),
          frame(0x281, {0xDE, 0xAD, 0xBE, 0xEF}),
          frame(0x1ABCDEF0, {0xAA, 0x55}, CanFrame::kExtended),
          rtr,
          frame(0x7FF, {0xFF})};
}

std::filesystem::path writeLog(const std::string& tag, const std::string& iface, const std::vector<CanFrame>& frames) {
  const auto path = std::filesystem::temp_directory_path() / ("rrf_" + tag + "_" + std::to_string(::getpid()) + ".log");
  std::ofstream out(path);
  std::int64_t t = 1'700'000'000'000'000'000;
  for (const CanFrame& f : frames) {
    out << formatCandumpLine(f, iface, t);
    t += 1'000'000;  // 1 ms apart, so canplayer's pacing keeps the run short
  }
  return path;
}

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(CandumpTools, Log2ascReadsOurLog) {
  if (!haveTool("log2asc")) GTEST_SKIP() << "log2asc (can-utils) is not installed: apt-get install can-utils";
  const auto log = writeLog("log2asc", "can0", sampleFrames());
  const auto asc = std::filesystem::path(log).replace_extension(".asc");
  const std::string cmd = "log2asc -I " + log.string() + " -O " + asc.string() + " can0";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string text = readAll(asc);
  std::filesystem::remove(log);
  std::filesystem::remove(asc);
  // ASC data lines: "<time> <channel>  <id>[x]  Rx   d <dlc> <bytes...>" (remote frames "r").
  EXPECT_NE(text.find("201             Rx   d 8 0F 00 E8 03 10 27 00 00"), std::string::npos) << text;
  EXPECT_NE(text.find("181             Rx   d 8 37 02 11 22 33 44 55 66"), std::string::npos) << text;
  EXPECT_NE(text.find("281             Rx   d 4 DE AD BE EF"), std::string::npos) << text;
  EXPECT_NE(text.find("1ABCDEF0x       Rx   d 2 AA 55"), std::string::npos) << text;
  EXPECT_NE(text.find("7FF             Rx   d 1 FF"), std::string::npos) << text;
  EXPECT_NE(text.find("705             Rx   r"), std::string::npos) << text;
  EXPECT_NE(text.find("80              Rx   d 0"), std::string::npos) << text;
}

TEST(SocketCanTools, CanplayerReplaysOurLogAndCandumpRecordsTheSameFrames) {
  std::string why;
  if (!SocketCanBus::kernelHasSocketCan(&why)) GTEST_SKIP() << why;
  const char* env = std::getenv("RRF_TEST_CAN_IFACE");
  const std::string iface = env != nullptr && *env != '\0' ? env : "vcan0";
  if (::if_nametoindex(iface.c_str()) == 0) GTEST_SKIP() << "CAN interface '" << iface << "' does not exist";
  if (!haveTool("candump") || !haveTool("canplayer")) GTEST_SKIP() << "candump/canplayer (can-utils) not installed";

  const std::vector<CanFrame> frames = sampleFrames();
  const auto ours = writeLog("ours", iface, frames);
  const auto recorded = std::filesystem::path(ours).replace_extension(".rec");
  // candump stops by itself after N frames (-n); it is started first and given a moment to bind.
  const std::string dump = "timeout 10 candump -L -n " + std::to_string(frames.size()) + " " + iface + " > " +
                           recorded.string() + " 2>&1 & echo $! > " + recorded.string() + ".pid";
  ASSERT_EQ(std::system(dump.c_str()), 0);
  ::usleep(300000);
  const std::string play = "canplayer -I " + ours.string();
  ASSERT_EQ(std::system(play.c_str()), 0) << play;
  // Wait (bounded) for candump to exit after its N frames.
  const std::string pid = readAll(recorded.string() + ".pid");
  const std::string wait = "i=0; while kill -0 " + pid.substr(0, pid.find('\n')) +
                           " 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i+1)); done";
  std::system(wait.c_str());

  std::vector<CanFrame> got;
  const CandumpReplayResult r =
      replayCandumpFile(recorded.string(), [&](const CandumpEntry& e) { got.push_back(e.frame); });
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? r.open_error : r.errors.front()) << "\n" << readAll(recorded);
  ASSERT_EQ(got.size(), frames.size()) << readAll(recorded);
  for (std::size_t i = 0; i < frames.size(); ++i)
    EXPECT_TRUE(sameContent(got[i], frames[i])) << i << ": " << formatCandumpLine(got[i], iface, 0);
  std::filesystem::remove(ours);
  std::filesystem::remove(recorded);
  std::filesystem::remove(recorded.string() + ".pid");
}

// Our backend against can-utils as a third-party peer: cansend's frames reach our socket, and candump
// records what our socket sends.
TEST(SocketCanTools, CansendReachesUsAndCandumpHearsUs) {
  std::string why;
  if (!SocketCanBus::kernelHasSocketCan(&why)) GTEST_SKIP() << why;
  const char* env = std::getenv("RRF_TEST_CAN_IFACE");
  const std::string iface = env != nullptr && *env != '\0' ? env : "vcan0";
  if (::if_nametoindex(iface.c_str()) == 0) GTEST_SKIP() << "CAN interface '" << iface << "' does not exist";
  if (!haveTool("candump") || !haveTool("cansend")) GTEST_SKIP() << "candump/cansend (can-utils) not installed";

  auto opened = SocketCanBus::open(SocketCanOptions(iface));
  ASSERT_TRUE(opened.bus) << opened.error;
  SocketCanBus& bus = *opened.bus;
  ASSERT_EQ(std::system(("cansend " + iface + " 185#DEADBEEF && cansend " + iface + " 12345678#R3").c_str()), 0);
  std::vector<CanFrame> got;
  for (int tries = 0; tries < 200 && got.size() < 2; ++tries) {
    std::array<CanFrame, 4> buf{};
    const std::size_t n = bus.receive(buf);
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<std::ptrdiff_t>(n));
    if (got.size() < 2) ::usleep(5000);
  }
  ASSERT_EQ(got.size(), 2u);
  EXPECT_TRUE(sameContent(got[0], frame(0x185, {0xDE, 0xAD, 0xBE, 0xEF})));
  CanFrame rtr = frame(0x12345678, {}, CanFrame::kExtended | CanFrame::kRtr);
  rtr.len = 3;
  EXPECT_TRUE(sameContent(got[1], rtr));

  const auto rec = std::filesystem::temp_directory_path() / ("rrf_hears_us_" + std::to_string(::getpid()) + ".log");
  ASSERT_EQ(std::system(("timeout 10 candump -L -n 2 " + iface + " > " + rec.string() + " 2>&1 & echo $! > " +
                         rec.string() + ".pid")
                            .c_str()),
            0);
  ::usleep(300000);
  const CanFrame a = frame(0x701, {0x05});
  const CanFrame b = frame(0x1FFFFFFF, {1, 2, 3, 4, 5, 6, 7, 8}, CanFrame::kExtended);
  ASSERT_EQ(bus.send(a), TxResult::Ok);
  ASSERT_EQ(bus.send(b), TxResult::Ok);
  const std::string pid = readAll(rec.string() + ".pid");
  std::system(("i=0; while kill -0 " + pid.substr(0, pid.find('\n')) +
               " 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i+1)); done")
                  .c_str());
  std::vector<CanFrame> heard;
  const CandumpReplayResult r =
      replayCandumpFile(rec.string(), [&](const CandumpEntry& e) { heard.push_back(e.frame); });
  EXPECT_TRUE(r.ok()) << readAll(rec);
  ASSERT_EQ(heard.size(), 2u) << readAll(rec);
  EXPECT_TRUE(sameContent(heard[0], a));
  EXPECT_TRUE(sameContent(heard[1], b));
  std::filesystem::remove(rec);
  std::filesystem::remove(rec.string() + ".pid");
}

}  // namespace
}  // namespace rrf::hw
