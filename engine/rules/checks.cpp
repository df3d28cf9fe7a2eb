// Steps 10 and 11 of the solve: the joint limits and the floor; the statement a correction blames.
#include "engine/rules/solve_context.hpp"

#include <algorithm>
#include <string_view>

namespace engine::rules::detail {
namespace {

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

// Lowest point of the body (joints, tips, heels).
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

}  // namespace

// Locals from the wanted world rotations, clamped joint by joint, parents first; the root.
void resolve_limits(Ctx& c, KeyPose& out) {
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
    if (r.clamped && r.excess_deg > kClampWarnDeg)
      c.warn.add({WarningCode::joint_limit, pos_for(c.spec, j, c.w.compensation_pos), j,
                  r.excess_deg, 0.0f});
    local = r.q;
    if (local.w < 0) local = -local;
    out.local[i] = local;
    world[i] = pw * local;
  }
  out.root = c.w.root;
}

// A first arabesque has the supporting leg's arm forward, a second the other one (The Manual:
// the second's arms are the first's reversed). A score that names one with the other's arms is
// told so; the pose is solved as notated.
void check_arabesque_arms(Ctx& c, const FootPlans& plans) {
  const auto& arms = c.spec.arms;
  if (!arms || (arms->position != score::ArmPosition::first_arabesque &&
                arms->position != score::ArmPosition::second_arabesque))
    return;
  if (plans[0].support == plans[1].support) return;  // no single supporting leg
  const score::Side support = plans[0].support ? score::Side::right : score::Side::left;
  const bool first = arms->position == score::ArmPosition::first_arabesque;
  const bool forward_on_support = arms->side == support;
  if (forward_on_support == first) return;
  c.warn.add({WarningCode::arabesque_arms, arms->pos,
              arms->side == score::Side::left ? J::leftHand : J::rightHand, first ? 1.0f : 2.0f,
              0.0f});
}

// airborne: the lowest point of the feet at the notated elevation; otherwise nothing below the
// floor: a raised foot that dips is turned up to skim it, else the whole dancer is lifted
void keep_above_floor(Ctx& c, const FootPlans& plans, KeyPose& out) {
  const skeleton::Skeleton& sk = c.sk;
  const auto& limits = c.S.limits();
  WorldPose wp = world_pose(sk, out);
  J low_j = J::hips;
  float low = lowest_point(sk, wp, &low_j);
  if (c.airborne) {
    out.root.y += c.spec.elevation_m - low;
    return;
  }
  if (low >= -kFloorTol) return;
  for (Side s : kSides) {
    const auto lj = skeleton::leg(s);
    const FootPlan& p = plans[s == Side::right ? 0 : 1];
    if (p.support) continue;
    const glm::vec3 tip = wp.pos[I(lj.toes)] + wp.rot[I(lj.toes)] * sk.tip[I(lj.toes)];
    if (tip.y < -kFloorTol) {
      // bisect the ankle's plantar flexion until the toe tips rest on the floor
      const auto& lim = limits[lj.foot];
      skeleton::SwingTwist st = skeleton::decompose(lim, out.local[I(lj.foot)]);
      float lo_a = -20.0f, hi_a = st.swing_a;
      for (int it = 0; it < 24; ++it) {
        const float mid = 0.5f * (lo_a + hi_a);
        skeleton::SwingTwist t2 = st;
        t2.swing_a = mid;
        KeyPose trial = out;
        trial.local[I(lj.foot)] = skeleton::compose(lim, t2);
        const WorldPose tw = world_pose(sk, trial);
        const glm::vec3 tp = tw.pos[I(lj.toes)] + tw.rot[I(lj.toes)] * sk.tip[I(lj.toes)];
        if (tp.y < 0.0f) hi_a = mid; else lo_a = mid;
      }
      st.swing_a = lo_a;
      out.local[I(lj.foot)] = skeleton::compose(lim, st);
      out.warnings.add({WarningCode::below_floor, p.pos, lj.toes, -tip.y, 0.0f});
    }
  }
  wp = world_pose(sk, out);
  low = lowest_point(sk, wp, &low_j);
  if (low < -kFloorTol) {
    out.root.y -= low;
    out.warnings.add({WarningCode::below_floor, pos_for(c.spec, low_j), low_j, -low, 0.0f});
  }
}

}  // namespace engine::rules::detail
