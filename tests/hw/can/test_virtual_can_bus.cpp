// The in-process hub: delivery, order, own echo, overflow, every fault, bus state, sever, threads.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "can/can_error_frame.hpp"
#include "can/virtual_can_bus.hpp"
#include "can_test_util.hpp"

namespace rrf::hw {
namespace {

using test::drain;
using test::frame;

TEST(VirtualCanBus, DeliversToEveryOtherEndpointInSendOrder) {
  VirtualCanHub hub(3, 16);
  auto& a = hub.endpoint(0);
  ASSERT_EQ(a.send(frame(0x181, {1, 2, 3})), TxResult::Ok);
  ASSERT_EQ(hub.endpoint(1).send(frame(0x201, {4})), TxResult::Ok);
  ASSERT_EQ(a.send(frame(0x080, {})), TxResult::Ok);

  const auto at0 = drain(hub.endpoint(0));
  const auto at1 = drain(hub.endpoint(1));
  const auto at2 = drain(hub.endpoint(2));
  ASSERT_EQ(at0.size(), 1u);  // only endpoint 1's frame: no own echo by default
  EXPECT_EQ(at0[0].id, 0x201u);
  ASSERT_EQ(at1.size(), 2u);
  EXPECT_EQ(at1[0].id, 0x181u);
  EXPECT_EQ(at1[1].id, 0x080u);
  ASSERT_EQ(at2.size(), 3u);
  EXPECT_TRUE(sameContent(at2[0], frame(0x181, {1, 2, 3})));
  EXPECT_TRUE(sameContent(at2[1], frame(0x201, {4})));
  EXPECT_TRUE(sameContent(at2[2], frame(0x080, {})));

  EXPECT_EQ(a.counters().tx_frames, 2u);
  EXPECT_EQ(hub.endpoint(2).counters().rx_frames, 3u);
  EXPECT_EQ(hub.hubCounters().frames_on_wire, 3u);
}

TEST(VirtualCanBus, ReceiveHonoursTheOutputSizeAndKeepsTheRest) {
  VirtualCanHub hub(2, 16);
  for (std::uint8_t i = 0; i < 5; ++i) hub.endpoint(0).send(frame(0x100u + i, {i}));
  std::array<CanFrame, 2> out{};
  ASSERT_EQ(hub.endpoint(1).receive(out), 2u);
  EXPECT_EQ(out[0].id, 0x100u);
  EXPECT_EQ(out[1].id, 0x101u);
  EXPECT_EQ(hub.endpoint(1).pending(), 3u);
  const auto rest = drain(hub.endpoint(1));
  ASSERT_EQ(rest.size(), 3u);
  EXPECT_EQ(rest[0].id, 0x102u);
  EXPECT_EQ(rest[2].id, 0x104u);
}

TEST(VirtualCanBus, OwnEchoDeliversToTheSenderToo) {
  VirtualCanHub hub(2, 8);
  hub.setOwnEcho(0, true);
  hub.endpoint(0).send(frame(0x123, {9}));
  const auto own = drain(hub.endpoint(0));
  ASSERT_EQ(own.size(), 1u);
  EXPECT_EQ(own[0].id, 0x123u);
  EXPECT_EQ(drain(hub.endpoint(1)).size(), 1u);
}

TEST(VirtualCanBus, FullRingCountsOverflowAndKeepsTheOldestFrames) {
  VirtualCanHub hub(2, 4);
  for (std::uint8_t i = 0; i < 7; ++i) ASSERT_EQ(hub.endpoint(0).send(frame(0x100u + i, {})), TxResult::Ok);
  EXPECT_EQ(hub.endpoint(1).counters().rx_overflow, 3u);
  const auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(got[i].id, 0x100u + i);
  // After draining, the ring takes frames again (the wrap-around path).
  for (std::uint8_t i = 0; i < 4; ++i) hub.endpoint(0).send(frame(0x200u + i, {}));
  const auto again = drain(hub.endpoint(1));
  ASSERT_EQ(again.size(), 4u);
  EXPECT_EQ(again[3].id, 0x203u);
}

TEST(VirtualCanBus, InvalidFramesAreRefused) {
  VirtualCanHub hub(2, 4);
  CanFrame too_long = frame(0x100, {});
  too_long.len = 9;
  EXPECT_EQ(hub.endpoint(0).send(too_long), TxResult::Error);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x800, {})), TxResult::Error);  // 12 bits in an 11-bit id
  EXPECT_EQ(hub.endpoint(0).send(frame(0x1FFFFFFF, {}, CanFrame::kExtended)), TxResult::Ok);
  EXPECT_EQ(hub.endpoint(0).send(makeErrorFrame(can_err::kBusOff)), TxResult::Error);
  EXPECT_EQ(hub.endpoint(0).counters().tx_failed, 3u);
  EXPECT_EQ(drain(hub.endpoint(1)).size(), 1u);
}

