#include "engine/rules/solver.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <cstdio>
#include <cstdlib>

#include "engine/rules/math.hpp"

namespace engine::rules {

using namespace detail;
using score::Depth;
using score::Extremity;
using score::FootContact;
using skeleton::JointId;
using skeleton::kJointCount;
using skeleton::Side;
using J = JointId;

namespace {

constexpr std::size_t I(J j) { return skeleton::index(j); }

const glm::vec3 kUp(0, 1, 0), kFront(0, 0, 1), kLeft(1, 0, 0);
const glm::quat kIdentity(1, 0, 0, 0);

float side_sign(Side s) { return s == Side::left ? 1.0f : -1.0f; }
Extremity hand_ext(Side s) { return s == Side::left ? Extremity::left_hand : Extremity::right_hand; }
Extremity foot_ext(Side s) { return s == Side::left ? Extremity::left_foot : Extremity::right_foot; }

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

struct CentreRange {
  float turn = 0, tilt = 0, bend_forward = 0, bend_back = 0;  // degrees, all positive
};

// Eq. 7: q = q_turn * q_tilt * q_bend. Turn about the vertical (+ left), tilt about the front
// axis (+ towards the dancer's left), bend about the lateral axis (+ forward).
glm::quat centre_rotation(const CentreState& c, const CentreRange& r) {
  const float turn = c.turn * r.turn;
  const float tilt = c.tilt * r.tilt;
  const float bend = c.bend * (c.bend >= 0 ? r.bend_forward : r.bend_back);
  const glm::quat qt = axis_angle(kUp, turn);
  const glm::quat ql = axis_angle(-kFront, tilt);
  const glm::quat qb = axis_angle(kLeft, bend);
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

// Everything solve() works on, on the stack.
struct Work {
  std::array<glm::quat, kJointCount> want{};  // desired world rotations
  std::array<bool, kJointCount> has_want{};
  std::array<glm::quat, kJointCount> local{};  // fixed local rotations (fingers, toes, ...)
  std::array<bool, kJointCount> has_local{};
  std::array<bool, kJointCount> world_locked{};  // keep the world rotation (feet on the floor)
  glm::quat pelvis_extra{1, 0, 0, 0};  // compensation for a raised leg behind (arabesque)
  score::SourcePos compensation_pos;   // the raised leg that caused it
  std::array<std::array<glm::vec3, 3>, 2> leg{};  // [right, left][hip, knee, ankle] as solved
  std::array<bool, kJointCount> trusted{};  // built inside its range: no clamp needed
  glm::quat F{1, 0, 0, 0};  // facing
  glm::vec3 origin{0.0f};   // the dancer's place on the floor
  glm::vec3 root{0.0f};
  glm::quat hips{1, 0, 0, 0}, spine{1, 0, 0, 0}, chest{1, 0, 0, 0};
};

struct FootPlan {
  bool support = false;
  bool on_floor = false;   // support or touch
  bool named = false;      // placed by the feet position rule
  FootContact contact = FootContact::flat;
  glm::vec3 anchor{0.0f};  // flat/demi-pointe: the ball (toe joint) on the floor; pointe and
                           // touch: the toe tips; raised: unused. World space.
  glm::vec3 dir{0, 0, 1};  // the foot's direction on the floor (world, horizontal)
  glm::vec3 ankle{0.0f};   // the ankle target (world)
  float pitch_deg = -1.0f; // demi-pointe's ankle pitch when not the preset's (half-raised heels)
  score::SourcePos pos;
};

}  // namespace

WorldPose world_pose(const skeleton::Skeleton& s, const KeyPose& k) {
  WorldPose w;
  skeleton::forward(s, k.local, k.root, w.rot, w.pos);
  return w;
}

Solver::Solver(const skeleton::Skeleton& s, skeleton::Profile profile, const Settings& settings)
    : skel_(s),
      m_(skeleton::measure(s)),
      limits_(skeleton::make_limits(s, profile)),
      preset_(rules::preset(settings.style)),
      settings_(settings),
      rest_(skeleton::rest_positions(s)) {
  const float a = m_.left_arm.upper, b = m_.left_arm.lower;
  const float interior = std::clamp(settings_.rounded_deg, 120.0f, 180.0f) * kDeg;
  rounded_chord_ = std::sqrt(std::max(0.0f, a * a + b * b - 2 * a * b * std::cos(interior)));
  // a pointed foot continues the shin: the ankle-to-ball line turned down to vertical
  {
    const glm::vec3 ball = s.offset[I(J::leftToes)];
    pointed_ankle_deg_ = 90.0f - std::atan2(-ball.y, std::hypot(ball.x, ball.z)) / kDeg +
                         (preset_.pointed_ankle_deg - 70.0f);
  }
  hand_.fill(glm::quat(1, 0, 0, 0));
  // the classical hand of the preset, as local finger rotations (constant per solver)
  const HandShape& hs = preset_.hand;
  for (bool left : {true, false}) {
    const J base = left ? J::leftIndexProximal : J::rightIndexProximal;
    for (int f = 0; f < 4; ++f) {
      for (int k = 0; k < 3; ++k) {
        const J j = static_cast<J>(I(base) + static_cast<std::size_t>(f * 3 + k));
        skeleton::SwingTwist st;
        st.swing_a = hs.flex[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)];
        if (k == 0) st.swing_b = hs.spread[static_cast<std::size_t>(f)];
        hand_[I(j)] = skeleton::clamp(limits_[j], skeleton::compose(limits_[j], st)).q;
      }
    }
    const J tm = left ? J::leftThumbMetacarpal : J::rightThumbMetacarpal;
    const J tp = left ? J::leftThumbProximal : J::rightThumbProximal;
    const J td = left ? J::leftThumbDistal : J::rightThumbDistal;
    skeleton::SwingTwist st;
    st.swing_b = -hs.thumb_opposition;  // towards the palm
    hand_[I(tm)] = skeleton::clamp(limits_[tm], skeleton::compose(limits_[tm], st)).q;
    st = {};
    st.swing_a = hs.thumb_proximal;
    hand_[I(tp)] = skeleton::clamp(limits_[tp], skeleton::compose(limits_[tp], st)).q;
    st = {};
    st.swing_a = hs.thumb_distal;
    hand_[I(td)] = skeleton::clamp(limits_[td], skeleton::compose(limits_[td], st)).q;
  }
  // the named crossed positions, standing: how far apart front to back the legs need the feet
  named_gap_.fill(0.0f);
  for (auto pos : {score::FeetPosition::third, score::FeetPosition::fourth,
                   score::FeetPosition::fifth}) {
    for (auto side : {score::Side::right, score::Side::left}) {
      PoseSpec spec = rest_spec(preset_);
      spec.feet->position = pos;
      spec.feet->front = side;
      KeyPose tmp;
      named_gap_[static_cast<std::size_t>(pos) * 2 + (side == score::Side::left ? 1 : 0)] =
          solve_impl(spec, tmp);
    }
  }
}

bool Solver::is_error(const Warning& w) const {
  if (w.code != WarningCode::unreachable) return false;
  return w.value > kUnreachableErrorFraction * w.limit;
}

namespace {

// ---- the solve, split in steps that share Work ----

struct Ctx {
  const Solver& S;
  const skeleton::Skeleton& sk;
  const skeleton::Measures& m;
  const std::array<glm::vec3, kJointCount>& rest;
  const PoseSpec& spec;
  Work& w;
  Warnings& warn;
  float turnout;
};

float stave_y(const skeleton::Measures& m, double h) {
  const double hc = std::clamp(h, 1.0, 6.0);
  const int lo = std::min(5, static_cast<int>(std::floor(hc)));
  const double p = hc - lo;  // Eq. 1
  return static_cast<float>(m.stave[lo] + p * (m.stave[lo + 1] - m.stave[lo]));
}

// Eq. 1-3 in the frame of the limb's origin: the point's offset (x outward-signed world-aligned
// in the dancer frame) for a limb of reach `l` rooted at rest position `c`. `lateral` is what
// width 1 means. Returns the shortfall (>0 when the point had to be pulled in to the reach).
float stave_offset(const score::StavePoint& p, float y_target, const glm::vec3& c, float l,
                   float lateral, float sx, glm::vec3& out, float* reach_width) {
  const float dy = y_target - c.y;
  float shortfall = 0.0f;
  if (p.depth == Depth::level) {
    float dy2 = dy;
    if (std::abs(dy2) > l) {
      shortfall = std::abs(dy2) - l;
      dy2 = std::copysign(l, dy2);
    }
    const float dx = std::sqrt(std::max(0.0f, l * l - dy2 * dy2));  // Eq. 2
    const float dir = p.width < 0 ? -1.0f : 1.0f;
    out = glm::vec3(sx * dir * dx, dy2, 0.0f);
    if (reach_width) *reach_width = (std::abs(c.x) * dir + dx) / lateral * dir;
    return shortfall;
  }
  const float x_centre = static_cast<float>(p.width) * lateral;  // from the centre line
  float dx = sx * x_centre - c.x;                                // from the limb's origin
  float dy2 = dy;
  float rem = l * l - dx * dx - dy2 * dy2;
  if (rem < 0.0f) {
    const float planar = std::sqrt(dx * dx + dy2 * dy2);
    shortfall = planar - l;
    dx *= l / planar;
    dy2 *= l / planar;
    rem = 0.0f;
  }
  const float dz = std::sqrt(rem) * (p.depth == Depth::front ? 1.0f : -1.0f);  // Eq. 3
  out = glm::vec3(dx, dy2, dz);
  return shortfall;
}

score::SourcePos pos_for_joint(const PoseSpec& spec, J j, const score::SourcePos& compensation) {
  if (j == J::hips || j == J::spine || j == J::chest) {
    if (compensation.line != 0) return compensation;
    return j == J::hips ? spec.pelvis.pos : spec.body.pos;
  }
  if (j == J::neck || j == J::head) return spec.head.pos;
  const std::string_view n = skeleton::name(j);
  const bool left = n.starts_with("left");
  if (n.find("Leg") != std::string_view::npos || n.find("Foot") != std::string_view::npos ||
      n.find("Toes") != std::string_view::npos) {
    return spec.ext[ext_index(left ? Extremity::left_foot : Extremity::right_foot)].pos;
  }
  return spec.ext[ext_index(left ? Extremity::left_hand : Extremity::right_hand)].pos;
}

// The statement a joint's correction is blamed on; the frame itself when nothing names it.
score::SourcePos pos_for(const PoseSpec& spec, J j, const score::SourcePos& compensation = {}) {
  const score::SourcePos p = pos_for_joint(spec, j, compensation);
  return p.line != 0 ? p : spec.frame_pos;
}

// Stave heights -> world-relative heights, used before the legs are solved.
float stave_y(const skeleton::Measures& m, double h);
float stave_offset(const score::StavePoint& p, float y_target, const glm::vec3& c, float l,
                   float lateral, float sx, glm::vec3& out, float* reach_width);

// A leg raised behind further than the hip extends (an arabesque) tilts the pelvis forward and
// opens it towards the working side, as dancers do (seed §5.4 d); the body above keeps the
// orientation the score gives it, so the spine arches to hold it.
void raised_leg_compensation(Ctx& c) {
  constexpr float kMaxTilt = 45.0f, kOpenShare = 0.3f;
  const auto& L = c.S.limits();
  float best_tilt = 0.0f, open = 0.0f;
  for (Side s : {Side::right, Side::left}) {
    const ExtremityState& e = c.spec.ext[ext_index(foot_ext(s))];
    if (e.support || e.from_named_feet || e.point.height <= 1.0 + 1e-9 ||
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
  c.w.pelvis_extra = axis_angle(kUp, open) * axis_angle(kLeft, best_tilt);
}

void solve_torso(Ctx& c) {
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

// World position of a torso-chain joint for the current root and torso rotations.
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

// Foot geometry on the floor: the rest vectors from the ankle.
struct FootGeo {
  glm::vec3 ball;  // ankle -> toe joint (rest, foot-local = world at rest)
  glm::vec3 tip;   // ankle -> toe tips
  glm::vec3 heel;  // ankle -> heel point
};
FootGeo foot_geo(const skeleton::Skeleton& sk, Side s) {
  const auto lj = skeleton::leg(s);
  FootGeo g;
  g.ball = sk.offset[I(lj.toes)];
  g.tip = g.ball + sk.tip[I(lj.toes)];
  g.heel = s == Side::left ? sk.left_heel : sk.right_heel;
  return g;
}

glm::quat yaw(float deg) { return axis_angle(kUp, deg); }

// The yaw taking +Z to the horizontal unit direction `dir` (the rotation of a flat foot).
glm::quat yaw_to(const glm::vec3& dir) {
  const float dz = dir.z, dx = dir.x;
  if (dz < -0.9999f) return glm::quat(0, 0, 1, 0);
  return glm::normalize(glm::quat(1.0f + dz, 0.0f, dx, 0.0f));
}

// Plantar flexion (about the foot's lateral axis) of the foot whose direction is `dir`.
glm::quat pitch(const glm::vec3& dir, float deg) {
  // cross(up, dir) points to the foot's left; a positive turn about it lowers the toes
  const glm::vec3 lateral = glm::normalize(glm::cross(kUp, dir));
  return axis_angle(lateral, deg);
}

// Shortest rotation taking unit vector a to unit vector b.
glm::quat shortest_arc(const glm::vec3& a, const glm::vec3& b) {
  const float d = glm::dot(a, b);
  if (d < -0.99999f) return glm::angleAxis(kPi, any_perpendicular(a));
  const glm::vec3 axis = glm::cross(a, b);
  return glm::normalize(glm::quat(1.0f + d, axis.x, axis.y, axis.z));
}

// Positions of the two feet for a named position, in the dancer frame (x left, z front), for
// flat feet: returns the ball (toe joint) point on the floor and the foot direction.
void named_feet(const Ctx& c, const FeetState& f, std::array<FootPlan, 2>& plans) {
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

// Ankle position of a supporting foot for its contact, from its anchor.
glm::vec3 support_ankle(const Ctx& c, Side s, const FootPlan& p, float* ankle_pitch_deg) {
  const FootGeo g = foot_geo(c.sk, s);
  const glm::quat r = yaw_to(p.dir);
  float deg = 0.0f;
  glm::vec3 ankle;
  switch (p.contact) {
    case FootContact::demi_pointe:
      deg = p.pitch_deg >= 0.0f ? p.pitch_deg : c.S.preset().demi_pointe_ankle_deg;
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

void plan_feet(Ctx& c, std::array<FootPlan, 2>& plans) {
  const PoseSpec& spec = c.spec;
  const std::array<Side, 2> sides{Side::right, Side::left};
  bool any_named = false;
  for (int k = 0; k < 2; ++k) {
    const ExtremityState& e = spec.ext[ext_index(foot_ext(sides[k]))];
    FootPlan& p = plans[k];
    p.pos = e.pos;
    p.named = e.from_named_feet && spec.feet.has_value();
    any_named |= p.named;
    const bool floor = e.point.height <= 1.0 + 1e-9;
    p.contact = e.foot_contact;
    if (p.named) {
      p.support = true;
      p.on_floor = true;
      p.contact = FootContact::flat;
    } else if (floor && e.foot_contact == FootContact::touch) {
      p.on_floor = true;
    } else if (floor && (e.support || e.foot_contact == FootContact::flat ||
                         e.foot_contact == FootContact::demi_pointe ||
                         e.foot_contact == FootContact::pointe)) {
      p.support = true;
      p.on_floor = true;
      if (p.contact == FootContact::none) p.contact = FootContact::flat;
    } else if (floor && e.support) {
      p.support = true;
      p.on_floor = true;
    } else if (floor) {
      // a foot at the floor line with no contact word: it stands (the commonest meaning)
      p.support = true;
      p.on_floor = true;
      p.contact = FootContact::flat;
    }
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
      p.pitch_deg = 0.5f * c.S.preset().demi_pointe_ankle_deg;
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
        const float deg = p.pitch_deg >= 0.0f ? p.pitch_deg : c.S.preset().demi_pointe_ankle_deg;
        const glm::vec3 pitched = pitch(p.dir, deg) * flat_ball;
        p.anchor = glm::vec3(ankle.x + pitched.x, p.anchor.y, ankle.z + pitched.z);
      }
    }
  }
}

// Root height so that every supporting leg reaches its ankle with the knee flexion asked for.
float two_bone(const glm::vec3& root, glm::vec3& end, float a, float b, const glm::vec3& bend_dir,
               glm::vec3& middle);

// Root height so that every supporting leg reaches its ankle: straight legs, or for a plié as
// deep as the rules allow. A demi-plié goes as deep as the heels stay down (the ankles'
// dorsiflexion, 90% of its range); a grand plié bends the knees to the preset's angle, with the
// heels down only in second, where the ankles limit it too.
void place_root(Ctx& c, std::array<FootPlan, 2>& plans) {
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
      const float ci = std::clamp((l.a * l.a + l.b * l.b - dist * dist) / (2 * l.a * l.b), -1.0f, 1.0f);
      const float flex = 180.0f - std::acos(ci) / kDeg;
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

// Turnout: rotate `patella` about the leg axis `up_leg` (from the distal joint towards the
// proximal one) outwards by `deg`.
glm::vec3 turn_out(const glm::vec3& patella, const glm::vec3& up_leg, Side s, float deg) {
  return axis_angle(up_leg, side_sign(s) * deg) * patella;
}

// Two-bone placement: middle joint for a chain root->end with lengths a, b, bending towards
// `bend_dir`. Returns the shortfall if the end was out of reach (then the chain is straight).
float two_bone(const glm::vec3& root, glm::vec3& end, float a, float b, const glm::vec3& bend_dir,
               glm::vec3& middle) {
  glm::vec3 d = end - root;
  float dist = glm::length(d);
  float shortfall = 0.0f;
  const float maxr = a + b, minr = std::abs(a - b) + 1e-4f;
  const glm::vec3 dn = safe_normalize(d, glm::vec3(0, -1, 0));
  if (dist > maxr) {
    shortfall = dist - maxr;
    dist = maxr;
    end = root + dn * maxr;
  } else if (dist < minr) {
    dist = minr;
    end = root + dn * minr;
  }
  const float along = (dist * dist + a * a - b * b) / (2.0f * dist);  // Eq. 4 (see bmn-text.md)
  const float h = std::sqrt(std::max(0.0f, a * a - along * along));   // Eq. 5
  const glm::vec3 v = perpendicular(bend_dir, dn, any_perpendicular(dn));
  middle = root + dn * along + v * h;
  return shortfall;
}

void solve_leg(Ctx& c, Side s, FootPlan& p, float airborne_lift) {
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
  } else {
    // raised or touching foot: Eq. 1-3 about the hip, in the dancer's upright frame
    const glm::vec3 c_rest = c.rest[I(lj.upper)];
    const glm::vec3 c_rel(c_rest.x, c_rest.y, 0.0f);  // the limb origin from the centre line
    glm::vec3 off;
    float reach_w = 0.0f;
    const float lateral = lm.lateral_reach;
    if (e.foot_contact == FootContact::touch && e.point.height <= 1.0 + 1e-9) {
      touch = true;
      const float l_eff = lm.reach() + glm::length(g.tip);
      const float y_floor_rel = 0.0f - hip.y + c_rest.y;  // the floor in rest-relative terms
      const float shortfall = stave_offset(e.point, y_floor_rel, c_rel, l_eff, lateral, sx, off,
                                           &reach_w);
      if (shortfall > 1e-4f) c.warn.add({WarningCode::unreachable, e.pos, lj.foot, shortfall, l_eff});
      tip_target = hip + w.F * off;
      tip_target.y = 0.0f;
      ankle = hip + (tip_target - hip) * (lm.reach() / std::max(1e-4f, glm::length(tip_target - hip)));
    } else {
      const float y_rel = stave_y(c.m, e.point.height);
      const float l = lm.reach();
      const float shortfall = stave_offset(e.point, y_rel, c_rel, l, lateral, sx, off, &reach_w);
      if (shortfall > 1e-4f) c.warn.add({WarningCode::unreachable, e.pos, lj.foot, shortfall, l});
      ankle = hip + w.F * off;
    }
    if (e.point.depth == Depth::level && std::abs(reach_w - static_cast<float>(e.point.width)) > 0.1f)
      c.warn.add({WarningCode::width_mismatch, e.pos, lj.foot, static_cast<float>(e.point.width),
                  reach_w});
  }

  // the knee: explicit (Eq. 6), else straight, else bent over the toes
  const glm::vec3 leg_dir = safe_normalize(ankle - hip, -kUp);
  glm::vec3 patella;
  if (p.support) {
    // a straight leg turns out mostly from the hip (the shin and foot add their shares); a bent
    // one puts the knee over the toes, less what the shin turns below the knee
    const bool bent = glm::length(ankle - hip) < lm.reach() - 1e-3f;
    patella = perpendicular(p.dir, leg_dir, w.F * kFront);
    patella = axis_angle(-leg_dir, -sx * (bent ? tibia_turn : tibia_turn + foot_turn)) * patella;
    patella = perpendicular(patella, leg_dir, w.F * kFront);
  } else {
    // the neutral patella carried by the shortest swing from the rest leg, then turned out
    const glm::vec3 rest_dir = glm::normalize(c.sk.offset[I(lj.lower)] + c.sk.offset[I(lj.foot)]);
    const glm::vec3 local_dir = glm::conjugate(w.F) * leg_dir;  // in the dancer's frame
    patella = w.F * (shortest_arc(rest_dir, local_dir) * kFront);
    patella = perpendicular(turn_out(patella, -leg_dir, s, hip_turn), leg_dir, w.F * kFront);
  }
  glm::vec3 knee;
  if (e.bend) {
    const glm::vec3 c_rest = c.rest[I(lj.upper)];
    glm::vec3 off;
    const float sf = stave_offset(*e.bend, stave_y(c.m, e.bend->height),
                                  glm::vec3(c_rest.x, c_rest.y, 0), lm.upper, lm.lateral_reach, sx,
                                  off, nullptr);
    if (sf > 1e-4f) c.warn.add({WarningCode::unreachable, e.bend_pos, lj.lower, sf, lm.upper});
    knee = hip + w.F * off;
    if (!p.support) {
      // §4.3 for the leg: the ankle about the knee, at its notated height and width, its depth
      // from the shank's length
      const glm::vec3 knee_rel = glm::vec3(c_rest.x, c_rest.y, 0) + off;
      glm::vec3 foff;
      const float sf2 = stave_offset(e.point, stave_y(c.m, e.point.height), knee_rel, lm.lower,
                                     lm.lateral_reach, sx, foff, nullptr);
      if (sf2 > 1e-4f) c.warn.add({WarningCode::unreachable, e.pos, lj.foot, sf2, lm.lower});
      ankle = knee + w.F * foff;
    } else {
      patella = perpendicular(knee - 0.5f * (hip + ankle), leg_dir, patella);
      two_bone(hip, ankle, lm.upper, lm.lower, patella, knee);
    }
  } else {
    const float sf = two_bone(hip, ankle, lm.upper, lm.lower, patella, knee);
    if (sf > 2e-3f && p.support)
      c.warn.add({WarningCode::support_unreachable, p.pos, lj.foot, sf, lm.reach()});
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
      if (std::abs(ex) > 0.5f) {
        for (float sign : {1.0f, -1.0f}) {
          const glm::vec3 pat2 = axis_angle(leg_dir, sign * std::abs(ex)) * patella;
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
    if (glm::length(bend) > 0.5f && angle_between_deg(thigh, shin) > 2.0f) {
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
    // on the hip: the wrist at the side of the waist, elbow out to the side
    glm::vec3 off;
    if (e.hand_contact == score::HandContact::on_hip) {
      off = glm::vec3(sx * 0.13f, c.m.stave[3] - 0.03f, 0.0f) - c_rel;
    } else {
      off = glm::vec3(sx * 0.06f, c_rest.y + 0.02f, 0.09f) - c_rel;
    }
    wrist = shoulder + body * off;
    bend_dir = outward - 0.3f * (body * kFront);
    two_bone(shoulder, wrist, am.upper, am.lower, bend_dir, elbow);
  } else if (e.bend) {
    glm::vec3 off;
    const float sf = stave_offset(*e.bend, stave_y(c.m, e.bend->height), c_rel, am.upper,
                                  am.lateral_reach, sx, off, nullptr);
    if (sf > 1e-4f) c.warn.add({WarningCode::unreachable, e.bend_pos, aj.lower, sf, am.upper});
    elbow = shoulder + body * off;
    // the wrist about the elbow: its height and width as notated, depth from the forearm length
    const glm::vec3 elbow_rel = c_rel + off;
    glm::vec3 woff;
    const float sf2 = stave_offset(e.point, stave_y(c.m, e.point.height), elbow_rel, am.lower,
                                   am.lateral_reach, sx, woff, nullptr);
    if (sf2 > 1e-4f) c.warn.add({WarningCode::unreachable, e.pos, aj.hand, sf2, am.lower});
    wrist = elbow + body * woff;
  } else {
    const float l = straight ? am.reach() : c.S.rounded_chord();
    glm::vec3 off;
    float reach_w = 0.0f;
    score::StavePoint pt = e.point;
    if (widen > 0.0f) pt.width += widen / am.lateral_reach;
    const float sf =
        stave_offset(pt, stave_y(c.m, pt.height), c_rel, l, am.lateral_reach, sx, off, &reach_w);
    if (sf > 1e-4f) c.warn.add({WarningCode::unreachable, e.pos, aj.hand, sf, l});
    if (pt.depth == Depth::level && std::abs(reach_w - static_cast<float>(pt.width)) > 0.1f)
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
      if (lat < -1e-3f || (std::abs(lat) <= 1e-3f && glm::dot(h, body * kFront) > 0)) h = -h;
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
    if (first > 3.0f) {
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
    wrist_deg = pr.wrist_curve_share * (180.0f - c.S.settings().rounded_deg);
  }
  w.want[I(aj.hand)] = axis_angle(hinge, wrist_deg) * w.want[I(aj.lower)];
  w.has_want[I(aj.upper)] = w.has_want[I(aj.lower)] = w.has_want[I(aj.hand)] = true;
  pose_hand(c, s);
  if (wrist_out) *wrist_out = wrist;
}

// Locals from the wanted world rotations, clamped joint by joint, parents first.
void resolve_locals(Ctx& c, KeyPose& out, bool warn) {
  const auto& L = c.S.limits();
  std::array<glm::quat, kJointCount> world{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const J j = static_cast<J>(i);
    const std::int8_t p = skeleton::parent(j);
    const glm::quat pw = p == skeleton::kNoParent ? kIdentity : world[static_cast<std::size_t>(p)];
    glm::quat local = kIdentity;
    if (c.w.has_local[i]) {
      local = c.w.local[i];
    } else if (c.w.has_want[i]) {
      // a limb keeps its own shape when a joint above it is clamped (relative to the wanted
      // parent); a foot on the floor keeps its place in the world (relative to the actual one)
      const bool parent_wanted = p != skeleton::kNoParent && c.w.has_want[static_cast<std::size_t>(p)];
      const glm::quat ref = parent_wanted && !c.w.world_locked[i]
                                ? c.w.want[static_cast<std::size_t>(p)]
                                : pw;
      local = glm::normalize(glm::conjugate(ref) * c.w.want[i]);
    }
    if (!c.sk.present[i]) local = kIdentity;
    if (c.w.trusted[i]) {
      out.local[i] = local;
      world[i] = pw * local;
      continue;
    }
    const skeleton::ClampResult r = skeleton::clamp(L.joint[i], local);
    if (r.clamped && r.excess_deg > 0.5f && warn)
      c.warn.add({WarningCode::joint_limit, pos_for(c.spec, j, c.w.compensation_pos), j,
                  r.excess_deg, 0.0f});
    local = r.q;
    if (local.w < 0) local = -local;
    out.local[i] = local;
    world[i] = pw * local;
  }
}

// Lowest point of the body (joints, tips, heels) and the legs' overlap; used by the checks.
float lowest_point(const skeleton::Skeleton& sk, const WorldPose& wp, J* which) {
  float lo = 1e9f;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    glm::vec3 p = wp.pos[i];
    if (p.y < lo) {
      lo = p.y;
      *which = static_cast<J>(i);
    }
    const glm::vec3 t = sk.tip[i];
    if (t != glm::vec3(0.0f)) {
      const glm::vec3 tp = wp.pos[i] + wp.rot[i] * t;
      if (tp.y < lo) {
        lo = tp.y;
        *which = static_cast<J>(i);
      }
    }
  }
  for (J f : {J::leftFoot, J::rightFoot}) {
    const glm::vec3 heel = f == J::leftFoot ? sk.left_heel : sk.right_heel;
    const glm::vec3 hp = wp.pos[I(f)] + wp.rot[I(f)] * heel;
    if (hp.y < lo) {
      lo = hp.y;
      *which = f;
    }
  }
  return lo;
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

}  // namespace

void Solver::solve(const PoseSpec& spec, KeyPose& out) const { solve_impl(spec, out); }

float Solver::named_feet_gap(score::FeetPosition p, score::Side front) const {
  return named_gap_[static_cast<std::size_t>(p) * 2 + (front == score::Side::left ? 1 : 0)];
}

float Solver::solve_impl(const PoseSpec& spec, KeyPose& out) const {
  float feet_moved = 0.0f;
  out.warnings = Warnings{};
  Work w;
  w.F = yaw(facing_deg(spec.facing));
  w.origin = glm::vec3(spec.location_x, 0.0f, spec.location_z);
  w.root = glm::vec3(spec.location_x, rest_[I(J::hips)].y, spec.location_z);
  Ctx c{*this, skel_, m_, rest_, spec, w, out.warnings, std::clamp(settings_.turnout_deg, 0.0f, 90.0f)};

  raised_leg_compensation(c);
  solve_torso(c);
  std::array<FootPlan, 2> plans{};
  plan_feet(c, plans);

  const bool airborne = spec.elevation_m > 0.0f;
  if (airborne) {
    for (auto& p : plans) p.contact = p.support ? FootContact::flat : p.contact;
  }
  bool any_support = false;
  for (auto& p : plans) any_support |= p.support;
  if (!any_support && !airborne) {
    // nothing bears weight: the lower foot is taken as the supporting one
    const int k = spec.ext[ext_index(Extremity::right_foot)].point.height <=
                          spec.ext[ext_index(Extremity::left_foot)].point.height
                      ? 0
                      : 1;
    out.warnings.add({WarningCode::no_support, spec.ext[ext_index(foot_ext(k == 0 ? Side::right : Side::left))].pos,
                      k == 0 ? J::rightFoot : J::leftFoot, 0.0f, 0.0f});
    plans[k].support = plans[k].on_floor = true;
    plans[k].contact = FootContact::flat;
    const Side s = k == 0 ? Side::right : Side::left;
    const glm::vec3 dir_local = yaw(side_sign(s) * c.turnout) * kFront;
    plans[k].dir = w.F * dir_local;
    const FootGeo g = foot_geo(skel_, s);
    const glm::vec3 hip = torso_pos(c, skeleton::leg(s).upper);
    plans[k].anchor = glm::vec3(hip.x, rest_[I(skeleton::leg(s).toes)].y, hip.z) +
                      yaw_to(plans[k].dir) * glm::vec3(g.ball.x, 0, g.ball.z);
  }
  place_root(c, plans);

  // legs, then the fifth's capsule check, which may move the feet apart and solve again
  const std::array<Side, 2> sides{Side::right, Side::left};
  for (int k = 0; k < 2; ++k) solve_leg(c, sides[k], plans[k], airborne ? 1.0f : 0.0f);

  // legs that would pass through each other (seed §5.3 d): move the feet apart along the
  // front-back line until the capsules only touch (soft tissue compresses 1 cm)
  if (plans[0].support && plans[1].support && !airborne) {
    constexpr float kCompression = 0.020f;
    float overlap = leg_overlap(w.leg, radii_, kCompression);
    float moved = 0.0f;
    for (int iter = 0; iter < 3 && overlap > 1e-3f; ++iter) {
      // the gap between the legs grows linearly from the hips to the feet
      const float hip_y = w.leg[1][0].y;
      const float knee_y = 0.5f * (w.leg[0][1].y + w.leg[1][1].y);
      const float ankle_y = 0.5f * (w.leg[0][2].y + w.leg[1][2].y);
      const float gain = (hip_y - ankle_y) / std::max(0.05f, hip_y - knee_y);
      const float step = 0.5f * (overlap * gain) + 0.5e-3f;  // each foot moves half
      const glm::vec3 fwd = w.F * kFront;
      const int front = glm::dot(plans[0].anchor - plans[1].anchor, fwd) >= 0.0f ? 0 : 1;
      plans[front].anchor += fwd * step;
      plans[1 - front].anchor -= fwd * step;
      moved += 2.0f * step;
      place_root(c, plans);
      for (int k = 0; k < 2; ++k) solve_leg(c, sides[k], plans[k], 0.0f);
      overlap = leg_overlap(w.leg, radii_, kCompression);
    }
    // a named position's rule already means "as close as the legs allow": its correction is part
    // of the rule; feet placed by explicit signs are reported
    const bool named = plans[0].named && plans[1].named;
    feet_moved = moved;
    if (moved > 0.0f && (!named || overlap > 1e-3f))
      out.warnings.add({WarningCode::legs_intersect,
                        spec.feet ? spec.feet->pos : plans[0].pos, J::rightUpperLeg, moved,
                        overlap});
  }

  std::array<glm::vec3, 2> wrist{};
  for (int k = 0; k < 2; ++k) solve_arm(c, sides[k], 0.0f, &wrist[static_cast<std::size_t>(k)]);

  // hands far enough apart (seed §5.3 g): fingertips at least min_hand_gap_m apart
  {
    // measured across the body (left is +X), so fingers that cross count as negative
    const glm::vec3 across = w.chest * kLeft;
    const float gap = glm::dot(middle_tip(c, Side::left, wrist[1]) -
                                   middle_tip(c, Side::right, wrist[0]),
                               across);
    const bool crossed = spec.ext[0].point.width < 0 || spec.ext[1].point.width < 0;
    if (gap < preset_.min_hand_gap_m && !crossed && !spec.ext[0].bend && !spec.ext[1].bend) {
      const float widen = 0.5f * (preset_.min_hand_gap_m - gap) + 0.004f;
      out.warnings.add({WarningCode::hands_too_close, spec.ext[0].pos, J::rightHand, gap,
                        preset_.min_hand_gap_m});
      for (int k = 0; k < 2; ++k) solve_arm(c, sides[k], widen, nullptr);
    }
  }

  // the locals, clamped into the joints' ranges, with the limit warnings
  resolve_locals(c, out, true);
  out.root = w.root;

  // airborne: the lowest point of the feet at the notated elevation
  WorldPose wp = world_pose(skel_, out);
  J low_j = J::hips;
  float low = lowest_point(skel_, wp, &low_j);
  if (airborne) {
    out.root.y += spec.elevation_m - low;
  } else if (low < -1e-3f) {
    // nothing below the floor: a raised foot that dips is turned up to skim it, else lift all
    for (Side s : sides) {
      const auto lj = skeleton::leg(s);
      const FootPlan& p = plans[s == Side::right ? 0 : 1];
      if (p.support) continue;
      const glm::vec3 tip = wp.pos[I(lj.toes)] + wp.rot[I(lj.toes)] * skel_.tip[I(lj.toes)];
      if (tip.y < -1e-3f) {
        // bisect the ankle's plantar flexion until the toe tips rest on the floor
        const auto& lim = limits_[lj.foot];
        skeleton::SwingTwist st = skeleton::decompose(lim, out.local[I(lj.foot)]);
        float lo_a = -20.0f, hi_a = st.swing_a;
        for (int it = 0; it < 24; ++it) {
          const float mid = 0.5f * (lo_a + hi_a);
          skeleton::SwingTwist t2 = st;
          t2.swing_a = mid;
          KeyPose trial = out;
          trial.local[I(lj.foot)] = skeleton::compose(lim, t2);
          const WorldPose tw = world_pose(skel_, trial);
          const glm::vec3 tp = tw.pos[I(lj.toes)] + tw.rot[I(lj.toes)] * skel_.tip[I(lj.toes)];
          if (tp.y < 0.0f) hi_a = mid; else lo_a = mid;
        }
        st.swing_a = lo_a;
        out.local[I(lj.foot)] = skeleton::compose(lim, st);
        out.warnings.add({WarningCode::below_floor, p.pos, lj.toes, -tip.y, 0.0f});
      }
    }
    wp = world_pose(skel_, out);
    low = lowest_point(skel_, wp, &low_j);
    if (low < -1e-3f) {
      out.root.y -= low;
      out.warnings.add({WarningCode::below_floor, pos_for(spec, low_j), low_j, -low, 0.0f});
    }
  }
  return feet_moved;
}

}  // namespace engine::rules

namespace engine::rules {

std::vector<std::vector<KeyPoseAt>> solve_key_poses(const score::Score& s, const Solver& solver) {
  const auto specs = accumulate(s, solver.preset());
  std::vector<std::vector<KeyPoseAt>> out(specs.size());
  for (std::size_t d = 0; d < specs.size(); ++d) {
    out[d].resize(specs[d].size());
    for (std::size_t k = 0; k < specs[d].size(); ++k) {
      out[d][k].frame = specs[d][k].frame;
      solver.solve(specs[d][k].spec, out[d][k].pose);
    }
  }
  return out;
}

void append_rule_diagnostics(const score::Score& s, const Solver& solver, const Warnings& w,
                             std::vector<score::Diagnostic>& errors,
                             std::vector<score::Diagnostic>& warnings) {
  for (const Warning& wn : w) {
    score::Diagnostic d;
    d.file = s.file;
    d.pos = wn.pos;
    d.message = describe(wn);
    if (solver.is_error(wn)) {
      d.severity = score::Severity::error;
      errors.push_back(std::move(d));
    } else {
      d.severity = score::Severity::warning;
      warnings.push_back(std::move(d));
    }
  }
}

}  // namespace engine::rules
