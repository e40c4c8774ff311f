#include "trial/store/unique_id.hpp"

#include <gtest/gtest.h>

#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "trial/store/sha256.hpp"

namespace rrf {
namespace {

bool isLowerHex(std::string_view s) {
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

TEST(RandomUid, IsThePrefixAndThirtyTwoLowerCaseHexDigits) {
  for (std::string_view prefix : {"tr-", "rig-", ""}) {
    const std::string uid = randomUid(prefix);
    ASSERT_EQ(uid.size(), prefix.size() + 32) << uid;
    EXPECT_EQ(uid.substr(0, prefix.size()), prefix);
    EXPECT_TRUE(isLowerHex(std::string_view(uid).substr(prefix.size()))) << uid;
  }
}

TEST(RandomUid, TenThousandAreDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 10000; ++i) seen.insert(randomUid("tr-"));
  EXPECT_EQ(seen.size(), 10000u);
}

TEST(RandomUid, DistinctAcrossThreads) {
  std::mutex m;
  std::set<std::string> seen;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      std::vector<std::string> mine;
      for (int i = 0; i < 2500; ++i) mine.push_back(randomUid("tr-"));
      const std::lock_guard lock(m);
      seen.insert(mine.begin(), mine.end());
    });
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(seen.size(), 10000u);
}

// The bits used when std::random_device fails are distinct too, even made in a tight loop (the
// clock may not advance between two of them).
TEST(RandomUid, FallbackBitsAreDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 10000; ++i) seen.insert(toHex(detail::fallbackUidBits()));
  EXPECT_EQ(seen.size(), 10000u);
}

}  // namespace
}  // namespace rrf
