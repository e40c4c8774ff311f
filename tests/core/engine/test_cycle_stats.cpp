#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <numeric>
#include <random>
#include <thread>
#include <vector>

#include "engine/cycle_stats.hpp"
#include "support/allocation_counter.hpp"

namespace rrf {
namespace {

using Layout = CycleHistogramLayout;

TEST(CycleStats, BucketsAreExactBelow64AndContiguousAbove) {
  for (std::int64_t v = 0; v < 64; ++v) {
    ASSERT_EQ(Layout::bucketOf(v), static_cast<std::size_t>(v));
    ASSERT_EQ(Layout::bucketLowerNs(Layout::bucketOf(v)), v);
    ASSERT_EQ(Layout::bucketUpperNs(Layout::bucketOf(v)), v);
  }
  EXPECT_EQ(Layout::bucketLowerNs(0), 0);
  for (std::size_t b = 0; b < Layout::kOverflowBucket; ++b) {
    const std::int64_t lower = Layout::bucketLowerNs(b), upper = Layout::bucketUpperNs(b);
    ASSERT_LE(lower, upper) << b;
    ASSERT_EQ(Layout::bucketOf(lower), b);
    ASSERT_EQ(Layout::bucketOf(upper), b);
    ASSERT_EQ(Layout::bucketLowerNs(b + 1), upper + 1) << "gap or overlap after bucket " << b;
  }
}

TEST(CycleStats, BucketsAreAtMostOneSixtyFourthWideUpToASecond) {
  for (std::size_t b = 64; b < Layout::kOverflowBucket; ++b) {
    const std::int64_t width = Layout::bucketUpperNs(b) - Layout::bucketLowerNs(b) + 1;
    ASSERT_LE(width * 64, Layout::bucketLowerNs(b)) << b;  // width <= lower / 64, about 1.6 %
  }
  EXPECT_LT(Layout::bucketOf(10'000'000), Layout::kOverflowBucket);  // 10 ms is finely resolved
  EXPECT_LT(Layout::bucketOf(1'000'000'000), Layout::kOverflowBucket);
  EXPECT_EQ(Layout::bucketOf(Layout::kFineLimitNs), Layout::kOverflowBucket);
  EXPECT_EQ(Layout::bucketOf(INT64_MAX), Layout::kOverflowBucket);
  EXPECT_EQ(Layout::bucketOf(-7), 0u);
  EXPECT_EQ(Layout::bucketWidthNs(10), 1);
  EXPECT_EQ(Layout::bucketWidthNs(1'000'000), 8192);  // [2^19, 2^20) split in 64
}

TEST(CycleStats, EmptySnapshotIsAllZero) {
  auto stats = std::make_unique<CycleStats>();
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.cycles, 0u);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.latency.count, 0u);
  EXPECT_EQ(s.latency.p99_9_ns, 0);
  EXPECT_EQ(s.latency.max_ns, 0);
  EXPECT_EQ(s.compute.count, 0u);
  EXPECT_EQ(s.compute.max_ns, 0);
}

TEST(CycleStats, CountsCyclesOverrunsMaxAndLast) {
  auto stats = std::make_unique<CycleStats>();
  stats->record(100, 200, 0);
  stats->record(300, 50, 2);
  stats->record(50, 400, 1);
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.cycles, 3u);
  EXPECT_EQ(s.overruns, 3u);  // the sum of missed deadlines, not the number of late cycles
  EXPECT_EQ(s.last_latency_ns, 50);
  EXPECT_EQ(s.last_compute_ns, 400);
  EXPECT_EQ(s.latency.max_ns, 300);
  EXPECT_EQ(s.compute.max_ns, 400);
  EXPECT_EQ(s.latency.count, 3u);
  EXPECT_EQ(s.compute.count, 3u);
}

TEST(CycleStats, PercentileIsClampedToTheObservedMax) {
  auto stats = std::make_unique<CycleStats>();
  for (int i = 0; i < 10; ++i) stats->record(1001, 1001, 0);  // bucket [1000, 1007]
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.latency.p50_ns, 1001);  // the bucket's upper edge 1007 would overstate it
  EXPECT_EQ(s.latency.p99_9_ns, 1001);
  EXPECT_EQ(s.compute.p99_ns, 1001);
}

