// Steps 7-9 of the solve: the arms (Eq. 1-6, §4.4), the classical hand (§5.2), hands in fifth (§5.3 g).
#include "engine/rules/solve_context.hpp"

#include <algorithm>
#include <cmath>

namespace engine::rules::detail {
namespace {

// The classical hand (preset), as local finger rotations.
void pose_hand(Ctx& c, Side s) {
  const auto& hand = c.S.hand_pose();
  const bool left = s == Side::left;
  const std::size_t first = I(left ? J::leftThumbMetacarpal : J::rightThumbMetacarpal);
  for (std::size_t i = first; i < first + 15; ++i) {
    c.w.local[i] = hand[i];
    c.w.has_local[i] = true;
    c.w.trusted[i] = true;
  }
}

// The middle finger's tip for a wrist at `wrist` with the hand's wanted rotation.
glm::vec3 middle_tip(const Ctx& c, Side s, const glm::vec3& wrist) {
  const bool left = s == Side::left;
  const J h = left ? J::leftHand : J::rightHand;
  const J p = left ? J::leftMiddleProximal : J::rightMiddleProximal;
  const J m = left ? J::leftMiddleIntermediate : J::rightMiddleIntermediate;
  const J d = left ? J::leftMiddleDistal : J::rightMiddleDistal;
  glm::quat r = c.w.want[I(h)];
  glm::vec3 pos = wrist + r * c.sk.offset[I(p)];
  r = r * c.w.local[I(p)];
  pos += r * c.sk.offset[I(m)];
  r = r * c.w.local[I(m)];
  pos += r * c.sk.offset[I(d)];
  r = r * c.w.local[I(d)];
  return pos + r * c.sk.tip[I(d)];
}

// Arms: Eq. 1-6 and §4.4. `widen` pushes a crossed/close hand outwards (metres, hands check).
void solve_arm(Ctx& c, Side s, float widen, glm::vec3* wrist_out) {
  const auto aj = skeleton::arm(s);
  const auto& am = c.m.arm(s);
  const ExtremityState& e = c.spec.ext[ext_index(hand_ext(s))];
  const Preset& pr = c.S.preset();
  const float sx = side_sign(s);
  Work& w = c.w;
  const glm::vec3 shoulder = torso_pos(c, aj.upper);
  const glm::quat body = w.chest;  // arms are read in the body's frame
  const glm::vec3 c_rest = c.rest[I(aj.upper)];
  const glm::vec3 c_rel(c_rest.x, c_rest.y, 0.0f);
  const bool straight = e.shape == ArmShape::straight;
  glm::vec3 wrist, elbow;
  glm::vec3 bend_dir;  // where the elbow goes from the shoulder-wrist line (world)
  const glm::vec3 outward = body * (sx * kLeft);

  if (e.hand_contact != score::HandContact::none) {
    // on the hip (the wrist at the side of the waist) or the shoulder, the elbow out to the side
    const bool hip = e.hand_contact == score::HandContact::on_hip;
    const HandContactPlace& place = hip ? pr.hand_on_hip : pr.hand_on_shoulder;
    const float ref_y = hip ? c.m.stave[3] : c_rest.y;
    const glm::vec3 off = glm::vec3(sx * place.out, ref_y + place.up, place.front) - c_rel;
    wrist = shoulder + body * off;
    bend_dir = outward - pr.hand_contact_elbow_back * (body * kFront);
    two_bone(shoulder, wrist, am.upper, am.lower, bend_dir, elbow);
  } else if (e.bend) {
    glm::vec3 off;
    const float sf = stave_offset(*e.bend, stave_y(c.m, e.bend->height), c_rel, am.upper,
                                  am.lateral_reach, sx, off, nullptr);
    if (sf > kReachTol) c.warn.add({WarningCode::unreachable, e.bend_pos, aj.lower, sf, am.upper});
    elbow = shoulder + body * off;
    // the wrist about the elbow: its height and width as notated, depth from the forearm length
    const glm::vec3 elbow_rel = c_rel + off;
    glm::vec3 woff;
    const float sf2 = stave_offset(e.point, stave_y(c.m, e.point.height), elbow_rel, am.lower,
                                   am.lateral_reach, sx, woff, nullptr);
    if (sf2 > kReachTol) c.warn.add({WarningCode::unreachable, e.pos, aj.hand, sf2, am.lower});
    wrist = elbow + body * woff;
  } else {
    const float l = straight ? am.reach() : c.S.chord(c.S.elbow_deg(e));
    glm::vec3 off;
    float reach_w = 0.0f;
    score::StavePoint pt = e.point;
    if (widen > 0.0f) pt.width += widen / am.lateral_reach;
    const float sf =
        stave_offset(pt, stave_y(c.m, pt.height), c_rel, l, am.lateral_reach, sx, off, &reach_w);
    if (sf > kReachTol) c.warn.add({WarningCode::unreachable, e.pos, aj.hand, sf, l});
    if (pt.depth == Depth::level && std::abs(reach_w - static_cast<float>(pt.width)) > kWidthTol)
      c.warn.add({WarningCode::width_mismatch, e.pos, aj.hand, static_cast<float>(pt.width),
                  reach_w});
    wrist = shoulder + body * off;
    const glm::vec3 u = glm::normalize(wrist - shoulder);
    // §4.2: the elbow on the plane of u and a horizontal vector: not dropped, not raised
    const glm::vec3 up = body * kUp;
    glm::vec3 h = glm::cross(up, u);
    if (glm::length(h) < 0.15f) {
      h = perpendicular(outward, u, any_perpendicular(u));
    } else {
      h = glm::normalize(h);
      const float lat = glm::dot(h, outward);
      if (lat < -kElbowSideTol || (std::abs(lat) <= kElbowSideTol && glm::dot(h, body * kFront) > 0)) h = -h;
    }
    // a position that holds the elbow above the horizontal (en haut) turns h up about u
    if (e.elbow_lift_deg != 0.0f) {
      const glm::vec3 lift = perpendicular(up, u, h);
      h = safe_normalize(std::cos(e.elbow_lift_deg * kDeg) * h + std::sin(e.elbow_lift_deg * kDeg) * lift, h);
    }
    bend_dir = h;
    if (straight) {
      elbow = shoulder + u * am.upper;
      wrist = shoulder + u * am.reach();
    } else {
      two_bone(shoulder, wrist, am.upper, am.lower, bend_dir, elbow);
    }
  }

  // §4.4: orientation. The rest arm bends its elbow towards +Z, palm down (-Y).
  const glm::vec3 down = -kUp;
  struct Oriented {
    glm::quat upper, lower;
    glm::vec3 palm;
  };
  auto orient = [&](const glm::vec3& el) {
    const glm::vec3 upper = el - shoulder, fore = wrist - el;
    const glm::vec3 fn = glm::normalize(fore);
    glm::vec3 flex_dir = perpendicular(fore, glm::normalize(upper), glm::vec3(0));
    glm::vec3 palm;
    if (straight || glm::length(flex_dir) < 0.5f) {
      // straight arm (Fig. 9 right): palm down, the bend plane from the palm
      palm = perpendicular(down, fn, body * kFront);
      const glm::vec3 un = glm::normalize(upper);
      // rest: palm = r x s (left) or s x r (right), so s = palm x r (left) or r x palm (right)
      flex_dir = s == Side::left ? glm::cross(palm, un) : glm::cross(un, palm);
    } else {
      // the palm faces the inside of the arm's curve, turned down by the preset for open arms
      const glm::vec3 inside = perpendicular(-(el - 0.5f * (shoulder + wrist)), fn, down);
      palm = perpendicular(glm::mix(inside, down, e.palm_down), fn, inside);
      // a low oval (bras bas): the palms turn towards the body, so the curved fingers meet in
      // front of the thighs instead of crossing
      if (e.palm_back > 0.0f)
        palm = perpendicular(glm::mix(palm, -(body * kFront), e.palm_back), fn, palm);
      if (e.hand_contact == score::HandContact::on_hip) palm = perpendicular(-outward, fn, down);
    }
    return Oriented{frame_rotation(c.sk.offset[I(aj.lower)], kFront, upper, flex_dir),
                    frame_rotation(c.sk.offset[I(aj.hand)], -kUp, fore, palm), palm};
  };
  Oriented o = orient(elbow);
  if (!straight && !e.bend && e.hand_contact == score::HandContact::none) {
    // the elbow may leave the chord on either side of it; take the side the shoulder and the
    // forearm can turn to (an arm curved behind the body bends the other way round)
    const auto& L = c.S.limits();
    auto excess = [&](const Oriented& x) {
      const glm::quat lu = glm::conjugate(body) * x.upper;
      const glm::quat ll = glm::conjugate(x.upper) * x.lower;
      return skeleton::clamp(L[aj.upper], lu).excess_deg + skeleton::clamp(L[aj.lower], ll).excess_deg;
    };
    const float first = excess(o);
    if (first > kElbowSideExcessDeg) {
      const glm::vec3 inner = shoulder + glm::normalize(wrist - shoulder) *
                                             glm::dot(elbow - shoulder, glm::normalize(wrist - shoulder));
      const glm::vec3 other_elbow = 2.0f * inner - elbow;
      const Oriented o2 = orient(other_elbow);
      if (excess(o2) < first) {
        o = o2;
        elbow = other_elbow;
      }
    }
  }
  const glm::vec3 fn = glm::normalize(wrist - elbow);
  const glm::vec3 palm = o.palm;
  w.want[I(aj.upper)] = o.upper;
  w.want[I(aj.lower)] = o.lower;
  // the wrist continues the curve (rounded) or lifts slightly (arabesque, seed §5.4 b)
  const glm::vec3 hinge = safe_normalize(glm::cross(fn, palm), any_perpendicular(fn));
  float wrist_deg = 0.0f;
  if (straight) {
    wrist_deg = -pr.arabesque_wrist_lift_deg;
  } else if (!e.bend && e.hand_contact == score::HandContact::none) {
    wrist_deg = std::min(pr.wrist_curve_max_deg, pr.wrist_curve_share * (180.0f - c.S.elbow_deg(e)));
  }
  w.want[I(aj.hand)] = axis_angle(hinge, wrist_deg * kDeg) * w.want[I(aj.lower)];
  w.has_want[I(aj.upper)] = w.has_want[I(aj.lower)] = w.has_want[I(aj.hand)] = true;
  pose_hand(c, s);
  if (wrist_out) *wrist_out = wrist;
}

}  // namespace

void solve_arms(Ctx& c) {
  for (int k = 0; k < 2; ++k) solve_arm(c, kSides[k], 0.0f, &c.w.wrist[static_cast<std::size_t>(k)]);
}

// hands far enough apart (seed §5.3 g): fingertips at least min_hand_gap_m apart
void open_hands(Ctx& c) {
  const Preset& pr = c.S.preset();
  const PoseSpec& spec = c.spec;
  // measured across the body (left is +X), so fingers that cross count as negative
  const glm::vec3 across = c.w.chest * kLeft;
  const float gap = glm::dot(middle_tip(c, Side::left, c.w.wrist[1]) -
                                 middle_tip(c, Side::right, c.w.wrist[0]),
                             across);
  const bool crossed = spec.ext[0].point.width < 0 || spec.ext[1].point.width < 0;
  if (gap < pr.min_hand_gap_m && !crossed && !spec.ext[0].bend && !spec.ext[1].bend) {
    const float widen = 0.5f * (pr.min_hand_gap_m - gap) + 0.004f;
    c.warn.add({WarningCode::hands_too_close, spec.ext[0].pos, J::rightHand, gap,
                pr.min_hand_gap_m});
    for (int k = 0; k < 2; ++k)
      solve_arm(c, kSides[k], widen, &c.w.wrist[static_cast<std::size_t>(k)]);
  }
}

}  // namespace engine::rules::detail
