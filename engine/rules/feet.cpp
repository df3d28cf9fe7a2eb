// Steps 3 and 4 of the solve: the feet on the floor (seed §4.6) and the root's height.
#include "engine/rules/solve_context.hpp"

#include <algorithm>
#include <cmath>

namespace engine::rules::detail {
namespace {

// Positions of the two feet for a named position, in the dancer frame (x left, z front), for
// flat feet: returns the ball (toe joint) point on the floor and the foot direction.
void named_feet(const Ctx& c, const FeetState& f, FootPlans& plans) {
  const float tau = c.turnout;
  const std::array<Side, 2> sides{Side::right, Side::left};
  std::array<glm::vec3, 2> dir{};
  std::array<FootGeo, 2> geo{};
  for (int k = 0; k < 2; ++k) {
    const float sx = side_sign(sides[k]);
    dir[k] = yaw(sx * tau) * kFront;  // left turns out towards +X
    geo[k] = foot_geo(c.sk, sides[k]);
  }
  auto horiz = [](glm::vec3 v) { return glm::vec3(v.x, 0, v.z); };
  // heel point and ball point of each foot from its ankle, in the rotated foot
  std::array<glm::vec3, 2> heel_from_ankle{}, ball_from_ankle{};
  for (int k = 0; k < 2; ++k) {
    const glm::quat r = yaw_to(dir[k]);
    heel_from_ankle[k] = horiz(r * geo[k].heel);
    ball_from_ankle[k] = horiz(r * geo[k].ball);
  }
  const float half_w = c.m.foot.half_width;
  std::array<glm::vec3, 2> ankle{};  // [0] right, [1] left
  switch (f.position) {
    case score::FeetPosition::first:
    case score::FeetPosition::second: {
      const float gap = f.position == score::FeetPosition::first
                            ? 0.012f  // heels touching (the heel points, not the bones)
                            : std::abs(c.m.left_arm.origin.x);  // heels under the shoulders
      for (int k = 0; k < 2; ++k) {
        const glm::vec3 heel(side_sign(sides[k]) * gap, 0, 0);
        ankle[k] = heel - heel_from_ankle[k];
      }
      break;
    }
    case score::FeetPosition::third:
    case score::FeetPosition::fourth:
    case score::FeetPosition::fifth: {
      const int front = f.front == score::Side::right ? 0 : 1;
      const int back = 1 - front;
      // the back foot is placed first, then the front heel against it
      ankle[back] = glm::vec3(0.0f);
      const glm::vec3 back_heel = ankle[back] + heel_from_ankle[back];
      const glm::vec3 back_ball = ankle[back] + ball_from_ankle[back];
      const glm::vec3 along = glm::normalize(back_ball - back_heel);
      glm::vec3 normal = glm::normalize(glm::cross(kUp, along));  // perpendicular on the floor
      if (normal.z < 0) normal = -normal;                          // towards the front
      glm::vec3 target_heel;
      if (f.position == score::FeetPosition::fifth) {
        target_heel = back_ball;  // the front heel at the big-toe joint of the back foot
      } else {
        target_heel = 0.5f * (back_heel + back_ball);  // third: the middle of the back foot
      }
      target_heel += normal * (2.0f * half_w);
      if (f.position == score::FeetPosition::fourth) {
        // fourth (croisé): from fifth, the front foot one foot length forward
        target_heel = back_ball + normal * (2.0f * half_w) + kFront * c.m.foot.length();
      }
      ankle[front] = target_heel - heel_from_ankle[front];
      // as close front to back as the legs allow (measured once per solver, see the constructor)
      const float extra = c.S.named_feet_gap(f.position, f.front);
      ankle[front] += kFront * (0.5f * extra);
      ankle[back] -= kFront * (0.5f * extra);
      // hips centred equally over the feet
      const glm::vec3 mid = 0.5f * (ankle[0] + ankle[1]);
      for (auto& a : ankle) a -= glm::vec3(mid.x, 0, mid.z);
      break;
    }
  }
  for (int k = 0; k < 2; ++k) {
    FootPlan& p = plans[k];
    if (!p.named) continue;
    p.dir = c.w.F * dir[k];
    p.anchor = c.w.origin + c.w.F * (ankle[k] + ball_from_ankle[k]);
    p.anchor.y = c.rest[I(skeleton::leg(sides[k]).toes)].y;  // the toe joint's height standing
  }
}

}  // namespace

glm::vec3 support_ankle(const Ctx& c, Side s, const FootPlan& p, float* ankle_pitch_deg) {
  const FootGeo g = foot_geo(c.sk, s);
  const glm::quat r = yaw_to(p.dir);
  float deg = 0.0f;
  glm::vec3 ankle;
  switch (p.contact) {
    case FootContact::demi_pointe:
      deg = p.pitch_deg >= 0.0f ? p.pitch_deg : c.S.demi_pointe_pitch_deg();
      ankle = p.anchor - pitch(p.dir, deg) * (r * g.ball);
      break;
    case FootContact::pointe: {
      // ankle straight above the toe tips: pitch until the ankle->tip vector is vertical
      const float below = std::atan2(-g.tip.y, std::hypot(g.tip.x, g.tip.z)) / kDeg;
      deg = 90.0f - below;
      ankle = p.anchor + glm::vec3(0, glm::length(g.tip), 0);
      break;
    }
    default:
      ankle = p.anchor - r * g.ball;
      break;
  }
  if (ankle_pitch_deg) *ankle_pitch_deg = deg;
  return ankle;
}

void plan_feet(Ctx& c, FootPlans& plans) {
  const PoseSpec& spec = c.spec;
  const std::array<Side, 2> sides{Side::right, Side::left};
  const Support support = supporting_feet(spec);
  bool any_named = false;
  for (int k = 0; k < 2; ++k) {
    const ExtremityState& e = spec.ext[ext_index(foot_ext(sides[k]))];
    FootPlan& p = plans[k];
    p.pos = e.pos;
    p.named = e.from_named_feet && spec.feet.has_value();
    any_named |= p.named;
    p.contact = e.foot_contact;
    if (support.assumed && support.feet[k]) continue;  // grounded below
    p.support = support.feet[k];
    p.on_floor = p.support || (at_floor_line(e.point) && e.foot_contact == FootContact::touch);
    // a named position stands flat; a foot at the floor line with no contact word stands flat
    // (the commonest meaning)
    if (p.named || (p.support && p.contact == FootContact::none)) p.contact = FootContact::flat;
  }
  if (any_named) named_feet(c, *spec.feet, plans);

  // explicit supporting feet: W sets the lateral place; front/behind one foot length
  for (int k = 0; k < 2; ++k) {
    FootPlan& p = plans[k];
    if (!p.support || p.named) continue;
    const Side s = sides[k];
    const ExtremityState& e = spec.ext[ext_index(foot_ext(s))];
    const float sx = side_sign(s);
    const float lateral = c.m.leg(s).lateral_reach;
    float z = 0.0f;
    if (e.point.depth == Depth::front) z = c.m.foot.length();
    if (e.point.depth == Depth::behind) z = -c.m.foot.length();
    const glm::vec3 dir_local = yaw(sx * c.turnout) * kFront;
    const FootGeo g = foot_geo(c.sk, s);
    const glm::quat r = yaw_to(dir_local);
    // the ankle sits at the notated place; the ball is where the foot meets the floor
    const glm::vec3 ankle_local(sx * static_cast<float>(e.point.width) * lateral, 0.0f, z);
    p.dir = c.w.F * dir_local;
    p.anchor = c.w.origin + c.w.F * (ankle_local + glm::vec3(r * g.ball).x * kLeft +
                                     glm::vec3(r * g.ball).z * kFront);
    p.anchor.y = c.rest[I(skeleton::leg(s).toes)].y;
  }

  // relevé and grand plié change how the supporting feet stand
  for (int k = 0; k < 2; ++k) {
    FootPlan& p = plans[k];
    if (!p.support) continue;
    if (spec.releve) {
      p.contact = *spec.releve == score::ReleveHeight::full ? FootContact::pointe
                                                            : FootContact::demi_pointe;
    } else if (spec.plie == score::PlieDepth::grand &&
               !(spec.feet && spec.feet->position == score::FeetPosition::second) &&
               p.contact == FootContact::flat) {
      // heels rise half way in grand plié, except in second
      p.contact = FootContact::demi_pointe;
      p.pitch_deg = 0.5f * c.S.demi_pointe_pitch_deg();
    }
    if (p.contact == FootContact::demi_pointe || p.contact == FootContact::pointe) {
      // rising, the dancer stays over her feet: the ankle keeps its place, the ball (or the
      // toe tips) comes under it
      const FootGeo g = foot_geo(c.sk, sides[k]);
      const glm::quat r = yaw_to(p.dir);
      const glm::vec3 flat_ball = r * g.ball;
      const glm::vec3 ankle(p.anchor.x - flat_ball.x, 0.0f, p.anchor.z - flat_ball.z);
      if (p.contact == FootContact::pointe) {
        p.anchor = glm::vec3(ankle.x, 0.0f, ankle.z);
      } else {
        const float deg = p.pitch_deg >= 0.0f ? p.pitch_deg : c.S.demi_pointe_pitch_deg();
        const glm::vec3 pitched = pitch(p.dir, deg) * flat_ball;
        p.anchor = glm::vec3(ankle.x + pitched.x, p.anchor.y, ankle.z + pitched.z);
      }
    }
  }

  if (c.airborne) {
    for (auto& p : plans) p.contact = p.support ? FootContact::flat : p.contact;
  }
  if (support.assumed) {
    // nothing bears weight: the lower foot is taken as the supporting one
    const int k = support.feet[0] ? 0 : 1;
    c.warn.add({WarningCode::no_support, spec.ext[ext_index(foot_ext(sides[k]))].pos,
                k == 0 ? J::rightFoot : J::leftFoot, 0.0f, 0.0f});
    plans[k].support = plans[k].on_floor = true;
    plans[k].contact = FootContact::flat;
    const Side s = k == 0 ? Side::right : Side::left;
    const glm::vec3 dir_local = yaw(side_sign(s) * c.turnout) * kFront;
    plans[k].dir = c.w.F * dir_local;
    const FootGeo g = foot_geo(c.sk, s);
    const glm::vec3 hip = torso_pos(c, skeleton::leg(s).upper);
    plans[k].anchor = glm::vec3(hip.x, c.rest[I(skeleton::leg(s).toes)].y, hip.z) +
                      yaw_to(plans[k].dir) * glm::vec3(g.ball.x, 0, g.ball.z);
  }
}

// Root height so that every supporting leg reaches its ankle: straight legs, or for a plié as
// deep as the rules allow. A demi-plié goes as deep as the heels stay down (the ankles'
// dorsiflexion, 90% of its range); a grand plié bends the knees to the preset's angle, with the
// heels down only in second, where the ankles limit it too.
void place_root(Ctx& c, FootPlans& plans) {
  const PoseSpec& spec = c.spec;
  const std::array<Side, 2> sides{Side::right, Side::left};
  struct LegAt {
    bool use = false;
    glm::vec3 hip_off{0.0f};
    float a = 0, b = 0;
  };
  std::array<LegAt, 2> legs{};
  float straight = c.w.root.y;
  bool any = false;
  for (int k = 0; k < 2; ++k) {
    FootPlan& p = plans[k];
    if (!p.support) continue;
    p.ankle = support_ankle(c, sides[k], p, nullptr);
    const auto& leg = c.m.leg(sides[k]);
    LegAt& l = legs[k];
    l.use = true;
    l.a = leg.upper;
    l.b = leg.lower;
    l.hip_off = torso_pos(c, skeleton::leg(sides[k]).upper) - c.w.root;
    const float reach = l.a + l.b;
    const glm::vec3 hip = c.w.root + l.hip_off;
    const float dh = std::hypot(hip.x - p.ankle.x, hip.z - p.ankle.z);
    float y;
    if (dh > reach) {
      c.warn.add({WarningCode::support_unreachable, p.pos, skeleton::leg(sides[k]).foot,
                  dh - reach, reach});
      y = p.ankle.y - l.hip_off.y;
    } else {
      y = p.ankle.y + std::sqrt(reach * reach - dh * dh) - l.hip_off.y;
    }
    straight = any ? std::min(straight, y) : y;
    any = true;
  }
  if (!any) return;
  c.w.root.y = straight;
  if (!spec.plie) return;

  const Preset& pr = c.S.preset();
  const bool demi = *spec.plie == score::PlieDepth::demi;
  const float knee_max = demi ? pr.demi_plie_knee_deg
                              : (spec.feet && spec.feet->position == score::FeetPosition::second
                                     ? pr.grand_plie_second_knee_deg
                                     : pr.grand_plie_knee_deg);
  const float dorsi_max =
      -c.S.limits()[J::leftFoot].swing_a.min * (demi ? 0.9f : 0.97f);
  auto feasible = [&](float y) {
    for (int k = 0; k < 2; ++k) {
      const LegAt& l = legs[k];
      if (!l.use) continue;
      const FootPlan& p = plans[k];
      const glm::vec3 root(c.w.root.x, y, c.w.root.z);
      const glm::vec3 hip = root + l.hip_off;
      glm::vec3 ankle = p.ankle;
      const float dist = glm::length(hip - ankle);
      const float flex = two_bone_flexion(l.a, l.b, dist) / kDeg;
      const bool heel_down = p.contact == FootContact::flat;
      if (flex > knee_max) return false;
      if (heel_down) {
        glm::vec3 knee;
        two_bone(hip, ankle, l.a, l.b, p.dir, knee);
        const glm::vec3 shin = knee - ankle;
        const float dorsi = std::atan2(glm::dot(shin, p.dir), shin.y) / kDeg;
        if (dorsi > dorsi_max) return false;
      }
    }
    return true;
  };
  float lo = straight - 0.6f, hi = straight;  // hi is feasible (straight legs)
  for (int it = 0; it < 16; ++it) {  // 0.6 m / 2^16: 9 µm
    const float mid = 0.5f * (lo + hi);
    if (feasible(mid)) hi = mid; else lo = mid;
  }
  c.w.root.y = hi;
}

}  // namespace engine::rules::detail
