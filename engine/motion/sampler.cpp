// The runtime sampler: one dancer's pose at one score time, from the compiled data's spans.
// Nothing here allocates.
#include <algorithm>

#include "engine/motion/compiled.hpp"
#include "engine/motion/limbs.hpp"

namespace engine::motion {

using detail::Mod;
using detail::PairData;
using detail::Phase;
using detail::Segment;
using skeleton::JointId;
using skeleton::kJointCount;
using J = JointId;
using Jump = TransitionInfo::Jump;

namespace {

using detail::I;
using detail::kUpperLeg;

bool is_leg(std::size_t j) { return j >= I(J::leftUpperLeg) && j <= I(J::rightToes); }

float hermite(float tau, float p0, float m0, float p1, float m1) {
  const float t2 = tau * tau, t3 = t2 * tau;
  return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + tau) * m0 + (-2 * t3 + 3 * t2) * p1 +
         (t3 - t2) * m1;
}

}  // namespace

namespace detail {

Phase phase_of(const Segment& g, double time, float time_factor) {
  Phase ph;
  const double s = (time - g.t0) / (g.t1 - g.t0);
  ph.u = curves::warp(static_cast<float>(s), time_factor);
  if (g.jump == Jump::none) {
    ph.uw = ph.u;
    for (int k = 0; k < 2; ++k) ph.floor[k] = g.feet[k].floor;
    return ph;
  }
  const float sw = static_cast<float>((time - g.w0) / (g.w1 - g.w0));
  ph.uw = curves::warp(sw, time_factor);
  ph.has_y = true;
  if (g.jump == Jump::take_off) {
    for (int k = 0; k < 2; ++k) ph.floor[k] = g.feet[k].floor && time < g.flight0;
    if (time <= g.hold_end) {
      ph.y = g.y_from;
    } else if (time < g.flight0) {
      const double tp = g.flight0 - g.hold_end;
      const float tau = static_cast<float>((time - g.hold_end) / tp);
      ph.y = hermite(tau, g.y_from, 0.0f, g.y_ground, g.v0 * static_cast<float>(tp));
    } else {
      const float tf = static_cast<float>(time - g.flight0);
      ph.y = g.y_ground + g.v0 * tf - 0.5f * g.gravity * tf * tf;
    }
  } else {
    for (int k = 0; k < 2; ++k) ph.floor[k] = g.feet[k].floor && time > g.flight1;
    if (time < g.flight1) {
      const float tf = static_cast<float>(time - g.t0);
      ph.y = g.y_from - 0.5f * g.gravity * tf * tf;
    } else if (time < g.hold_end) {
      const double tl = g.hold_end - g.flight1;
      const float tau = static_cast<float>((time - g.flight1) / tl);
      ph.y = hermite(tau, g.y_ground, -g.v0 * static_cast<float>(tl), g.y_to, 0.0f);
    } else {
      ph.y = g.y_to;
    }
  }
  return ph;
}

void pose_at(const Rig& rig, const TrackView& t, const Segment& g, const Phase& ph,
             const rules::Effort& e, std::span<glm::quat> local, glm::vec3& root) {
  const auto& qa = t.keys[g.key].pose.local;
  const auto& qb = t.keys[g.key + 1].pose.local;
  const PairData& p = t.pairs[g.pair];
  const curves::SlerpArc* arcs = t.arcs.data() + p.arcs;
  for (std::size_t j = 1; j < kJointCount; ++j)
    local[j] = curves::eval_arc(arcs[j], qa[j], qb[j], is_leg(j) ? ph.uw : ph.u);
  const glm::quat hips_r = curves::eval_arc(arcs[0], g.hips0, g.hips1, ph.uw);

  // modulations, accumulated per joint (mods are sorted by joint)
  glm::quat pelvis(1, 0, 0, 0);
  bool pelvis_moved = false;
  for (std::uint32_t i = p.mods_begin; i < p.mods_end;) {
    const std::uint8_t j = t.mods[i].joint;
    glm::vec3 rv(0.0f);
    for (; i < p.mods_end && t.mods[i].joint == j; ++i) {
      const Mod& m = t.mods[i];
      const float uj = is_leg(j) || j == 0 ? ph.uw : ph.u;
      const float k = mod_scale(m.kind, uj, e);
      if (k != 0.0f) rv += k * m.v;
    }
    if (rv == glm::vec3(0.0f)) continue;
    const glm::quat r = curves::rotation_exp(rv);
    if (j == 0) {
      pelvis = r;
      pelvis_moved = true;
    } else {
      local[j] = r * local[j];
    }
  }
  const float yaw = g.yaw0 + ph.uw * g.yaw_delta;
  const glm::quat Y = curves::yaw_quat(yaw);
  local[0] = Y * pelvis * hips_r;
  if (pelvis_moved) {
    // the legs keep their orientation in the world: the supporting leg is never altered
    const glm::quat counter = glm::conjugate(hips_r) * glm::conjugate(pelvis) * hips_r;
    for (J j : kUpperLeg) local[I(j)] = counter * local[I(j)];
  }
  const glm::vec3 pivot = g.pivot0 + (g.pivot1 - g.pivot0) * ph.uw;
  root = pivot + Y * (g.rho0 + (g.rho1 - g.rho0) * ph.uw);
  if (ph.has_y) {
    root.y = ph.y;
  } else if (e.weight > 0.0f && p.heavy_dip > 0.0f) {
    root.y -= p.heavy_dip * e.weight * curves::bump(ph.u);
  }

  for (std::uint64_t mask = p.clamp_mask; mask != 0; mask &= mask - 1) {
    const int j = __builtin_ctzll(mask);
    local[j] = skeleton::clamp(rig.limits.joint[j], local[j]).q;
  }

  plant_legs(rig, g, ph, pivot, Y, local, root);
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (local[j].w < 0.0f) local[j] = -local[j];
}

}  // namespace detail

rules::Effort Motion::effort_at(std::size_t dancer, std::size_t k, const EffortOverride& o) const {
  rules::Effort e = dancers_[dancer].keys[k].effort;
  if (o.weight) e.weight = *o.weight;
  if (o.time) e.time = *o.time;
  if (o.space) e.space = *o.space;
  e.weight = std::clamp(e.weight, -1.0f, 1.0f);
  e.time = std::clamp(e.time, -1.0f, 1.0f);
  e.space = std::clamp(e.space, -1.0f, 1.0f);
  return e;
}

void Motion::sample(std::size_t dancer, double time, const EffortOverride& override,
                    std::span<glm::quat> local, glm::vec3& root) const {
  const DancerTrack& t = dancers_[dancer];
  const auto& keys = t.keys;
  if (keys.size() == 1 || time <= keys.front().time) {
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
  const std::size_t b = static_cast<std::size_t>(it - keys.begin());
  const detail::Track& c = compiled_->tracks[dancer];
  const Segment& g = c.segments[b - 1];
  const rules::Effort e = effort_at(dancer, b, override);
  const Phase ph = detail::phase_of(g, time, e.time);
  detail::pose_at(compiled_->rig, detail::view(t, c), g, ph, e, local, root);
}

}  // namespace engine::motion
