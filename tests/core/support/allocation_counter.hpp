#pragma once
// Counts heap allocations made by this thread while a guard is alive: the test binary replaces the
// global operator new (allocation_counter.cpp), so "a step never allocates" is checked, not assumed.
#include <cstddef>

namespace rrf::test {

std::size_t allocationsOnThisThread() noexcept;

class CountAllocations {
 public:
  CountAllocations() noexcept : start_(allocationsOnThisThread()) {}
  std::size_t count() const noexcept { return allocationsOnThisThread() - start_; }

 private:
  std::size_t start_;
};

}  // namespace rrf::test