TEST(VirtualCanBus, DropsOnlyTheKthMatchingFrame) {
  VirtualCanHub hub(2, 32);
  const int rule = hub.dropFrames(FrameMatch::exact(0x181), 2);
  ASSERT_GE(rule, 0);
  for (std::uint8_t i = 0; i < 4; ++i) {
    hub.endpoint(0).send(frame(0x181, {i}));
    hub.endpoint(0).send(frame(0x281, {i}));
  }
  const auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 7u);
  std::vector<std::uint8_t> tpdo1;
  for (const auto& f : got)
    if (f.id == 0x181) tpdo1.push_back(f.data[0]);
  EXPECT_EQ(tpdo1, (std::vector<std::uint8_t>{0, 2, 3}));  // the second (data 1) is gone
  EXPECT_EQ(hub.faultHits(rule), 1u);
  EXPECT_EQ(hub.hubCounters().dropped, 1u);
}

TEST(VirtualCanBus, DropsEveryMatchingFrameByMaskUntilRemoved) {
  VirtualCanHub hub(2, 32);
  const int rule = hub.dropFrames(FrameMatch{0x180, 0x780});  // all TPDO1 (0x180..0x1FF)
  hub.endpoint(0).send(frame(0x181, {}));
  hub.endpoint(0).send(frame(0x182, {}));
  hub.endpoint(0).send(frame(0x201, {}));
  hub.removeFault(rule);
  hub.endpoint(0).send(frame(0x183, {}));
  const auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].id, 0x201u);
  EXPECT_EQ(got[1].id, 0x183u);
  EXPECT_EQ(hub.faultHits(rule), 2u);
}

TEST(VirtualCanBus, CorruptsBitsAndLength) {
  VirtualCanHub hub(2, 8);
  hub.corruptFrames(FrameMatch::exact(0x201), {0x01, 0, 0, 0x80, 0, 0, 0, 0}, -1, 1);
  hub.corruptFrames(FrameMatch::exact(0x301), {}, 5);
  hub.endpoint(0).send(frame(0x201, {0x10, 0x20, 0x30, 0x40}));
  hub.endpoint(0).send(frame(0x201, {0x10, 0x20, 0x30, 0x40}));  // only the first is hit
  hub.endpoint(0).send(frame(0x301, {1, 2, 3, 4, 5, 6, 7, 8}));
  const auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_TRUE(sameContent(got[0], frame(0x201, {0x11, 0x20, 0x30, 0xC0})));
  EXPECT_TRUE(sameContent(got[1], frame(0x201, {0x10, 0x20, 0x30, 0x40})));
  EXPECT_TRUE(sameContent(got[2], frame(0x301, {1, 2, 3, 4, 5})));
  EXPECT_EQ(hub.hubCounters().corrupted, 2u);
}

TEST(VirtualCanBus, DelaysMatchingFramesByTicksAndKeepsOtherTrafficFlowing) {
  VirtualCanHubConfig cfg;
  cfg.tick_period_ns = 1'000'000;
  VirtualCanHub hub(cfg);
  hub.delayFrames(FrameMatch::exact(0x181), 2);
  hub.endpoint(0).send(frame(0x181, {1}));
  hub.endpoint(0).send(frame(0x080, {}));
  auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x080u);
  EXPECT_EQ(got[0].t_ns, 0);

  hub.tick();
  EXPECT_TRUE(drain(hub.endpoint(1)).empty());
  hub.tick();
  got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x181u);
  EXPECT_EQ(got[0].t_ns, 2'000'000);  // stamped when it arrived, two ticks later
  EXPECT_EQ(hub.hubCounters().delayed, 1u);
}

TEST(VirtualCanBus, DelayedFramesKeepTheirSendOrder) {
  VirtualCanHub hub(2, 16);
  hub.delayFrames(FrameMatch::any(), 1);
  for (std::uint8_t i = 0; i < 5; ++i) hub.endpoint(0).send(frame(0x100u + i, {}));
  hub.tick(3);
  const auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(got[i].id, 0x100u + i);
}

