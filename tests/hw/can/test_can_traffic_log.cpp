// The recording decorator: every frame sent and received lands in the file, in order; a full queue
// drops frames and counts them instead of blocking the sender.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>

#include <thread>
#include <vector>

#include "can/can_traffic_log.hpp"
#include "can/candump_log.hpp"
#include "can/virtual_can_bus.hpp"
#include "can_test_util.hpp"
#include "engine/cycle_clock.hpp"

namespace rrf::hw {
namespace {

using test::frame;

class CanTrafficLogTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() /
            ("rrf_traffic_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".log");
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::vector<CandumpEntry> readBack(CandumpReplayResult* result = nullptr) {
    std::vector<CandumpEntry> got;
    const CandumpReplayResult r = replayCandumpFile(path_.string(), [&](const CandumpEntry& e) { got.push_back(e); });
    EXPECT_TRUE(r.ok()) << (r.errors.empty() ? r.open_error : r.errors.front());
    if (result != nullptr) *result = r;
    return got;
  }
  std::filesystem::path path_;
};

TEST_F(CanTrafficLogTest, RecordsEverySentAndReceivedFrameInOrder) {
  VirtualCanHub hub(2, 1024);
  SimulatedClock clock(1'000'000'000);
  auto opened = CanTrafficLogger::open({path_.string(), "vcan0"});
  ASSERT_TRUE(opened.logger) << opened.error;
  CanTrafficLogger& logger = *opened.logger;
  LoggingCanBus master(hub.endpoint(0), logger, &clock);

  // 500 cycles of: receive the drive's answer, send a command and SYNC.
  std::array<CanFrame, 8> rx{};
  std::vector<CanFrame> expected;
  for (int cycle = 0; cycle < 500; ++cycle) {
    const auto c = static_cast<std::uint8_t>(cycle & 0xFF);
    hub.endpoint(1).send(frame(0x181, {c, 1}));
    const std::size_t n = master.receive(rx);
    ASSERT_EQ(n, 1u);
    expected.push_back(rx[0]);
    const CanFrame cmd = frame(0x201, {c, 2});
    ASSERT_EQ(master.send(cmd), TxResult::Ok);
    expected.push_back(cmd);
    ASSERT_EQ(master.send(frame(0x080, {})), TxResult::Ok);
    expected.push_back(frame(0x080, {}));
    hub.tick();
    clock.advanceNs(1'000'000);
  }
  hub.forceBusy(0, 1);
  EXPECT_EQ(master.send(frame(0x201, {9})), TxResult::Busy);  // not sent: not logged
  logger.stop();
  EXPECT_EQ(logger.dropped(), 0u);
  EXPECT_EQ(logger.recorded(), expected.size());
  EXPECT_EQ(logger.written(), expected.size());
  EXPECT_TRUE(logger.writeError().empty());

  const auto got = readBack();
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(sameContent(got[i].frame, expected[i])) << "line " << i + 1;
    EXPECT_EQ(got[i].ifaceName(), "vcan0");
  }
  // Sent frames carry the cycle clock's time (microseconds in the file); received ones the hub's stamp.
  EXPECT_EQ(got[1].t_ns, 1'000'000'000);
  EXPECT_EQ(got[3 * 499 + 1].t_ns, 1'000'000'000 + 499 * 1'000'000);
  EXPECT_EQ(got[3].t_ns, 1'000'000);  // hub time: tick 1
}

TEST_F(CanTrafficLogTest, FullQueueDropsAndCountsInsteadOfBlocking) {
  VirtualCanHub hub(2, 16);
  CanTrafficLogger::Options opt{path_.string(), "can0"};
  opt.start_writer = false;  // nothing drains the queue yet
  auto opened = CanTrafficLogger::open(opt);
  ASSERT_TRUE(opened.logger) << opened.error;
  CanTrafficLogger& logger = *opened.logger;
  LoggingCanBus bus(hub.endpoint(0), logger);
  const std::size_t total = CanTrafficLogger::kQueueCapacity + 100;
  for (std::size_t i = 0; i < total; ++i)
    ASSERT_EQ(bus.send(frame(0x100u + (i & 0xFF), {static_cast<std::uint8_t>(i & 0xFF)})), TxResult::Ok);
  EXPECT_EQ(logger.recorded(), CanTrafficLogger::kQueueCapacity);
  EXPECT_EQ(logger.dropped(), 100u);
  logger.startWriter();
  logger.stop();
  EXPECT_EQ(logger.written(), CanTrafficLogger::kQueueCapacity);
  const auto got = readBack();
  ASSERT_EQ(got.size(), CanTrafficLogger::kQueueCapacity);
  EXPECT_EQ(got.front().frame.id, 0x100u);  // the oldest are kept, the newest dropped
  EXPECT_EQ(got.back().frame.data[0], static_cast<std::uint8_t>((CanTrafficLogger::kQueueCapacity - 1) & 0xFF));
}

TEST_F(CanTrafficLogTest, WriterKeepsUpWithAProducerThread) {
  auto opened = CanTrafficLogger::open({path_.string(), "can0"});
  ASSERT_TRUE(opened.logger) << opened.error;
  CanTrafficLogger& logger = *opened.logger;
  // Bursts well below the queue size with short pauses, as a 1 kHz cycle produces them.
  std::thread producer([&] {
    for (int burst = 0; burst < 200; ++burst) {
      for (int i = 0; i < 8; ++i) logger.record(frame(0x181, {static_cast<std::uint8_t>(burst & 0xFF)}));
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  producer.join();
  logger.stop();
  EXPECT_EQ(logger.recorded(), 1600u);
  EXPECT_EQ(logger.dropped(), 0u);
  EXPECT_EQ(readBack().size(), 1600u);
}

TEST(CanTrafficLog, OpenFailureSaysWhy) {
  auto opened = CanTrafficLogger::open({"/nonexistent/dir/x.log", "can0"});
  EXPECT_FALSE(opened.logger);
  EXPECT_NE(opened.error.find("cannot create CAN log '/nonexistent/dir/x.log'"), std::string::npos) << opened.error;
}

TEST(CanTrafficLog, WriteErrorIsReportedNotThrown) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  auto opened = CanTrafficLogger::open({"/dev/full", "can0"});
  ASSERT_TRUE(opened.logger) << opened.error;
  for (int i = 0; i < 10; ++i) opened.logger->record(frame(0x181, {1}));
  opened.logger->stop();
  EXPECT_FALSE(opened.logger->writeError().empty());
}

}  // namespace
}  // namespace rrf::hw
