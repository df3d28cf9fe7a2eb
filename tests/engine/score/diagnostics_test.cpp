#include "engine/score/diagnostics.hpp"

#include <gtest/gtest.h>

namespace engine::score {
namespace {

TEST(Diagnostic, FormatIsGccStyle) {
  Diagnostic d;
  d.file = "scores/port.bmn";
  d.pos = {12, 7};
  d.message = "unknown foot contact \"demi-point\"";
  EXPECT_EQ(d.format(), "scores/port.bmn:12:7: error: unknown foot contact \"demi-point\"");
  d.severity = Severity::warning;
  EXPECT_EQ(d.format(), "scores/port.bmn:12:7: warning: unknown foot contact \"demi-point\"");
}

TEST(ClosestMatch, SuggestsAOneLetterSlip) {
  const std::vector<std::string> contacts{"support", "flat", "demi-pointe", "pointe", "touch"};
  EXPECT_EQ(closest_match("demi-point", contacts), "demi-pointe");
  EXPECT_EQ(closest_match("suport", contacts), "support");
  EXPECT_EQ(closest_match("tuch", contacts), "touch");
}

TEST(ClosestMatch, CountsASwapOfNeighboursAsOneEdit) {
  const std::vector<std::string> facings{"front", "back", "left", "right"};
  EXPECT_EQ(closest_match("fornt", facings), "front");
  EXPECT_EQ(closest_match("rigth", facings), "right");
}

TEST(ClosestMatch, IgnoresCase) {
  EXPECT_EQ(closest_match("PLIE", {"plie", "releve"}), "plie");
  EXPECT_EQ(closest_match("a", {"A", "B"}), "A");
}

TEST(ClosestMatch, PrefersTheNearest) {
  EXPECT_EQ(closest_match("fifth-en-hau", {"fifth-en-bas", "fifth-en-haut"}), "fifth-en-haut");
}

TEST(ClosestMatch, SaysNothingWhenNothingIsClose) {
  const std::vector<std::string> contacts{"support", "flat", "demi-pointe", "pointe", "touch"};
  EXPECT_EQ(closest_match("banana", contacts), "");
  EXPECT_EQ(closest_match("x", {"y", "z"}), "");  // replacing every letter is not a slip
  EXPECT_EQ(closest_match("", contacts), "");
  EXPECT_EQ(closest_match("anything", {}), "");
  EXPECT_EQ(closest_match(std::string(1000, 'a'), {std::string(1000, 'a')}), "");  // too long
}

}  // namespace
}  // namespace engine::score
