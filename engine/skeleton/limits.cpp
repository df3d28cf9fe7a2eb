#include "engine/skeleton/limits.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

namespace engine::skeleton {
namespace {

using J = JointId;

constexpr float kDeg = glm::pi<float>() / 180.0f;

// The left side is defined; right joints decompose in mirrored space (x -> -x), so one table
// serves both sides and a mirrored score gives a mirrored pose exactly.
glm::quat mirror_q(const glm::quat& q) { return glm::quat(q.w, q.x, -q.y, -q.z); }
glm::vec3 mirror_v(const glm::vec3& v) { return glm::vec3(-v.x, v.y, v.z); }

struct Spec {
  // swing a axis hint in the left-side local frame; orthogonalized against the twist axis
  glm::vec3 a_hint;
  Range ga, gb, gt;  // general profile: swing a, swing b, twist
  Range ba, bb, bt;  // ballet profile
  std::string_view dof;
};

// Ranges in degrees, left side, in the conventions of limits.hpp (T-pose local frames).
//
// General profile: NASA-STD-3000 Vol. I §3.3.2 (Man-Systems Integration Standards, joint motion
// ranges), rounded to 5°; where NASA gives no figure (hip extension, tibial rotation, toes) the
// AAOS "Joint Motion: Method of Measuring and Recording" norms are used.
// Ballet profile: professional dancers measured by Hamilton et al. 1992 ("A profile of the
// musculoskeletal characteristics of elite professional ballet dancers", Am J Sports Med 20:267)
// show more hip external rotation, hip flexion and ankle plantar flexion; the values below are
// the ranges a trained classical dancer works in: hip external rotation 70° standing (turnout is
// carried mostly there, the rest below the knee: tibial rotation 12°, foot abduction 20°); as a
// twist after the swing (this file's measure) a leg à la seconde or in retiré with the knee to
// the ceiling twists 90°, which the abducted, flexed hip and the opened pelvis allow, so the
// box's twist reaches 100°; hip flexion
// 150°, extension 55° and abduction 100° (développé and grand battement), ankle plantar flexion 95° (a pointed
// foot whose line continues the shin; the foot is one segment, so the midfoot's part is here),
// toe extension 90° (a high demi-pointe), back bend (cambré) 30° at spine and chest each.
Spec spec_for(J j) {
  const glm::vec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  switch (j) {
    case J::spine:
      // a: +X bends forward; b: lean to the dancer's left; twist: turn to the dancer's left
      return {X, {-25, 45}, {-20, 20}, {-25, 25}, {-30, 45}, {-20, 20}, {-25, 25},
              "bend (forward +) / tilt (left +) / turn (left +)"};
    case J::chest:
      return {X, {-20, 30}, {-15, 15}, {-20, 20}, {-30, 30}, {-15, 15}, {-20, 20},
              "bend (forward +) / tilt (left +) / turn (left +)"};
    case J::neck:
      return {X, {-45, 45}, {-30, 30}, {-45, 45}, {-45, 45}, {-30, 30}, {-45, 45},
              "bend (forward +) / tilt (left +) / turn (left +)"};
    case J::head:
      return {X, {-25, 20}, {-15, 15}, {-35, 35}, {-25, 20}, {-15, 15}, {-35, 35},
              "bend (forward +) / tilt (left +) / turn (left +)"};
    case J::leftShoulder:
      // a: +Z elevates; b: forward (protraction); twist along the clavicle
      return {Z, {-10, 30}, {-15, 20}, {-5, 5}, {-10, 30}, {-15, 20}, {-5, 5},
              "elevation + / protraction + / roll"};
    case J::leftUpperArm:
      // a: +Z raises the arm from the T-pose (-90 = at the side); b: forward (+) / back;
      // twist: internal rotation +
      return {Z, {-120, 95}, {-50, 135}, {-90, 100}, {-120, 95}, {-50, 135}, {-90, 100},
              "raise + (from T-pose) / forward + / internal rotation +"};
    case J::leftLowerArm:
      // a: -Y flexes the elbow (forearm forward); twist: pronation + (bind is palm down)
      return {-Y, {-5, 145}, {-3, 3}, {-175, 15}, {-5, 145}, {-3, 3}, {-175, 15},
              "flexion + / carrying angle / pronation + (bind palm down)"};
    case J::leftHand:
      // a: +Z extends (back of the hand up), - flexes towards the palm; b: radial deviation +
      return {Z, {-85, 75}, {-40, 25}, {-5, 5}, {-85, 75}, {-40, 25}, {-5, 5},
              "extension + / radial deviation + / none"};
    case J::leftUpperLeg:
      // a: +X extends (leg back), - flexes; b: abduction +; twist: internal rotation +
      return {X, {-115, 30}, {-30, 55}, {-45, 40}, {-150, 55}, {-40, 100}, {-100, 35},
              "extension + / abduction + / internal rotation +"};
    case J::leftLowerLeg:
      // a: +X flexes the knee; twist: internal tibial rotation +. A trained dancer's knee draws
      // back up to 10° past straight (the ballet profile; the rules use 8° in first position)
      return {X, {-5, 135}, {-2, 2}, {-10, 10}, {-10, 150}, {-2, 2}, {-12, 10},
              "flexion + / none / internal rotation +"};
    case J::leftFoot:
      // twist axis is the shin; a: +X plantar flexion (points the foot); b: inversion/eversion;
      // twist: adduction + (toes in), - abduction (toes out)
      return {X, {-20, 50}, {-20, 20}, {-15, 15}, {-35, 95}, {-25, 25}, {-20, 15},
              "plantar flexion + / roll / adduction +"};
    case J::leftToes:
      // a: +X flexes the toes down, - extends (demi-pointe)
      return {X, {-70, 40}, {-10, 10}, {-5, 5}, {-90, 50}, {-10, 10}, {-5, 5},
              "flexion + / spread / roll"};
    case J::leftThumbMetacarpal:
      return {Z, {-50, 30}, {-40, 40}, {-30, 30}, {-50, 30}, {-40, 40}, {-30, 30},
              "opposition"};
    case J::leftThumbProximal:
    case J::leftThumbDistal:
      return {Z, {-80, 15}, {-10, 10}, {-10, 10}, {-80, 15}, {-10, 10}, {-10, 10},
              "flexion - / spread / roll"};
    case J::leftIndexProximal:
    case J::leftMiddleProximal:
    case J::leftRingProximal:
    case J::leftLittleProximal:
      // a: -Z flexes (curls towards the palm)
      return {Z, {-90, 20}, {-20, 20}, {-5, 5}, {-90, 20}, {-20, 20}, {-5, 5},
              "flexion - / spread / roll"};
    case J::leftIndexIntermediate:
    case J::leftMiddleIntermediate:
    case J::leftRingIntermediate:
    case J::leftLittleIntermediate:
      return {Z, {-100, 2}, {-3, 3}, {-3, 3}, {-100, 2}, {-3, 3}, {-3, 3},
              "flexion - / none / none"};
    case J::leftIndexDistal:
    case J::leftMiddleDistal:
    case J::leftRingDistal:
    case J::leftLittleDistal:
      return {Z, {-80, 5}, {-3, 3}, {-3, 3}, {-80, 5}, {-3, 3}, {-3, 3},
              "flexion - / none / none"};
    default:
      return {X, {}, {}, {}, {}, {}, {}, ""};
  }
}

// The bone a joint rotates: towards its first child (or its tip); the foot's twist axis is the
// shin, so turning the toes out is its twist.
glm::vec3 bone_direction(const Skeleton& s, J j) {
  auto child_of = [](J jj) -> J {
    switch (jj) {
      case J::hips: return J::spine;
      case J::spine: return J::chest;
      case J::chest: return J::neck;
      case J::neck: return J::head;
      case J::leftShoulder: return J::leftUpperArm;
      case J::leftUpperArm: return J::leftLowerArm;
      case J::leftLowerArm: return J::leftHand;
      case J::leftHand: return J::leftMiddleProximal;
      case J::rightShoulder: return J::rightUpperArm;
      case J::rightUpperArm: return J::rightLowerArm;
      case J::rightLowerArm: return J::rightHand;
      case J::rightHand: return J::rightMiddleProximal;
      case J::leftUpperLeg: return J::leftLowerLeg;
      case J::leftLowerLeg: return J::leftFoot;
      case J::leftFoot: return J::leftToes;
      case J::rightUpperLeg: return J::rightLowerLeg;
      case J::rightLowerLeg: return J::rightFoot;
      case J::rightFoot: return J::rightToes;
      default: {
        // fingers: the next joint in the chain, or the tip for distal joints
        const std::size_t i = index(jj);
        if (i + 1 < kJointCount && parent(static_cast<J>(i + 1)) == static_cast<std::int8_t>(i))
          return static_cast<J>(i + 1);
        return jj;
      }
    }
  };
  glm::vec3 d{0.0f};
  if (j == J::leftFoot || j == J::rightFoot) {
    d = s.offset[index(j)];  // knee -> ankle
  } else if (j == J::head) {
    d = s.tip[index(J::head)];
  } else {
    const J c = child_of(j);
    d = c == j ? s.tip[index(j)] : s.offset[index(c)];
  }
  const float len = glm::length(d);
  if (len < 1e-6f) return glm::vec3(0, 1, 0);
  return d / len;
}

glm::vec3 orthonormal_to(const glm::vec3& axis, const glm::vec3& hint) {
  glm::vec3 a = hint - glm::dot(hint, axis) * axis;
  if (glm::length(a) < 1e-4f) {
    const glm::vec3 alt = std::abs(axis.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
    a = alt - glm::dot(alt, axis) * axis;
  }
  return glm::normalize(a);
}

bool is_right(J j) { return mirror(j) != j && name(j).starts_with("right"); }

float wrap180(float deg) {
  while (deg > 180.0f) deg -= 360.0f;
  while (deg < -180.0f) deg += 360.0f;
  return deg;
}

}  // namespace

Limits make_limits(const Skeleton& s, Profile p) {
  Limits out;
  out.profile = p;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const J j = static_cast<J>(i);
    JointLimit& l = out.joint[i];
    if (j == J::hips) {
      l.limited = false;
      l.dof = "free (the dancer's orientation on the stage)";
      continue;
    }
    const bool right = is_right(j);
    const J left_j = right ? mirror(j) : j;
    const Spec sp = spec_for(left_j);
    // Axes live in left-side space: a right joint's bone direction is mirrored into it.
    glm::vec3 twist = bone_direction(s, j);
    if (right) twist = mirror_v(twist);
    l.twist_axis = twist;
    l.swing_a_axis = orthonormal_to(twist, sp.a_hint);
    l.swing_b_axis = glm::normalize(glm::cross(twist, l.swing_a_axis));
    const bool ballet = p == Profile::ballet;
    l.swing_a = ballet ? sp.ba : sp.ga;
    l.swing_b = ballet ? sp.bb : sp.gb;
    l.twist = ballet ? sp.bt : sp.gt;
    l.dof = sp.dof;
    l.mirrored = right;
  }
  return out;
}

SwingTwist decompose(const JointLimit& l, const glm::quat& q_in) {
  glm::quat q = l.mirrored ? mirror_q(q_in) : q_in;
  if (q.w < 0.0f) q = -q;
  const glm::vec3 v(q.x, q.y, q.z);
  const float proj = glm::dot(v, l.twist_axis);
  glm::quat twist(q.w, l.twist_axis.x * proj, l.twist_axis.y * proj, l.twist_axis.z * proj);
  const float tn = glm::length(twist);
  SwingTwist st;
  if (tn < 1e-9f) {
    twist = glm::quat(1, 0, 0, 0);  // a 180° swing: twist undefined, take none
  } else {
    twist = twist / tn;
    const float along = glm::dot(glm::vec3(twist.x, twist.y, twist.z), l.twist_axis);
    st.twist = wrap180(2.0f * std::atan2(along, twist.w) / kDeg);
  }
  glm::quat swing = q * glm::conjugate(twist);
  if (swing.w < 0.0f) swing = -swing;
  const glm::vec3 sv(swing.x, swing.y, swing.z);
  const float sn = glm::length(sv);
  glm::vec3 rv(0.0f);
  if (sn > 1e-9f) {
    const float angle = 2.0f * std::atan2(sn, swing.w);
    rv = sv / sn * angle;
  }
  st.swing_a = glm::dot(rv, l.swing_a_axis) / kDeg;
  st.swing_b = glm::dot(rv, l.swing_b_axis) / kDeg;
  return st;
}

glm::quat compose(const JointLimit& l, const SwingTwist& st) {
  const glm::vec3 rv = (l.swing_a_axis * st.swing_a + l.swing_b_axis * st.swing_b) * kDeg;
  const float angle = glm::length(rv);
  glm::quat swing(1, 0, 0, 0);
  if (angle > 1e-9f) swing = glm::angleAxis(angle, rv / angle);
  const glm::quat twist = glm::angleAxis(st.twist * kDeg, l.twist_axis);
  glm::quat q = glm::normalize(swing * twist);
  return l.mirrored ? mirror_q(q) : q;
}

ClampResult clamp(const JointLimit& l, const glm::quat& q) {
  ClampResult r;
  r.q = q;
  if (!l.limited) return r;
  // every range holds zero, so the identity (and anything within ~0.05° of it) is inside
  if (std::abs(q.w) >= 0.9999999f) return r;
  SwingTwist st = decompose(l, q);
  auto fit = [&](float& v, const Range& range) {
    const float c = std::clamp(v, range.min, range.max);
    const float excess = std::abs(c - v);
    if (excess > 1e-3f) {
      r.clamped = true;
      r.excess_deg = std::max(r.excess_deg, excess);
    }
    v = c;
  };
  fit(st.swing_a, l.swing_a);
  fit(st.swing_b, l.swing_b);
  fit(st.twist, l.twist);
  if (r.clamped) r.q = compose(l, st);
  return r;
}

}  // namespace engine::skeleton
