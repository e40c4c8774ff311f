#pragma once
// Globally unique names for things that travel between stores: a trial ("tr-"), a rig PC ("rig-"), a
// store. Random rather than counted, so that ids made on different PCs, offline, never collide: 128
// random bits make a collision among a billion ids about 1 in 10^21.
#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace rrf {

// prefix followed by 32 lower-case hex digits (128 bits from std::random_device). Should the random
// device fail (it throws when the system has no entropy source to offer), the bits are a mix of the
// time, a process-wide counter, the thread and the process instead: still distinct within and, almost
// surely, across processes, but no longer unpredictable. Thread-safe.
std::string randomUid(std::string_view prefix);

namespace detail {
// The fallback bits randomUid uses when std::random_device fails; exposed for the tests.
std::array<std::uint8_t, 16> fallbackUidBits() noexcept;
}  // namespace detail

}  // namespace rrf
