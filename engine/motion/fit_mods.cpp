// The modulations fitted into the joint limits: each joint's non-via modulations are bisected
// down until, at full amplitude, the joint leaves its limits by no more than its plain slerp
// does (via points are within the limits already).
#include <algorithm>

#include "engine/motion/build.hpp"

namespace engine::motion::detail {

void fit_mods(const skeleton::Limits& limits, std::span<const curves::SlerpArc> arcs,
              const rules::KeyPose& qa, const rules::KeyPose& qb, std::vector<Mod>& mods) {
  auto base = [&](std::size_t j, float u) {
    return curves::eval_arc(arcs[j], qa.local[j], qb.local[j], u);
  };
  const rules::Effort full{-1.0f, 0.0f, -1.0f};
  for (std::size_t i = 0; i < mods.size();) {
    const std::uint8_t j = mods[i].joint;
    std::size_t end = i;
    while (end < mods.size() && mods[end].joint == j) ++end;
    if (j != 0) {
      auto worst = [&](float scale) {
        float excess = 0.0f;
        for (float u : {0.28f, 0.5f, 0.72f}) {
          glm::vec3 rv(0.0f);
          for (std::size_t q = i; q < end; ++q) {
            const float k = mod_scale(mods[q].kind, u, full);
            rv += (mods[q].kind == Mod::Kind::via ? 1.0f : scale) * k * mods[q].v;
          }
          const glm::quat lq = curves::rotation_exp(rv) * base(j, u);
          const auto r = skeleton::clamp(limits.joint[j], lq);
          const auto r0 = skeleton::clamp(limits.joint[j], base(j, u));
          excess = std::max(excess, r.excess_deg - r0.excess_deg);
        }
        return excess;
      };
      if (worst(1.0f) > kExcessTolDeg) {
        float lo = 0.0f, hi = 1.0f;
        for (int it = 0; it < 6; ++it) {
          const float midv = 0.5f * (lo + hi);
          if (worst(midv) > kExcessTolDeg)
            hi = midv;
          else
            lo = midv;
        }
        for (std::size_t q = i; q < end; ++q)
          if (mods[q].kind != Mod::Kind::via) mods[q].v *= lo;
      }
    }
    i = end;
  }
}

}  // namespace engine::motion::detail
