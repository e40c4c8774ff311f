#include "plot/signal_buffer.hpp"

#include <algorithm>

namespace rrf::gui {

SignalBuffer::SignalBuffer(std::size_t capacity)
    : capacity_(std::max<std::size_t>(capacity, 1)),
      t_(std::make_unique_for_overwrite<double[]>(capacity_)),
      v_(std::make_unique_for_overwrite<double[]>(capacity_)) {}

void SignalBuffer::clear() noexcept {
  head_ = 0;
  tail_ = 0;
  size_ = 0;
}

std::size_t SignalBuffer::lowerBound(double t_s) const noexcept {
  std::size_t lo = 0;
  std::size_t hi = size_;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (t(mid) < t_s) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo;
}

std::size_t SignalBuffer::upperBound(double t_s) const noexcept {
  std::size_t lo = 0;
  std::size_t hi = size_;
  while (lo < hi) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (t(mid) <= t_s) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  return lo;
}

std::pair<std::size_t, std::size_t> SignalBuffer::indexRange(double t0_s, double t1_s) const noexcept {
  const std::size_t first = lowerBound(t0_s);
  if (!(t1_s > t0_s)) return {first, first};
  return {first, std::max(first, lowerBound(t1_s))};
}

std::size_t SignalBuffer::nearestIndex(double t_s) const noexcept {
  if (size_ == 0) return 0;
  const std::size_t i = lowerBound(t_s);
  if (i == 0) return 0;
  if (i == size_) return size_ - 1;
  return (t_s - t(i - 1)) <= (t(i) - t_s) ? i - 1 : i;
}

}  // namespace rrf::gui
