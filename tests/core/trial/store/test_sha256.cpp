#include "trial/store/sha256.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rrf {
namespace {

// The FIPS 180-4 / NIST CAVP example messages and their digests.
constexpr std::string_view k448Bits = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
constexpr std::string_view k896Bits =
    "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu";

TEST(Sha256, EmptyMessage) {
  EXPECT_EQ(sha256Hex(std::string_view{}), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Abc) { EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"); }

TEST(Sha256, FourHundredFortyEightBits) {
  ASSERT_EQ(k448Bits.size() * 8, 448u);
  EXPECT_EQ(sha256Hex(k448Bits), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, EightHundredNinetySixBits) {
  ASSERT_EQ(k896Bits.size() * 8, 896u);
  EXPECT_EQ(sha256Hex(k896Bits), "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, OneMillionA) {
  EXPECT_EQ(sha256Hex(std::string(1'000'000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // The same message in updates of 1000 bytes, as a trial is hashed while it is read.
  Sha256 h;
  const std::string thousand(1000, 'a');
  for (int i = 0; i < 1000; ++i) h.update(thousand);
  EXPECT_EQ(toHex(h.finish()), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// Lengths around the padding boundaries (55, 56 and 64 bytes decide whether the length fits in the
// last block): the span and text overloads agree, and byte-by-byte updates give the one-shot digest.
TEST(Sha256, PaddingBoundaries) {
  EXPECT_EQ(sha256Hex(std::string(55, 'a')), "9f4390f8d30c2dd92ec9f095b65e2b9ae9b0a925a5258e241c9f1e910f734318");
  EXPECT_EQ(sha256Hex(std::string(56, 'a')), "b35439a4ac6f0948b6d6f9e3c6af0f5f590ce20f1bde7090ef7970686ec6738a");
  EXPECT_EQ(sha256Hex(std::string(64, 'a')), "ffe054fe7ae0cb6dc65c3af9b61d5209f439851db43d0ba5997337df154668eb");
  for (std::size_t n = 0; n <= 130; ++n) {
    std::vector<std::uint8_t> bytes(n);
    for (std::size_t i = 0; i < n; ++i) bytes[i] = static_cast<std::uint8_t>(i * 131 + 7);
    Sha256 h;
    for (std::uint8_t b : bytes) h.update(std::span<const std::uint8_t>(&b, 1));
    EXPECT_EQ(toHex(h.finish()), sha256Hex(bytes)) << n << " bytes";
  }
}

TEST(Sha256, EverySplitOfAMessageGivesTheOneShotDigest) {
  std::vector<std::uint8_t> message(200);
  for (std::size_t i = 0; i < message.size(); ++i) message[i] = static_cast<std::uint8_t>(i * 37 + 11);
  const std::string one_shot = sha256Hex(message);
  const std::span<const std::uint8_t> all(message);
  for (std::size_t split = 0; split <= message.size(); ++split) {
    Sha256 h;
    h.update(all.first(split));
    h.update(all.subspan(split));
    EXPECT_EQ(toHex(h.finish()), one_shot) << "split at " << split;
  }
  // Three pieces, every pair of split points.
  for (std::size_t i = 0; i <= message.size(); i += 7)
    for (std::size_t j = i; j <= message.size(); j += 5) {
      Sha256 h;
      h.update(all.subspan(0, i));
      h.update(all.subspan(i, j - i));
      h.update(all.subspan(j));
      EXPECT_EQ(toHex(h.finish()), one_shot) << "splits at " << i << " and " << j;
    }
}

TEST(Sha256, FinishStartsANewMessage) {
  Sha256 h;
  h.update("some earlier message that is longer than one block of sixty-four bytes, to leave state behind");
  (void)h.finish();
  EXPECT_EQ(toHex(h.finish()), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  h.update("ab");
  h.update("c");
  EXPECT_EQ(toHex(h.finish()), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, HexIsLowerCaseTwoDigitsAByte) {
  const std::vector<std::uint8_t> bytes = {0x00, 0x0f, 0xa0, 0xff};
  EXPECT_EQ(toHex(bytes), "000fa0ff");
  EXPECT_EQ(toHex(std::span<const std::uint8_t>{}), "");
  Sha256 h;
  const Sha256::Digest d = h.finish();
  EXPECT_EQ(toHex(d).size(), 64u);
}

}  // namespace
}  // namespace rrf
