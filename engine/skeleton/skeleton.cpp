#include "engine/skeleton/skeleton.hpp"

#include <algorithm>
#include <cmath>

namespace engine::skeleton {
namespace {

using J = JointId;

struct JointInfo {
  std::string_view name;
  std::int8_t parent;
  JointId mirror;
};

constexpr std::int8_t P(J j) { return static_cast<std::int8_t>(j); }

// clang-format off
constexpr std::array<JointInfo, kJointCount> kJoints = {{
  {"hips", kNoParent, J::hips},
  {"spine", P(J::hips), J::spine},
  {"chest", P(J::spine), J::chest},
  {"neck", P(J::chest), J::neck},
  {"head", P(J::neck), J::head},
  {"leftShoulder", P(J::chest), J::rightShoulder},
  {"leftUpperArm", P(J::leftShoulder), J::rightUpperArm},
  {"leftLowerArm", P(J::leftUpperArm), J::rightLowerArm},
  {"leftHand", P(J::leftLowerArm), J::rightHand},
  {"rightShoulder", P(J::chest), J::leftShoulder},
  {"rightUpperArm", P(J::rightShoulder), J::leftUpperArm},
  {"rightLowerArm", P(J::rightUpperArm), J::leftLowerArm},
  {"rightHand", P(J::rightLowerArm), J::leftHand},
  {"leftUpperLeg", P(J::hips), J::rightUpperLeg},
  {"leftLowerLeg", P(J::leftUpperLeg), J::rightLowerLeg},
  {"leftFoot", P(J::leftLowerLeg), J::rightFoot},
  {"leftToes", P(J::leftFoot), J::rightToes},
  {"rightUpperLeg", P(J::hips), J::leftUpperLeg},
  {"rightLowerLeg", P(J::rightUpperLeg), J::leftLowerLeg},
  {"rightFoot", P(J::rightLowerLeg), J::leftFoot},
  {"rightToes", P(J::rightFoot), J::leftToes},
  {"leftThumbMetacarpal", P(J::leftHand), J::rightThumbMetacarpal},
  {"leftThumbProximal", P(J::leftThumbMetacarpal), J::rightThumbProximal},
  {"leftThumbDistal", P(J::leftThumbProximal), J::rightThumbDistal},
  {"leftIndexProximal", P(J::leftHand), J::rightIndexProximal},
  {"leftIndexIntermediate", P(J::leftIndexProximal), J::rightIndexIntermediate},
  {"leftIndexDistal", P(J::leftIndexIntermediate), J::rightIndexDistal},
  {"leftMiddleProximal", P(J::leftHand), J::rightMiddleProximal},
  {"leftMiddleIntermediate", P(J::leftMiddleProximal), J::rightMiddleIntermediate},
  {"leftMiddleDistal", P(J::leftMiddleIntermediate), J::rightMiddleDistal},
  {"leftRingProximal", P(J::leftHand), J::rightRingProximal},
  {"leftRingIntermediate", P(J::leftRingProximal), J::rightRingIntermediate},
  {"leftRingDistal", P(J::leftRingIntermediate), J::rightRingDistal},
  {"leftLittleProximal", P(J::leftHand), J::rightLittleProximal},
  {"leftLittleIntermediate", P(J::leftLittleProximal), J::rightLittleIntermediate},
  {"leftLittleDistal", P(J::leftLittleIntermediate), J::rightLittleDistal},
  {"rightThumbMetacarpal", P(J::rightHand), J::leftThumbMetacarpal},
  {"rightThumbProximal", P(J::rightThumbMetacarpal), J::leftThumbProximal},
  {"rightThumbDistal", P(J::rightThumbProximal), J::leftThumbDistal},
  {"rightIndexProximal", P(J::rightHand), J::leftIndexProximal},
  {"rightIndexIntermediate", P(J::rightIndexProximal), J::leftIndexIntermediate},
  {"rightIndexDistal", P(J::rightIndexIntermediate), J::leftIndexDistal},
  {"rightMiddleProximal", P(J::rightHand), J::leftMiddleProximal},
  {"rightMiddleIntermediate", P(J::rightMiddleProximal), J::leftMiddleIntermediate},
  {"rightMiddleDistal", P(J::rightMiddleIntermediate), J::leftMiddleDistal},
  {"rightRingProximal", P(J::rightHand), J::leftRingProximal},
  {"rightRingIntermediate", P(J::rightRingProximal), J::leftRingIntermediate},
  {"rightRingDistal", P(J::rightRingIntermediate), J::leftRingDistal},
  {"rightLittleProximal", P(J::rightHand), J::leftLittleProximal},
  {"rightLittleIntermediate", P(J::rightLittleProximal), J::leftLittleIntermediate},
  {"rightLittleDistal", P(J::rightLittleIntermediate), J::leftLittleDistal},
}};
// clang-format on

static_assert(kJoints.size() == kJointCount);

constexpr bool parents_precede_children() {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (kJoints[i].parent >= static_cast<std::int8_t>(i)) return false;
  }
  return true;
}
static_assert(parents_precede_children());

}  // namespace

