#include "engine/skeleton/skeleton.hpp"

#include <array>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace engine::skeleton {
namespace {

constexpr float kMm = 1e-3f;

JointId joint(std::size_t i) { return static_cast<JointId>(i); }

TEST(Skeleton, NamesRoundTripAndAreUnique) {
  std::set<std::string> seen;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::string_view n = name(joint(i));
    ASSERT_FALSE(n.empty());
    EXPECT_TRUE(seen.insert(std::string(n)).second) << n;
    const auto back = from_name(n);
    ASSERT_TRUE(back.has_value()) << n;
    EXPECT_EQ(index(*back), i);
  }
  EXPECT_FALSE(from_name("upperChest").has_value());
  EXPECT_FALSE(from_name("").has_value());
  EXPECT_FALSE(from_name("Hips").has_value());  // names are case-sensitive
}

TEST(Skeleton, ParentsPrecedeChildren) {
  EXPECT_EQ(parent(JointId::hips), kNoParent);
  for (std::size_t i = 1; i < kJointCount; ++i) {
    const std::int8_t p = parent(joint(i));
    ASSERT_GE(p, 0) << name(joint(i));
    EXPECT_LT(static_cast<std::size_t>(p), i) << name(joint(i));
  }
  EXPECT_EQ(parent(JointId::leftToes), static_cast<std::int8_t>(index(JointId::leftFoot)));
  EXPECT_EQ(parent(JointId::leftShoulder), static_cast<std::int8_t>(index(JointId::chest)));
}

TEST(Skeleton, MirrorIsAnInvolutionThatSwapsSides) {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const JointId j = joint(i);
    EXPECT_EQ(mirror(mirror(j)), j) << name(j);
    const std::string n(name(j));
    const std::string m(name(mirror(j)));
    if (n.rfind("left", 0) == 0) {
      EXPECT_EQ(m, "right" + n.substr(4));
    } else if (n.rfind("right", 0) == 0) {
      EXPECT_EQ(m, "left" + n.substr(5));
    } else {
      EXPECT_EQ(m, n);
    }
    EXPECT_EQ(is_finger(j), is_finger(mirror(j)));
  }
  EXPECT_EQ(arm(Side::left).hand, mirror(arm(Side::right).hand));
  EXPECT_EQ(leg(Side::left).toes, mirror(leg(Side::right).toes));
}

TEST(Skeleton, DefaultDancerMeasures) {
  const Skeleton s = default_dancer();
  EXPECT_EQ(s.source, "default");
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_TRUE(s.present[i]);
    EXPECT_FLOAT_EQ(s.bind_rotation[i].w, 1.0f);
  }
  const Measures m = measure(s);
  EXPECT_NEAR(m.height, 1.68f, kMm);
  EXPECT_NEAR(m.stave[1], 0.0f, kMm);
  for (int k = 2; k <= 6; ++k) EXPECT_GT(m.stave[k], m.stave[k - 1]) << "stave " << k;
  EXPECT_NEAR(m.stave[5], m.height, kMm);
  // Left and right are mirror images.
  EXPECT_NEAR(m.left_arm.upper, m.right_arm.upper, kMm);
  EXPECT_NEAR(m.left_arm.lower, m.right_arm.lower, kMm);
  EXPECT_NEAR(m.left_leg.reach(), m.right_leg.reach(), kMm);
  EXPECT_NEAR(m.left_arm.origin.x, -m.right_arm.origin.x, kMm);
  EXPECT_NEAR(m.left_arm.origin.y, m.right_arm.origin.y, kMm);
  EXPECT_GT(m.left_arm.origin.x, 0.0f);                  // left is +X
  EXPECT_NEAR(m.left_leg.upper, m.left_leg.lower, kMm);  // straight leg, no "S"
  const auto rest = rest_positions(s);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const glm::vec3 a = rest[i];
    const glm::vec3 b = rest[index(mirror(joint(i)))];
    EXPECT_NEAR(a.x, -b.x, kMm) << name(joint(i));
    EXPECT_NEAR(a.y, b.y, kMm) << name(joint(i));
    EXPECT_NEAR(a.z, b.z, kMm) << name(joint(i));
  }
  EXPECT_GT(m.hand_length, 0.15f);
  EXPECT_LT(m.hand_length, 0.21f);
  EXPECT_GT(m.foot.length(), 0.2f);
}

