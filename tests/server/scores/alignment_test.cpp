// The music statements replaced in a score's text (server/scores/alignment.hpp): where they go,
// what stays byte for byte, and which field a line is.
#include "server/scores/alignment.hpp"

#include <gtest/gtest.h>

#include <string>

#include "server/scores/compiled.hpp"

namespace server::scores {
namespace {

const std::string kScore =
    "bmn 1\r\n"
    "title \"Aligned\"\r\n"
    "music at 3   # the pickup\r\n"
    "tempo 60 bpm\r\n"
    "meter 4/4\r\n"
    "music bar 3 at 11\r\n"
    "\r\n"
    "bar 1\r\n"
    "frame at 1\r\n"
    "  feet first\r\n"
    "bar 4\r\n"
    "frame at 1\r\n"
    "  feet fifth right\r\n";

engine::score::Score parsed(const std::string& text) {
  const auto c = compile(text, "t.bmn");
  EXPECT_TRUE(c.compiled) << (c.errors.empty() ? "" : c.errors[0].message);
  return c.compiled ? c.compiled->score : engine::score::Score{};
}

TEST(Alignment, ReadsTheStatements) {
  const Alignment a = alignment_of(parsed(kScore));
  EXPECT_EQ(a.offset, 3.0);
  ASSERT_EQ(a.markers.size(), 1u);
  EXPECT_EQ(a.markers[0].bar, 3);
  EXPECT_EQ(a.markers[0].count, 1.0);
  EXPECT_EQ(a.markers[0].time, 11.0);
}

TEST(Alignment, ReplacesThemWhereTheFirstStoodKeepingEverythingElse) {
  Alignment a;
  a.offset = 0.1 + 0.2;  // no short decimal: written so that it reads back exactly
  a.markers = {{2, 2.5, 7.25}, {4, 1.0, 15.0}};
  const Rewritten r = with_alignment(kScore, parsed(kScore), a);
  EXPECT_EQ(r.text,
            "bmn 1\r\n"
            "title \"Aligned\"\r\n"
            "music at 0.30000000000000004\r\n"
            "music bar 2 count 2.5 at 7.25\r\n"
            "music bar 4 at 15\r\n"
            "tempo 60 bpm\r\n"
            "meter 4/4\r\n"
            "\r\n"
            "bar 1\r\n"
            "frame at 1\r\n"
            "  feet first\r\n"
            "bar 4\r\n"
            "frame at 1\r\n"
            "  feet fifth right\r\n");
  EXPECT_EQ(r.first_line, 3u);
  EXPECT_EQ(r.field_of_line(2), std::nullopt);
  EXPECT_EQ(r.field_of_line(3), "/offset");
  EXPECT_EQ(r.field_of_line(4), "/markers/0");
  EXPECT_EQ(r.field_of_line(5), "/markers/1");
  EXPECT_EQ(r.field_of_line(6), std::nullopt);
  const Alignment back = alignment_of(parsed(r.text));
  EXPECT_EQ(back.offset, a.offset);
  ASSERT_EQ(back.markers.size(), 2u);
  EXPECT_EQ(back.markers[0].count, 2.5);
  EXPECT_EQ(back.markers[1].time, 15.0);
}

TEST(Alignment, WithoutStatementsTheyGoBeforeTheTimelineAndNoneIsNothing) {
  const std::string plain = "bmn 1\ntempo 60 bpm\n\nbar 1\nframe at 1\n  feet first\n";
  const Rewritten r = with_alignment(plain, parsed(plain), Alignment{2.0, {}});
  EXPECT_EQ(r.text, "bmn 1\ntempo 60 bpm\n\nmusic at 2\nbar 1\nframe at 1\n  feet first\n");
  EXPECT_EQ(r.field_of_line(4), "/offset");
  // offset 0 and no markers: the format's default, no statement (the score's own are removed)
  EXPECT_EQ(with_alignment(r.text, parsed(r.text), Alignment{}).text, plain);
  EXPECT_EQ(with_alignment(kScore, parsed(kScore), Alignment{}).statements, 0u);
}

}  // namespace
}  // namespace server::scores