std::string_view name(JointId j) { return kJoints[index(j)].name; }

std::optional<JointId> from_name(std::string_view vrm_name) {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (kJoints[i].name == vrm_name) return static_cast<JointId>(i);
  }
  return std::nullopt;
}

std::int8_t parent(JointId j) { return kJoints[index(j)].parent; }
JointId mirror(JointId j) { return kJoints[index(j)].mirror; }
bool is_finger(JointId j) { return index(j) >= index(J::leftThumbMetacarpal); }

FingerChains finger_chains(Side s) {
  // the enum lists each hand's digits in this order, three joints each
  static_assert(index(J::leftLittleDistal) - index(J::leftThumbMetacarpal) == 14);
  static_assert(index(J::rightLittleDistal) - index(J::rightThumbMetacarpal) == 14);
  static_assert(index(J::leftMiddleIntermediate) == index(J::leftThumbMetacarpal) + 7);
  const std::size_t first = index(s == Side::left ? J::leftThumbMetacarpal : J::rightThumbMetacarpal);
  FingerChains c{};
  for (std::size_t f = 0; f < 5; ++f)
    for (std::size_t k = 0; k < 3; ++k) c[f][k] = static_cast<JointId>(first + 3 * f + k);
  return c;
}

ArmJoints arm(Side s) {
  return s == Side::left
             ? ArmJoints{J::leftShoulder, J::leftUpperArm, J::leftLowerArm, J::leftHand}
             : ArmJoints{J::rightShoulder, J::rightUpperArm, J::rightLowerArm, J::rightHand};
}

LegJoints leg(Side s) {
  return s == Side::left ? LegJoints{J::leftUpperLeg, J::leftLowerLeg, J::leftFoot, J::leftToes}
                         : LegJoints{J::rightUpperLeg, J::rightLowerLeg, J::rightFoot, J::rightToes};
}

