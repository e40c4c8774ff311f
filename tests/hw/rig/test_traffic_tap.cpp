// The traffic tap records exactly the frames that pass while recording is on, can be switched on and
// off from another thread while a "cycle" thread keeps sending (run under TSan in CI), and the rig
// factory builds every CAN rig with one.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "can/candump_log.hpp"
#include "can/virtual_can_bus.hpp"
#include "rig/rig_factory.hpp"
#include "rig/traffic_tap.hpp"

namespace rrf::hw {
namespace {

std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "rrf_traffic_tap";
  std::filesystem::create_directories(dir);
  return dir / name;
}

std::size_t framesIn(const std::filesystem::path& p) {
  std::size_t n = 0;
  const auto r = replayCandumpFile(p.string(), [&](const CandumpEntry&) { ++n; });
  EXPECT_TRUE(r.ok()) << p;
  return n;
}

CanFrame frame(std::uint32_t id) {
  CanFrame f;
  f.id = id;
  f.len = 1;
  f.data[0] = static_cast<std::uint8_t>(id);
  return f;
}

TEST(TrafficTap, RecordsOnlyWhileOnSentAndReceivedFrames) {
  VirtualCanHub hub(VirtualCanHubConfig{});
  TrafficTap tap(hub.endpoint(0), nullptr, 0, "vcan0");
  EXPECT_TRUE(tap.send(frame(0x101)) == TxResult::Ok);  // not recorded: off
  const auto log = scratch("on-off.log");
  ASSERT_FALSE(tap.startLog(log.string()));
  EXPECT_TRUE(tap.logging());
  EXPECT_TRUE(tap.send(frame(0x102)) == TxResult::Ok);
  EXPECT_TRUE(hub.endpoint(1).send(frame(0x181)) == TxResult::Ok);
  CanFrame in[4];
  EXPECT_EQ(tap.receive(in), 1u);
  const auto summary = tap.stopLog();
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(summary->written, 2u);
  EXPECT_EQ(summary->dropped, 0u);
  EXPECT_TRUE(tap.send(frame(0x103)) == TxResult::Ok);  // off again
  EXPECT_EQ(framesIn(log), 2u);
  EXPECT_FALSE(tap.stopLog().has_value());
}

TEST(TrafficTap, AnUnwritableFileIsRefusedWithTheReasonAndNothingChanges) {
  VirtualCanHub hub(VirtualCanHubConfig{});
  TrafficTap tap(hub.endpoint(0), nullptr, 0, "vcan0");
  const auto err = tap.startLog("/nonexistent-dir/traffic.log");
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("/nonexistent-dir/traffic.log"), std::string::npos) << *err;
  EXPECT_FALSE(tap.logging());
}

TEST(TrafficTap, SwitchingOnAndOffWhileTheCycleSendsLosesNothingItRecorded) {
  VirtualCanHubConfig cfg;
  cfg.rx_capacity = 64;
  VirtualCanHub hub(cfg);
  TrafficTap tap(hub.endpoint(0), nullptr, 0, "vcan0");
  std::atomic<bool> quit{false};
  std::thread cycle([&] {
    std::uint32_t id = 0;
    while (!quit.load()) {
      (void)tap.send(frame(0x200 + (id++ % 0x80)));
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
  });
  std::uint64_t written = 0;
  for (int i = 0; i < 5; ++i) {
    const auto log = scratch("switch-" + std::to_string(i) + ".log");
    ASSERT_FALSE(tap.startLog(log.string()));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const auto s = tap.stopLog();
    ASSERT_TRUE(s.has_value());
    EXPECT_EQ(s->dropped, 0u);
    EXPECT_EQ(framesIn(log), s->written);
    written += s->written;
  }
  quit.store(true);
  cycle.join();
  EXPECT_GT(written, 0u);
}

TEST(RigFactory, CanRigsComeWithATapAndTheTwinWithout) {
  RigSpec spec;
  spec.kind = RigKind::Twin;
  EXPECT_EQ(makeRig(spec).tap, nullptr);
  spec.kind = RigKind::VirtualCan;
  BuiltRig rig = makeRig(spec);
  ASSERT_NE(rig.tap, nullptr);
  ASSERT_NE(rig.can, nullptr);
  ASSERT_NE(rig.virtual_rig, nullptr);
  spec.kind = RigKind::Twin;
  spec.can_log_path = "/tmp/x.log";
  EXPECT_THROW(makeRig(spec), RigSetupError);
  EXPECT_FALSE(parseRigKind("ethercat").has_value());
  EXPECT_EQ(parseRigKind("virtual"), RigKind::VirtualCan);
}

}  // namespace
}  // namespace rrf::hw
