// The Effort modulations of one transition (engine/motion/README.md, "Laban Effort"): indirect
// space's detours of the arms, the centre and a raised leg; light weight's lift of the arms and
// the chest and Blasis's wrist. Each is a rotation vector at full effort, in the joint's parent
// frame, scaled at sampling time by mod_scale.
#include <algorithm>

#include <glm/geometric.hpp>

#include "engine/motion/build.hpp"
#include "engine/motion/limbs.hpp"
#include "engine/rules/math.hpp"

namespace engine::motion::detail {

using rules::detail::perpendicular;
using rules::detail::safe_normalize;
using skeleton::JointId;
using J = JointId;
using Jump = TransitionInfo::Jump;
using Amounts = Motion::Amounts;
using curves::kDeg;

namespace {

const glm::vec3 kUp(0, 1, 0);

constexpr float kFullTravel = 0.15f;    // hand travel (m) from which the arm's amounts are full
constexpr float kMinArmLength = 0.05f;  // shoulder-to-hand distance below which no detour
constexpr float kLookRise = 0.02f;      // the leading hand's rise (m) the head looks up or down to
constexpr float kLegTravel = 0.05f;     // a raised foot's travel (m) below which no detour
constexpr float kRaisedFoot = 0.09f;    // a foot lower than this (m) is not a raised leg

}  // namespace

void effort_mods(const skeleton::Skeleton& sk, const Segment& g, const rules::WorldPose& wa,
                 const rules::WorldPose& wb, const PlainPath& path, const rules::PoseSpec& sa,
                 const rules::PoseSpec& sb, std::vector<Mod>& mods) {
  const auto& wr = path.mid.rot;
  const auto& wp = path.mid.pos;
  auto to_parent = [&](J j, const glm::vec3& world_vec) {
    return glm::conjugate(wr[static_cast<std::size_t>(skeleton::parent(j))]) * world_vec;
  };

  // arms: space detour outward/forward, light weight's lift and Blasis's wrist
  std::array<float, 2> hand_travel{};
  std::array<float, 2> hand_rise{};
  for (int k = 0; k < 2; ++k) {
    const Side side = k == 0 ? Side::right : Side::left;
    const auto aj = skeleton::arm(side);
    const std::size_t up = I(aj.upper), hand = I(aj.hand);
    // travel of the wrist relative to the chest (the arm's own movement)
    auto rel = [&](const rules::WorldPose& w) {
      return glm::conjugate(w.rot[I(J::chest)]) * (w.pos[hand] - w.pos[I(J::chest)]);
    };
    const glm::vec3 delta_body = rel(wb) - rel(wa);
    hand_travel[k] = glm::length(delta_body);
    hand_rise[k] = delta_body.y;
    const float moving = std::clamp(hand_travel[k] / kFullTravel, 0.0f, 1.0f);
    if (moving <= 0.0f) continue;
    const glm::vec3 chest_rot_delta = wr[I(J::chest)] * delta_body;  // world direction
    const glm::vec3 h = wp[hand] - wp[up];
    const float hl = glm::length(h);
    if (hl < kMinArmLength) continue;
    const glm::vec3 hn = h / hl;
    // the detour leaves the plane of the plain path (radius x tangent), away from the body
    const glm::vec3 tangent =
        perpendicular(path.after.pos[hand] - path.before.pos[hand], hn, glm::vec3(0.0f));
    glm::vec3 o = safe_normalize(glm::cross(hn, tangent), glm::vec3(0.0f));
    if (o == glm::vec3(0.0f)) continue;
    const glm::vec3 away = wp[hand] - wp[I(J::chest)] + wr[I(J::chest)] * glm::vec3(0, 0, 0.05f);
    if (glm::dot(o, away) < 0.0f) o = -o;
    const glm::vec3 axis = safe_normalize(glm::cross(hn, o), glm::vec3(0.0f));
    const float angle = moving * Amounts::space_hand_m / hl;
    mods.push_back(
        {static_cast<std::uint8_t>(up), Mod::Kind::space, to_parent(aj.upper, axis * angle)});
    // light: the arm lifts a little
    const glm::vec3 upv = perpendicular(kUp, hn, o);
    const glm::vec3 lift_axis = safe_normalize(glm::cross(hn, upv), glm::vec3(0.0f));
    mods.push_back({static_cast<std::uint8_t>(up), Mod::Kind::light_lift,
                    to_parent(aj.upper, lift_axis * (moving * Amounts::light_lift_deg * kDeg))});
    // Blasis: the hand trails the wrist's travel, then leads, on a half circle
    const std::size_t middle = I(k == 0 ? J::rightMiddleProximal : J::leftMiddleProximal);
    const glm::vec3 fingers = safe_normalize(wr[hand] * sk.offset[middle], hn);
    const glm::vec3 trail = safe_normalize(glm::cross(chest_rot_delta, fingers), glm::vec3(0.0f));
    if (glm::length(trail) > 0.5f) {
      const glm::vec3 circle = safe_normalize(glm::cross(fingers, trail), glm::vec3(0.0f));
      const float amp = moving * Amounts::light_wrist_deg * kDeg;
      mods.push_back({static_cast<std::uint8_t>(hand), Mod::Kind::light_wave,
                      to_parent(aj.hand, trail * amp)});
      mods.push_back({static_cast<std::uint8_t>(hand), Mod::Kind::light_circle,
                      to_parent(aj.hand, circle * (0.5f * amp))});
    }
  }
  // light: the chest lifts
  mods.push_back({static_cast<std::uint8_t>(I(J::chest)), Mod::Kind::light_lift,
                  to_parent(J::chest, wr[I(J::chest)] * glm::vec3(-Amounts::light_chest_deg * kDeg,
                                                                  0.0f, 0.0f))});

  // centre joints: minor rotations on the axes the notation leaves free, the focus following
  // the hand that travels most (turn and tilt towards it, looking up or down with it)
  {
    const int lead = hand_travel[1] > hand_travel[0] ? 1 : 0;
    const float sigma = lead == 1 ? 1.0f : -1.0f;  // + is the dancer's left
    const float look =
        hand_rise[lead] > kLookRise ? -1.0f : hand_rise[lead] < -kLookRise ? 1.0f : 0.0f;
    const float any_motion =
        std::clamp(std::max(hand_travel[0], hand_travel[1]) / kFullTravel, 0.0f, 1.0f);
    auto centre = [&](J j, const rules::CentreState& ca, const rules::CentreState& cb, float deg,
                      float turn, float tilt, float bend) {
      const bool turn_free = ca.turn == 0.0f && cb.turn == 0.0f;
      const bool tilt_free = ca.tilt == 0.0f && cb.tilt == 0.0f;
      const bool bend_free = ca.bend == 0.0f && cb.bend == 0.0f;
      // body axes of the joint's parent: turn about +Y (+ left), tilt about -Z (+ left), bend
      // about +X (+ forward); in the joint's own rest frame for the hips
      const glm::vec3 v =
          glm::vec3(bend_free ? bend : 0.0f, turn_free ? turn : 0.0f, tilt_free ? -tilt : 0.0f) *
          (deg * kDeg * any_motion);
      if (v != glm::vec3(0.0f))
        mods.push_back({static_cast<std::uint8_t>(I(j)), Mod::Kind::space, v});
    };
    const float half_head = 0.5f * Amounts::space_head_deg;
    centre(J::neck, sa.head, sb.head, half_head, sigma, 0.6f * sigma, 0.5f * look);
    centre(J::head, sa.head, sb.head, half_head, sigma, 0.6f * sigma, 0.5f * look);
    centre(J::chest, sa.body, sb.body, Amounts::space_chest_deg, sigma, -0.5f * sigma, 0.0f);
    centre(J::spine, sa.body, sb.body, Amounts::space_chest_deg, sigma, -0.5f * sigma, 0.0f);
    centre(J::hips, sa.pelvis, sb.pelvis, Amounts::space_pelvis_deg, -sigma, 0.5f * sigma, 0.0f);
  }

  // a raised leg (supporting in neither key) detours outward, the knee untouched
  if (g.jump != Jump::none) return;
  for (int k = 0; k < 2; ++k) {
    const std::size_t ul = I(kUpperLeg[k]), ft = I(kFoot[k]);
    if (g.feet[k].floor) continue;
    const glm::vec3 pa = wa.pos[ft] - wa.pos[ul], pb = wb.pos[ft] - wb.pos[ul];
    if (glm::length(pb - pa) < kLegTravel) continue;
    // both keys must hold the foot off the floor or on it without weight
    bool supported = false;
    for (const rules::WorldPose* w : {&wa, &wb}) supported |= w->pos[ft].y < kRaisedFoot;
    if (supported) continue;
    const glm::vec3 leg = wp[ft] - wp[ul];
    const glm::vec3 out = glm::vec3(k == 0 ? -1.0f : 1.0f, 0.0f, 0.0f);
    const glm::vec3 o = perpendicular(wr[0] * out, safe_normalize(leg, -kUp), out);
    const glm::vec3 axis =
        safe_normalize(glm::cross(safe_normalize(leg, -kUp), o), glm::vec3(0.0f));
    mods.push_back({static_cast<std::uint8_t>(ul), Mod::Kind::space,
                    glm::conjugate(wr[0]) * axis * (Amounts::space_leg_deg * kDeg)});
  }
}

}  // namespace engine::motion::detail
