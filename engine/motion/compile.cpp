// Motion::compile: the whole score. Every key pose solved (each distinct spec once), timed, and
// every transition prepared; transitions between the same two poses share one pair's data.
#include <algorithm>
#include <map>
#include <memory>
#include <tuple>

#include "engine/motion/build.hpp"

namespace engine::motion {

using detail::KeyInfo;
using detail::Segment;
using detail::Track;
using skeleton::kJointCount;
using Jump = TransitionInfo::Jump;

namespace {

// The identity of a pair's shared data: the two poses, the turns, the via poses, the jump.
struct PairKey {
  std::uint32_t a = 0, b = 0, turns = 0;
  std::array<std::int64_t, 4> via{-1, -1, -1, -1};
  std::uint8_t jump = 0;
  bool operator<(const PairKey& o) const {
    return std::tie(a, b, turns, via, jump) < std::tie(o.a, o.b, o.turns, o.via, o.jump);
  }
};

float wrap_pi(float a) {
  while (a > curves::kPi) a -= 2.0f * curves::kPi;
  while (a < -curves::kPi) a += 2.0f * curves::kPi;
  return a;
}

}  // namespace

Motion::Motion() = default;
Motion::Motion(const Motion&) = default;
Motion::Motion(Motion&&) noexcept = default;
Motion& Motion::operator=(const Motion&) = default;
Motion& Motion::operator=(Motion&&) noexcept = default;
Motion::~Motion() = default;

const skeleton::Skeleton& Motion::skeleton() const {
  static const skeleton::Skeleton kNone{};
  return compiled_ ? compiled_->rig.skeleton : kNone;
}

Motion Motion::compile(const score::Score& s, const rules::Solver& solver) {
  Motion m;
  m.timing_ = timing_of(s);
  auto compiled = std::make_shared<Compiled>();
  compiled->rig = detail::make_rig(solver.skeleton(), solver.limits());
  const detail::Rig& rig = compiled->rig;
  const auto specs = rules::accumulate(s, solver.preset());
  detail::SolveCache cache(solver);
  const rules::PoseSpec rest = rules::rest_spec(solver.preset());

  for (std::size_t d = 0; d < s.header.dancers.size(); ++d) {
    DancerTrack t;
    t.id = s.header.dancers[d].id;
    t.name = s.header.dancers[d].name;
    std::vector<KeyInfo> info;
    info.reserve(specs[d].size() + 1);
    t.keys.reserve(specs[d].size() + 1);
    for (const auto& ks : specs[d]) {
      Key k;
      k.time = m.timing_.time_of(ks.frame->bar, ks.frame->count);
      k.bar = ks.frame->bar;
      k.count = ks.frame->count;
      k.effort = ks.spec.effort;
      k.pos = ks.frame->pos;
      KeyInfo ki;
      ki.pose_id = cache.solve(ks.spec, k.pose);
      ki.spec = &ks.spec;
      t.keys.push_back(std::move(k));
      info.push_back(ki);
    }
    if (t.keys.empty()) {
      Key k;
      KeyInfo ki;
      ki.pose_id = cache.solve(rest, k.pose);
      ki.spec = &rest;
      t.keys.push_back(std::move(k));
      info.push_back(ki);
    }
    for (std::size_t k = 0; k < t.keys.size(); ++k) {
      KeyInfo& ki = info[k];
      const glm::quat h = t.keys[k].pose.local[0];
      ki.yaw = curves::yaw_of(h);
      ki.hips_r = glm::normalize(glm::conjugate(curves::yaw_quat(ki.yaw)) * h);
      ki.world = &cache.world(ki.pose_id);
      ki.support = detail::supporting_feet(*ki.spec, *ki.world, solver.skeleton());
      ki.airborne = ki.spec->elevation_m > 0.0f;
    }

    Track c;
    std::map<PairKey, std::uint32_t> pair_index;
    const std::size_t n = t.keys.size();
    c.segments.reserve(n > 0 ? n - 1 : 0);
    t.transitions.reserve(n > 0 ? n - 1 : 0);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const KeyInfo& A = info[i];
      const KeyInfo& B = info[i + 1];
      const rules::PoseSpec& sb = *B.spec;
      const Key& ka = t.keys[i];
      const Key& kb = t.keys[i + 1];
      Segment g;
      TransitionInfo ti;
      g.key = static_cast<std::uint32_t>(i);
      g.t0 = ka.time;
      g.t1 = kb.time;
      g.hips0 = A.hips_r;
      g.hips1 = B.hips_r;
      g.yaw0 = A.yaw;
      const float dir = sb.turn_dir == Side::left ? 1.0f : -1.0f;
      g.yaw_delta =
          wrap_pi(B.yaw - A.yaw) + dir * static_cast<float>(sb.turns) * 2.0f * curves::kPi;
      ti.turns = sb.turns;
      ti.yaw_change_deg = g.yaw_delta / curves::kDeg;

      if (!A.airborne && B.airborne) g.jump = Jump::take_off;
      if (A.airborne && !B.airborne) g.jump = Jump::landing;
      if (A.airborne && B.airborne)
        m.notes_.push_back({MotionNote::Code::airborne_to_airborne, d, i + 1, kb.pos, 0.0, 0.0});
      if (g.jump != Jump::none) {
        const rules::PoseSpec& floor_spec = g.jump == Jump::take_off ? *A.spec : sb;
        if (const auto refit = detail::plan_jump(g, ti, ka, kb, floor_spec, cache))
          m.notes_.push_back(
              {MotionNote::Code::jump_refit, d, i + 1, kb.pos, *refit, Amounts::gravity});
      }
      detail::plan_feet(g, ti, A, B, ka, kb);

      // the pair's shared data
      PairKey pk;
      pk.a = A.pose_id;
      pk.b = B.pose_id;
      pk.turns = sb.turns;
      pk.jump = static_cast<std::uint8_t>(g.jump);
      std::array<rules::KeyPose, 4> via_pose{};
      std::array<const rules::KeyPose*, 4> via{};
      for (int e = 0; e < 4; ++e) {
        if (!sb.via[e]) continue;
        pk.via[e] = cache.solve(detail::via_spec(sb, e), via_pose[e]);
        via[e] = &via_pose[e];
      }
      auto found = pair_index.find(pk);
      if (found != pair_index.end()) {
        g.pair = found->second;
      } else {
        g.pair = static_cast<std::uint32_t>(c.pairs.size());
        pair_index.emplace(pk, g.pair);
        detail::PairData p;
        p.arcs = static_cast<std::uint32_t>(c.arcs.size());
        c.arcs.push_back(curves::make_arc(A.hips_r, B.hips_r));
        for (std::size_t j = 1; j < kJointCount; ++j)
          c.arcs.push_back(curves::make_arc(ka.pose.local[j], kb.pose.local[j]));
        p.mods_begin = p.mods_end = static_cast<std::uint32_t>(c.mods.size());
        c.pairs.push_back(p);
        detail::compile_pair(rig, t, c, g, via, *A.spec, sb);
      }
      ti.heavy_dip_m = c.pairs[g.pair].heavy_dip;
      c.segments.push_back(g);
      t.transitions.push_back(ti);
    }
    m.duration_ = std::max(m.duration_, t.keys.back().time);
    m.dancers_.push_back(std::move(t));
    compiled->tracks.push_back(std::move(c));
  }
  m.compiled_ = std::move(compiled);
  return m;
}

}  // namespace engine::motion
