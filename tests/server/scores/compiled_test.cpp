// A compiled score revision (server/scores/compiled.hpp): the size estimate the service's cache
// is bounded by, measured against the heap a compile really keeps, and the bar limit.
#include "server/scores/compiled.hpp"

#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdio>
#include <string>
#include <tuple>

#include "tests/server/support/sanitizer.hpp"

namespace {

// `varied`: every frame a pose of its own (the head's turn changes), so nothing is shared
// between transitions; else four arm positions repeat.
std::string many_frames(int bars, int dancers, bool varied) {
  std::string s = "bmn 1\ntitle \"Big\"\ntempo 120 bpm\nmeter 4/4\n";
  for (int d = 0; d < dancers; ++d) s += "dancer D" + std::to_string(d) + "\n";
  const char* arms[] = {"fifth-en-bas", "first", "second", "fifth-en-haut"};
  for (int b = 1; b <= bars; ++b) {
    s += "bar " + std::to_string(b) + "\n";
    for (int c = 1; c <= 4; ++c)
      for (int d = 0; d < dancers; ++d)
        s += "frame D" + std::to_string(d) + " at " + std::to_string(c) + "\n  feet first\n  arms " +
             arms[(b + c + d) % 4] + "\n" +
             (varied ? "  head turn left 0." + std::to_string(100 + (b * 4 + c) % 800) + "\n" : "");
  }
  return s;
}

std::size_t heap_in_use() { return mallinfo2().uordblks; }

TEST(Compiled, TheSizeEstimateIsWithinAFactorOfTwoOfTheHeapItKeeps) {
#if ARABESQUE_TEST_ASAN
  GTEST_SKIP() << "AddressSanitizer's allocator does not report mallinfo2";
#endif
  for (const auto& [bars, dancers, varied] :
       {std::tuple{50, 1, false}, std::tuple{100, 4, false}, std::tuple{100, 2, true}}) {
    const std::string text = many_frames(bars, dancers, varied);
    const std::size_t before = heap_in_use();
    auto result = server::scores::compile(text, "big.bmn");
    ASSERT_TRUE(result.compiled) << (result.errors.empty() ? "" : result.errors[0].message);
    const std::size_t kept = heap_in_use() - before;
    const double ratio = static_cast<double>(result.compiled->bytes) / static_cast<double>(kept);
    const std::string what = std::to_string(bars) + " bars x " + std::to_string(dancers) +
                             (varied ? " varied" : " repeated") + ": estimate " +
                             std::to_string(result.compiled->bytes) + ", heap " +
                             std::to_string(kept);
    EXPECT_GT(ratio, 0.5) << what;
    EXPECT_LT(ratio, 2.0) << what;
    std::printf("%s\n", what.c_str());
  }
}

TEST(Compiled, AScorePastTheBarLimitIsAnErrorAtItsFrame) {
  const std::string text = "bmn 1\ndancer A\nbar 1\nframe A at 1\n  feet first\nbar " +
                           std::to_string(server::scores::kMaxBars + 1) +
                           "\nframe A at 1\n  feet first\n";
  const auto r = server::scores::compile(text, "long.bmn");
  EXPECT_FALSE(r.compiled);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].pos.line, 7u);  // the frame that reaches past the limit
  EXPECT_NE(r.errors[0].message.find("at most 10000 bars"), std::string::npos) << r.errors[0].message;
}

TEST(Compiled, TheTimelinesBarsFollowTheMusicMarkers) {
  // 4/4 at 60 bpm: 4 s a bar as notated; the recording has bar 3 at 2 + 6 s (3 s a bar)
  const std::string text =
      "bmn 1\ntempo 60 bpm\nmusic at 2\nmusic bar 3 at 8\nbar 1\nframe at 1\n  feet first\n"
      "bar 4\nframe at 3\n  feet first\n";
  const auto r = server::scores::compile(text, "music.bmn");
  ASSERT_TRUE(r.compiled) << (r.errors.empty() ? "" : r.errors[0].message);
  const auto& tl = r.compiled->timeline;
  EXPECT_DOUBLE_EQ(tl.music_offset, 2.0);
  ASSERT_EQ(tl.bars.size(), 4u);
  for (int b = 0; b < 4; ++b) {
    EXPECT_DOUBLE_EQ(tl.bars[b].start, 3.0 * b) << b;
    EXPECT_DOUBLE_EQ(tl.bars[b].duration, 3.0) << b;
  }
  EXPECT_DOUBLE_EQ(tl.duration, 9.0 + 1.5);  // bar 4 count 3
}

}  // namespace