TEST(VirtualCanBus, DelayQueueOverflowLosesTheFrameAndCountsIt) {
  VirtualCanHubConfig cfg;
  cfg.delay_capacity = 2;
  VirtualCanHub hub(cfg);
  hub.delayFrames(FrameMatch::any(), 1);
  for (std::uint8_t i = 0; i < 3; ++i) hub.endpoint(0).send(frame(0x100u + i, {}));
  hub.tick();
  EXPECT_EQ(drain(hub.endpoint(1)).size(), 2u);
  EXPECT_EQ(hub.hubCounters().delay_overflow, 1u);
}

TEST(VirtualCanBus, ForcedBusyRefusesSendsForTheGivenCount) {
  VirtualCanHub hub(2, 8);
  hub.forceBusy(0, 2);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Busy);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Busy);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Ok);
  EXPECT_EQ(hub.endpoint(1).send(frame(0x181, {})), TxResult::Ok);  // other endpoints unaffected
  hub.forceBusy(0);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Busy);
  hub.forceBusy(0, 0);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Ok);
  EXPECT_EQ(hub.endpoint(0).counters().tx_busy, 12u);
  EXPECT_EQ(drain(hub.endpoint(1)).size(), 2u);
}

TEST(VirtualCanBus, BusStatesDeliverSocketCanErrorFrames) {
  VirtualCanHub hub(2, 16);
  hub.setBusState(BusState::Warning);
  hub.setBusState(BusState::Passive);
  hub.setBusState(BusState::Passive);  // no change, no frame
  hub.setBusState(BusState::Active);
  EXPECT_EQ(hub.endpoint(0).state(), BusState::Active);
  const auto got = drain(hub.endpoint(0));
  ASSERT_EQ(got.size(), 3u);
  for (const auto& f : got) {
    EXPECT_TRUE(f.isError());
    EXPECT_EQ(f.id, can_err::kCrtl);
    EXPECT_EQ(f.len, 8);
  }
  EXPECT_EQ(got[0].data[1], can_err::kCrtlTxWarning | can_err::kCrtlRxWarning);
  EXPECT_EQ(got[1].data[1], can_err::kCrtlTxPassive | can_err::kCrtlRxPassive);
  EXPECT_EQ(got[2].data[1], can_err::kCrtlActive);
  EXPECT_EQ(hub.endpoint(0).counters().error_frames, 3u);
  EXPECT_EQ(hub.endpoint(0).counters().rx_frames, 0u);
  EXPECT_EQ(drain(hub.endpoint(1)).size(), 3u);  // every endpoint gets them, including the sender's peers
}

TEST(VirtualCanBus, BusOffFailsSendsUntilRestart) {
  VirtualCanHub hub(2, 16);
  hub.setBusState(BusState::BusOff);
  EXPECT_EQ(hub.endpoint(0).state(), BusState::BusOff);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Down);
  EXPECT_EQ(hub.endpoint(1).send(frame(0x181, {})), TxResult::Down);
  EXPECT_EQ(hub.endpoint(0).counters().tx_failed, 1u);
  EXPECT_EQ(hub.endpoint(0).counters().bus_off_events, 1u);

  hub.restart();
  EXPECT_EQ(hub.busState(), BusState::Active);
  EXPECT_EQ(hub.endpoint(0).send(frame(0x201, {})), TxResult::Ok);
  const auto got = drain(hub.endpoint(1));
  ASSERT_EQ(got.size(), 3u);
  EXPECT_TRUE(got[0].isError());
  EXPECT_EQ(got[0].id, can_err::kBusOff);
  EXPECT_TRUE(got[1].isError());
  EXPECT_EQ(got[1].id, can_err::kRestarted);
  EXPECT_EQ(got[2].id, 0x201u);
}

TEST(VirtualCanBus, InjectedErrorFrameAppliesItsState) {
  VirtualCanHub hub(2, 16);
  hub.injectErrorFrame(makeErrorFrame(can_err::kAck));
  EXPECT_EQ(hub.busState(), BusState::Active);  // no ACK says nothing about the state
  hub.injectErrorFrame(makeErrorFrame(can_err::kCrtl | can_err::kAck, can_err::kCrtlTxPassive));
  EXPECT_EQ(hub.busState(), BusState::Passive);
  EXPECT_EQ(drain(hub.endpoint(1)).size(), 2u);
}

