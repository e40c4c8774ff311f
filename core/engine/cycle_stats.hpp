#pragma once
// Timing statistics of the control loop: the loop thread records each cycle's wake latency and compute
// time, and any other thread (status bar, rrf-bench-loop) takes a snapshot at any time, without locks.
// Percentiles come from fixed log-linear histograms, so recording costs the same at cycle 10 as at
// cycle 10^9 and never allocates; they are estimates within one bucket (<= 1/64 = 1.6 % relative).
#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rrf {

// Order statistics of a set of durations, by the nearest-rank rule: the p-quantile is the smallest
// sample with at least p x count samples <= it.
struct LatencyPercentiles {
  std::uint64_t count = 0;  // 0: no samples, every other field 0
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t p99_9_ns = 0;
  std::int64_t max_ns = 0;
};

// Exact percentiles of raw samples (rrf-bench-loop keeps every sample; the engine cannot). Takes the
// vector by value because it sorts it. Not real-time safe.
LatencyPercentiles percentilesOf(std::vector<std::int64_t> samples_ns);

struct CycleStatsSnapshot {
  std::uint64_t cycles = 0;    // cycles recorded
  std::uint64_t overruns = 0;  // deadlines missed, summed over all cycles
  std::int64_t last_latency_ns = 0;
  std::int64_t last_compute_ns = 0;
  LatencyPercentiles latency;  // wake latency: histogram estimates, exact max
  LatencyPercentiles compute;  // compute time: histogram estimates, exact max
};

// The bucket layout shared by both histograms, HDR-style: values below 64 ns have a bucket each; above,
// each power of two [2^e, 2^(e+1)) is split into 64 equal buckets of width 2^(e-6), so a bucket is at
// most 1/64 of its lower edge wide. Fine buckets reach 2^30 ns (1.07 s, far beyond any sane cycle); a
// last bucket holds everything longer, and a percentile landing there reports the observed max.
struct CycleHistogramLayout {
  static constexpr int kSubBucketBits = 6;
  static constexpr std::int64_t kSubBuckets = std::int64_t{1} << kSubBucketBits;
  static constexpr int kTopExponent = 30;
  static constexpr std::int64_t kFineLimitNs = std::int64_t{1} << kTopExponent;  // first value in overflow
  static constexpr std::size_t kOverflowBucket =
      static_cast<std::size_t>(kSubBuckets * (kTopExponent - kSubBucketBits + 1));
  static constexpr std::size_t kBuckets = kOverflowBucket + 1;

  // Negative values count as 0. Real-time safe.
  static constexpr std::size_t bucketOf(std::int64_t value_ns) noexcept {
    if (value_ns < kSubBuckets) return value_ns < 0 ? 0 : static_cast<std::size_t>(value_ns);
    if (value_ns >= kFineLimitNs) return kOverflowBucket;
    const auto v = static_cast<std::uint64_t>(value_ns);
    const int shift = static_cast<int>(std::bit_width(v)) - 1 - kSubBucketBits;  // >= 0 here
    // 64 x shift buckets lie below this power of two's; v >> shift is in [64, 128).
    return static_cast<std::size_t>(kSubBuckets * shift) + static_cast<std::size_t>(v >> shift);
  }
  // Smallest value in the bucket.
  static constexpr std::int64_t bucketLowerNs(std::size_t bucket) noexcept {
    if (bucket >= kOverflowBucket) return kFineLimitNs;
    const std::int64_t b = static_cast<std::int64_t>(bucket);
    const std::int64_t shift = b < 2 * kSubBuckets ? 0 : b / kSubBuckets - 1;
    return (b - kSubBuckets * shift) << shift;
  }
  // Largest value in the bucket (inclusive); the overflow bucket has none, so INT64_MAX.
  static constexpr std::int64_t bucketUpperNs(std::size_t bucket) noexcept {
    if (bucket >= kOverflowBucket) return INT64_MAX;
    return bucketLowerNs(bucket + 1) - 1;
  }
  // Width of the bucket holding value_ns: how far an estimate may be from the exact percentile.
  static constexpr std::int64_t bucketWidthNs(std::int64_t value_ns) noexcept {
    const std::size_t b = bucketOf(value_ns);
    return b >= kOverflowBucket ? INT64_MAX : bucketUpperNs(b) - bucketLowerNs(b) + 1;
  }
};

// One writer (the loop thread) and any number of readers. About 26 KB (two histograms of 1601
// counters): keep it inside a heap-allocated engine, not on a small stack.
class CycleStats {
 public:
  CycleStats() noexcept = default;
  CycleStats(const CycleStats&) = delete;
  CycleStats& operator=(const CycleStats&) = delete;

  // Adds one cycle. Only one thread may call it (max and last are updated by load and store, which is
  // exact with one writer). Negative durations count as 0. Real-time safe: relaxed/release atomic
  // increments and stores only, no locks, no allocation.
  void record(std::int64_t wake_latency_ns, std::int64_t compute_ns, std::uint64_t missed_deadlines) noexcept;

  // Any thread, at any time. Every cycle counted in `cycles` is fully visible in the rest; cycles recorded
  // during the call may be partly included, so the histograms' counts can exceed `cycles` by a few.
  // Percentiles are clamped to the observed max. Not real-time safe (allocates a scratch copy).
  CycleStatsSnapshot snapshot() const;

  // Zeroes everything. Not real-time safe. Meant for while the loop is stopped; while it runs, the
  // snapshot right after may mix a few counts from before the reset with those after (slight tearing).
  void reset() noexcept;

 private:
  using Histogram = std::array<std::atomic<std::uint64_t>, CycleHistogramLayout::kBuckets>;
  static LatencyPercentiles estimate(const Histogram& histogram, const std::atomic<std::int64_t>& max_ns);

  std::atomic<std::uint64_t> cycles_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::int64_t> last_latency_ns_{0};
  std::atomic<std::int64_t> last_compute_ns_{0};
  std::atomic<std::int64_t> max_latency_ns_{0};
  std::atomic<std::int64_t> max_compute_ns_{0};
  Histogram latency_{};
  Histogram compute_{};
};

}  // namespace rrf
