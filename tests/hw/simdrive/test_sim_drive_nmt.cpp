// The simulated drive as an NMT slave: boot-up, state changes, resets, the heartbeat producer, and
// frames it must count rather than act on.
#include <gtest/gtest.h>

#include "sim_drive_fixture.hpp"

namespace rrf::hw::simdrive {
namespace {

using canopen::NmtCommand;
using canopen::NmtState;
using test::bytes;
using test::rawFrame;
using test::SimDriveFixture;
using B = std::vector<std::uint8_t>;
constexpr NodeId kNode = SimDriveFixture::kNode;
constexpr std::uint32_t kHb = 0x700 + kNode;

TEST(SimDriveNmt, SendsBootUpOnceThenIsPreOperational) {
  SimDriveFixture f;
  auto out = f.service();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, kHb);
  EXPECT_EQ(bytes(out[0]), (B{0x00}));
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);
  EXPECT_TRUE(f.service().empty());  // no heartbeat: 0x1017 is 0 by default
  EXPECT_EQ(f.drive->state(), DriveState::SwitchOnDisabled);
}

TEST(SimDriveNmt, HeartbeatProducerKeepsItsPeriodAndCarriesTheState) {
  SimDriveFixture f;
  f.boot();
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 20, 2), 0u);
  std::vector<std::int64_t> times;
  for (int ms = 1; ms <= 100; ++ms) {
    f.advance(1'000'000);
    for (const auto& fr : f.service())
      if (fr.id == kHb) {
        EXPECT_EQ(bytes(fr), (B{0x7F}));
        times.push_back(f.now_ns);
      }
  }
  ASSERT_EQ(times.size(), 5u);
  for (std::size_t i = 0; i < times.size(); ++i) EXPECT_EQ(times[i], static_cast<std::int64_t>(i + 1) * 20'000'000);
  f.start();
  f.advance(20'000'000);
  auto out = SimDriveFixture::withId(f.service(), kHb);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(bytes(out[0]), (B{0x05}));
  f.exchange(canopen::encodeNmt(NmtCommand::Stop, kNode));
  f.advance(20'000'000);
  out = SimDriveFixture::withId(f.service(), kHb);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(bytes(out[0]), (B{0x04}));  // heartbeats continue in Stopped
  EXPECT_EQ(f.drive->counters().heartbeats_sent, 7u);
}

TEST(SimDriveNmt, StartStopPreOperationalAndBroadcast) {
  SimDriveFixture f;
  f.boot();
  f.exchange(canopen::encodeNmt(NmtCommand::Start, 0));  // all nodes
  EXPECT_EQ(f.drive->nmtState(), NmtState::Operational);
  f.exchange(canopen::encodeNmt(NmtCommand::Stop, kNode + 1));  // another node
  EXPECT_EQ(f.drive->nmtState(), NmtState::Operational);
  f.exchange(canopen::encodeNmt(NmtCommand::Stop, kNode));
  EXPECT_EQ(f.drive->nmtState(), NmtState::Stopped);
  f.exchange(canopen::encodeNmt(NmtCommand::EnterPreOperational, kNode));
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);
}

TEST(SimDriveNmt, ResetNodeSendsBootUpAndRestoresEveryDefault) {
  SimDriveFixture f;
  f.boot();
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 20, 2), 0u);
  ASSERT_EQ(f.write(canopen::od::kModesOfOperation, 10, 1), 0u);
  f.start();
  auto out = f.exchange(canopen::encodeNmt(NmtCommand::ResetNode, kNode));
  ASSERT_EQ(SimDriveFixture::withId(out, kHb).size(), 1u);
  EXPECT_EQ(bytes(SimDriveFixture::withId(out, kHb)[0]), (B{0x00}));
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);
  EXPECT_EQ(f.read(canopen::od::kProducerHeartbeat), 0u);
  EXPECT_EQ(f.read(canopen::od::kModesOfOperation), 0u);
}

