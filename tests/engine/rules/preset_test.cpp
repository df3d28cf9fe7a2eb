// engine/rules/preset.hpp: the three schools and the named arm positions.
#include "engine/rules/preset.hpp"

#include <gtest/gtest.h>

namespace engine::rules {
namespace {

using score::ArmPosition;
using score::Side;

TEST(Preset, CecchettiIsTheSeedPapersMethod) {
  const Preset& p = preset(score::Style::cecchetti);
  EXPECT_EQ(p.name, "cecchetti");
  EXPECT_FLOAT_EQ(p.rounded_deg, 154.0f);
  EXPECT_FLOAT_EQ(p.turnout_deg, 90.0f);
  EXPECT_NEAR(p.hip_turnout_share + p.tibia_turnout_share + p.foot_turnout_share, 1.0f, 1e-6f);
  EXPECT_GT(p.hip_turnout_share, 0.5f);  // turnout is carried mostly by the hip
}

TEST(Preset, TheSchoolsDifferInCurvatureTurnoutAndWhereTheArmsGo) {
  const Preset& c = preset(score::Style::cecchetti);
  const Preset& v = preset(score::Style::vaganova);
  const Preset& r = preset(score::Style::rad);
  EXPECT_GT(v.rounded_deg, c.rounded_deg);
  EXPECT_LT(r.rounded_deg, c.rounded_deg);
  EXPECT_LT(r.turnout_deg, c.turnout_deg);
  const auto cs = arm_target(c, ArmPosition::second, Side::right, Side::right).point;
  const auto vs = arm_target(v, ArmPosition::second, Side::right, Side::right).point;
  EXPECT_GT(vs.height, cs.height);
}

TEST(Preset, AsymmetricPositionsFollowTheirSide) {
  const Preset& p = preset(score::Style::cecchetti);
  const auto avant = arm_target(p, ArmPosition::fifth_en_avant, Side::right, Side::right);
  const auto second = arm_target(p, ArmPosition::second, Side::right, Side::right);
  // fourth en avant right: the right arm in fifth en avant, the left in second
  const auto r = arm_target(p, ArmPosition::fourth_en_avant, Side::right, Side::right);
  const auto l = arm_target(p, ArmPosition::fourth_en_avant, Side::right, Side::left);
  EXPECT_DOUBLE_EQ(r.point.height, avant.point.height);
  EXPECT_DOUBLE_EQ(l.point.height, second.point.height);
  // and with the side left, the other way round
  EXPECT_DOUBLE_EQ(arm_target(p, ArmPosition::fourth_en_avant, Side::left, Side::left).point.height,
                   avant.point.height);
}

TEST(Preset, ArabesqueArmsAreStraightAndEveryOtherPositionRounded) {
  const Preset& p = preset(score::Style::cecchetti);
  for (int i = 0; i < 12; ++i) {
    const auto pos = static_cast<ArmPosition>(i);
    const bool arabesque = pos == ArmPosition::first_arabesque ||
                           pos == ArmPosition::second_arabesque ||
                           pos == ArmPosition::third_arabesque;
    for (Side arm : {Side::right, Side::left}) {
      const ArmTarget t = arm_target(p, pos, Side::right, arm);
      EXPECT_EQ(t.shape == ArmShape::straight, arabesque) << i;
      EXPECT_GE(t.point.height, 1.0);
      EXPECT_LE(t.point.height, 6.0);
    }
  }
}

}  // namespace
}  // namespace engine::rules