TEST(CycleStats, BeyondTheFineRangeReportsTheMax) {
  auto stats = std::make_unique<CycleStats>();
  stats->record(1'000, 0, 0);
  stats->record(5'000'000'000, 0, 5000);  // a 5 s stall
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.latency.max_ns, 5'000'000'000);
  EXPECT_EQ(s.latency.p99_ns, 5'000'000'000);
  EXPECT_GE(s.latency.p50_ns, 1'000);
  EXPECT_LT(s.latency.p50_ns, 1'000 + Layout::bucketWidthNs(1'000));
}

TEST(CycleStats, NegativeDurationsCountAsZero) {
  auto stats = std::make_unique<CycleStats>();
  stats->record(-5, -1, 0);
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.last_latency_ns, 0);
  EXPECT_EQ(s.latency.max_ns, 0);
  EXPECT_EQ(s.latency.p50_ns, 0);
  EXPECT_EQ(s.compute.max_ns, 0);
}

void expectWithinOneBucket(const LatencyPercentiles& estimate, const LatencyPercentiles& exact) {
  EXPECT_EQ(estimate.count, exact.count);
  EXPECT_EQ(estimate.max_ns, exact.max_ns);  // the max is tracked exactly
  const std::pair<std::int64_t, std::int64_t> pairs[] = {
      {estimate.p50_ns, exact.p50_ns}, {estimate.p99_ns, exact.p99_ns}, {estimate.p99_9_ns, exact.p99_9_ns}};
  for (const auto& [est, ex] : pairs) {
    // The estimate is the upper edge of the bucket holding the exact value: never below it, and less
    // than one bucket width above.
    EXPECT_GE(est, ex);
    EXPECT_LT(est - ex, Layout::bucketWidthNs(ex)) << "exact " << ex << ", estimate " << est;
  }
}

TEST(CycleStats, PercentilesOfAKnownDistributionAreWithinOneBucket) {
  // Latency: 98.5 % spread over 5..60 us, 1.5 % spread over 2..9 ms (a tail the p99 and p99.9 land in).
  // Compute: a skewed bulk around 150 us. Fixed seed; only the engine's raw 64-bit output is used, which
  // the standard pins down, so the data are the same on every platform.
  std::mt19937_64 rng(20240611);
  std::vector<std::int64_t> latency_ns, compute_ns;
  auto stats = std::make_unique<CycleStats>();
  for (int i = 0; i < 200'000; ++i) {
    const std::uint64_t r = rng();
    const bool tail = r % 1000 < 15;
    const auto u = static_cast<std::int64_t>((r >> 20) % 1'000'000);  // 0 .. 999,999
    const std::int64_t lat = tail ? 2'000'000 + u * 7 : 5'000 + u * 55 / 1000;
    const std::int64_t cmp = 100'000 + (u * u) / 10'000'000;  // 100 us .. 200 us, denser at the bottom
    latency_ns.push_back(lat);
    compute_ns.push_back(cmp);
    stats->record(lat, cmp, 0);
  }
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.cycles, 200'000u);
  {
    SCOPED_TRACE("latency");
    expectWithinOneBucket(s.latency, percentilesOf(latency_ns));
  }
  {
    SCOPED_TRACE("compute");
    expectWithinOneBucket(s.compute, percentilesOf(compute_ns));
  }
  EXPECT_GT(s.latency.p99_ns, 2'000'000);  // the tail really is where the test says it is
  EXPECT_LT(s.latency.p50_ns, 60'000);
}

TEST(CycleStats, RecordDoesNotAllocate) {
  auto stats = std::make_unique<CycleStats>();
  test::CountAllocations count;
  for (std::int64_t i = 0; i < 10'000; ++i) stats->record(i * 37, i * 11, static_cast<std::uint64_t>(i % 3));
  EXPECT_EQ(count.count(), 0u);
}

TEST(CycleStats, ResetZeroesEverything) {
  auto stats = std::make_unique<CycleStats>();
  for (int i = 0; i < 100; ++i) stats->record(1000 + i, 2000 + i, 1);
  stats->reset();
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.cycles, 0u);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_EQ(s.last_latency_ns, 0);
  EXPECT_EQ(s.latency.count, 0u);
  EXPECT_EQ(s.latency.max_ns, 0);
  EXPECT_EQ(s.compute.count, 0u);
  stats->record(5, 6, 0);  // usable again
  EXPECT_EQ(stats->snapshot().latency.max_ns, 5);
}

TEST(CycleStats, ConcurrentRecordAndSnapshotAreConsistent) {
  // The loop thread records while a status thread snapshots; under TSan this must be race-free, and
  // every snapshot must be internally ordered even while the counts move.
  constexpr std::int64_t kCycles = 300'000;
  auto stats = std::make_unique<CycleStats>();
  std::atomic<bool> writer_done{false};
  std::uint64_t snapshots = 0, violations = 0;

  std::thread writer([&] {
    for (std::int64_t i = 0; i < kCycles; ++i)
      stats->record(1'000 + (i * 7919) % 50'000, 20'000 + (i * 104729) % 30'000,
                    static_cast<std::uint64_t>(i % 1000 == 0));
    writer_done.store(true, std::memory_order_release);
  });
  std::thread reader([&] {
    std::uint64_t last_cycles = 0;
    bool done = false;
    while (!done) {
      done = writer_done.load(std::memory_order_acquire);  // one more snapshot after the writer finished
      const CycleStatsSnapshot s = stats->snapshot();
      ++snapshots;
      const bool ok = s.cycles >= last_cycles && s.latency.count >= s.cycles && s.compute.count >= s.cycles &&
                      s.latency.p50_ns <= s.latency.p99_ns && s.latency.p99_ns <= s.latency.p99_9_ns &&
                      s.latency.p99_9_ns <= s.latency.max_ns && s.compute.p99_9_ns <= s.compute.max_ns &&
                      s.latency.max_ns < 51'000 && s.compute.max_ns < 50'000;
      if (!ok) ++violations;
      last_cycles = s.cycles;
    }
  });
  writer.join();
  reader.join();

  EXPECT_EQ(violations, 0u) << "of " << snapshots << " snapshots";
  const CycleStatsSnapshot s = stats->snapshot();
  EXPECT_EQ(s.cycles, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(s.latency.count, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(s.overruns, 300u);
}

TEST(CycleStats, PercentilesOfSmallSetByHand) {
  // Nearest rank: p50 of 5 samples is the ceil(2.5) = 3rd smallest; p99 and p99.9 the 5th.
  const LatencyPercentiles p = percentilesOf({5, 1, 4, 2, 3});
  EXPECT_EQ(p.count, 5u);
  EXPECT_EQ(p.p50_ns, 3);
  EXPECT_EQ(p.p99_ns, 5);
  EXPECT_EQ(p.p99_9_ns, 5);
  EXPECT_EQ(p.max_ns, 5);
}

TEST(CycleStats, PercentilesOfOneToAThousandByHand) {
  std::vector<std::int64_t> v(1000);
  std::iota(v.begin(), v.end(), 1);
  std::reverse(v.begin(), v.end());  // order must not matter
  const LatencyPercentiles p = percentilesOf(v);
  EXPECT_EQ(p.p50_ns, 500);    // rank 500
  EXPECT_EQ(p.p99_ns, 990);    // rank 990
  EXPECT_EQ(p.p99_9_ns, 999);  // rank 999, not 1000: integer ranks, no 0.999 x 1000 rounding
  EXPECT_EQ(p.max_ns, 1000);
}

TEST(CycleStats, PercentilesOfTenThousandShuffledByHand) {
  std::vector<std::int64_t> v(10'000);
  std::iota(v.begin(), v.end(), 1);
  std::mt19937_64 rng(7);
  for (std::size_t i = v.size() - 1; i > 0; --i) std::swap(v[i], v[rng() % (i + 1)]);
  const LatencyPercentiles p = percentilesOf(v);
  EXPECT_EQ(p.count, 10'000u);
  EXPECT_EQ(p.p50_ns, 5'000);
  EXPECT_EQ(p.p99_ns, 9'900);
  EXPECT_EQ(p.p99_9_ns, 9'990);
  EXPECT_EQ(p.max_ns, 10'000);
}

TEST(CycleStats, PercentilesOfEdgeCases) {
  const LatencyPercentiles empty = percentilesOf({});
  EXPECT_EQ(empty.count, 0u);
  EXPECT_EQ(empty.p50_ns, 0);
  EXPECT_EQ(empty.max_ns, 0);
  const LatencyPercentiles one = percentilesOf({42});
  EXPECT_EQ(one.p50_ns, 42);
  EXPECT_EQ(one.p99_9_ns, 42);
  EXPECT_EQ(one.max_ns, 42);
  const LatencyPercentiles dup = percentilesOf({7, -3, 7, 100, 7});  // raw samples are not clamped
  EXPECT_EQ(dup.p50_ns, 7);
  EXPECT_EQ(dup.p99_ns, 100);
  EXPECT_EQ(dup.max_ns, 100);
}

}  // namespace
}  // namespace rrf
