#include <gtest/gtest.h>

#include <cstddef>
#include <utility>

#include "plot/signal_buffer.hpp"

namespace rrf::gui {
namespace {

using Range = std::pair<std::size_t, std::size_t>;

SignalBuffer filled(std::size_t capacity, std::size_t n) {
  SignalBuffer b(capacity);
  for (std::size_t i = 0; i < n; ++i) b.append(static_cast<double>(i), 10.0 * static_cast<double>(i));
  return b;
}

TEST(SignalBuffer, StartsEmptyWithItsCapacity) {
  const SignalBuffer b(60'000);
  EXPECT_EQ(b.size(), 0u);
  EXPECT_TRUE(b.empty());
  EXPECT_EQ(b.capacity(), 60'000u);
  EXPECT_EQ(b.latestT(), 0.0);
  EXPECT_EQ(b.indexRange(0.0, 1.0), Range(0, 0));
  EXPECT_EQ(b.nearestIndex(3.0), 0u);
}

TEST(SignalBuffer, ZeroCapacityIsTakenAsOne) {
  SignalBuffer b(0);
  EXPECT_EQ(b.capacity(), 1u);
  b.append(1.0, 2.0);
  b.append(2.0, 3.0);
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b.t(0), 2.0);
  EXPECT_EQ(b.v(0), 3.0);
}

TEST(SignalBuffer, KeepsPointsInAppendOrderOldestFirst) {
  const SignalBuffer b = filled(10, 4);
  ASSERT_EQ(b.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(b.t(i), static_cast<double>(i));
    EXPECT_EQ(b.v(i), 10.0 * static_cast<double>(i));
  }
  EXPECT_EQ(b.latestT(), 3.0);
  EXPECT_EQ(b.earliestT(), 0.0);
}

TEST(SignalBuffer, OverwritesTheOldestWhenFull) {
  const SignalBuffer b = filled(5, 13);
  ASSERT_EQ(b.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(b.t(i), static_cast<double>(8 + i));
    EXPECT_EQ(b.v(i), 10.0 * static_cast<double>(8 + i));
  }
  EXPECT_EQ(b.earliestT(), 8.0);
  EXPECT_EQ(b.latestT(), 12.0);
}

TEST(SignalBuffer, IndexRangeIsHalfOpen) {
  const SignalBuffer b = filled(100, 10);          // t = 0..9
  EXPECT_EQ(b.indexRange(2.0, 5.0), Range(2, 5));  // t in [2, 5): 2, 3, 4
  EXPECT_EQ(b.indexRange(1.5, 5.5), Range(2, 6));  // 2..5
  EXPECT_EQ(b.indexRange(-3.0, 100.0), Range(0, 10));
  EXPECT_EQ(b.indexRange(20.0, 30.0), Range(10, 10));  // after the data: empty at the end
  EXPECT_EQ(b.indexRange(-9.0, -1.0), Range(0, 0));    // before the data: empty at the start
  EXPECT_EQ(b.indexRange(4.0, 4.0), Range(4, 4));      // empty range
  EXPECT_EQ(b.indexRange(6.0, 3.0), Range(6, 6));      // inverted: empty
}

TEST(SignalBuffer, IndexRangeWorksAcrossTheWrap) {
  const SignalBuffer b = filled(7, 20);  // t = 13..19, stored across the end of the ring
  EXPECT_EQ(b.indexRange(14.0, 18.0), Range(1, 5));
  EXPECT_EQ(b.t(1), 14.0);
  EXPECT_EQ(b.t(4), 17.0);
  EXPECT_EQ(b.indexRange(0.0, 13.0), Range(0, 0));  // overwritten points are gone
}

TEST(SignalBuffer, IndexRangeOfEqualTimes) {
  SignalBuffer b(10);
  for (double t : {1.0, 2.0, 2.0, 2.0, 3.0}) b.append(t, t);
  EXPECT_EQ(b.indexRange(2.0, 3.0), Range(1, 4));
  EXPECT_EQ(b.lowerBound(2.0), 1u);
  EXPECT_EQ(b.upperBound(2.0), 4u);
}

TEST(SignalBuffer, NearestIndex) {
  const SignalBuffer b = filled(100, 10);
  EXPECT_EQ(b.nearestIndex(-5.0), 0u);
  EXPECT_EQ(b.nearestIndex(3.2), 3u);
  EXPECT_EQ(b.nearestIndex(3.7), 4u);
  EXPECT_EQ(b.nearestIndex(3.5), 3u);  // a tie: the earlier
  EXPECT_EQ(b.nearestIndex(50.0), 9u);
}

TEST(SignalBuffer, ClearEmptiesAndTheRingRefillsFromTheStart) {
  SignalBuffer b = filled(5, 8);
  b.clear();
  EXPECT_EQ(b.size(), 0u);
  EXPECT_EQ(b.capacity(), 5u);
  b.append(100.0, 1.0);
  b.append(101.0, 2.0);
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b.t(0), 100.0);
  EXPECT_EQ(b.v(1), 2.0);
  EXPECT_EQ(b.indexRange(100.0, 102.0), Range(0, 2));
}

}  // namespace
}  // namespace rrf::gui
