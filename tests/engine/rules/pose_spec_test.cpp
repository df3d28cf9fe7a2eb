// engine/rules/pose_spec.hpp: what persists from frame to frame.
#include "engine/rules/pose_spec.hpp"

#include <gtest/gtest.h>

#include "engine/score/parser.hpp"

namespace engine::rules {
namespace {

using score::Extremity;

std::vector<std::vector<KeyFrameSpec>> specs_of(const std::string& text, score::Score& keep) {
  auto r = score::parse(text, "t.bmn");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
  keep = *r.score;
  return accumulate(keep, preset(keep.header.style));
}

TEST(PoseSpec, TheFirstFrameStartsFromFirstPositionAndFifthEnBas) {
  const PoseSpec rest = rest_spec(preset(score::Style::cecchetti));
  ASSERT_TRUE(rest.feet.has_value());
  EXPECT_EQ(rest.feet->position, score::FeetPosition::first);
  const ArmTarget bas = arm_target(preset(score::Style::cecchetti),
                                   score::ArmPosition::fifth_en_bas, score::Side::right,
                                   score::Side::right);
  EXPECT_DOUBLE_EQ(rest.ext[ext_index(Extremity::right_hand)].point.height, bas.point.height);
  EXPECT_EQ(rest.head.turn, 0.0f);
}

TEST(PoseSpec, WhatAFrameDoesNotMentionKeepsItsValue) {
  score::Score s;
  const auto d = specs_of(
      "bmn 1\nbar 1\nframe at 1\n  arms second\n  head turn left 0.5\n  effort time 1\n"
      "frame at 2\n  feet fifth right\n",
      s);
  ASSERT_EQ(d.size(), 1u);
  ASSERT_EQ(d[0].size(), 2u);
  const PoseSpec& b = d[0][1].spec;
  EXPECT_FLOAT_EQ(b.head.turn, 0.5f);
  EXPECT_FLOAT_EQ(b.effort.time, 1.0f);
  EXPECT_DOUBLE_EQ(b.ext[ext_index(Extremity::left_hand)].point.width,
                   d[0][0].spec.ext[ext_index(Extremity::left_hand)].point.width);
  EXPECT_EQ(b.feet->position, score::FeetPosition::fifth);
  EXPECT_EQ(b.frame_pos.line, 7u);
}

TEST(PoseSpec, PlieReleveElevationTurnAndPathBelongToTheirFrameOnly) {
  score::Score s;
  const auto d = specs_of(
      "bmn 1\nbar 1\nframe at 1\n  plie demi\n  turn 2 left\n  path right-hand via 4 1 front\n"
      "frame at 2\n  releve full\nframe at 3\n  elevation 20\nframe at 4\n  arms second\n",
      s);
  const auto& k = d[0];
  EXPECT_TRUE(k[0].spec.plie.has_value());
  EXPECT_EQ(k[0].spec.turns, 2u);
  EXPECT_TRUE(k[0].spec.via[ext_index(Extremity::right_hand)].has_value());
  EXPECT_FALSE(k[1].spec.plie.has_value());
  EXPECT_EQ(k[1].spec.turns, 0u);
  EXPECT_FALSE(k[1].spec.via[ext_index(Extremity::right_hand)].has_value());
  EXPECT_TRUE(k[1].spec.releve.has_value());
  EXPECT_FALSE(k[2].spec.releve.has_value());
  EXPECT_FLOAT_EQ(k[2].spec.elevation_m, 0.2f);
  EXPECT_FLOAT_EQ(k[3].spec.elevation_m, 0.0f);
}

TEST(PoseSpec, ABendIsClearedWhenItsLimbIsPlacedAgain) {
  score::Score s;
  const auto d = specs_of(
      "bmn 1\nbar 1\nframe at 1\n  right-elbow 4 0.5 front\n  right-hand 4 0.2 front\n"
      "frame at 2\n  left-hand 3 0.5 front\nframe at 3\n  right-hand 3 0.8 front\n",
      s);
  EXPECT_TRUE(d[0][0].spec.ext[ext_index(Extremity::right_hand)].bend.has_value());
  EXPECT_TRUE(d[0][1].spec.ext[ext_index(Extremity::right_hand)].bend.has_value());
  EXPECT_FALSE(d[0][2].spec.ext[ext_index(Extremity::right_hand)].bend.has_value());
}

TEST(PoseSpec, AnExplicitFootEndsTheNamedPositionForThatFootOnly) {
  score::Score s;
  const auto d = specs_of(
      "bmn 1\nbar 1\nframe at 1\n  feet fifth right\nframe at 2\n  right-foot 1 0.6 level touch\n"
      "frame at 3\n  left-foot 1 0 level support\n",
      s);
  EXPECT_TRUE(d[0][1].spec.feet.has_value());
  EXPECT_TRUE(d[0][1].spec.ext[ext_index(Extremity::left_foot)].from_named_feet);
  EXPECT_FALSE(d[0][1].spec.ext[ext_index(Extremity::right_foot)].from_named_feet);
  EXPECT_FALSE(d[0][2].spec.feet.has_value());
}

TEST(PoseSpec, ACentreSignReplacesAllThreeRotationsOfItsPart) {
  score::Score s;
  const auto d = specs_of(
      "bmn 1\nbar 1\nframe at 1\n  head turn left 0.5, tilt right 0.2\nframe at 2\n"
      "  head bend back 0.3\nframe at 3\n  square\n",
      s);
  EXPECT_FLOAT_EQ(d[0][0].spec.head.turn, 0.5f);
  EXPECT_FLOAT_EQ(d[0][0].spec.head.tilt, -0.2f);  // right is negative
  EXPECT_FLOAT_EQ(d[0][1].spec.head.turn, 0.0f);
  EXPECT_FLOAT_EQ(d[0][1].spec.head.bend, -0.3f);  // back is negative
  EXPECT_FLOAT_EQ(d[0][2].spec.head.bend, 0.0f);
}

TEST(PoseSpec, EachDancerAccumulatesSeparately) {
  score::Score s;
  const auto d = specs_of(
      "bmn 1\ndancer A\ndancer B\nbar 1\nframe A at 1\n  arms second\nframe B at 2\n"
      "  head turn left\nframe A at 3\n  feet fifth right\n",
      s);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].size(), 2u);
  EXPECT_EQ(d[1].size(), 1u);
  EXPECT_FLOAT_EQ(d[0][1].spec.head.turn, 0.0f);  // B's head is not A's
  EXPECT_GT(d[1][0].spec.head.turn, 0.0f);        // the preset's default amount
}

TEST(PoseSpec, SettingsComeFromTheHeaderThePresetOrTheOverride) {
  auto r = score::parse("bmn 1\nstyle rad\nrounded 140\nbar 1\nframe at 1\n  arms second\n", "t");
  ASSERT_TRUE(r.ok());
  const Settings a = settings_for(*r.score);
  EXPECT_FLOAT_EQ(a.turnout_deg, 80.0f);  // RAD's default
  EXPECT_FLOAT_EQ(a.rounded_deg, 140.0f);
  EXPECT_FLOAT_EQ(settings_for(*r.score, 30.0f).turnout_deg, 30.0f);
}

}  // namespace
}  // namespace engine::rules
