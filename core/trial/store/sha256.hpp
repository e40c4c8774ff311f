#pragma once
// SHA-256 (FIPS 180-4), the content hash of a trial (TrialStore::contentHash): the same trial hashes to
// the same digest in a workspace file and in a lab store, so a sync can tell a complete copy from a
// partial or altered one. Incremental, because a trial is hashed as it is read (tens of MB) rather than
// gathered into one buffer first. Portable C++: no CPU instructions assumed, the same result everywhere.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace rrf {

class Sha256 {
 public:
  static constexpr std::size_t kDigestBytes = 32;
  using Digest = std::array<std::uint8_t, kDigestBytes>;

  Sha256() noexcept { reset(); }

  // Appends bytes to the message. Any split of a message into updates gives the same digest.
  void update(std::span<const std::uint8_t> bytes) noexcept;
  // Appends the text's bytes as they are (no encoding, no terminating NUL).
  void update(std::string_view text) noexcept;

  // The digest of everything given since construction or the last finish(). Then starts over: the
  // object is as if new, ready for the next message.
  Digest finish() noexcept;

 private:
  static constexpr std::size_t kBlockBytes = 64;

  void reset() noexcept;
  void compress(const std::uint8_t* block) noexcept;

  std::array<std::uint32_t, 8> state_{};
  std::array<std::uint8_t, kBlockBytes> pending_{};  // the start of a block not yet compressed
  std::size_t pending_bytes_ = 0;                    // 0..63
  std::uint64_t message_bytes_ = 0;                  // bytes given so far (the length FIPS 180-4 appends, / 8)
};

// The bytes as lower-case hexadecimal, two digits a byte: a digest becomes 64 digits.
std::string toHex(std::span<const std::uint8_t> bytes);

// The SHA-256 of the bytes, as 64 lower-case hex digits.
std::string sha256Hex(std::span<const std::uint8_t> bytes);
std::string sha256Hex(std::string_view text);

}  // namespace rrf
