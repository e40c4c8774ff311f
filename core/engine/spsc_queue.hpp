#pragma once
// A fixed-capacity, lock-free, single-producer single-consumer ring. The engine's cycle pushes one
// sample per cycle and one non-real-time thread drains it, so a ring with one writer per index needs
// no lock and no compare-and-swap: each side publishes its own index with a release store and reads
// the other's with an acquire load.
//
// Storage is inline (std::array) and T is trivially copyable, so nothing allocates or runs user code
// after construction. For the same reason a large queue must be heap-allocated: at Capacity 16384 and
// a few hundred bytes per sample it is megabytes, far beyond a thread's stack. The engine holds it via
// std::make_unique, which honours the 64-byte alignment (C++17 aligned new).
//
// Only one thread may call tryPush and only one (other) thread may call tryPop for the queue's
// lifetime; sizeApprox may be called from any thread.
#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <type_traits>

namespace rrf {

template <class T, std::size_t Capacity>
class SpscQueue {
  static_assert(std::has_single_bit(Capacity),
                "SpscQueue: Capacity must be a power of two so an index wraps by a mask");
  static_assert(std::is_trivially_copyable_v<T>,
                "SpscQueue: T must be trivially copyable: a slot is overwritten by plain assignment and never "
                "destroyed, and a copy must not be able to allocate in the real-time cycle");
  static_assert(std::is_default_constructible_v<T>, "SpscQueue: T must be default-constructible (inline slots)");
  static_assert(std::atomic<std::size_t>::is_always_lock_free,
                "SpscQueue: the indices must be lock-free atomics, or the cycle could block on a hidden lock");

 public:
  using value_type = T;

  // Zero-initialises every slot, which also faults the storage's pages in before the loop starts.
  SpscQueue() noexcept = default;
  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  static constexpr std::size_t capacity() noexcept { return Capacity; }

  // Producer only. Returns false, and leaves the queue untouched, when it is full: the cycle never waits
  // for the consumer. Real-time safe.
  bool tryPush(const T& value) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);  // only this thread writes it
    if (tail - cached_head_ >= Capacity) {
      // Refresh the consumer's index only when the stale copy says full, so the common case touches
      // no cache line the consumer writes. Acquire: the consumer has finished reading the slot it freed.
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail - cached_head_ >= Capacity) return false;
    }
    slots_[tail & kMask] = value;
    tail_.store(tail + 1, std::memory_order_release);  // publishes the slot's contents with the index
    return true;
  }

  // Consumer only. Returns false, and leaves `out` untouched, when the queue is empty. Real-time safe.
  bool tryPop(T& out) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);  // only this thread writes it
    if (head == cached_tail_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);  // acquire: see the slot the producer filled
      if (head == cached_tail_) return false;
    }
    out = slots_[head & kMask];
    head_.store(head + 1, std::memory_order_release);  // hands the slot back only after it was read
    return true;
  }

  // The number of queued elements at some instant during the call: exact when neither side is active,
  // otherwise a snapshot that may already be stale. Any thread. Real-time safe.
  std::size_t sizeApprox() const noexcept {
    // Head first: the tail read afterwards is at least the tail at that time, which is >= head, so the
    // difference cannot underflow. It can exceed Capacity if both sides moved in between; clamp it.
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t size = tail - head;
    return size > Capacity ? Capacity : size;
  }

 private:
  // 64 bytes on x86-64 and most aarch64 cores. Not std::hardware_destructive_interference_size: GCC
  // warns whenever a header uses it (-Winterference-size), as it may differ between translation units.
  static constexpr std::size_t kCacheLineBytes = 64;
  static constexpr std::size_t kMask = Capacity - 1;

  // The indices count pushes and pops since construction and are masked only to address a slot, so all
  // Capacity slots are usable (full is tail - head == Capacity, empty is tail == head). Unsigned
  // wrap-around after 2^64 operations keeps the arithmetic right, as Capacity divides 2^64.
  //
  // Producer's cache line: the index it publishes and its private copy of the consumer's.
  alignas(kCacheLineBytes) std::atomic<std::size_t> tail_{0};
  std::size_t cached_head_ = 0;
  // Consumer's cache line, so the two sides do not invalidate each other's line on every operation.
  alignas(kCacheLineBytes) std::atomic<std::size_t> head_{0};
  std::size_t cached_tail_ = 0;
  // On its own lines; the class's 64-byte alignment pads the end, so no neighbour shares the last one.
  alignas(kCacheLineBytes) std::array<T, Capacity> slots_{};
};

}  // namespace rrf
