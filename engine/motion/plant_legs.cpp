// The runtime leg re-solve: each foot that must stay on the floor is brought to its floor target
// (an analytic two-bone solve about the knee's hinge, the hip's twist kept within its limit),
// and a free foot that would dip below the floor is raised. Nothing here allocates.
#include <algorithm>
#include <cmath>

#include "engine/motion/compiled.hpp"
#include "engine/motion/limbs.hpp"
#include "engine/rules/math.hpp"

namespace engine::motion::detail {

using rules::detail::axis_angle;
using rules::detail::safe_normalize;
using rules::detail::shortest_arc;
using rules::detail::two_bone_flexion;
using skeleton::JointId;
using J = JointId;

namespace {

const glm::vec3 kUp(0, 1, 0);


}  // namespace

void plant_legs(const Rig& rig, const Segment& g, const Phase& ph, const glm::vec3& pivot,
                const glm::quat& Y, std::span<glm::quat> local, glm::vec3& root) {
  const glm::quat& H = local[0];
  const skeleton::Skeleton& sk = rig.skeleton;
  const auto& off = sk.offset;
  std::array<glm::vec3, 2> ankle_t{};
  std::array<glm::quat, 2> foot_t{};
  float drop = 0.0f;
  for (int k = 0; k < 2; ++k) {
    if (!ph.floor[k]) continue;
    const FootPath& f = g.feet[k];
    const glm::quat fr = curves::eval_arc(f.arc, f.rot0, f.rot1, ph.uw);
    const glm::vec3 fb = f.ball0 + (f.ball1 - f.ball0) * ph.uw;
    foot_t[k] = f.world ? fr : Y * fr;
    const glm::vec3 ball = f.world ? fb : pivot + Y * fb;
    ankle_t[k] = ball - foot_t[k] * off[I(kToes[k])];
    // a target out of the straight leg's reach lowers the root instead of lifting the foot
    const glm::vec3 d = root + H * off[I(kUpperLeg[k])] - ankle_t[k];
    const float reach = (rig.leg_a[k] + rig.leg_b[k]) * (1.0f - kReachMargin);
    const float h2 = d.x * d.x + d.z * d.z;
    if (glm::dot(d, d) > reach * reach && h2 < reach * reach)
      drop = std::max(drop, d.y - std::sqrt(reach * reach - h2));
  }
  root.y -= drop;
  for (int k = 0; k < 2; ++k) {
    const std::size_t ul = I(kUpperLeg[k]), ll = I(kLowerLeg[k]), ft = I(kFoot[k]);
    const glm::vec3 hip = root + H * off[ul];
    glm::quat thigh = H * local[ul];
    const glm::vec3 knee = hip + thigh * off[ll];
    glm::quat shin = thigh * local[ll];
    const glm::vec3 ankle = knee + shin * off[ft];
    glm::vec3 target;
    glm::quat foot_world;
    if (ph.floor[k]) {
      target = ankle_t[k];
      foot_world = foot_t[k];
      if (glm::dot(target - ankle, target - ankle) < kOnTarget2) {
        local[ft] = glm::normalize(glm::conjugate(shin) * foot_world);
        continue;
      }
    } else {
      // lowest point of the foot: heel, ball, toe tips
      foot_world = shin * local[ft];
      const std::size_t to = I(kToes[k]);
      const glm::vec3 ball = ankle + foot_world * off[to];
      const glm::vec3 tip = ball + foot_world * local[to] * sk.tip[to];
      const glm::vec3 heel = ankle + foot_world * (k == 0 ? sk.right_heel : sk.left_heel);
      const float lo = std::min({ball.y, tip.y, heel.y});
      if (lo > -kBelowFloorTol) continue;
      target = ankle + glm::vec3(0.0f, -lo, 0.0f);
    }
    const float a = rig.leg_a[k], b = rig.leg_b[k];
    const skeleton::JointLimit& lim = rig.limits.joint[ul];
    const glm::vec3& ax = rig.hip_twist_axis[k];
    const float dt = std::clamp(glm::length(target - hip), std::abs(a - b) + kMinChain, a + b);
    for (int pass = 0; pass < 3; ++pass) {
      thigh = H * local[ul];
      const glm::vec3 kn = hip + thigh * off[ll];
      const glm::vec3 an = kn + thigh * (local[ll] * off[ft]);
      const float delta = two_bone_flexion(a, b, dt) - two_bone_flexion(a, b, glm::length(an - hip));
      local[ll] = axis_angle(rig.knee_hinge[k], delta) * local[ll];
      const glm::vec3 ankle2 = kn + thigh * (local[ll] * off[ft]);
      thigh = shortest_arc(safe_normalize(ankle2 - hip, -kUp), safe_normalize(target - hip, -kUp)) *
              thigh;
      local[ul] = glm::normalize(glm::conjugate(H) * thigh);
      // the hip's rotation (turnout) stays within its limit; a second pass re-reaches the target
      const glm::quat& q = local[ul];
      const float tw = 2.0f * std::atan2(q.x * ax.x + q.y * ax.y + q.z * ax.z, q.w) / curves::kDeg;
      const float fixed = std::clamp(tw, lim.twist.min, lim.twist.max);
      if (fixed == tw || pass == 2) break;
      local[ul] = local[ul] * axis_angle(ax, (fixed - tw) * curves::kDeg);
    }
    shin = H * local[ul] * local[ll];
    local[ft] = glm::normalize(glm::conjugate(shin) * foot_world);
  }
}

}  // namespace engine::motion::detail
