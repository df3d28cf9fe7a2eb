// Degrees of freedom and joint limits, in two profiles.
//
// Each joint's local rotation (relative to the bind pose, see skeleton.hpp) is split into
// swing-twist about the joint's twist axis: twist is the rotation about that axis, swing the rest,
// written as a rotation vector perpendicular to it and measured on two axes (a, b). A limit is a
// box on (swing a, swing b, twist) in degrees, positive by the right-hand rule about the axis in
// the joint's local frame. Ranges for the `general` profile follow the NASA Man-Systems
// Integration Standards (NASA-STD-3000, Vol. I, §3.3.2), the source the seed paper's limits come
// from (via Grosso et al. 1987); the `ballet` profile widens what classical training gives:
// turnout at the hip, hip flexion for développés, a pointed foot and toes that take a demi-pointe
// (see limits.cpp for each range and its source).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/skeleton/skeleton.hpp"

namespace engine::skeleton {

enum class Profile : std::uint8_t { general, ballet };

struct Range {
  float min = 0.0f;  // degrees
  float max = 0.0f;  // degrees
};

struct JointLimit {
  glm::vec3 twist_axis{0.0f, 1.0f, 0.0f};   // unit, local frame: along the bone
  glm::vec3 swing_a_axis{1.0f, 0.0f, 0.0f}; // unit, perpendicular to twist_axis
  glm::vec3 swing_b_axis{0.0f, 0.0f, 1.0f}; // twist × swing_a
  Range swing_a, swing_b, twist;
  bool limited = true;   // false: free (the root)
  bool mirrored = false; // right-side joint: axes and ranges are the left side's, applied to the
                         // rotation mirrored through the x = 0 plane
  std::string_view dof; // what the three numbers mean anatomically, e.g. "flex/abduct/rotate"
};

struct Limits {
  Profile profile = Profile::ballet;
  std::array<JointLimit, kJointCount> joint{};
  const JointLimit& operator[](JointId j) const { return joint[index(j)]; }
};

// Limits laid on this skeleton's bone directions (an A-pose avatar gets its own axes).
Limits make_limits(const Skeleton& s, Profile p);

struct SwingTwist {
  float swing_a = 0.0f, swing_b = 0.0f, twist = 0.0f;  // degrees
};

SwingTwist decompose(const JointLimit& l, const glm::quat& q);
glm::quat compose(const JointLimit& l, const SwingTwist& st);

struct ClampResult {
  glm::quat q{1.0f, 0.0f, 0.0f, 0.0f};
  bool clamped = false;
  float excess_deg = 0.0f;  // the largest amount by which one component was outside its range
};

// Clamps a local rotation into the joint's box. Rotations already inside come back unchanged
// (within float rounding) with clamped = false.
ClampResult clamp(const JointLimit& l, const glm::quat& q);

}  // namespace engine::skeleton
