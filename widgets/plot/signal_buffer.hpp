#pragma once
// A fixed-capacity ring of (time, value) pairs for the live plots: appended in time order, the oldest
// overwritten once full. Allocated in the constructor, so appending never allocates. Plain C++.
#include <cstddef>
#include <memory>
#include <utility>

namespace rrf::gui {

class SignalBuffer {
 public:
  // capacity >= 1 (0 is taken as 1).
  explicit SignalBuffer(std::size_t capacity);

  // Times must not decrease (the plot data model guarantees it); a full ring overwrites the oldest.
  void append(double t_s, double v) noexcept {
    t_[tail_] = t_s;
    v_[tail_] = v;
    tail_ = tail_ + 1 == capacity_ ? 0 : tail_ + 1;
    if (size_ < capacity_) {
      ++size_;
    } else {
      head_ = tail_;
    }
  }
  void clear() noexcept;

  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  std::size_t capacity() const noexcept { return capacity_; }
  // i = 0 is the oldest point; i < size().
  double t(std::size_t i) const noexcept { return t_[physical(i)]; }
  double v(std::size_t i) const noexcept { return v_[physical(i)]; }
  // The newest and oldest times; 0 when empty.
  double latestT() const noexcept { return size_ == 0 ? 0.0 : t(size_ - 1); }
  double earliestT() const noexcept { return size_ == 0 ? 0.0 : t(0); }

  // [first, last): the points with t0_s <= t < t1_s, by binary search (O(log n)). Empty (first == last)
  // when none; first is then where such a point would be.
  std::pair<std::size_t, std::size_t> indexRange(double t0_s, double t1_s) const noexcept;
  // The first index with t >= t_s (size() when none) and the first with t > t_s.
  std::size_t lowerBound(double t_s) const noexcept;
  std::size_t upperBound(double t_s) const noexcept;
  // The index of the point nearest in time to t_s (the earlier one on a tie); size() when empty.
  std::size_t nearestIndex(double t_s) const noexcept;

 private:
  std::size_t physical(std::size_t i) const noexcept {
    const std::size_t j = head_ + i;
    return j >= capacity_ ? j - capacity_ : j;
  }

  std::size_t capacity_;
  // Allocated once, uninitialised: the pages are touched only as points arrive.
  std::unique_ptr<double[]> t_;
  std::unique_ptr<double[]> v_;
  std::size_t head_ = 0;  // physical index of the oldest point
  std::size_t tail_ = 0;  // physical index the next point goes to
  std::size_t size_ = 0;
};

}  // namespace rrf::gui
