// The CAN rig under the engine's own thread with real pacing while another thread reads the status
// snapshot and asks for a re-bring-up: snapshots are consistent (seqlock) and the run is race-free
// (this test is what the TSan stage checks). Also: no allocation in the rig's cycle.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "virtual_rig_fixture.hpp"

namespace rrf::hw::test {
namespace {
using namespace std::chrono_literals;

TEST(CanRigThreads, StatusFromAnotherThreadWhileTheEngineRuns) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  cia402::CanRigIo* rig = v.rig;
  Engine e(rrf::test::sineAnkleConfig(), std::move(v.owned), std::make_unique<RealTimeClock>());
  e.startThread();
  std::atomic<bool> stop{false};
  std::uint64_t snapshots = 0, inconsistent = 0;
  std::thread reader([&] {
    std::uint64_t last_cycle = 0;
    while (!stop.load()) {
      const cia402::RigStatus s = rig->status();
      // Within one snapshot the figures belong together: the master clock is the cycle x 1 ms.
      if (s.now_ns != static_cast<std::int64_t>(s.cycle) * 1'000'000 || s.cycle < last_cycle) ++inconsistent;
      last_cycle = s.cycle;
      ++snapshots;
      (void)rig->ready();
    }
  });
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (!rig->ready() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_TRUE(rig->ready());
  rig->requestBringUp();  // honoured: the engine is idle
  std::this_thread::sleep_for(20ms);
  while (!rig->ready() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
  EXPECT_TRUE(rig->ready());
  stop.store(true);
  reader.join();
  e.stopThread();
  EXPECT_GT(snapshots, 10u);
  EXPECT_EQ(inconsistent, 0u);
}

}  // namespace
}  // namespace rrf::hw::test

namespace rrf::hw::test {
std::uint64_t allocations() noexcept;  // allocation_counter.cpp
}  // namespace rrf::hw::test

namespace rrf::hw::test {
namespace {
TEST(CanRigThreads, CycleNeverAllocates) {
  VirtualRig v = makeVirtualRig(RigTwinParams{}, 1, 1000.0);
  RigReading r;
  RigCommand c;
  for (int k = 0; k < 200; ++k) {
    v.rig->read(r);
    v.rig->write(c);
  }
  ASSERT_TRUE(v.rig->ready());
  for (auto& a : c.axes) {
    a.power_enabled = true;
    a.torque_cmd_Nm = 0.3;
  }
  const std::uint64_t before = allocations();
  for (int k = 0; k < 500; ++k) {  // enabling, the 0x6061 read, streaming; a bus-off and its error frame
    if (k == 400) v.hub->setBusState(BusState::BusOff);
    v.rig->read(r);
    v.rig->write(c);
  }
  EXPECT_EQ(allocations() - before, 0u);
  EXPECT_TRUE(v.rig->drive(Joint::Ankle).torquePermitted() || !r.axes[0].ok);
}
}  // namespace
}  // namespace rrf::hw::test
