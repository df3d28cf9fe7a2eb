// Heavy weight's dip: the deepest root dip mid-transition, up to Amounts::heavy_dip_m, that the
// planted legs take with their knees and ankles within their limits (bisected).
#include "engine/motion/build.hpp"
#include "engine/motion/limbs.hpp"

namespace engine::motion::detail {

using skeleton::JointId;
using J = JointId;
using Jump = TransitionInfo::Jump;

float heavy_dip(const Rig& rig, const TrackView& t, const Segment& g) {
  if (g.jump != Jump::none || !(g.feet[0].floor || g.feet[1].floor)) return 0.0f;
  // the pair's data with a trial dip, sampled in place of the pair's own
  PairData trial = t.pairs[g.pair];
  Segment tg = g;
  tg.pair = 0;
  TrackView tv = t;
  tv.pairs = std::span<const PairData>(&trial, 1);
  std::array<glm::quat, skeleton::kJointCount> local{};
  glm::vec3 root{0.0f};
  auto fits = [&](float dip) {
    trial.heavy_dip = dip;
    Phase ph;
    ph.u = ph.uw = 0.5f;
    ph.floor = {g.feet[0].floor, g.feet[1].floor};
    pose_at(rig, tv, tg, ph, rules::Effort{1.0f, 0.0f, 1.0f}, local, root);
    for (int k = 0; k < 2; ++k) {
      if (!g.feet[k].floor) continue;
      for (J j : {kLowerLeg[k], kFoot[k]})
        if (skeleton::clamp(rig.limits[j], local[skeleton::index(j)]).excess_deg > kExcessTolDeg)
          return false;
    }
    return true;
  };
  float dip = Motion::Amounts::heavy_dip_m;
  if (!fits(dip)) {
    float lo = 0.0f, hi = dip;
    for (int it = 0; it < 6; ++it) {
      const float midv = 0.5f * (lo + hi);
      if (fits(midv))
        lo = midv;
      else
        hi = midv;
    }
    dip = lo;
  }
  return dip;
}

}  // namespace engine::motion::detail
