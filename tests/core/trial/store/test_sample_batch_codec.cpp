#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "store_test_support.hpp"
#include "trial/store/sample_batch_codec.hpp"

namespace rrf {
namespace {

using test::syntheticSamples;

TEST(TrialStoreCodec, RoundTripIsBitExactForEveryChannel) {
  const auto samples = syntheticSamples(0, 2000);
  std::vector<std::uint8_t> blob;
  encodeSampleBatch(samples, blob);
  ASSERT_EQ(blob.size(), sampleBatchBytes(samples.size()));
  EXPECT_EQ(sampleBatchCount(blob), 2000u);

  std::vector<EngineSample> back = syntheticSamples(5000, 3);  // decoding appends
  ASSERT_FALSE(decodeSampleBatch(blob, back).has_value());
  ASSERT_EQ(back.size(), 2003u);
  back.erase(back.begin(), back.begin() + 3);
  EXPECT_TRUE(test::sameBits(samples, back));
}

TEST(TrialStoreCodec, LayoutIsTheDocumentedLittleEndianRecord) {
  EngineSample s;
  s.cycle = 0x0102030405060708ull;
  s.t_s = 1.5;  // 0x3FF8000000000000
  s.state = EngineState::Running;
  s.mode = ControlMode::Hybrid;
  s.wake_latency_ns = -2;
  s.axes[0].ref_angle_rad = -0.0;
  s.axes[1].estimates.theta[2] = 2.0;  // 0x4000000000000000
  s.axes[1].in_contact = 1;
  s.axes[1].active = ActiveLaw::Torque;
  s.axes[1].enabled = 1;
  s.axes[1].io_ok = 0;
  std::vector<std::uint8_t> b;
  encodeSampleBatch({&s, 1}, b);
  ASSERT_EQ(b.size(), 16u + 328u);
  EXPECT_EQ(kSampleRecordBytes, 328u);
  EXPECT_EQ(0, std::memcmp(b.data(), "RRFB", 4));
  const std::uint8_t header[] = {1, 0, 2, 0, 5, 0, 18, 0, 1, 0, 0, 0};
  EXPECT_EQ(0, std::memcmp(b.data() + 4, header, sizeof header));
  const std::uint8_t* r = b.data() + 16;
  const std::uint8_t cycle[] = {8, 7, 6, 5, 4, 3, 2, 1};
  EXPECT_EQ(0, std::memcmp(r, cycle, 8));
  EXPECT_EQ(r[8 + 7], 0x3f);
  EXPECT_EQ(r[8 + 6], 0xf8);
  EXPECT_EQ(r[16], 0xfe);  // -2, two's complement
  for (int i = 1; i < 8; ++i) EXPECT_EQ(r[16 + i], 0xff);
  EXPECT_EQ(r[32], 2);         // state Running
  EXPECT_EQ(r[33], 2);         // mode Hybrid
  EXPECT_EQ(r[40 + 7], 0x80);  // axis 0 word 0: -0.0
  const std::uint8_t* axis1 = r + 40 + 18 * 8;
  EXPECT_EQ(axis1[16 * 8 + 7], 0x40);  // theta[2] = 2.0
  const std::uint8_t flags[] = {1, 3, 1, 0, 0, 0, 0, 0};
  EXPECT_EQ(0, std::memcmp(axis1 + 17 * 8, flags, 8));
}

TEST(TrialStoreCodec, RejectsMalformedBatchesAndLeavesTheOutputAlone) {
  const auto samples = syntheticSamples(0, 3);
  std::vector<std::uint8_t> good;
  encodeSampleBatch(samples, good);
  const auto rejects = [](std::vector<std::uint8_t> bytes, const char* expect) {
    std::vector<EngineSample> out(2);
    const auto err = decodeSampleBatch(bytes, out);
    EXPECT_EQ(out.size(), 2u);
    if (!err) return ::testing::AssertionFailure() << "accepted";
    if (err->find(expect) == std::string::npos) return ::testing::AssertionFailure() << *err;
    return ::testing::AssertionSuccess();
  };
  EXPECT_TRUE(rejects({good.begin(), good.begin() + 10}, "shorter"));
  auto bad = good;
  bad[0] = 'X';
  EXPECT_TRUE(rejects(bad, "magic"));
  bad = good;
  bad[4] = 9;
  EXPECT_TRUE(rejects(bad, "format version 9"));
  bad = good;
  bad[6] = 3;
  EXPECT_TRUE(rejects(bad, "3 joints"));
  EXPECT_TRUE(rejects({good.begin(), good.end() - 1}, "announces 3 samples"));
  bad = good;
  bad[16 + 2 * 328 + 32] = 7;  // third sample's state
  EXPECT_TRUE(rejects(bad, "sample 2"));
  bad = good;
  bad[16 + 40 + 17 * 8 + 1] = 4;  // first sample, axis 0, active law
  EXPECT_TRUE(rejects(bad, "active-law"));
}

}  // namespace
}  // namespace rrf