TEST(Skeleton, ForwardWithIdentityIsTheRestPose) {
  const Skeleton s = default_dancer();
  std::vector<glm::quat> local(kJointCount, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  std::vector<glm::quat> wr(kJointCount);
  std::vector<glm::vec3> wp(kJointCount);
  forward(s, local, s.offset[index(JointId::hips)], wr, wp);
  const auto rest = rest_positions(s);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_NEAR(glm::distance(wp[i], rest[i]), 0.0f, 1e-5f) << name(joint(i));
    EXPECT_NEAR(wr[i].w, 1.0f, 1e-6f);
  }
}

TEST(Skeleton, ForwardRotatesChildren) {
  const Skeleton s = default_dancer();
  std::vector<glm::quat> local(kJointCount, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  // Bend the left knee 90 degrees about +X: the ankle goes from below the knee to behind it.
  local[index(JointId::leftLowerLeg)] =
      glm::angleAxis(glm::radians(90.0f), glm::vec3(1.0f, 0.0f, 0.0f));
  std::vector<glm::quat> wr(kJointCount);
  std::vector<glm::vec3> wp(kJointCount);
  forward(s, local, s.offset[index(JointId::hips)], wr, wp);
  const glm::vec3 knee = wp[index(JointId::leftLowerLeg)];
  const glm::vec3 ankle = wp[index(JointId::leftFoot)];
  EXPECT_NEAR(ankle.y, knee.y, kMm);
  EXPECT_NEAR(ankle.z, knee.z - 0.425f, kMm);
}

TEST(Skeleton, FeetStandOnTheFloor) {
  const Skeleton s = default_dancer();
  const Measures m = measure(s);
  const auto rest = rest_positions(s);
  for (Side side : {Side::left, Side::right}) {
    const LegJoints l = leg(side);
    const glm::vec3 ankle = rest[index(l.foot)];
    EXPECT_NEAR(ankle.y, m.foot.ankle_height, kMm);
    const glm::vec3 heel = ankle + (side == Side::left ? s.left_heel : s.right_heel);
    EXPECT_NEAR(heel.y, 0.0f, kMm);
    const glm::vec3 toe_tip = rest[index(l.toes)] + s.tip[index(l.toes)];
    EXPECT_GE(toe_tip.y, 0.0f);
    EXPECT_GE(rest[index(l.toes)].y, 0.0f);
    EXPECT_GT(toe_tip.z, ankle.z);  // feet point forward (+Z)
  }
}

TEST(Skeleton, FingerChainsRunFromTheWristOutwards) {
  for (Side side : {Side::left, Side::right}) {
    const FingerChains c = finger_chains(side);
    const JointId hand = arm(side).hand;
    std::set<JointId> seen;
    for (const auto& chain : c) {
      EXPECT_EQ(parent(chain[0]), static_cast<std::int8_t>(index(hand))) << name(chain[0]);
      for (std::size_t k = 1; k < 3; ++k)
        EXPECT_EQ(parent(chain[k]), static_cast<std::int8_t>(index(chain[k - 1]))) << name(chain[k]);
      for (JointId j : chain) {
        EXPECT_TRUE(is_finger(j));
        seen.insert(j);
      }
    }
    EXPECT_EQ(seen.size(), 15u);  // every digit joint of the hand once
    EXPECT_EQ(name(c[0][0]), side == Side::left ? "leftThumbMetacarpal" : "rightThumbMetacarpal");
    EXPECT_EQ(name(c[4][2]), side == Side::left ? "leftLittleDistal" : "rightLittleDistal");
  }
}

}  // namespace
}  // namespace engine::skeleton