// The default dancer: a female classical dancer 1.68 m tall.
//
// Proportions start from the segment-length ratios of Drillis and Contini as tabulated by
// D. A. Winter, "Biomechanics and Motor Control of Human Movement" (4th ed., 2009, Fig. 4.1),
// as fractions of standing height H: upper arm 0.186 H, forearm 0.146 H, hand 0.108 H,
// thigh 0.245 H, shank 0.246 H, foot length 0.152 H, ankle height 0.039 H, shoulder height
// 0.818 H, shoulder width 0.259 H, hip width 0.191 H. A ballet dancer is then given what
// classical training selects for and the paper's §5.2 missed in its Cal3D figure: legs a little
// longer than the mean (hip joint at 0.548 H instead of 0.530 H, thigh and shank equal so the
// straight leg has no "S" shape), narrower hips (hip joints 0.16 m apart) and shoulders
// (glenohumeral joints 0.34 m apart), a long neck, and a slightly shorter foot (0.143 H).
Skeleton default_dancer() {
  Skeleton s;
  s.source = "default";
  s.present.fill(true);
  s.bind_rotation.fill(glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  auto set = [&](J j, float x, float y, float z) { s.offset[index(j)] = glm::vec3(x, y, z); };
  auto tip = [&](J j, float x, float y, float z) { s.tip[index(j)] = glm::vec3(x, y, z); };

  // Centre line. Hip joints at y = 0.92, the pelvis root 3 cm above them.
  set(J::hips, 0.0f, 0.950f, 0.0f);
  set(J::spine, 0.0f, 0.100f, -0.010f);  // waist, y = 1.05 (stave 3)
  set(J::chest, 0.0f, 0.150f, 0.000f);   // y = 1.20
  set(J::neck, 0.0f, 0.215f, -0.005f);   // base of the neck, y = 1.415
  set(J::head, 0.0f, 0.105f, 0.010f);    // skull base, y = 1.52
  tip(J::head, 0.0f, 0.160f, 0.0f);      // top of the head, 1.68 m (stave 5)

  for (int side = 0; side < 2; ++side) {
    const float sx = side == 0 ? 1.0f : -1.0f;  // left is +X
    const bool left = side == 0;
    const J shoulder = left ? J::leftShoulder : J::rightShoulder;
    const J upper = left ? J::leftUpperArm : J::rightUpperArm;
    const J lower = left ? J::leftLowerArm : J::rightLowerArm;
    const J hand = left ? J::leftHand : J::rightHand;
    set(shoulder, sx * 0.025f, 0.170f, -0.005f);  // sternoclavicular, y = 1.37
    set(upper, sx * 0.145f, 0.010f, 0.0f);        // glenohumeral, x = ±0.17, y = 1.38 (stave 4)
    set(lower, sx * 0.300f, 0.0f, 0.0f);          // upper arm 0.30 m
    set(hand, sx * 0.240f, 0.0f, 0.0f);           // forearm 0.24 m

    // Hand in T-pose: palm down (-Y), thumb forward (+Z). Wrist to middle tip 0.18 m.
    const FingerChains chains = finger_chains(left ? Side::left : Side::right);
    const auto* fingers = chains.data() + 1;  // index to little
    // metacarpal length (wrist to knuckle), across-palm z, phalanx lengths
    const float meta[4] = {0.088f, 0.090f, 0.085f, 0.078f};
    const float across[4] = {0.028f, 0.009f, -0.010f, -0.027f};
    const float ph[4][3] = {{0.040f, 0.024f, 0.020f},
                            {0.044f, 0.027f, 0.021f},
                            {0.041f, 0.026f, 0.020f},
                            {0.032f, 0.019f, 0.018f}};
    for (int f = 0; f < 4; ++f) {
      set(fingers[f][0], sx * meta[f], -0.004f, across[f]);
      set(fingers[f][1], sx * ph[f][0], 0.0f, 0.0f);
      set(fingers[f][2], sx * ph[f][1], 0.0f, 0.0f);
      tip(fingers[f][2], sx * ph[f][2], 0.0f, 0.0f);
    }
    const J tm = left ? J::leftThumbMetacarpal : J::rightThumbMetacarpal;
    const J tp = left ? J::leftThumbProximal : J::rightThumbProximal;
    const J td = left ? J::leftThumbDistal : J::rightThumbDistal;
    set(tm, sx * 0.022f, -0.012f, 0.022f);
    set(tp, sx * 0.030f, -0.006f, 0.024f);
    set(td, sx * 0.024f, -0.002f, 0.016f);
    tip(td, sx * 0.020f, 0.0f, 0.012f);

    // Leg: hip joints at x = ±0.08, y = 0.92; thigh 0.425, shank 0.425, ankle at 0.07.
    const J ul = left ? J::leftUpperLeg : J::rightUpperLeg;
    const J ll = left ? J::leftLowerLeg : J::rightLowerLeg;
    const J ft = left ? J::leftFoot : J::rightFoot;
    const J to = left ? J::leftToes : J::rightToes;
    set(ul, sx * 0.080f, -0.030f, 0.0f);
    set(ll, 0.0f, -0.425f, 0.0f);  // knee at y = 0.495 (stave 2)
    set(ft, 0.0f, -0.425f, 0.0f);  // ankle at y = 0.07
    // Toe joint (metatarsal heads) 0.135 forward of the ankle and on the floor's level of the
    // ball (0.02 above the floor); toe tips 0.055 further.
    set(to, 0.0f, -0.050f, 0.135f);
    tip(to, 0.0f, -0.012f, 0.055f);
    (left ? s.left_heel : s.right_heel) = glm::vec3(0.0f, -0.070f, -0.050f);
  }
  s.foot_half_width = 0.045f;
  return s;
}

std::array<glm::vec3, kJointCount> rest_positions(const Skeleton& s) {
  std::array<glm::vec3, kJointCount> out{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::int8_t p = kJoints[i].parent;
    out[i] = p == kNoParent ? s.offset[i] : out[static_cast<std::size_t>(p)] + s.offset[i];
  }
  return out;
}

void forward(const Skeleton& s, std::span<const glm::quat> local, glm::vec3 root_position,
             std::span<glm::quat> world_rot, std::span<glm::vec3> world_pos) {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::int8_t p = kJoints[i].parent;
    if (p == kNoParent) {
      world_rot[i] = local[i];
      world_pos[i] = root_position;
    } else {
      const auto pi = static_cast<std::size_t>(p);
      world_rot[i] = world_rot[pi] * local[i];
      world_pos[i] = world_pos[pi] + world_rot[pi] * s.offset[i];
    }
  }
}

