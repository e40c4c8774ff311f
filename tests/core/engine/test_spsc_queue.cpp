#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "engine/spsc_queue.hpp"
#include "support/allocation_counter.hpp"

namespace rrf {
namespace {

// Several words, so a torn copy (a slot read while being written) shows up as a sequence/check mismatch.
struct Item {
  std::uint64_t seq = 0;
  std::uint64_t check = 0;
  double payload[4] = {};
};

Item makeItem(std::uint64_t seq) {
  Item it;
  it.seq = seq;
  it.check = seq * 0x9E3779B97F4A7C15ULL;
  for (int i = 0; i < 4; ++i) it.payload[i] = static_cast<double>(seq) + i;
  return it;
}

bool intact(const Item& it) {
  if (it.check != it.seq * 0x9E3779B97F4A7C15ULL) return false;
  for (int i = 0; i < 4; ++i)
    if (it.payload[i] != static_cast<double>(it.seq) + i) return false;
  return true;
}

static_assert(SpscQueue<int, 8>::capacity() == 8);
static_assert(alignof(SpscQueue<int, 8>) >= 64, "indices and slots start on their own cache lines");
static_assert(sizeof(SpscQueue<int, 8>) >= 3 * 64, "producer line, consumer line, slots");

TEST(SpscQueue, PreservesOrder) {
  SpscQueue<int, 16> q;
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(q.tryPush(i));
  for (int i = 0; i < 10; ++i) {
    int v = -1;
    ASSERT_TRUE(q.tryPop(v));
    EXPECT_EQ(v, i);
  }
}

TEST(SpscQueue, HoldsExactlyCapacityAndRejectsWhenFull) {
  SpscQueue<int, 8> q;
  EXPECT_EQ(q.sizeApprox(), 0u);
  for (int i = 0; i < 8; ++i) ASSERT_TRUE(q.tryPush(i)) << i;
  EXPECT_EQ(q.sizeApprox(), 8u);
  EXPECT_FALSE(q.tryPush(99));  // full: refused, not overwritten
  EXPECT_EQ(q.sizeApprox(), 8u);
  int v = -1;
  ASSERT_TRUE(q.tryPop(v));
  EXPECT_EQ(v, 0);  // the oldest survived the refused push
  EXPECT_TRUE(q.tryPush(8));
  EXPECT_FALSE(q.tryPush(9));
  for (int expected = 1; expected <= 8; ++expected) {
    ASSERT_TRUE(q.tryPop(v));
    EXPECT_EQ(v, expected);
  }
}

TEST(SpscQueue, PopFromEmptyFailsAndLeavesOutputUntouched) {
  SpscQueue<int, 4> q;
  int v = 42;
  EXPECT_FALSE(q.tryPop(v));
  EXPECT_EQ(v, 42);
  ASSERT_TRUE(q.tryPush(7));
  ASSERT_TRUE(q.tryPop(v));
  EXPECT_EQ(v, 7);
  v = 42;
  EXPECT_FALSE(q.tryPop(v));  // empty again after draining
  EXPECT_EQ(v, 42);
  EXPECT_EQ(q.sizeApprox(), 0u);
}

TEST(SpscQueue, CapacityOneWorks) {
  SpscQueue<int, 1> q;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(q.tryPush(i));
    ASSERT_FALSE(q.tryPush(-1));
    int v = -1;
    ASSERT_TRUE(q.tryPop(v));
    ASSERT_EQ(v, i);
    ASSERT_FALSE(q.tryPop(v));
  }
}

TEST(SpscQueue, WrapsAroundManyTimes) {
  // Fill levels cycling through 1..4 on a 4-slot ring, so the indices pass the wrap point at every
  // offset, thousands of times, including while completely full.
  SpscQueue<std::uint64_t, 4> q;
  std::uint64_t next_push = 0, next_pop = 0;
  for (int round = 0; round < 20000; ++round) {
    const int batch = 1 + round % 4;
    for (int i = 0; i < batch; ++i) ASSERT_TRUE(q.tryPush(next_push++));
    ASSERT_EQ(q.sizeApprox(), static_cast<std::size_t>(batch));
    if (batch == 4) {
      ASSERT_FALSE(q.tryPush(next_push));
    }
    for (int i = 0; i < batch; ++i) {
      std::uint64_t v = 0;
      ASSERT_TRUE(q.tryPop(v));
      ASSERT_EQ(v, next_pop++);
    }
  }
  EXPECT_EQ(next_pop, next_push);
  EXPECT_GT(next_push, 10000u * q.capacity());
}

TEST(SpscQueue, PushAndPopDoNotAllocate) {
  auto q = std::make_unique<SpscQueue<Item, 64>>();  // constructed outside the counted region
  test::CountAllocations count;
  for (std::uint64_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(q->tryPush(makeItem(i)));
    Item out;
    ASSERT_TRUE(q->tryPop(out));
    ASSERT_EQ(out.seq, i);
  }
  EXPECT_EQ(count.count(), 0u);
}

TEST(SpscQueue, LargeQueueOnTheHeapIsAlignedAndZeroed) {
  // The engine's shape: a big ring via make_unique (too big for a stack), aligned by C++17 aligned new.
  using BigQueue = SpscQueue<Item, 1 << 14>;
  static_assert(sizeof(BigQueue) > 512 * 1024);
  auto q = std::make_unique<BigQueue>();
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(q.get()) % 64, 0u);
  EXPECT_EQ(q->sizeApprox(), 0u);
  std::size_t pushed = 0;
  while (q->tryPush(makeItem(pushed))) ++pushed;
  EXPECT_EQ(pushed, BigQueue::capacity());
}

TEST(SpscQueue, TwoThreadsSeeEverySequenceNumberOnceInOrder) {
  // 2,000,000 items through a 1024-slot ring: the ring is full and empty many times, both sides race on
  // the indices constantly, and under TSan any missing acquire/release is reported. A third thread
  // (this one) polls sizeApprox meanwhile, as a status display would.
  constexpr std::uint64_t kItems = 2'000'000;
  using Queue = SpscQueue<Item, 1024>;
  auto q = std::make_unique<Queue>();

  std::atomic<bool> consumer_done{false};
  std::uint64_t received = 0, out_of_order = 0, torn = 0, first_bad_seq = 0;

  std::thread producer([&] {
    for (std::uint64_t seq = 0; seq < kItems; ++seq) {
      const Item it = makeItem(seq);
      while (!q->tryPush(it)) std::this_thread::yield();  // a 2-core VM may run both on one core
    }
  });
  std::thread consumer([&] {
    Item it;
    while (received < kItems) {
      if (!q->tryPop(it)) {
        std::this_thread::yield();
        continue;
      }
      if (it.seq != received && out_of_order++ == 0) first_bad_seq = it.seq;
      if (!intact(it)) ++torn;
      ++received;
    }
    consumer_done.store(true, std::memory_order_release);
  });

  std::size_t max_size_seen = 0;
  while (!consumer_done.load(std::memory_order_acquire)) {
    max_size_seen = std::max(max_size_seen, q->sizeApprox());
    std::this_thread::yield();
  }
  producer.join();
  consumer.join();

  EXPECT_EQ(received, kItems);
  EXPECT_EQ(out_of_order, 0u) << "first unexpected sequence number " << first_bad_seq;
  EXPECT_EQ(torn, 0u);
  EXPECT_LE(max_size_seen, Queue::capacity());
  Item extra;
  EXPECT_FALSE(q->tryPop(extra));
  EXPECT_EQ(q->sizeApprox(), 0u);
}

}  // namespace
}  // namespace rrf
