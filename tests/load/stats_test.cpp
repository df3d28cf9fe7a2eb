#include "tests/load/stats.hpp"

#include <gtest/gtest.h>

namespace load {
namespace {

TEST(Histogram, EmptyIsZero) {
  Histogram h;
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.quantile(0.5), 0);
  EXPECT_EQ(h.max(), 0);
}

TEST(Histogram, QuantilesAtBucketResolution) {
  Histogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 100);  // 0.1 ms .. 100 ms, uniform
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.5)), 50'000.0, Histogram::kBucketUs + 100);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.99)), 99'000.0, Histogram::kBucketUs + 100);
  EXPECT_EQ(h.quantile(1.0), 100'000);
  EXPECT_EQ(h.max(), 100'000);
  EXPECT_NEAR(h.mean(), 50'050.0, 1e-6);
}

TEST(Histogram, OverflowKeepsTheExactMaximumAndNegativesCountAsZero) {
  Histogram h;
  h.add(-5);
  h.add(5'000'000);  // past the span
  EXPECT_EQ(h.quantile(0.0), Histogram::kBucketUs);  // the 0 sample's bucket bound
  EXPECT_EQ(h.quantile(0.99), 5'000'000);
  EXPECT_EQ(h.max(), 5'000'000);
}

TEST(Histogram, MergeAddsCounts) {
  Histogram a, b;
  a.add(1000);
  b.add(3000);
  b.add(3000);
  a.merge(b);
  EXPECT_EQ(a.count(), 3u);
  EXPECT_EQ(a.max(), 3000);
  EXPECT_EQ(a.quantile(0.5), 3000);
}

TEST(SocketFrames, CountsGapsAndProduced) {
  SocketFrames f;
  EXPECT_EQ(f.produced(), 0u);
  EXPECT_EQ(f.add(10, 0, 100), 0u);
  EXPECT_EQ(f.add(11, 16'667, 100), 0u);
  EXPECT_EQ(f.add(14, 66'667, 100), 2u);  // 12 and 13 never came
  EXPECT_EQ(f.received, 3u);
  EXPECT_EQ(f.gaps, 2u);
  EXPECT_EQ(f.bytes, 300u);
  EXPECT_EQ(f.produced(), 5u);
}

TEST(SocketFrames, RateFromIndexAndArrivalSpans) {
  SocketFrames f;
  for (std::uint32_t i = 0; i <= 60; ++i) f.add(i, static_cast<std::int64_t>(i) * 16'667, 1);
  EXPECT_NEAR(f.rate_hz(), 60.0, 0.01);
  SocketFrames one;
  one.add(7, 0, 1);
  EXPECT_EQ(one.rate_hz(), 0.0);
}

TEST(SocketFrames, IndexWrapsAt2To32) {
  SocketFrames f;
  f.add(0xFFFFFFFFu, 0, 1);
  EXPECT_EQ(f.add(1, 33'333, 1), 1u);  // 0 was skipped
  EXPECT_EQ(f.produced(), 3u);
}

}  // namespace
}  // namespace load
