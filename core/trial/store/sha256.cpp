#include "trial/store/sha256.hpp"

#include <bit>
#include <utility>

namespace rrf {
namespace {

// FIPS 180-4 section 4.2.2: the first 32 bits of the fractional parts of the cube roots of the first
// 64 primes.
constexpr std::array<std::uint32_t, 64> kRoundConstants = {
    0x428a2f98u, 0x71374491u, 0xb5c0fbcfu, 0xe9b5dba5u, 0x3956c25bu, 0x59f111f1u, 0x923f82a4u, 0xab1c5ed5u,
    0xd807aa98u, 0x12835b01u, 0x243185beu, 0x550c7dc3u, 0x72be5d74u, 0x80deb1feu, 0x9bdc06a7u, 0xc19bf174u,
    0xe49b69c1u, 0xefbe4786u, 0x0fc19dc6u, 0x240ca1ccu, 0x2de92c6fu, 0x4a7484aau, 0x5cb0a9dcu, 0x76f988dau,
    0x983e5152u, 0xa831c66du, 0xb00327c8u, 0xbf597fc7u, 0xc6e00bf3u, 0xd5a79147u, 0x06ca6351u, 0x14292967u,
    0x27b70a85u, 0x2e1b2138u, 0x4d2c6dfcu, 0x53380d13u, 0x650a7354u, 0x766a0abbu, 0x81c2c92eu, 0x92722c85u,
    0xa2bfe8a1u, 0xa81a664bu, 0xc24b8b70u, 0xc76c51a3u, 0xd192e819u, 0xd6990624u, 0xf40e3585u, 0x106aa070u,
    0x19a4c116u, 0x1e376c08u, 0x2748774cu, 0x34b0bcb5u, 0x391c0cb3u, 0x4ed8aa4au, 0x5b9cca4fu, 0x682e6ff3u,
    0x748f82eeu, 0x78a5636fu, 0x84c87814u, 0x8cc70208u, 0x90befffau, 0xa4506cebu, 0xbef9a3f7u, 0xc67178f2u};

// FIPS 180-4 section 5.3.3: the first 32 bits of the fractional parts of the square roots of the first
// 8 primes.
constexpr std::array<std::uint32_t, 8> kInitialState = {0x6a09e667u, 0xbb67ae85u, 0x3c6ef372u, 0xa54ff53au,
                                                        0x510e527fu, 0x9b05688cu, 0x1f83d9abu, 0x5be0cd19u};

// SHA-256 is defined on big-endian words; bytes are assembled one by one so that neither the host's
// byte order nor the buffer's alignment matters.
std::uint32_t loadBigEndian(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
         static_cast<std::uint32_t>(p[2]) << 8 | static_cast<std::uint32_t>(p[3]);
}

// One round of FIPS 180-4 section 6.2.2 with the working variables a..h at v[(8 - I) % 8],
// v[(9 - I) % 8], ...: rather than moving all eight along each round, the next round looks one place
// further, so a round writes only d and h (h becomes the next round's a). I is a template argument so
// that every index is a constant and v lives in registers.
template <std::size_t I>
inline void round(std::array<std::uint32_t, 8>& v, std::uint32_t k_plus_w) noexcept {
  const std::uint32_t a = v[(8 - I) & 7u], b = v[(9 - I) & 7u], c = v[(10 - I) & 7u];
  const std::uint32_t e = v[(12 - I) & 7u], f = v[(13 - I) & 7u], g = v[(14 - I) & 7u];
  std::uint32_t& d = v[(11 - I) & 7u];
  std::uint32_t& h = v[(15 - I) & 7u];
  const std::uint32_t sum1 = std::rotr(e, 6) ^ std::rotr(e, 11) ^ std::rotr(e, 25);
  const std::uint32_t ch = (e & f) ^ (~e & g);
  const std::uint32_t t1 = h + sum1 + ch + k_plus_w;
  const std::uint32_t sum0 = std::rotr(a, 2) ^ std::rotr(a, 13) ^ std::rotr(a, 22);
  const std::uint32_t maj = (a & b) ^ (a & c) ^ (b & c);
  d += t1;
  h = t1 + sum0 + maj;
}

// W[t] for t >= 16 in a rolling window of 16 words (it only needs W[t-2], W[t-7], W[t-15], W[t-16]).
template <std::size_t J>
inline std::uint32_t nextScheduleWord(std::array<std::uint32_t, 16>& w) noexcept {
  const std::uint32_t w15 = w[(J + 1) & 15u];
  const std::uint32_t w2 = w[(J + 14) & 15u];
  const std::uint32_t s0 = std::rotr(w15, 7) ^ std::rotr(w15, 18) ^ (w15 >> 3);
  const std::uint32_t s1 = std::rotr(w2, 17) ^ std::rotr(w2, 19) ^ (w2 >> 10);
  return w[J & 15u] += s0 + w[(J + 9) & 15u] + s1;
}

// Eight rounds from round t on, unrolled (the round numbers are constants throughout).
template <std::size_t T, std::size_t... I>
inline void eightRounds(std::array<std::uint32_t, 8>& v, std::array<std::uint32_t, 16>& w,
                        std::index_sequence<I...>) noexcept {
  if constexpr (T < 16)
    (round<I>(v, kRoundConstants[T + I] + w[T + I]), ...);
  else
    (round<I>(v, kRoundConstants[T + I] + nextScheduleWord<T + I>(w)), ...);
}

}  // namespace

void Sha256::reset() noexcept {
  state_ = kInitialState;
  pending_bytes_ = 0;
  message_bytes_ = 0;
}

// FIPS 180-4 section 6.2.2, fully unrolled (about 250 MB/s on one core of a rig PC, so hashing a trial
// of tens of MB for a sync takes a fraction of a second).
void Sha256::compress(const std::uint8_t* block) noexcept {
  std::array<std::uint32_t, 16> w;
  for (std::size_t t = 0; t < 16; ++t) w[t] = loadBigEndian(block + 4 * t);
  std::array<std::uint32_t, 8> v = state_;
  constexpr auto kEight = std::make_index_sequence<8>{};
  eightRounds<0>(v, w, kEight);
  eightRounds<8>(v, w, kEight);
  eightRounds<16>(v, w, kEight);
  eightRounds<24>(v, w, kEight);
  eightRounds<32>(v, w, kEight);
  eightRounds<40>(v, w, kEight);
  eightRounds<48>(v, w, kEight);
  eightRounds<56>(v, w, kEight);
  for (std::size_t i = 0; i < 8; ++i) state_[i] += v[i];
}

void Sha256::update(std::span<const std::uint8_t> bytes) noexcept {
  const std::uint8_t* p = bytes.data();
  std::size_t n = bytes.size();
  message_bytes_ += n;
  // Complete a block begun by an earlier update first.
  if (pending_bytes_ > 0) {
    const std::size_t take = n < kBlockBytes - pending_bytes_ ? n : kBlockBytes - pending_bytes_;
    for (std::size_t i = 0; i < take; ++i) pending_[pending_bytes_ + i] = p[i];
    pending_bytes_ += take;
    p += take;
    n -= take;
    if (pending_bytes_ < kBlockBytes) return;
    compress(pending_.data());
    pending_bytes_ = 0;
  }
  // Whole blocks straight from the caller's buffer, without copying.
  for (; n >= kBlockBytes; p += kBlockBytes, n -= kBlockBytes) compress(p);
  for (std::size_t i = 0; i < n; ++i) pending_[i] = p[i];
  pending_bytes_ = n;
}

void Sha256::update(std::string_view text) noexcept {
  update(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

Sha256::Digest Sha256::finish() noexcept {
  // FIPS 180-4 section 5.1.1: a 1 bit, zeros up to 8 bytes short of a block boundary, then the message
  // length in bits as a big-endian 64-bit number (modulo 2^64, as the standard's limit allows).
  const std::uint64_t message_bits = message_bytes_ * 8u;
  pending_[pending_bytes_++] = 0x80u;
  if (pending_bytes_ > kBlockBytes - 8) {
    while (pending_bytes_ < kBlockBytes) pending_[pending_bytes_++] = 0;
    compress(pending_.data());
    pending_bytes_ = 0;
  }
  while (pending_bytes_ < kBlockBytes - 8) pending_[pending_bytes_++] = 0;
  for (std::size_t i = 0; i < 8; ++i)
    pending_[kBlockBytes - 1 - i] = static_cast<std::uint8_t>(message_bits >> (8 * i));
  compress(pending_.data());

  Digest digest;
  for (std::size_t i = 0; i < 8; ++i)
    for (std::size_t k = 0; k < 4; ++k) digest[4 * i + k] = static_cast<std::uint8_t>(state_[i] >> (24 - 8 * k));
  reset();
  return digest;
}

std::string toHex(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string hex(2 * bytes.size(), '0');
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    hex[2 * i] = kDigits[bytes[i] >> 4];
    hex[2 * i + 1] = kDigits[bytes[i] & 0x0fu];
  }
  return hex;
}

std::string sha256Hex(std::span<const std::uint8_t> bytes) {
  Sha256 h;
  h.update(bytes);
  return toHex(h.finish());
}

std::string sha256Hex(std::string_view text) {
  Sha256 h;
  h.update(text);
  return toHex(h.finish());
}

}  // namespace rrf
