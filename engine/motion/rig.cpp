// The body the sampler re-solves legs on: the skeleton, its limits, and per leg the knee's hinge
// axis, the hip's twist axis and the two bone lengths.
#include "engine/motion/compiled.hpp"
#include "engine/motion/limbs.hpp"

#include <glm/geometric.hpp>

namespace engine::motion::detail {

namespace {

// The axis of a limit's rotation as it acts on the joint (a mirrored limit mirrors its axis).
glm::vec3 acting_axis(const skeleton::JointLimit& l, glm::vec3 a) {
  if (l.mirrored) a = glm::vec3(a.x, -a.y, -a.z);
  return glm::normalize(a);
}

}  // namespace

Rig make_rig(const skeleton::Skeleton& s, const skeleton::Limits& l) {
  Rig r;
  r.skeleton = s;
  r.limits = l;
  for (int k = 0; k < 2; ++k) {
    const skeleton::JointLimit& knee = l[kLowerLeg[k]];
    r.knee_hinge[k] = acting_axis(knee, knee.swing_a_axis);
    const skeleton::JointLimit& hip = l[kUpperLeg[k]];
    r.hip_twist_axis[k] = acting_axis(hip, hip.twist_axis);
    r.leg_a[k] = glm::length(s.offset[skeleton::index(kLowerLeg[k])]);
    r.leg_b[k] = glm::length(s.offset[skeleton::index(kFoot[k])]);
  }
  return r;
}

}  // namespace engine::motion::detail
