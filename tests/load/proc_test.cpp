#include "tests/load/proc.hpp"

#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <vector>

namespace load {
namespace {

TEST(Proc, ThisProcessHasMemoryAndThreads) {
  const auto s = sample_process(0);
  ASSERT_TRUE(s.has_value());
  EXPECT_GT(s->rss_kib, 0);
  EXPECT_GE(s->hwm_kib, s->rss_kib);
  EXPECT_GE(s->threads, 1);
}

TEST(Proc, CpuTimeGrowsWithWork) {
  const auto before = sample_process(static_cast<int>(getpid()));
  ASSERT_TRUE(before.has_value());
  volatile double x = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(300);
  while (std::chrono::steady_clock::now() < until) x = x + 1.0;
  const auto after = sample_process(static_cast<int>(getpid()));
  ASSERT_TRUE(after.has_value());
  EXPECT_GT(after->cpu_seconds, before->cpu_seconds);
}

TEST(Proc, ResidentMemoryGrowsWhenPagesAreTouched) {
  const auto before = sample_process(0);
  std::vector<char> block(64u << 20, 1);  // 64 MiB, written
  const auto after = sample_process(0);
  ASSERT_TRUE(before && after);
  EXPECT_GT(after->rss_kib - before->rss_kib, 32 * 1024);
  EXPECT_EQ(block[12345], 1);
}

TEST(Proc, AnAbsentProcessIsNullopt) { EXPECT_FALSE(sample_process(1 << 29).has_value()); }

}  // namespace
}  // namespace load
