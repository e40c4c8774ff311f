#include "engine/cycle_stats.hpp"

#include <algorithm>

namespace rrf {
namespace {

static_assert(std::atomic<std::uint64_t>::is_always_lock_free && std::atomic<std::int64_t>::is_always_lock_free,
              "CycleStats::record must not fall back to a lock-based atomic on this target");

// The rank (1-based) of the p-quantile among n samples, p = num / den: ceil(p x n), at least 1. In
// integers, so p99.9 of 1000 samples is rank 999 exactly rather than whatever 0.999 * 1000 rounds to.
std::uint64_t nearestRank(std::uint64_t n, std::uint64_t num, std::uint64_t den) noexcept {
  return std::max<std::uint64_t>(1, (n * num + den - 1) / den);
}

struct Quantile {
  std::uint64_t num, den;
};
constexpr Quantile kP50{1, 2}, kP99{99, 100}, kP99_9{999, 1000};

void raiseMax(std::atomic<std::int64_t>& max_ns, std::int64_t value_ns) noexcept {
  if (value_ns > max_ns.load(std::memory_order_relaxed)) max_ns.store(value_ns, std::memory_order_relaxed);
}

}  // namespace

LatencyPercentiles percentilesOf(std::vector<std::int64_t> samples_ns) {
  LatencyPercentiles p;
  if (samples_ns.empty()) return p;
  std::sort(samples_ns.begin(), samples_ns.end());
  const auto n = static_cast<std::uint64_t>(samples_ns.size());
  const auto at = [&](Quantile q) { return samples_ns[static_cast<std::size_t>(nearestRank(n, q.num, q.den) - 1)]; };
  p.count = n;
  p.p50_ns = at(kP50);
  p.p99_ns = at(kP99);
  p.p99_9_ns = at(kP99_9);
  p.max_ns = samples_ns.back();
  return p;
}

void CycleStats::record(std::int64_t wake_latency_ns, std::int64_t compute_ns,
                        std::uint64_t missed_deadlines) noexcept {
  const std::int64_t latency_ns = std::max<std::int64_t>(wake_latency_ns, 0);
  const std::int64_t busy_ns = std::max<std::int64_t>(compute_ns, 0);
  // Max before the bucket, and the bucket with release: a reader that sees this bucket's count (acquire)
  // also sees the max it implies, so a percentile clamped to the max never falls below its bucket.
  raiseMax(max_latency_ns_, latency_ns);
  raiseMax(max_compute_ns_, busy_ns);
  latency_[CycleHistogramLayout::bucketOf(latency_ns)].fetch_add(1, std::memory_order_release);
  compute_[CycleHistogramLayout::bucketOf(busy_ns)].fetch_add(1, std::memory_order_release);
  last_latency_ns_.store(latency_ns, std::memory_order_relaxed);
  last_compute_ns_.store(busy_ns, std::memory_order_relaxed);
  if (missed_deadlines != 0) overruns_.fetch_add(missed_deadlines, std::memory_order_relaxed);
  // Last, with release: a reader that acquires this count sees everything above for these cycles.
  // Increments rather than load + store, so a reset() racing with the loop loses one count, not all.
  cycles_.fetch_add(1, std::memory_order_release);
}

LatencyPercentiles CycleStats::estimate(const Histogram& histogram, const std::atomic<std::int64_t>& max_ns) {
  // Copy first, so the total and the scan for ranks see the same counts while the writer goes on.
  std::vector<std::uint64_t> counts(histogram.size());
  std::uint64_t total = 0;
  for (std::size_t b = 0; b < histogram.size(); ++b) {
    counts[b] = histogram[b].load(std::memory_order_acquire);
    total += counts[b];
  }
  LatencyPercentiles p;
  if (total == 0) return p;
  p.count = total;
  p.max_ns = max_ns.load(std::memory_order_relaxed);  // after the buckets: at least every value counted
  const auto at = [&](Quantile q) {
    const std::uint64_t rank = nearestRank(total, q.num, q.den);
    std::uint64_t cumulative = 0;
    for (std::size_t b = 0; b < counts.size(); ++b) {
      cumulative += counts[b];
      if (cumulative >= rank) return std::min(CycleHistogramLayout::bucketUpperNs(b), p.max_ns);
    }
    return p.max_ns;  // unreachable: the ranks are <= total
  };
  p.p50_ns = at(kP50);
  p.p99_ns = at(kP99);
  p.p99_9_ns = at(kP99_9);
  return p;
}

CycleStatsSnapshot CycleStats::snapshot() const {
  CycleStatsSnapshot s;
  s.cycles = cycles_.load(std::memory_order_acquire);  // first: pairs with the release at the end of record()
  s.overruns = overruns_.load(std::memory_order_relaxed);
  s.last_latency_ns = last_latency_ns_.load(std::memory_order_relaxed);
  s.last_compute_ns = last_compute_ns_.load(std::memory_order_relaxed);
  s.latency = estimate(latency_, max_latency_ns_);
  s.compute = estimate(compute_, max_compute_ns_);
  return s;
}

void CycleStats::reset() noexcept {
  for (auto& c : latency_) c.store(0, std::memory_order_relaxed);
  for (auto& c : compute_) c.store(0, std::memory_order_relaxed);
  overruns_.store(0, std::memory_order_relaxed);
  last_latency_ns_.store(0, std::memory_order_relaxed);
  last_compute_ns_.store(0, std::memory_order_relaxed);
  max_latency_ns_.store(0, std::memory_order_relaxed);
  max_compute_ns_.store(0, std::memory_order_relaxed);
  cycles_.store(0, std::memory_order_release);
}

}  // namespace rrf
