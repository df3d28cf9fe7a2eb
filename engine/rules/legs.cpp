// Steps 5 and 6 of the solve: the legs (Eq. 4-6, turnout) and the fifth's capsule check (§5.3 d).
#include "engine/rules/solve_context.hpp"

#include <algorithm>
#include <cmath>

namespace engine::rules::detail {
namespace {

// Turnout: rotate `patella` about the leg axis `up_leg` (from the distal joint towards the
// proximal one) outwards by `deg`.
glm::vec3 turn_out(const glm::vec3& patella, const glm::vec3& up_leg, Side s, float deg) {
  return axis_angle(up_leg, side_sign(s) * deg * kDeg) * patella;
}

// Both feet still placed by the named first position, standing flat: the knees close.
bool stands_in_first(const Ctx& c) {
  const auto& spec = c.spec;
  if (!spec.feet || spec.plie || spec.releve) return false;
  if (spec.feet->position != score::FeetPosition::first) return false;
  return spec.ext[ext_index(score::Extremity::right_foot)].from_named_feet &&
         spec.ext[ext_index(score::Extremity::left_foot)].from_named_feet;
}

// A straight leg's knee drawn back by `deg` past straight (away from `patella`), the hip and the
// ankle kept: the knee leaves the hip-ankle line by the height of the triangle whose sides are
// the two bones and whose angle at the knee is 180° - deg.
glm::vec3 pulled_up_knee(const glm::vec3& hip, const glm::vec3& ankle, float upper, float lower,
                         const glm::vec3& patella, float deg) {
  const glm::vec3 axis = safe_normalize(ankle - hip, -kUp);
  const glm::vec3 back = -perpendicular(patella, axis, patella);
  const float inner = (180.0f - deg) * kDeg;
  const float chord = std::sqrt(upper * upper + lower * lower - 2.0f * upper * lower * std::cos(inner));
  const float along = (upper * upper - lower * lower + chord * chord) / (2.0f * chord);
  const float off = std::sqrt(std::max(0.0f, upper * upper - along * along));
  return hip + axis * (along * glm::length(ankle - hip) / chord) + back * off;
}

// A raised leg placed by a rule rather than by its sign: the ankle and the knee's direction.
struct LegOverride {
  glm::vec3 ankle{0.0f};
  glm::vec3 knee_dir{0.0f};  // world, where the knee goes from the hip-ankle line
};

void solve_leg(Ctx& c, Side s, FootPlan& p, float airborne_lift,
               const LegOverride* ov = nullptr) {
  const auto lj = skeleton::leg(s);
  const auto& lm = c.m.leg(s);
  const ExtremityState& e = c.spec.ext[ext_index(foot_ext(s))];
  const Preset& pr = c.S.preset();
  const float sx = side_sign(s);
  Work& w = c.w;
  const glm::vec3 hip = torso_pos(c, lj.upper);
  const FootGeo g = foot_geo(c.sk, s);
  const float hip_turn = c.turnout * pr.hip_turnout_share;
  const float tibia_turn = c.turnout * pr.tibia_turnout_share;
  const float foot_turn = c.turnout * pr.foot_turnout_share;

  glm::vec3 ankle;
  glm::vec3 tip_target{0.0f};
  bool touch = false;
  if (p.support && airborne_lift <= 0.0f) {
    ankle = support_ankle(c, s, p, nullptr);
  } else if (p.support) {
    // airborne: the legs hang straight to the position's place, lifted with the root
    glm::vec3 a = support_ankle(c, s, p, nullptr);
    const float dh = std::hypot(hip.x - a.x, hip.z - a.z);
    const float l = lm.reach();
    ankle = glm::vec3(a.x, hip.y - std::sqrt(std::max(0.0f, l * l - dh * dh)), a.z);
  } else if (ov) {
    ankle = ov->ankle;
  } else {
    // raised or touching foot: Eq. 1-3 about the hip, in the dancer's upright frame
    const glm::vec3 c_rest = c.rest[I(lj.upper)];
    const glm::vec3 c_rel(c_rest.x, c_rest.y, 0.0f);  // the limb origin from the centre line
    glm::vec3 off;
    float reach_w = 0.0f;
    const float lateral = lm.lateral_reach;
    if (e.foot_contact == FootContact::touch && at_floor_line(e.point)) {
      touch = true;
      const float l_eff = lm.reach() + glm::length(g.tip);
      const float y_floor_rel = 0.0f - hip.y + c_rest.y;  // the floor in rest-relative terms
      const float shortfall = stave_offset(e.point, y_floor_rel, c_rel, l_eff, lateral, sx, off,
                                           &reach_w);
      if (shortfall > kReachTol) c.warn.add({WarningCode::unreachable, e.pos, lj.foot, shortfall, l_eff});
      tip_target = hip + w.F * off;
      tip_target.y = 0.0f;
      ankle = hip + (tip_target - hip) * (lm.reach() / std::max(kReachTol, glm::length(tip_target - hip)));
    } else {
      const float y_rel = stave_y(c.m, e.point.height);
      const float l = lm.reach();
      const float shortfall = stave_offset(e.point, y_rel, c_rel, l, lateral, sx, off, &reach_w);
      if (shortfall > kReachTol) c.warn.add({WarningCode::unreachable, e.pos, lj.foot, shortfall, l});
      ankle = hip + w.F * off;
    }
    if (e.point.depth == Depth::level && std::abs(reach_w - static_cast<float>(e.point.width)) > kWidthTol)
      c.warn.add({WarningCode::width_mismatch, e.pos, lj.foot, static_cast<float>(e.point.width),
                  reach_w});
  }

  // the knee: explicit (Eq. 6), else straight, else bent over the toes
  const glm::vec3 leg_dir = safe_normalize(ankle - hip, -kUp);
  glm::vec3 patella;
  if (p.support) {
    // a straight leg turns out mostly from the hip (the shin and foot add their shares); a bent
    // one puts the knee over the toes, less what the shin turns below the knee
    const bool bent = glm::length(ankle - hip) < lm.reach() - kStraightLegTol;
    patella = perpendicular(p.dir, leg_dir, w.F * kFront);
    patella = axis_angle(-leg_dir, -sx * (bent ? tibia_turn : tibia_turn + foot_turn) * kDeg) * patella;
    patella = perpendicular(patella, leg_dir, w.F * kFront);
  } else {
    // the neutral patella carried by the shortest swing from the rest leg, then turned out
    const glm::vec3 rest_dir = glm::normalize(c.sk.offset[I(lj.lower)] + c.sk.offset[I(lj.foot)]);
    const glm::vec3 local_dir = glm::conjugate(w.F) * leg_dir;  // in the dancer's frame
    patella = w.F * (shortest_arc(rest_dir, local_dir) * kFront);
    patella = perpendicular(turn_out(patella, -leg_dir, s, hip_turn), leg_dir, w.F * kFront);
  }
  if (ov) patella = perpendicular(ov->knee_dir, leg_dir, patella);
  glm::vec3 knee;
  if (e.bend && !ov) {
    const glm::vec3 c_rest = c.rest[I(lj.upper)];
    glm::vec3 off;
    const float sf = stave_offset(*e.bend, stave_y(c.m, e.bend->height),
                                  glm::vec3(c_rest.x, c_rest.y, 0), lm.upper, lm.lateral_reach, sx,
                                  off, nullptr);
    if (sf > kReachTol) c.warn.add({WarningCode::unreachable, e.bend_pos, lj.lower, sf, lm.upper});
    knee = hip + w.F * off;
    if (!p.support) {
      // §4.3 for the leg: the ankle about the knee, at its notated height and width, its depth
      // from the shank's length
      const glm::vec3 knee_rel = glm::vec3(c_rest.x, c_rest.y, 0) + off;
      glm::vec3 foff;
      const float sf2 = stave_offset(e.point, stave_y(c.m, e.point.height), knee_rel, lm.lower,
                                     lm.lateral_reach, sx, foff, nullptr);
      if (sf2 > kReachTol) c.warn.add({WarningCode::unreachable, e.pos, lj.foot, sf2, lm.lower});
      ankle = knee + w.F * foff;
    } else {
      patella = perpendicular(knee - 0.5f * (hip + ankle), leg_dir, patella);
      two_bone(hip, ankle, lm.upper, lm.lower, patella, knee);
    }
  } else {
    const float sf = two_bone(hip, ankle, lm.upper, lm.lower, patella, knee);
    if (sf > kSupportShortTol && p.support)
      c.warn.add({WarningCode::support_unreachable, p.pos, lj.foot, sf, lm.reach()});
    if (p.support && stands_in_first(c) && glm::length(ankle - hip) >= lm.reach() - kStraightLegTol)
      knee = pulled_up_knee(hip, ankle, lm.upper, lm.lower, patella, pr.first_knee_hyperextension_deg);
    if (p.support) {
      // a bent supporting leg whose hip would have to turn out past its range: the knee comes
      // in by the excess (the knee no longer quite over the toes), rather than the hip breaking
      const auto& lim = c.S.limits()[lj.upper];
      auto twist_excess = [&](const glm::vec3& kn, const glm::vec3& pat) {
        const glm::vec3 th = kn - hip;
        const glm::quat q = frame_rotation(c.sk.offset[I(lj.lower)], kFront, th,
                                           perpendicular(pat, glm::normalize(th), pat));
        const float t = skeleton::decompose(lim, glm::conjugate(w.hips) * q).twist;
        return t < lim.twist.min ? t - lim.twist.min : (t > lim.twist.max ? t - lim.twist.max : 0.0f);
      };
      const float ex = twist_excess(knee, patella);
      if (std::abs(ex) > kTwistExcessDeg) {
        for (float sign : {1.0f, -1.0f}) {
          const glm::vec3 pat2 = axis_angle(leg_dir, sign * std::abs(ex) * kDeg) * patella;
          glm::vec3 knee2;
          glm::vec3 ankle2 = ankle;
          two_bone(hip, ankle2, lm.upper, lm.lower, pat2, knee2);
          if (std::abs(twist_excess(knee2, pat2)) < std::abs(ex) * 0.5f) {
            patella = pat2;
            knee = knee2;
            break;
          }
        }
      }
    }
  }

  w.leg[s == Side::right ? 0 : 1] = {hip, knee, ankle};
  // thigh and shin rotations: the rest patella looks forward (+Z). A bent knee faces away from
  // where the shin goes (its hinge decides); a straight one where the turnout turned it.
  const glm::vec3 thigh = knee - hip, shin = ankle - knee;
  bool knee_bent = false;
  {
    const glm::vec3 bend = perpendicular(shin, glm::normalize(thigh), glm::vec3(0.0f));
    // a knee drawn back past straight (pulled_up_knee) bends towards the patella: not a flexion
    if (glm::length(bend) > 0.5f && angle_between_deg(thigh, shin) > kBentKneeDeg &&
        glm::dot(bend, patella) < 0.0f) {
      patella = -bend;
      knee_bent = true;
    }
  }
  const glm::vec3 knee_front_thigh = perpendicular(patella, glm::normalize(thigh), patella);
  w.want[I(lj.upper)] = frame_rotation(c.sk.offset[I(lj.lower)], kFront, thigh, knee_front_thigh);
  // the front of the shin: where the thigh comes from when the knee is bent (a pure hinge)
  glm::vec3 knee_front_shin =
      knee_bent ? perpendicular(glm::normalize(thigh), glm::normalize(shin), patella)
                : perpendicular(patella, glm::normalize(shin), patella);
  knee_front_shin = turn_out(knee_front_shin, -glm::normalize(shin), s, tibia_turn);
  w.want[I(lj.lower)] = frame_rotation(c.sk.offset[I(lj.foot)], kFront, shin, knee_front_shin);
  w.has_want[I(lj.upper)] = w.has_want[I(lj.lower)] = true;

  // the foot and the toes
  const glm::quat shin_rot = w.want[I(lj.lower)];
  if (p.support && airborne_lift <= 0.0f) {
    float deg = 0.0f;
    support_ankle(c, s, p, &deg);
    const glm::quat flat = yaw_to(p.dir);
    const glm::quat pitched = pitch(p.dir, deg) * flat;
    w.want[I(lj.foot)] = pitched;
    w.has_want[I(lj.foot)] = true;
    w.world_locked[I(lj.foot)] = w.world_locked[I(lj.toes)] = true;
    if (p.contact == FootContact::pointe) {
      w.local[I(lj.toes)] = kIdentity;
    } else {
      w.want[I(lj.toes)] = flat;  // the toes stay flat on the floor
      w.has_want[I(lj.toes)] = true;
    }
    if (p.contact == FootContact::pointe || p.contact == FootContact::demi_pointe) {
      w.has_local[I(lj.toes)] = p.contact == FootContact::pointe;
    }
  } else if (touch) {
    // tendu: the pointed foot's tips on the floor at the notated place
    // pointed in line with the shin, the top of the foot faces where the knee faces
    const glm::vec3 instep = shin_rot * kFront;
    w.want[I(lj.foot)] = frame_rotation(g.tip, kUp, tip_target - ankle, instep);
    w.has_want[I(lj.foot)] = true;
    w.local[I(lj.toes)] = kIdentity;
    w.has_local[I(lj.toes)] = true;
  } else {
    // a foot off the floor points: ankle plantar flexion, the toes continue the line
    const auto& lim = c.S.limits();
    skeleton::SwingTwist st;
    st.swing_a = c.S.pointed_ankle_deg();
    st.twist = -foot_turn;  // abduction (toes out) is negative twist, both sides (mirrored)
    w.local[I(lj.foot)] = skeleton::compose(lim[lj.foot], st);
    w.has_local[I(lj.foot)] = true;
    skeleton::SwingTwist tt;
    tt.swing_a = pr.pointed_toes_deg;
    w.local[I(lj.toes)] = skeleton::compose(lim[lj.toes], tt);
    w.has_local[I(lj.toes)] = true;
  }
}

float leg_overlap(const std::array<std::array<glm::vec3, 3>, 2>& leg, const LegRadii& r,
                  float compression) {
  const auto& segR = leg[0];  // right: hip, knee, ankle
  const auto& segL = leg[1];
  auto radius = [&](int seg, float t) {
    return seg == 0 ? r.thigh_top + (r.knee - r.thigh_top) * t
                    : (t < 0.3f ? r.knee + (r.calf - r.knee) * (t / 0.3f)
                                : r.calf + (r.ankle - r.calf) * ((t - 0.3f) / 0.7f));
  };
  float worst = 0.0f;
  for (int a = 0; a < 2; ++a) {
    for (int b = 0; b < 2; ++b) {
      float s, t;
      const float d = segment_distance(segL[a], segL[a + 1], segR[b], segR[b + 1], s, t);
      // the top of both thighs meets at the pelvis by construction: skip the hip region
      if (a == 0 && b == 0 && s < 0.25f && t < 0.25f) continue;
      const float need = radius(a, s) + radius(b, t) - compression;
      worst = std::max(worst, need - d);
    }
  }
  return worst;
}

// Retiré and passé: a raised foot notated with a bent knee near the centre line at about the
// supporting knee's height (stave 1.7-2.6, |W| <= 0.25), the other foot standing. The rule places the pointed toe
// against the supporting knee, on the notated side (front, level: the side, behind), and opens
// the working knee to the side with the turnout, a little in front of the hips' line; the
// notated knee sign gives way to it.
bool is_retire(const Ctx& c, Side s, const FootPlans& plans) {
  const std::size_t k = s == Side::right ? 0 : 1;
  const ExtremityState& e = c.spec.ext[ext_index(foot_ext(s))];
  return !c.airborne && !plans[k].support && plans[1 - k].support && e.bend.has_value() &&
         e.foot_contact != FootContact::touch && e.point.height >= kRetireLowH &&
         e.point.height <= kRetireHighH && std::abs(e.point.width) <= kRetireMaxW;
}

// The pointed foot's toe tips for the leg as solved into Work.
glm::vec3 toe_tip(const Ctx& c, Side s) {
  const auto lj = skeleton::leg(s);
  const glm::vec3 ankle = c.w.leg[s == Side::right ? 0 : 1][2];
  const glm::quat foot = c.w.want[I(lj.lower)] * c.w.local[I(lj.foot)];
  const glm::quat toes = foot * c.w.local[I(lj.toes)];
  return ankle + foot * c.sk.offset[I(lj.toes)] + toes * c.sk.tip[I(lj.toes)];
}

void solve_retire(Ctx& c, Side s, FootPlans& plans) {
  const std::size_t k = s == Side::right ? 0 : 1;
  const ExtremityState& e = c.spec.ext[ext_index(foot_ext(s))];
  const glm::vec3 knee = c.w.leg[1 - k][1];  // the supporting knee, solved first
  const glm::vec3 front = c.w.F * kFront;
  const glm::vec3 outward = c.w.F * (side_sign(s) * kLeft);
  const float touch = c.S.leg_radii().knee + kToeHalfThickness;
  glm::vec3 target = knee;
  if (e.point.depth == Depth::front) target += front * touch;
  if (e.point.depth == Depth::behind) target -= front * touch;
  if (e.point.depth == Depth::level) target += outward * touch;
  // the knee to the side with the turnout, a little in front of the hips' line
  const float forward_deg = (90.0f - c.turnout) + kRetireKneeForwardDeg;
  LegOverride ov;
  ov.knee_dir = axis_angle(c.w.F * kUp, -side_sign(s) * forward_deg * kDeg) * outward;
  const glm::vec3 hip = torso_pos(c, skeleton::leg(s).upper);
  ov.ankle = target - glm::normalize(target - hip) * 0.1f;
  for (int it = 0; it < kRetireIterations; ++it) {
    solve_leg(c, s, plans[k], 0.0f, &ov);
    ov.ankle += target - toe_tip(c, s);
  }
  solve_leg(c, s, plans[k], 0.0f, &ov);
}

}  // namespace

void solve_legs(Ctx& c, FootPlans& plans) {
  for (int k = 0; k < 2; ++k)
    if (!is_retire(c, kSides[k], plans)) solve_leg(c, kSides[k], plans[k], c.airborne ? 1.0f : 0.0f);
  for (int k = 0; k < 2; ++k)
    if (is_retire(c, kSides[k], plans)) solve_retire(c, kSides[k], plans);
}

// legs that would pass through each other (seed §5.3 d): move the feet apart along the
// front-back line until the capsules only touch (soft tissue compresses 1 cm on each leg)
float separate_legs(Ctx& c, FootPlans& plans) {
  if (!(plans[0].support && plans[1].support && !c.airborne)) return 0.0f;
  Work& w = c.w;
  const LegRadii& radii = c.S.leg_radii();
  constexpr float kCompression = 0.020f;
  float overlap = leg_overlap(w.leg, radii, kCompression);
  float moved = 0.0f;
  for (int iter = 0; iter < 3 && overlap > kOverlapTol; ++iter) {
    // the gap between the legs grows linearly from the hips to the feet
    const float hip_y = w.leg[1][0].y;
    const float knee_y = 0.5f * (w.leg[0][1].y + w.leg[1][1].y);
    const float ankle_y = 0.5f * (w.leg[0][2].y + w.leg[1][2].y);
    const float gain = (hip_y - ankle_y) / std::max(0.05f, hip_y - knee_y);
    const float step = 0.5f * (overlap * gain) + kOverlapStep;  // each foot moves half
    const glm::vec3 fwd = w.F * kFront;
    const int front = glm::dot(plans[0].anchor - plans[1].anchor, fwd) >= 0.0f ? 0 : 1;
    plans[front].anchor += fwd * step;
    plans[1 - front].anchor -= fwd * step;
    moved += 2.0f * step;
    place_root(c, plans);
    for (int k = 0; k < 2; ++k) solve_leg(c, kSides[k], plans[k], 0.0f);
    overlap = leg_overlap(w.leg, radii, kCompression);
  }
  // a named position's rule already means "as close as the legs allow": its correction is part
  // of the rule; feet placed by explicit signs are reported
  const bool named = plans[0].named && plans[1].named;
  if (moved > 0.0f && (!named || overlap > kOverlapTol))
    c.warn.add({WarningCode::legs_intersect, c.spec.feet ? c.spec.feet->pos : plans[0].pos,
                J::rightUpperLeg, moved, overlap});
  return moved;
}

}  // namespace engine::rules::detail