TEST(SimDriveNmt, ResetCommunicationRestoresOnlyTheCommunicationArea) {
  SimDriveFixture f;
  f.boot();
  ASSERT_EQ(f.write(canopen::od::kProducerHeartbeat, 20, 2), 0u);
  ASSERT_EQ(f.write(canopen::od::kModesOfOperation, 10, 1), 0u);
  auto out = f.exchange(canopen::encodeNmt(NmtCommand::ResetCommunication, kNode));
  ASSERT_EQ(SimDriveFixture::withId(out, kHb).size(), 1u);
  EXPECT_EQ(bytes(SimDriveFixture::withId(out, kHb)[0]), (B{0x00}));
  EXPECT_EQ(f.read(canopen::od::kProducerHeartbeat), 0u);
  EXPECT_EQ(f.read(canopen::od::kModesOfOperation), 10u);
}

TEST(SimDriveNmt, MalformedAndForeignFramesAreCountedAndNeverAnswered) {
  SimDriveFixture f;
  f.boot();
  const auto c0 = f.drive->counters();
  f.send(rawFrame(0x000, {0x01}));                       // NMT with 1 byte
  f.send(rawFrame(0x000, {0x07, kNode}));                // unknown NMT command
  f.send(rawFrame(0x080, {1, 2}));                       // SYNC with 2 bytes
  f.send(rawFrame(0x700 + 9, {0x33}));                   // heartbeat with an invalid state
  f.send(rawFrame(0x585, {0x60, 0, 0, 0, 0, 0, 0, 0}));  // somebody else answers with our SDO id
  f.send(rawFrame(0x186, {1, 2}));                       // another node's TPDO
  f.send(rawFrame(0x205, {1, 2}));                       // an RPDO while pre-operational
  CanFrame err;                                          // the controller's error frame (no ACK), from the hub
  err.id = 0x20;
  err.len = 8;
  err.flags = CanFrame::kError;
  f.hub.injectErrorFrame(err);
  CanFrame ext = rawFrame(0x605, {0x40, 0, 0x10, 0, 0, 0, 0, 0});
  ext.flags = CanFrame::kExtended;
  f.send(ext);
  for (const auto& fr : f.service()) EXPECT_TRUE(fr.isError()) << std::hex << fr.id;  // the drive sent nothing
  const auto c = f.drive->counters();
  EXPECT_EQ(c.malformed - c0.malformed, 4u);
  EXPECT_EQ(c.unexpected - c0.unexpected, 2u);
  EXPECT_EQ(c.ignored - c0.ignored, 3u);
  EXPECT_EQ(c.frames_handled, c0.frames_handled);
  EXPECT_EQ(f.drive->nmtState(), NmtState::PreOperational);
}

TEST(SimDriveNmt, RandomFramesNeverCrashTheDrive) {
  SimDriveFixture f;
  f.boot();
  f.configureRigPdos();
  f.start();
  const auto c0 = f.drive->counters();
  std::uint64_t x = 0x243F6A8885A308D3ULL;
  auto next = [&] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return x;
  };
  for (int i = 0; i < 20000; ++i) {
    CanFrame fr;
    const std::uint64_t r = next();
    // Mostly this node's identifiers, so the decoders see garbage of every kind.
    const std::uint32_t bases[] = {0x000, 0x080, 0x205, 0x305, 0x605, 0x701, 0x185};
    fr.id = (r & 1) ? bases[(r >> 1) % 7] : static_cast<std::uint32_t>((r >> 8) & 0x7FF);
    fr.len = static_cast<std::uint8_t>((r >> 20) % 9);
    for (auto& b : fr.data) b = static_cast<std::uint8_t>(next());
    if (fr.id == 0x000 && fr.len == 2 && (fr.data[0] == 0x81 || fr.data[0] == 0x82)) fr.data[0] = 0x01;
    f.send(fr);
    if (i % 8 == 0) {
      f.service();
      f.advance(1'000'000);
    }
  }
  f.service();
  const auto c = f.drive->counters();
  EXPECT_GT(c.malformed, 0u);
  EXPECT_GT(c.frames_handled, 0u);
  EXPECT_EQ((c.malformed + c.unexpected + c.ignored + c.frames_handled) -
                (c0.malformed + c0.unexpected + c0.ignored + c0.frames_handled),
            20000u);
}

}  // namespace
}  // namespace rrf::hw::simdrive
