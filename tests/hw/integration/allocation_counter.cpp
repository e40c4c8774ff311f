// Counts every allocation of the hw test binary through a replaced global operator new (in its own
// translation unit, so the compiler cannot pair an inlined new with the wrong delete). Sanitizer
// runtimes interpose malloc, not operator new, so this works under ASan and TSan too.
#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <new>

namespace rrf::hw::test {
std::atomic<std::uint64_t> g_allocations{0};
std::uint64_t allocations() noexcept { return g_allocations.load(std::memory_order_relaxed); }
}  // namespace rrf::hw::test

void* operator new(std::size_t n) {
  rrf::hw::test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
