// The speed-limiter flag in a stored batch: per-axis flags word, byte 4 (sample_batch_codec.hpp).
#include <gtest/gtest.h>

#include "store_test_support.hpp"
#include "trial/store/sample_batch_codec.hpp"

namespace rrf {
namespace {

constexpr std::size_t kAxisFlagsOffset(std::size_t sample, std::size_t axis) {
  return kSampleBatchHeaderBytes + sample * kSampleRecordBytes + (kSampleHeaderWords + kSampleAxisWords * axis) * 8 +
         17 * 8;
}

TEST(TrialStoreCodecSpeedLimited, TheFlagRoundTripsInByte4OfTheAxisFlags) {
  auto samples = test::syntheticSamples(0, 40);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    samples[k].axes[0].speed_limited = static_cast<std::uint8_t>(k % 3 == 0);
    samples[k].axes[1].speed_limited = static_cast<std::uint8_t>(k % 5 == 0);
  }
  std::vector<std::uint8_t> blob;
  encodeSampleBatch(samples, blob);
  EXPECT_EQ(blob[kAxisFlagsOffset(0, 0) + 4], 1);
  EXPECT_EQ(blob[kAxisFlagsOffset(1, 0) + 4], 0);
  EXPECT_EQ(blob[kAxisFlagsOffset(5, 1) + 4], 1);
  for (std::size_t b = 5; b < 8; ++b) EXPECT_EQ(blob[kAxisFlagsOffset(0, 0) + b], 0) << b;
  std::vector<EngineSample> back;
  ASSERT_FALSE(decodeSampleBatch(blob, back).has_value());
  ASSERT_EQ(back.size(), samples.size());
  EXPECT_TRUE(test::sameBits(samples, back));
  for (std::size_t k = 0; k < samples.size(); ++k)
    for (std::size_t j = 0; j < kJointCount; ++j)
      EXPECT_EQ(back[k].axes[j].speed_limited, samples[k].axes[j].speed_limited) << k << " " << j;
}

TEST(TrialStoreCodecSpeedLimited, ABatchWrittenBeforeTheFlagReadsAsNeverLimited) {
  // Before the flag, bytes 4-7 were written as zero: exactly what a batch of unlimited samples holds.
  auto samples = test::syntheticSamples(100, 10);
  std::vector<std::uint8_t> blob;
  encodeSampleBatch(samples, blob);
  for (std::size_t k = 0; k < samples.size(); ++k)
    for (std::size_t j = 0; j < kJointCount; ++j)
      for (std::size_t b = 4; b < 8; ++b) ASSERT_EQ(blob[kAxisFlagsOffset(k, j) + b], 0);
  std::vector<EngineSample> back;
  ASSERT_FALSE(decodeSampleBatch(blob, back).has_value());
  for (const EngineSample& s : back)
    for (const AxisSample& a : s.axes) EXPECT_EQ(a.speed_limited, 0);
}

TEST(TrialStoreCodecSpeedLimited, UnknownFlagBytesAreRefused) {
  std::vector<std::uint8_t> good;
  encodeSampleBatch(test::syntheticSamples(0, 3), good);
  for (const auto& [byte, value] : {std::pair{4, 2}, std::pair{5, 1}, std::pair{7, 0x80}}) {
    auto bad = good;
    bad[kAxisFlagsOffset(1, 1) + static_cast<std::size_t>(byte)] = static_cast<std::uint8_t>(value);
    std::vector<EngineSample> out;
    const auto err = decodeSampleBatch(bad, out);
    ASSERT_TRUE(err.has_value()) << byte;
    EXPECT_NE(err->find("sample 1"), std::string::npos) << *err;
    EXPECT_TRUE(out.empty());
  }
}

}  // namespace
}  // namespace rrf
