// engine/motion/timing.hpp: bars and counts to seconds, tempo words to beats per minute.
#include "engine/motion/timing.hpp"

#include <gtest/gtest.h>

#include "engine/score/parser.hpp"

namespace engine::motion {
namespace {

score::Score parse(const std::string& header) {
  auto r = score::parse("bmn 1\n" + header + "bar 1\nframe at 1\n  arms second\n", "t.bmn");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
  return r.ok() ? *r.score : score::Score{};
}

TEST(Timing, BarsAndCountsToSeconds) {
  const Timing t = timing_of(parse("tempo 120 bpm\nmeter 3/4\n"));
  EXPECT_DOUBLE_EQ(t.bpm, 120.0);
  EXPECT_EQ(t.counts_per_bar, 3u);
  EXPECT_DOUBLE_EQ(t.seconds_per_count(), 0.5);
  EXPECT_DOUBLE_EQ(t.time_of(1, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(t.time_of(1, 2.5), 0.75);  // the "and" of 2
  EXPECT_DOUBLE_EQ(t.time_of(2, 1.0), 1.5);   // one full 3/4 bar
  EXPECT_DOUBLE_EQ(t.time_of(7, 3.0), 6 * 1.5 + 1.0);
}

TEST(Timing, DefaultsAreModerateFourFour) {
  const Timing t = timing_of(parse(""));
  EXPECT_DOUBLE_EQ(t.bpm, bpm_of(score::TempoWord::moderate));
  EXPECT_EQ(t.counts_per_bar, 4u);
}

TEST(Timing, TempoWordsAreOrderedAndParsed) {
  using W = score::TempoWord;
  const W latin[] = {W::grave,   W::largo,     W::lento,      W::larghetto,  W::adagio,
                     W::andante, W::andantino, W::moderato,   W::allegretto, W::allegro,
                     W::vivace,  W::presto,    W::prestissimo};
  for (std::size_t i = 1; i < std::size(latin); ++i)
    EXPECT_LT(bpm_of(latin[i - 1]), bpm_of(latin[i])) << static_cast<int>(latin[i]);
  EXPECT_LT(bpm_of(W::slow), bpm_of(W::moderate));
  EXPECT_LT(bpm_of(W::moderate), bpm_of(W::fast));
  EXPECT_DOUBLE_EQ(timing_of(parse("tempo adagio\n")).bpm, bpm_of(W::adagio));
  EXPECT_DOUBLE_EQ(timing_of(parse("tempo fast\n")).bpm, bpm_of(W::fast));
}

TEST(Timing, BarCountAtInvertsTimeOf) {
  const Timing t = timing_of(parse("tempo 66 bpm\nmeter 3/4\n"));
  for (std::uint32_t bar = 1; bar < 20; bar += 3) {
    for (double count : {1.0, 1.5, 2.0, 2.33, 3.0, 3.75}) {
      std::uint32_t b = 0;
      double c = 0.0;
      t.bar_count_at(t.time_of(bar, count), b, c);
      EXPECT_EQ(b, bar);
      EXPECT_NEAR(c, count, 1e-9);
    }
  }
  std::uint32_t b = 0;
  double c = 0.0;
  t.bar_count_at(-1.0, b, c);  // before the start: bar 1 count 1
  EXPECT_EQ(b, 1u);
  EXPECT_DOUBLE_EQ(c, 1.0);
}

// Playback at a tempo factor f samples score time f x elapsed: the timing itself never changes,
// and doubling the tempo in the score halves every time.
TEST(Timing, TempoScalesTimesInversely) {
  const Timing slow = timing_of(parse("tempo 60 bpm\n"));
  const Timing fast = timing_of(parse("tempo 120 bpm\n"));
  for (std::uint32_t bar = 1; bar < 5; ++bar)
    EXPECT_DOUBLE_EQ(slow.time_of(bar, 2.5), 2.0 * fast.time_of(bar, 2.5));
}

}  // namespace
}  // namespace engine::motion
