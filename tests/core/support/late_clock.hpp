#pragma once
// For the overrun tests of the engine and of the panels that show its overruns.
#include <algorithm>
#include <cstdint>
#include <limits>

#include "engine/cycle_clock.hpp"

namespace rrf::test {

// A clock that wakes late: the calls after `late_from` (`count` of them, default all) sleep `late_ns`
// past their deadline.
class LateClock final : public rrf::CycleClock {
 public:
  LateClock(int late_from, std::int64_t late_ns, int count = std::numeric_limits<int>::max())
      : late_from_(late_from), count_(count), late_ns_(late_ns) {}
  std::int64_t nowNs() noexcept override { return now_; }
  std::int64_t sleepUntilNs(std::int64_t deadline) noexcept override {
    ++calls_;
    const bool late = calls_ > late_from_ && calls_ - late_from_ <= count_;
    now_ = std::max(now_, deadline) + (late ? late_ns_ : 0);
    return now_;
  }
  bool isSimulated() const noexcept override { return true; }

 private:
  int late_from_;
  int count_;
  std::int64_t late_ns_;
  int calls_ = 0;
  std::int64_t now_ = 0;
};

}  // namespace rrf::test
