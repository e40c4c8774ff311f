#include "trial/store/unique_id.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <random>
#include <thread>

#include "trial/store/sha256.hpp"

namespace rrf {
namespace {

// SplitMix64's finaliser: every input bit affects every output bit, so inputs that differ only in a
// counter's low bits still give unrelated outputs.
std::uint64_t mix64(std::uint64_t x) noexcept {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

void putBigEndian(std::uint64_t v, std::uint8_t* out) noexcept {
  for (int i = 0; i < 8; ++i) out[i] = static_cast<std::uint8_t>(v >> (56 - 8 * i));
}

std::array<std::uint8_t, 16> randomDeviceBits() {
  // One device per thread: std::random_device is not safe to share between threads, and opening it
  // for every id would cost a system call or two more than needed.
  thread_local std::random_device device;
  std::array<std::uint8_t, 16> bits;
  for (std::size_t i = 0; i < bits.size(); i += 4) {
    const std::uint32_t r = device();  // 32 bits (random_device::result_type is unsigned int)
    for (std::size_t k = 0; k < 4; ++k) bits[i + k] = static_cast<std::uint8_t>(r >> (8 * k));
  }
  return bits;
}

}  // namespace

namespace detail {

std::array<std::uint8_t, 16> fallbackUidBits() noexcept {
  // The counter makes ids of one process distinct whatever the clock does; the time, process id and
  // thread make those of different processes (and PCs, most likely) differ.
  static std::atomic<std::uint64_t> counter{0};
  const std::uint64_t n = counter.fetch_add(1, std::memory_order_relaxed);
  const auto wall_ns = static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  const auto steady_ns = static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  const std::uint64_t thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
  const auto pid = static_cast<std::uint64_t>(::getpid());
  // The first half is a bijection of the counter and the process start, so it never repeats within
  // a process; the second half spreads everything else.
  static const std::uint64_t process_salt = mix64(wall_ns ^ mix64(pid) ^ mix64(steady_ns));
  const std::uint64_t hi = mix64(process_salt + n);
  const std::uint64_t lo = mix64(wall_ns ^ mix64(steady_ns ^ mix64(thread ^ mix64(pid ^ mix64(n)))));
  std::array<std::uint8_t, 16> bits;
  putBigEndian(hi, bits.data());
  putBigEndian(lo, bits.data() + 8);
  return bits;
}

}  // namespace detail

std::string randomUid(std::string_view prefix) {
  std::array<std::uint8_t, 16> bits;
  try {
    bits = randomDeviceBits();
  } catch (const std::exception&) {  // std::random_device reports a missing or failing source this way
    bits = detail::fallbackUidBits();
  }
  std::string uid(prefix);
  uid += toHex(bits);
  return uid;
}

}  // namespace rrf
