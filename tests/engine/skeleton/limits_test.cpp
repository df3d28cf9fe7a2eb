// engine/skeleton/limits.hpp: swing-twist limits, the two profiles, mirrored right side.
#include "engine/skeleton/limits.hpp"

#include <gtest/gtest.h>

#include <random>

namespace engine::skeleton {
namespace {

using J = JointId;

const Limits& ballet() {
  static const Limits l = make_limits(default_dancer(), Profile::ballet);
  return l;
}
const Limits& general() {
  static const Limits l = make_limits(default_dancer(), Profile::general);
  return l;
}

// The angle of the rotation between two orientations, in degrees (atan2: exact near zero).
float angle_between(const glm::quat& a, const glm::quat& b) {
  const glm::quat d = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  const float v = glm::length(glm::vec3(d.x, d.y, d.z));
  return 2.0f * std::atan2(v, std::abs(d.w)) * 180.0f / 3.14159265f;
}

TEST(Limits, DecomposeThenComposeIsTheIdentityInsideTheRange) {
  std::mt19937 rng(7);
  for (J j : {J::leftUpperLeg, J::rightUpperLeg, J::leftUpperArm, J::rightLowerArm, J::leftFoot,
              J::spine, J::head, J::rightIndexProximal}) {
    const JointLimit& l = ballet()[j];
    std::uniform_real_distribution<float> a(l.swing_a.min, l.swing_a.max);
    std::uniform_real_distribution<float> b(l.swing_b.min, l.swing_b.max);
    std::uniform_real_distribution<float> t(l.twist.min, l.twist.max);
    for (int i = 0; i < 200; ++i) {
      const SwingTwist st{a(rng), b(rng), t(rng)};
      const glm::quat q = compose(l, st);
      const SwingTwist back = decompose(l, q);
      EXPECT_NEAR(back.swing_a, st.swing_a, 0.05f) << name(j);
      EXPECT_NEAR(back.swing_b, st.swing_b, 0.05f) << name(j);
      EXPECT_NEAR(back.twist, st.twist, 0.05f) << name(j);
      const ClampResult c = clamp(l, q);
      EXPECT_FALSE(c.clamped) << name(j);
      EXPECT_LT(angle_between(c.q, q), 0.01f);
    }
  }
}

TEST(Limits, ClampBringsARotationBackToTheBoundary) {
  const JointLimit& knee = ballet()[J::leftLowerLeg];
  // a knee bent backwards 30 degrees (hyperextension far past the ballet profile's -10)
  const glm::quat bad = compose(knee, SwingTwist{-30.0f, 0.0f, 0.0f});
  const ClampResult c = clamp(knee, bad);
  EXPECT_TRUE(c.clamped);
  EXPECT_NEAR(c.excess_deg, 20.0f, 0.1f);
  EXPECT_NEAR(decompose(knee, c.q).swing_a, knee.swing_a.min, 0.05f);
}

TEST(Limits, TheRightSideMirrorsTheLeft) {
  // a rotation of the left joint and its mirror image on the right decompose alike
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (J left : {J::leftUpperLeg, J::leftFoot, J::leftUpperArm, J::leftHand, J::leftThumbProximal}) {
    const J right = mirror(left);
    for (int i = 0; i < 100; ++i) {
      const glm::quat q = glm::normalize(glm::quat(1.0f + std::abs(u(rng)), u(rng), u(rng), u(rng)));
      const glm::quat m(q.w, q.x, -q.y, -q.z);  // reflection through x = 0
      const SwingTwist a = decompose(ballet()[left], q);
      const SwingTwist b = decompose(ballet()[right], m);
      EXPECT_NEAR(a.swing_a, b.swing_a, 0.05f) << name(left);
      EXPECT_NEAR(a.swing_b, b.swing_b, 0.05f) << name(left);
      EXPECT_NEAR(a.twist, b.twist, 0.05f) << name(left);
    }
  }
}

TEST(Limits, TheBalletProfileAllowsTurnoutAndPointeThatTheGeneralOneDoesNot) {
  // hip external rotation (left: negative twist)
  EXPECT_LE(ballet()[J::leftUpperLeg].twist.min, -70.0f);
  EXPECT_GT(general()[J::leftUpperLeg].twist.min, -50.0f);
  // ankle plantar flexion for a pointed foot
  EXPECT_GE(ballet()[J::leftFoot].swing_a.max, 90.0f);
  EXPECT_LE(general()[J::leftFoot].swing_a.max, 55.0f);
  // toes extended for a high demi-pointe
  EXPECT_LE(ballet()[J::leftToes].swing_a.min, -85.0f);
  // a 60-degree turnout at the hip is legal in ballet, clamped in the general profile
  const glm::quat turned = compose(ballet()[J::leftUpperLeg], SwingTwist{0, 0, -60});
  EXPECT_FALSE(clamp(ballet()[J::leftUpperLeg], turned).clamped);
  EXPECT_TRUE(clamp(general()[J::leftUpperLeg], turned).clamped);
}

TEST(Limits, TheRootIsFreeAndEveryOtherJointIsLimited) {
  EXPECT_FALSE(ballet()[J::hips].limited);
  for (std::size_t i = 1; i < kJointCount; ++i) {
    const JointLimit& l = ballet().joint[i];
    EXPECT_TRUE(l.limited);
    EXPECT_LE(l.swing_a.min, l.swing_a.max);
    EXPECT_NEAR(glm::length(l.twist_axis), 1.0f, 1e-4f);
    EXPECT_NEAR(glm::dot(l.twist_axis, l.swing_a_axis), 0.0f, 1e-4f);
    EXPECT_FALSE(l.dof.empty()) << name(static_cast<J>(i));
  }
}

TEST(Limits, AxesFollowTheAvatarsBones) {
  // an A-pose avatar: the arm hangs 45 degrees down; its twist axis follows the bone
  Skeleton s = default_dancer();
  const float len = glm::length(s.offset[index(J::leftLowerArm)]);
  s.offset[index(J::leftLowerArm)] = glm::vec3(len * 0.7071f, -len * 0.7071f, 0.0f);
  const Limits l = make_limits(s, Profile::ballet);
  EXPECT_NEAR(l[J::leftUpperArm].twist_axis.y, -0.7071f, 1e-3f);
}

}  // namespace
}  // namespace engine::skeleton
