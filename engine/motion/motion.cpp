#include "engine/motion/motion.hpp"

#include <algorithm>
#include <cmath>

namespace engine::motion {

Motion Motion::compile(const score::Score& s, const rules::Solver& solver) {
  Motion m;
  m.timing_ = timing_of(s);
  m.skeleton_ = solver.skeleton();
  const auto specs = rules::accumulate(s, solver.preset());
  for (std::size_t d = 0; d < s.header.dancers.size(); ++d) {
    DancerTrack t;
    t.id = s.header.dancers[d].id;
    t.name = s.header.dancers[d].name;
    for (const auto& ks : specs[d]) {
      Key k;
      k.time = m.timing_.time_of(ks.frame->bar, ks.frame->count);
      k.bar = ks.frame->bar;
      k.count = ks.frame->count;
      k.effort = ks.spec.effort;
      k.pos = ks.frame->pos;
      solver.solve(ks.spec, k.pose);
      t.keys.push_back(k);
    }
    if (t.keys.empty()) {
      Key k;
      solver.solve(rules::rest_spec(solver.preset()), k.pose);
      t.keys.push_back(k);
    }
    m.duration_ = std::max(m.duration_, t.keys.back().time);
    m.dancers_.push_back(std::move(t));
  }
  return m;
}

// Provisional interpolation: smoothstep slerp between neighbouring key poses. The Laban Effort
// curves, ballet paths, turns and travel replace it (issue: Motion).
void Motion::sample(std::size_t dancer, double time, const EffortOverride& /*override*/,
                    std::span<glm::quat> local, glm::vec3& root) const {
  const DancerTrack& t = dancers_[dancer];
  const auto& keys = t.keys;
  if (time <= keys.front().time || keys.size() == 1) {
    std::copy(keys.front().pose.local.begin(), keys.front().pose.local.end(), local.begin());
    root = keys.front().pose.root;
    return;
  }
  if (time >= keys.back().time) {
    std::copy(keys.back().pose.local.begin(), keys.back().pose.local.end(), local.begin());
    root = keys.back().pose.root;
    return;
  }
  const auto it = std::upper_bound(keys.begin(), keys.end(), time,
                                   [](double v, const Key& k) { return v < k.time; });
  const Key& b = *it;
  const Key& a = *(it - 1);
  const double u = (time - a.time) / (b.time - a.time);
  const float s = static_cast<float>(u * u * (3.0 - 2.0 * u));
  for (std::size_t i = 0; i < skeleton::kJointCount; ++i)
    local[i] = glm::slerp(a.pose.local[i], b.pose.local[i], s);
  root = a.pose.root + (b.pose.root - a.pose.root) * s;
}

}  // namespace engine::motion
