// The planted feet: which feet bear weight in a key, the pivot a transition turns and travels
// about, and each planted foot's floor path (re-solved every sample by plant_legs.cpp).
#include <algorithm>

#include "engine/motion/build.hpp"
#include "engine/motion/limbs.hpp"

namespace engine::motion::detail {

using skeleton::JointId;
using J = JointId;
using Jump = TransitionInfo::Jump;

namespace {


glm::vec3 floor_point(glm::vec3 p) { return glm::vec3(p.x, 0.0f, p.z); }

}  // namespace

std::array<bool, 2> supporting_feet(const rules::PoseSpec& sp, const rules::WorldPose& w,
                                    const skeleton::Skeleton& sk) {
  if (sp.elevation_m > 0.0f) return {};
  std::array<bool, 2> out = rules::supporting_feet(sp).feet;
  for (int k = 0; k < 2; ++k) {
    if (!out[k]) continue;
    const glm::vec3 heel = k == 0 ? sk.right_heel : sk.left_heel;
    const std::size_t f = I(kFoot[k]), t = I(kToes[k]);
    const float lo =
        std::min({(w.pos[f] + w.rot[f] * heel).y, w.pos[t].y, (w.pos[t] + w.rot[t] * sk.tip[t]).y});
    if (lo > kOnFloorTol) out[k] = false;
  }
  return out;
}

void plan_feet(Segment& g, TransitionInfo& ti, const KeyInfo& A, const KeyInfo& B, const Key& ka,
               const Key& kb) {
  const rules::PoseSpec& sb = *B.spec;
  // the pivot: the supporting foot for a turn, else the dancer's place on the floor
  int pivot_side = -1;
  if (sb.turns > 0) {
    for (int k = 0; k < 2 && pivot_side < 0; ++k)
      if (B.support[k]) pivot_side = k;
    for (int k = 0; k < 2 && pivot_side < 0; ++k)
      if (A.support[k]) pivot_side = k;
  }
  if (pivot_side >= 0) {
    g.pivot0 = floor_point(A.world->pos[I(kToes[pivot_side])]);
    g.pivot1 = floor_point(B.world->pos[I(kToes[pivot_side])]);
    ti.pivot_on_foot = true;
  } else {
    g.pivot0 = glm::vec3(A.spec->location_x, 0.0f, A.spec->location_z);
    g.pivot1 = glm::vec3(sb.location_x, 0.0f, sb.location_z);
  }
  const glm::quat ya = glm::conjugate(curves::yaw_quat(A.yaw));
  const glm::quat yb = glm::conjugate(curves::yaw_quat(B.yaw));
  g.rho0 = ya * (ka.pose.root - g.pivot0);
  g.rho1 = yb * (kb.pose.root - g.pivot1);
  for (int k = 0; k < 2; ++k) {
    FootPath& f = g.feet[k];
    const std::size_t to = I(kToes[k]), ft = I(kFoot[k]);
    const bool from_a = g.jump == Jump::take_off;
    const bool from_b = g.jump == Jump::landing;
    f.floor = from_a ? A.support[k] : from_b ? B.support[k] : A.support[k] && B.support[k];
    if (!f.floor) continue;
    f.ball0 = ya * (A.world->pos[to] - g.pivot0);
    f.rot0 = glm::normalize(ya * A.world->rot[ft]);
    f.ball1 = yb * (B.world->pos[to] - g.pivot1);
    f.rot1 = glm::normalize(yb * B.world->rot[ft]);
    if (sb.turns == 0) {
      // no turn: a standing foot keeps its place in the world however the body turns
      f.world = true;
      f.ball0 = A.world->pos[to];
      f.rot0 = A.world->rot[ft];
      f.ball1 = B.world->pos[to];
      f.rot1 = B.world->rot[ft];
    }
    if (from_a) {
      f.ball1 = f.ball0;
      f.rot1 = f.rot0;
    } else if (from_b) {
      f.ball0 = f.ball1;
      f.rot0 = f.rot1;
    }
    f.arc = curves::make_arc(f.rot0, f.rot1);
  }
}

}  // namespace engine::motion::detail
