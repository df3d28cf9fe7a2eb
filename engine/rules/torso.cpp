// Steps 1 and 2 of the solve: the centre joints (Eq. 7) and the pelvis under a raised leg behind.
#include "engine/rules/solve_context.hpp"

#include <algorithm>
#include <initializer_list>

namespace engine::rules::detail {
namespace {

struct CentreRange {
  float turn = 0, tilt = 0, bend_forward = 0, bend_back = 0;  // degrees, all positive
};

// Eq. 7: q = q_turn * q_tilt * q_bend. Turn about the vertical (+ left), tilt about the front
// axis (+ towards the dancer's left), bend about the lateral axis (+ forward).
glm::quat centre_rotation(const CentreState& c, const CentreRange& r) {
  const float turn = c.turn * r.turn;
  const float tilt = c.tilt * r.tilt;
  const float bend = c.bend * (c.bend >= 0 ? r.bend_forward : r.bend_back);
  const glm::quat qt = axis_angle(kUp, turn * kDeg);
  const glm::quat ql = axis_angle(-kFront, tilt * kDeg);
  const glm::quat qb = axis_angle(kLeft, bend * kDeg);
  return glm::normalize(qt * ql * qb);
}

CentreRange range_of(const skeleton::Limits& L, std::initializer_list<J> joints) {
  CentreRange r;
  for (J j : joints) {
    const auto& l = L[j];
    r.turn += std::min(-l.twist.min, l.twist.max);
    r.tilt += std::min(-l.swing_b.min, l.swing_b.max);
    r.bend_forward += l.swing_a.max;
    r.bend_back += -l.swing_a.min;
  }
  return r;
}

}  // namespace

float facing_deg(score::Facing f) {
  switch (f) {
    case score::Facing::front: return 0;
    case score::Facing::front_left: return 45;
    case score::Facing::left: return 90;
    case score::Facing::back_left: return 135;
    case score::Facing::back: return 180;
    case score::Facing::back_right: return -135;
    case score::Facing::right: return -90;
    case score::Facing::front_right: return -45;
  }
  return 0;
}

// A leg raised behind further than the hip extends (an arabesque) tilts the pelvis forward and
// opens it towards the working side, as dancers do (seed §5.4 d); the body above keeps the
// orientation the score gives it, so the spine arches to hold it.
void compensate_raised_leg(Ctx& c) {
  constexpr float kMaxTilt = 45.0f, kOpenShare = 0.3f;
  const auto& L = c.S.limits();
  float best_tilt = 0.0f, open = 0.0f;
  for (Side s : {Side::right, Side::left}) {
    const ExtremityState& e = c.spec.ext[ext_index(foot_ext(s))];
    if (e.support || e.from_named_feet || at_floor_line(e.point) ||
        e.point.depth != Depth::behind)
      continue;
    const auto lj = skeleton::leg(s);
    const glm::vec3 c_rest = c.rest[I(lj.upper)];
    glm::vec3 off;
    stave_offset(e.point, stave_y(c.m, e.point.height), glm::vec3(c_rest.x, c_rest.y, 0),
                 c.m.leg(s).reach(), c.m.leg(s).lateral_reach, side_sign(s), off, nullptr);
    const float behind = std::atan2(-off.z, -off.y) / kDeg;  // from hanging straight down
    const float hip_ext = L[lj.upper].swing_a.max;
    if (behind > hip_ext) {
      const float tilt = std::min(kMaxTilt, behind - hip_ext);
      if (tilt > best_tilt) {
        best_tilt = tilt;
        c.w.compensation_pos = e.pos;
        open = side_sign(s) * -kOpenShare * tilt;  // the working hip opens backwards
      }
    }
  }
  c.w.pelvis_extra = axis_angle(kUp, open * kDeg) * axis_angle(kLeft, best_tilt * kDeg);
}

void solve_centre(Ctx& c) {
  const auto& L = c.S.limits();
  const CentreRange pelvis_range{30.0f, 20.0f, 30.0f, 15.0f};
  const CentreRange body_range = range_of(L, {J::spine, J::chest});
  const CentreRange head_range = range_of(L, {J::neck, J::head});
  const glm::quat qp = centre_rotation(c.spec.pelvis, pelvis_range) * c.w.pelvis_extra;
  const glm::quat qb = centre_rotation(c.spec.body, body_range);
  const glm::quat qh = centre_rotation(c.spec.head, head_range);
  Work& w = c.w;
  w.hips = w.F * qp;
  w.spine = w.F * glm::slerp(qp, qb, 0.5f);
  w.chest = w.F * qb;
  w.want[I(J::hips)] = w.hips;
  w.want[I(J::spine)] = w.spine;
  w.want[I(J::chest)] = w.chest;
  // the head's rotation is Eq. 7 as a whole; the neck carries a share of it
  const float share = c.S.preset().head_neck_share;
  w.want[I(J::neck)] = w.chest * glm::slerp(kIdentity, qh, share);
  w.want[I(J::head)] = w.chest * qh;
  w.want[I(J::leftShoulder)] = w.chest;
  w.want[I(J::rightShoulder)] = w.chest;
  for (J j : {J::hips, J::spine, J::chest, J::neck, J::head, J::leftShoulder, J::rightShoulder})
    w.has_want[I(j)] = true;
}

glm::vec3 torso_pos(const Ctx& c, J j) {
  const auto& off = c.sk.offset;
  const Work& w = c.w;
  const glm::vec3 spine = w.root + w.hips * off[I(J::spine)];
  const glm::vec3 chest = spine + w.spine * off[I(J::chest)];
  switch (j) {
    case J::hips: return w.root;
    case J::spine: return spine;
    case J::chest: return chest;
    case J::leftUpperLeg:
    case J::rightUpperLeg: return w.root + w.hips * off[I(j)];
    case J::leftUpperArm:
    case J::rightUpperArm: {
      const J sh = j == J::leftUpperArm ? J::leftShoulder : J::rightShoulder;
      return chest + w.chest * off[I(sh)] + w.chest * off[I(j)];
    }
    default: return chest;
  }
}

}  // namespace engine::rules::detail