Measures measure(const Skeleton& s) {
  Measures m;
  const auto rest = rest_positions(s);
  auto at = [&](J j) { return rest[index(j)]; };
  auto len = [&](J j) { return glm::length(s.offset[index(j)]); };

  for (Side side : {Side::left, Side::right}) {
    const ArmJoints a = arm(side);
    LimbMeasures& am = side == Side::left ? m.left_arm : m.right_arm;
    am.origin = at(a.upper);
    am.upper = len(a.lower);
    am.lower = len(a.hand);
    am.lateral_reach = std::abs(am.origin.x) + am.reach();
    const LegJoints l = leg(side);
    LimbMeasures& lm = side == Side::left ? m.left_leg : m.right_leg;
    lm.origin = at(l.upper);
    lm.upper = len(l.lower);
    lm.lower = len(l.foot);
    lm.lateral_reach = std::abs(lm.origin.x) + lm.reach();
  }

  const glm::vec3 ankle = at(J::leftFoot);
  const glm::vec3 ball = at(J::leftToes);
  const glm::vec3 toe_tip = ball + s.tip[index(J::leftToes)];
  m.foot.ankle_height = ankle.y;
  m.foot.heel = std::abs(s.left_heel.z);
  m.foot.ball = std::hypot(ball.z - ankle.z, ball.x - ankle.x);
  m.foot.toes = std::hypot(toe_tip.z - ball.z, toe_tip.x - ball.x);
  m.foot.half_width = s.foot_half_width;

  const glm::vec3 mid_tip = at(J::leftMiddleDistal) + s.tip[index(J::leftMiddleDistal)];
  m.hand_length = glm::length(mid_tip - at(J::leftHand));

  m.height = at(J::head).y + s.tip[index(J::head)].y;
  m.stave[0] = 0.0f;
  m.stave[1] = 0.0f;
  m.stave[2] = 0.5f * (at(J::leftLowerLeg).y + at(J::rightLowerLeg).y);
  m.stave[3] = at(J::spine).y;
  m.stave[4] = 0.5f * (m.left_arm.origin.y + m.right_arm.origin.y);
  m.stave[5] = m.height;
  m.stave[6] = m.stave[4] + 0.5f * (m.left_arm.reach() + m.right_arm.reach());
  return m;
}

}  // namespace engine::skeleton
