// The `music` statements (engine/score/bmn-text.md §3.1): parsed, checked with clear errors, and
// followed by the compiled timing (engine/motion/timing.hpp) so that bars, counts and key poses
// land where the recording has them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/motion/timing.hpp"
#include "engine/pipeline/pipeline.hpp"
#include "engine/score/parser.hpp"

namespace engine::motion {
namespace {

using ::testing::HasSubstr;

score::ParseResult run(const std::string& header) {
  return score::parse("bmn 1\ntempo 120 bpm\nmeter 3/4\n" + header +
                          "bar 1\nframe at 1\n  arms second\nbar 5\nframe at 2\n  arms fifth-en-haut\n",
                      "t.bmn");
}

Timing timing(const std::string& header) {
  const auto r = run(header);
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
  return r.ok() ? timing_of(*r.score) : Timing{};
}

// The one error of `header`: its line and column and a part of its message.
void one_error(const std::string& header, std::uint32_t line, std::uint32_t column,
               const std::string& fragment) {
  const auto r = run(header);
  ASSERT_EQ(r.errors.size(), 1u) << header;
  EXPECT_EQ(r.errors[0].pos.line, line) << r.errors[0].format();
  EXPECT_EQ(r.errors[0].pos.column, column) << r.errors[0].format();
  EXPECT_THAT(r.errors[0].message, HasSubstr(fragment)) << r.errors[0].format();
}

TEST(MusicTiming, WithoutMusicTheNotatedTempo) {
  const Timing t = timing("");
  EXPECT_DOUBLE_EQ(t.music_offset, 0.0);
  EXPECT_TRUE(t.points.empty());
  EXPECT_DOUBLE_EQ(t.time_of(2, 1.0), 1.5);
  EXPECT_DOUBLE_EQ(t.bpm_at(7.0), 120.0);
}

TEST(MusicTiming, AnOffsetMovesTheRecordingNotTheScore) {
  const Timing t = timing("music at 12.35\n");
  EXPECT_DOUBLE_EQ(t.music_offset, 12.35);
  EXPECT_DOUBLE_EQ(t.time_of(1, 1.0), 0.0);  // score time 0 = 12.35 s of the recording
  EXPECT_DOUBLE_EQ(t.time_of(3, 2.0), 3.5);  // the notated tempo throughout
}

TEST(MusicTiming, MarkersStretchTheScoreToTheRecording) {
  // bar 1 at 2 s of the recording; bar 3 at 6 s (6 beats in 4 s: 90 bpm); bar 4 count 2 at
  // 7.2 s (4 beats in 1.2 s: 200 bpm); after it the last segment's rate continues
  const Timing t = timing("music at 2\nmusic bar 3 at 6\nmusic bar 4 count 2 at 7.2\n");
  ASSERT_EQ(t.points.size(), 2u);
  EXPECT_DOUBLE_EQ(t.time_of(3, 1.0) + t.music_offset, 6.0);
  EXPECT_DOUBLE_EQ(t.time_of(4, 2.0) + t.music_offset, 7.2);
  EXPECT_DOUBLE_EQ(t.time_of(2, 1.0), 2.0);          // halfway along the first segment
  EXPECT_NEAR(t.time_of(3, 3.0), 4.0 + 0.6, 1e-12);  // 2 of the 4 beats of the second
  EXPECT_NEAR(t.time_of(5, 2.0), 5.2 + 0.9, 1e-12);  // 3 beats past the last marker at 200 bpm
  EXPECT_DOUBLE_EQ(t.bpm_at(1.0), 90.0);
  EXPECT_NEAR(t.bpm_at(7.0), 200.0, 1e-9);
  EXPECT_NEAR(t.bpm_at(20.0), 200.0, 1e-9);
  // beat_at and bar_count_at invert time_of, across the segments
  for (double beat : {0.0, 1.5, 6.0, 7.25, 10.0, 13.0}) {
    EXPECT_NEAR(t.beat_at(t.time_of_beat(beat)), beat, 1e-9) << beat;
    std::uint32_t bar = 0;
    double count = 0;
    t.bar_count_at(t.time_of_beat(beat), bar, count);
    EXPECT_NEAR((bar - 1) * 3.0 + count - 1.0, beat, 1e-9) << beat;
  }
}

TEST(MusicTiming, TheCompiledKeyPosesFollowTheMarkers) {
  pipeline::Result r = pipeline::run(*run("music at 1\nmusic bar 5 at 9\n").score);
  ASSERT_TRUE(r.ok());
  // bar 5 count 2 is one beat past the marker at the marked rate (12 beats in 8 s: 1.5 s a beat)
  const auto& keys = r.motion->dancer(0).keys;
  ASSERT_EQ(keys.size(), 2u);
  EXPECT_DOUBLE_EQ(keys[0].time, 0.0);
  EXPECT_DOUBLE_EQ(keys[1].time, 8.0 + 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.motion->duration(), keys[1].time);
}

TEST(MusicTiming, BadMarkersAreClearErrors) {
  one_error("music at -1\n", 4, 10, "music offset");
  one_error("music at 1\nmusic at 2\n", 5, 1, "second \"music\"");
  one_error("music 12\n", 4, 7, "\"at\"");
  one_error("music bar 3 at\n", 4, 15, "music time");
  one_error("music bar 2 count 4 at 5\n", 4, 19, "count 4 of a music marker is out of range");
  one_error("music at 5\nmusic bar 1 at 6\n", 5, 1,
            "the music marker at bar 1 count 1 is not after bar 1 count 1");
  one_error("music bar 3 at 9\nmusic bar 2 at 10\n", 5, 1,
            "the music marker at bar 2 count 1 is not after bar 3 count 1 (at 9 s, line 4)");
  one_error("music at 5\nmusic bar 2 at 4\n", 5, 16, "is not later in the recording");
  one_error("music bar 2 at 0.1\n", 4, 16, "makes the tempo since bar 1 count 1");
  one_error("music bar 2 at 5 s\n", 4, 18, "unexpected \"s\"");
  // a marker after the first bar is a header statement out of place
  const auto late = score::parse("bmn 1\nbar 1\nframe at 1\n  arms second\nmusic at 1\n", "t.bmn");
  ASSERT_EQ(late.errors.size(), 1u);
  EXPECT_THAT(late.errors[0].message, HasSubstr("after the first bar"));
}

}  // namespace
}  // namespace engine::motion
