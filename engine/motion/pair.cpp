// One pair of key poses: the limb rotations through the via points, the Effort modulations
// fitted into the limits, the joints clamped when sampled, and the heavy dip.
#include <algorithm>

#include <glm/geometric.hpp>

#include "engine/motion/build.hpp"
#include "engine/motion/limbs.hpp"

namespace engine::motion::detail {

using skeleton::JointId;
using skeleton::kJointCount;
using J = JointId;

namespace {


// Joints of each extremity's limb (score::Extremity order), for via points.
std::array<J, 4> limb_of(score::Extremity e) {
  switch (e) {
    case score::Extremity::right_hand:
      return {J::rightShoulder, J::rightUpperArm, J::rightLowerArm, J::rightHand};
    case score::Extremity::left_hand:
      return {J::leftShoulder, J::leftUpperArm, J::leftLowerArm, J::leftHand};
    case score::Extremity::right_foot:
      return {J::rightUpperLeg, J::rightLowerLeg, J::rightFoot, J::rightToes};
    case score::Extremity::left_foot:
      return {J::leftUpperLeg, J::leftLowerLeg, J::leftFoot, J::leftToes};
  }
  return {};
}

rules::WorldPose plain_world(const Rig& rig, const TrackView& t, const Segment& g, float u) {
  Phase ph;
  ph.u = ph.uw = u;
  std::array<glm::quat, kJointCount> local{};
  glm::vec3 root{0.0f};
  pose_at(rig, t, g, ph, rules::Effort{}, local, root);
  rules::WorldPose w;
  skeleton::forward(rig.skeleton, local, root, w.rot, w.pos);
  return w;
}

}  // namespace

rules::PoseSpec via_spec(const rules::PoseSpec& sb, int e) {
  rules::PoseSpec vs = sb;
  rules::ExtremityState& x = vs.ext[e];
  x.point = *sb.via[e];
  x.bend.reset();
  x.hand_contact = score::HandContact::none;
  if (e >= 2) {
    x.support = false;
    x.from_named_feet = false;
    x.foot_contact = score::FootContact::none;
  }
  return vs;
}

void compile_pair(const Rig& rig, const DancerTrack& t, Track& c, const Segment& g,
                  const std::array<const rules::KeyPose*, 4>& via, const rules::PoseSpec& sa,
                  const rules::PoseSpec& sb) {
  const auto arcs = std::span<const curves::SlerpArc>(c.arcs).subspan(c.pairs[g.pair].arcs);
  const rules::KeyPose& ka = t.keys[g.key].pose;
  const rules::KeyPose& kb = t.keys[g.key + 1].pose;
  auto base = [&](std::size_t j, float u) {
    return curves::eval_arc(arcs[j], ka.local[j], kb.local[j], u);
  };
  std::vector<Mod> mods;

  // via points: the limb's mid-transition rotations pass through the via pose's
  for (int e = 0; e < 4; ++e) {
    if (!via[e]) continue;
    for (J j : limb_of(static_cast<score::Extremity>(e))) {
      const std::size_t ji = I(j);
      const glm::vec3 w = curves::rotation_log(via[e]->local[ji] * glm::conjugate(base(ji, 0.5f)));
      if (glm::length(w) > kMinModRad)
        mods.push_back({static_cast<std::uint8_t>(ji), Mod::Kind::via, w});
    }
  }

  // the Effort modulations about the plain path, fitted into the limits
  const TrackView tv = view(t, c);
  const PlainPath path{plain_world(rig, tv, g, 0.5f), plain_world(rig, tv, g, 0.45f),
                       plain_world(rig, tv, g, 0.55f)};
  const rules::WorldPose wa = rules::world_pose(rig.skeleton, ka);
  const rules::WorldPose wb = rules::world_pose(rig.skeleton, kb);
  effort_mods(rig.skeleton, g, wa, wb, path, sa, sb, mods);
  std::stable_sort(mods.begin(), mods.end(),
                   [](const Mod& x, const Mod& y) { return x.joint < y.joint; });
  fit_mods(rig.limits, arcs, ka, kb, mods);
  c.mods.insert(c.mods.end(), mods.begin(), mods.end());
  PairData& p = c.pairs[g.pair];
  p.mods_end = static_cast<std::uint32_t>(c.mods.size());

  // joints whose plain interpolation would leave their limits mid-way are clamped when sampled
  for (std::size_t j = 1; j < I(J::leftThumbMetacarpal); ++j) {
    if (arcs[j].constant) continue;
    for (float u : {0.25f, 0.5f, 0.75f}) {
      if (skeleton::clamp(rig.limits.joint[j], base(j, u)).excess_deg > kClampExcessDeg) {
        p.clamp_mask |= std::uint64_t{1} << j;
        break;
      }
    }
  }

  p.heavy_dip = heavy_dip(rig, view(t, c), g);
}

}  // namespace engine::motion::detail
