// SampleHub as the event queue's consumer: every sink sees every event, in the loop's order relative to
// the samples (an event stamped cycle c before the sample of cycle c, after the sample of cycle c - 1).
#include <gtest/gtest.h>

#include <vector>

#include "engine/sample_hub.hpp"
#include "support/engine_fixture.hpp"

namespace rrf {
namespace {

// Logs what it sees as one stream: a sample as its cycle, an event as (cycle, kind).
class StreamSink final : public SampleSink {
 public:
  struct Item {
    bool is_event = false;
    std::uint64_t cycle = 0;
    EventKind kind = EventKind::StateChanged;
  };
  void onSamples(const EngineSample* s, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i) items.push_back({false, s[i].cycle, EventKind::StateChanged});
  }
  void onEvents(const EngineEvent* e, std::size_t n) override {
    for (std::size_t i = 0; i < n; ++i) items.push_back({true, e[i].cycle, e[i].kind});
  }
  std::vector<Item> items;
};

class SamplesOnlySink final : public SampleSink {
 public:
  void onSamples(const EngineSample*, std::size_t n) override { count += n; }
  std::size_t count = 0;
};

void expectLoopOrder(const std::vector<StreamSink::Item>& items) {
  std::uint64_t last_sample = 0;
  bool any_sample = false;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const auto& it = items[i];
    if (it.is_event) {
      // After the sample of cycle - 1, before the sample of cycle.
      if (any_sample) {
        EXPECT_LT(last_sample, it.cycle) << "event " << i << " delivered after its cycle's sample";
      }
    } else {
      if (any_sample) {
        EXPECT_EQ(it.cycle, last_sample + 1) << "sample gap at item " << i;
      }
      last_sample = it.cycle;
      any_sample = true;
    }
  }
}

TEST(SampleHubEvents, EverySinkGetsEveryEventInOrderWithTheSamples) {
  auto t = test::makeTwinEngine(test::sineAnkleConfig());
  Engine& e = *t.engine;
  SampleHub hub(e, 64);  // a small batch: events fall inside and between batches
  StreamSink a, b;
  SamplesOnlySink plain;  // a sink without onEvents keeps working
  hub.addSink(&a);
  hub.addSink(&b);
  hub.addSink(&plain);
  ASSERT_TRUE(hub.drainsEvents());

  test::armAndStart(e);
  e.runCycles(150);
  hub.pump();  // some of the stream now, the rest later
  PidGains g = pidFromPaper();
  g.kp_Nm_per_rad *= 1.1;
  ASSERT_FALSE(e.setPidGains(Joint::Ankle, g));
  e.runCycles(100);
  ASSERT_FALSE(e.stop());
  e.runCycles(2000);
  hub.pump();

  EXPECT_EQ(e.status().events_dropped, 0u);
  EXPECT_EQ(e.status().samples_dropped, 0u);
  std::size_t samples = 0, events = 0, applied = 0, states = 0;
  for (const auto& it : a.items) {
    if (!it.is_event) {
      ++samples;
      continue;
    }
    ++events;
    applied += it.kind == EventKind::ParamsApplied;
    states += it.kind == EventKind::StateChanged;
  }
  EXPECT_EQ(samples, e.status().cycle);  // every cycle's sample
  EXPECT_EQ(plain.count, samples);
  EXPECT_EQ(applied, 4u);  // every applied change is reported: arm, start, the gains, stop
  EXPECT_GE(states, 3u);   // armed, running, stopping (and idle)
  EXPECT_EQ(hub.eventsDelivered(), events);
  EXPECT_EQ(hub.delivered(), samples);
  expectLoopOrder(a.items);
  ASSERT_EQ(a.items.size(), b.items.size());
  for (std::size_t i = 0; i < a.items.size(); ++i) {
    EXPECT_EQ(a.items[i].is_event, b.items[i].is_event);
    EXPECT_EQ(a.items[i].cycle, b.items[i].cycle);
  }
  // Nothing left behind for another reader: the hub is the only consumer.
  EngineEvent ev;
  EXPECT_FALSE(e.events().tryPop(ev));
}

TEST(SampleHubEvents, EventArrivesJustBeforeTheSampleOfItsCycle) {
  auto t = test::makeTwinEngine(test::sineAnkleConfig());
  Engine& e = *t.engine;
  SampleHub hub(e);
  StreamSink s;
  hub.addSink(&s);
  e.runCycles(10);
  ASSERT_FALSE(e.arm());
  e.runCycles(10);
  hub.pump();
  // The arm is applied in cycle 10 (two events: the state change and the applied command): the stream
  // is samples 0..9, the two events (cycle 10), samples 10..19.
  ASSERT_EQ(s.items.size(), 22u);
  for (std::size_t i = 0; i < 10; ++i) EXPECT_FALSE(s.items[i].is_event);
  for (std::size_t i = 10; i < 12; ++i) {
    EXPECT_TRUE(s.items[i].is_event);
    EXPECT_EQ(s.items[i].cycle, 10u);
  }
  EXPECT_EQ(s.items[10].kind, EventKind::StateChanged);
  EXPECT_EQ(s.items[11].kind, EventKind::ParamsApplied);
  EXPECT_FALSE(s.items[12].is_event);
  EXPECT_EQ(s.items[12].cycle, 10u);
}

TEST(SampleHubEvents, SampleQueueOnlyHubLeavesTheEventsToTheirReader) {
  auto t = test::makeTwinEngine(test::sineAnkleConfig());
  Engine& e = *t.engine;
  SampleHub hub(e.samples());
  StreamSink s;
  hub.addSink(&s);
  test::armAndStart(e);
  e.runCycles(5);
  hub.pump();
  EXPECT_FALSE(hub.drainsEvents());
  for (const auto& it : s.items) EXPECT_FALSE(it.is_event);
  EXPECT_FALSE(test::drainEvents(e).empty());  // still there for the old reader (the GUI's event log)
}

}  // namespace
}  // namespace rrf