TEST(VirtualCanBus, SeveredEndpointHearsNothingAndItsSendsVanish) {
  VirtualCanHub hub(3, 16);
  hub.endpoint(0).send(frame(0x100, {}));  // queued at 2 before the sever: lost with it
  hub.sever(2);
  EXPECT_TRUE(hub.isSevered(2));
  EXPECT_EQ(hub.endpoint(2).state(), BusState::Down);
  EXPECT_EQ(hub.endpoint(2).send(frame(0x702, {5})), TxResult::Ok);
  hub.endpoint(0).send(frame(0x080, {}));
  hub.setBusState(BusState::Warning);
  EXPECT_TRUE(drain(hub.endpoint(2)).empty());
  const auto at1 = drain(hub.endpoint(1));
  ASSERT_EQ(at1.size(), 3u);  // 0x100, SYNC, the error frame; nothing from the severed node
  EXPECT_EQ(at1[1].id, 0x080u);

  hub.reconnect(2);
  hub.endpoint(2).send(frame(0x702, {5}));
  hub.endpoint(0).send(frame(0x080, {}));
  const auto after = drain(hub.endpoint(1));
  ASSERT_EQ(after.size(), 2u);  // the node is heard again, and hears again
  EXPECT_EQ(after[0].id, 0x702u);
  EXPECT_EQ(after[1].id, 0x080u);
  const auto at2 = drain(hub.endpoint(2));
  ASSERT_EQ(at2.size(), 1u);
  EXPECT_EQ(at2[0].id, 0x080u);
}

TEST(VirtualCanBus, SeveredEndpointCanFailItsSends) {
  VirtualCanHub hub(2, 4);
  hub.sever(1, SeverMode::FailSends);
  EXPECT_EQ(hub.endpoint(1).send(frame(0x702, {5})), TxResult::Down);
  EXPECT_EQ(hub.endpoint(1).counters().tx_failed, 1u);
}

TEST(VirtualCanBus, FaultTableIsBoundedAndCanBeCleared) {
  VirtualCanHub hub(2, 4);
  for (std::size_t i = 0; i < VirtualCanHub::kMaxFaultRules; ++i)
    EXPECT_GE(hub.dropFrames(FrameMatch::exact(0x7FF)), 0);
  EXPECT_EQ(hub.dropFrames(FrameMatch::exact(0x7FF)), -1);
  hub.clearFaults();
  EXPECT_GE(hub.dropFrames(FrameMatch::exact(0x7FF)), 0);
  EXPECT_EQ(hub.faultHits(99), 0u);
}

TEST(VirtualCanBus, ConstructionRejectsNonsense) {
  EXPECT_THROW(VirtualCanHub(0, 4), std::invalid_argument);
  EXPECT_THROW(VirtualCanHub(2, 0), std::invalid_argument);
  VirtualCanHub hub(2, 4);
  EXPECT_THROW(hub.endpoint(2), std::out_of_range);
}

// A master thread and a drive thread on one hub, with faults toggled from a third: nothing is lost beyond
// what the faults take, and (under TSan) no data race.
TEST(VirtualCanBus, ThreadedSendReceiveWithFaultsFromAnotherThread) {
  VirtualCanHub hub(2, 4096);
  constexpr int kFrames = 2000;
  std::atomic<bool> done{false};
  std::thread drive([&] {
    for (int i = 0; i < kFrames; ++i) {
      CanFrame f = frame(0x181, {static_cast<std::uint8_t>(i & 0xFF)});
      while (hub.endpoint(1).send(f) == TxResult::Busy) std::this_thread::yield();
    }
    done = true;
  });
  std::thread faults([&] {
    for (int i = 0; i < 50; ++i) {
      hub.forceBusy(1, 3);
      hub.setBusState(i % 2 ? BusState::Warning : BusState::Active);
      std::this_thread::yield();
    }
  });
  std::size_t data_frames = 0;
  std::array<CanFrame, 64> buf{};
  while (!done.load() || hub.endpoint(0).pending() > 0) {
    const std::size_t n = hub.endpoint(0).receive(buf);
    for (std::size_t i = 0; i < n; ++i)
      if (!buf[i].isError()) ++data_frames;
  }
  drive.join();
  faults.join();
  data_frames += [&] {
    std::size_t k = 0;
    for (const auto& f : drain(hub.endpoint(0)))
      if (!f.isError()) ++k;
    return k;
  }();
  EXPECT_EQ(data_frames, static_cast<std::size_t>(kFrames));
  EXPECT_EQ(hub.endpoint(1).counters().tx_frames, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(hub.endpoint(0).counters().rx_overflow, 0u);
}

}  // namespace
}  // namespace rrf::hw
