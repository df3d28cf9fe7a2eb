#include "engine/motion/motion.hpp"

#include "engine/motion/compiled.hpp"

#include "engine/rules/math.hpp"
#include "engine/rules/pose_identity.hpp"

#include <algorithm>
#include <cmath>
#include <cassert>
#include <cstring>
#include <deque>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace engine::motion {

using curves::bump;
using curves::eval_arc;
using curves::kDeg;
using curves::kPi;
using curves::make_arc;
using curves::rotation_exp;
using curves::rotation_log;
using curves::SlerpArc;
using curves::wave;
using curves::yaw_quat;
using rules::detail::axis_angle;
using rules::detail::perpendicular;
using rules::detail::safe_normalize;
using rules::detail::shortest_arc;
using rules::detail::two_bone_flexion;
using detail::Compiled;
using detail::FootPath;
using detail::Mod;
using detail::PairData;
using detail::Phase;
using detail::Segment;
using skeleton::JointId;
using skeleton::kJointCount;
using J = JointId;
using Jump = TransitionInfo::Jump;

namespace {

constexpr std::size_t I(J j) { return skeleton::index(j); }
const glm::quat kIdentity(1, 0, 0, 0);
const glm::vec3 kUp(0, 1, 0);

constexpr std::array<J, 2> kUpperLeg{J::rightUpperLeg, J::leftUpperLeg};
constexpr std::array<J, 2> kLowerLeg{J::rightLowerLeg, J::leftLowerLeg};
constexpr std::array<J, 2> kFoot{J::rightFoot, J::leftFoot};
constexpr std::array<J, 2> kToes{J::rightToes, J::leftToes};
constexpr std::array<score::Extremity, 2> kFootExt{score::Extremity::right_foot,
                                                   score::Extremity::left_foot};

bool is_leg(std::size_t j) { return j >= I(J::leftUpperLeg) && j <= I(J::rightToes); }

float wrap_pi(float a) {
  while (a > kPi) a -= 2.0f * kPi;
  while (a < -kPi) a += 2.0f * kPi;
  return a;
}

// Solves each distinct spec once; a repeated pose gets the first solve with its warnings moved
// to the repeating frame's lines.
class SolveCache {
 public:
  explicit SolveCache(const rules::Solver& s) : solver_(s) {}
  // The world transforms of pose `id` (the same spec always gives the same world pose).
  const rules::WorldPose& world(std::uint32_t id) {
    Entry& e = entries_[id];
    if (!e.world) e.world = rules::world_pose(solver_.skeleton(), e.pose);
    return *e.world;
  }
  // Returns the pose id (stable) and writes the pose for this spec.
  std::uint32_t solve(const rules::PoseSpec& spec, rules::KeyPose& out) {
    rules::SolveKey key = rules::solve_key(spec);
    auto it = index_.find(key);
    if (it == index_.end()) {
      Entry e;
      solver_.solve(spec, e.pose);
      e.pos = rules::source_positions(spec);
      entries_.push_back(e);
      it = index_.emplace(key, static_cast<std::uint32_t>(entries_.size() - 1)).first;
      out = entries_.back().pose;
      return it->second;
    }
    const Entry& e = entries_[it->second];
    out = e.pose;
    const auto now = rules::source_positions(spec);
    for (std::uint8_t w = 0; w < out.warnings.count; ++w) {
      auto& wp = out.warnings.items[w].pos;
      for (std::size_t f = 0; f < e.pos.size(); ++f) {
        if (e.pos[f] == wp) {
          wp = now[f];
          break;
        }
      }
    }
    return it->second;
  }

 private:
  struct Entry {
    rules::KeyPose pose;
    std::array<score::SourcePos, rules::kSpecPositions> pos{};
    std::optional<rules::WorldPose> world;  // computed on first use
  };
  const rules::Solver& solver_;
  // keyed on the spec's identity as the solver reads it (rules/pose_identity.hpp)
  std::unordered_map<rules::SolveKey, std::uint32_t, rules::SolveKey::Hash> index_;
  std::deque<Entry> entries_;  // a deque: references to entries stay valid as it grows
};

// Which feet bear weight in a solved key (Side order: right, left): the rules' reading of the
// spec (none in the air), confirmed by the solved foot touching the floor.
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
    if (lo > 0.01f) out[k] = false;
  }
  return out;
}

struct KeyInfo {
  std::uint32_t pose_id = 0;
  const rules::PoseSpec* spec = nullptr;
  float yaw = 0.0f;
  glm::quat hips_r{1, 0, 0, 0};  // hips without the yaw
  const rules::WorldPose* world = nullptr;  // into the solve cache (stable)
  std::array<bool, 2> support{};
  bool airborne = false;
};

float hermite(float tau, float p0, float m0, float p1, float m1) {
  const float t2 = tau * tau, t3 = t2 * tau;
  return (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + tau) * m0 + (-2 * t3 + 3 * t2) * p1 +
         (t3 - t2) * m1;
}

}  // namespace

Motion::Motion() = default;
Motion::Motion(const Motion&) = default;
Motion::Motion(Motion&&) noexcept = default;
Motion& Motion::operator=(const Motion&) = default;
Motion& Motion::operator=(Motion&&) noexcept = default;
Motion::~Motion() = default;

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

namespace {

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

float mod_scale(Mod::Kind k, float u, const rules::Effort& e) {
  switch (k) {
    case Mod::Kind::via:
      return bump(u);
    case Mod::Kind::space:
      return e.space < 0.0f ? -e.space * bump(u) : 0.0f;
    case Mod::Kind::light_lift:
    case Mod::Kind::light_circle:
      return e.weight < 0.0f ? -e.weight * bump(u) : 0.0f;
    case Mod::Kind::light_wave:
      return e.weight < 0.0f ? -e.weight * wave(u) : 0.0f;
  }
  return 0.0f;
}

}  // namespace

void Motion::pose_at(const DancerTrack& t, const Compiled& c, const Segment& g, const Phase& ph,
                     const rules::Effort& e, std::span<glm::quat> local, glm::vec3& root) const {
  const auto& qa = t.keys[g.key].pose.local;
  const auto& qb = t.keys[g.key + 1].pose.local;
  const PairData& p = c.pairs[g.pair];
  const SlerpArc* arcs = c.arcs.data() + p.arcs;
  for (std::size_t j = 1; j < kJointCount; ++j)
    local[j] = eval_arc(arcs[j], qa[j], qb[j], is_leg(j) ? ph.uw : ph.u);
  const glm::quat hips_r = eval_arc(arcs[0], g.hips0, g.hips1, ph.uw);

  // modulations, accumulated per joint (mods are sorted by joint)
  glm::quat pelvis = kIdentity;
  bool pelvis_moved = false;
  for (std::uint32_t i = p.mods_begin; i < p.mods_end;) {
    const std::uint8_t j = c.mods[i].joint;
    glm::vec3 rv(0.0f);
    for (; i < p.mods_end && c.mods[i].joint == j; ++i) {
      const Mod& m = c.mods[i];
      const float uj = is_leg(j) || j == 0 ? ph.uw : ph.u;
      const float k = mod_scale(m.kind, uj, e);
      if (k != 0.0f) rv += k * m.v;
    }
    if (rv == glm::vec3(0.0f)) continue;
    const glm::quat r = rotation_exp(rv);
    if (j == 0) {
      pelvis = r;
      pelvis_moved = true;
    } else {
      local[j] = r * local[j];
    }
  }
  const float yaw = g.yaw0 + ph.uw * g.yaw_delta;
  const glm::quat Y = yaw_quat(yaw);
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
    root.y -= p.heavy_dip * e.weight * bump(ph.u);
  }

  for (std::uint64_t mask = p.clamp_mask; mask != 0; mask &= mask - 1) {
    const int j = __builtin_ctzll(mask);
    local[j] = skeleton::clamp(limits_.joint[j], local[j]).q;
  }

  // legs: supporting feet to their floor targets, the others kept above the floor
  const glm::quat& H = local[0];
  const auto& off = skeleton_.offset;
  std::array<glm::vec3, 2> ankle_t{};
  std::array<glm::quat, 2> foot_t{};
  float drop = 0.0f;
  for (int k = 0; k < 2; ++k) {
    if (!ph.floor[k]) continue;
    const FootPath& f = g.feet[k];
    const glm::quat fr = eval_arc(f.arc, f.rot0, f.rot1, ph.uw);
    const glm::vec3 fb = f.ball0 + (f.ball1 - f.ball0) * ph.uw;
    foot_t[k] = f.world ? fr : Y * fr;
    const glm::vec3 ball = f.world ? fb : pivot + Y * fb;
    ankle_t[k] = ball - foot_t[k] * off[I(kToes[k])];
    // a target out of the straight leg's reach lowers the root instead of lifting the foot
    const glm::vec3 d = root + H * off[I(kUpperLeg[k])] - ankle_t[k];
    const float reach = (leg_a_[k] + leg_b_[k]) * (1.0f - 1e-5f);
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
      if (glm::dot(target - ankle, target - ankle) < 1e-10f) {
        local[ft] = glm::normalize(glm::conjugate(shin) * foot_world);
        continue;
      }
    } else {
      // lowest point of the foot: heel, ball, toe tips
      foot_world = shin * local[ft];
      const std::size_t to = I(kToes[k]);
      const glm::vec3 ball = ankle + foot_world * off[to];
      const glm::vec3 tip = ball + foot_world * local[to] * skeleton_.tip[to];
      const glm::vec3 heel =
          ankle + foot_world * (k == 0 ? skeleton_.right_heel : skeleton_.left_heel);
      const float lo = std::min({ball.y, tip.y, heel.y});
      if (lo > -1e-4f) continue;
      target = ankle + glm::vec3(0.0f, -lo, 0.0f);
    }
    const float a = leg_a_[k], b = leg_b_[k];
    const skeleton::JointLimit& lim = limits_.joint[ul];
    const glm::vec3& ax = hip_twist_axis_[k];
    const float dt = std::clamp(glm::length(target - hip), std::abs(a - b) + 1e-4f, a + b);
    for (int pass = 0; pass < 3; ++pass) {
      thigh = H * local[ul];
      const glm::vec3 kn = hip + thigh * off[ll];
      const glm::vec3 an = kn + thigh * (local[ll] * off[ft]);
      const float delta = two_bone_flexion(a, b, dt) - two_bone_flexion(a, b, glm::length(an - hip));
      local[ll] = axis_angle(knee_hinge_[k], delta) * local[ll];
      const glm::vec3 ankle2 = kn + thigh * (local[ll] * off[ft]);
      thigh = shortest_arc(safe_normalize(ankle2 - hip, -kUp), safe_normalize(target - hip, -kUp)) *
              thigh;
      local[ul] = glm::normalize(glm::conjugate(H) * thigh);
      // the hip's rotation (turnout) stays within its limit; a second pass re-reaches the target
      const glm::quat& q = local[ul];
      const float tw = 2.0f * std::atan2(q.x * ax.x + q.y * ax.y + q.z * ax.z, q.w) / kDeg;
      const float fixed = std::clamp(tw, lim.twist.min, lim.twist.max);
      if (fixed == tw || pass == 2) break;
      local[ul] = local[ul] * axis_angle(ax, (fixed - tw) * kDeg);
    }
    shin = H * local[ul] * local[ll];
    local[ft] = glm::normalize(glm::conjugate(shin) * foot_world);
  }
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (local[j].w < 0.0f) local[j] = -local[j];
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
  const Compiled& c = compiled_[dancer];
  const Segment& g = c.segments[b - 1];
  const rules::Effort e = effort_at(dancer, b, override);
  const Phase ph = phase_of(g, time, e.time);
  pose_at(t, c, g, ph, e, local, root);
}

// ---- compile ----

namespace {

struct PairKey {
  std::uint32_t a = 0, b = 0, turns = 0;
  std::array<std::int64_t, 4> via{-1, -1, -1, -1};
  std::uint8_t jump = 0;
  bool operator<(const PairKey& o) const {
    return std::tie(a, b, turns, via, jump) < std::tie(o.a, o.b, o.turns, o.via, o.jump);
  }
};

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

}  // namespace

Motion Motion::compile(const score::Score& s, const rules::Solver& solver) {
  Motion m;
  m.timing_ = timing_of(s);
  m.skeleton_ = solver.skeleton();
  m.limits_ = solver.limits();
  for (int k = 0; k < 2; ++k) {
    const skeleton::JointLimit& l = m.limits_[kLowerLeg[k]];
    glm::vec3 h = l.swing_a_axis;
    if (l.mirrored) h = glm::vec3(h.x, -h.y, -h.z);  // the axis of a mirrored rotation
    m.knee_hinge_[k] = glm::normalize(h);
    const skeleton::JointLimit& hl = m.limits_[kUpperLeg[k]];
    glm::vec3 ta = hl.twist_axis;
    if (hl.mirrored) ta = glm::vec3(ta.x, -ta.y, -ta.z);
    m.hip_twist_axis_[k] = glm::normalize(ta);
    m.leg_a_[k] = glm::length(m.skeleton_.offset[I(kLowerLeg[k])]);
    m.leg_b_[k] = glm::length(m.skeleton_.offset[I(kFoot[k])]);
  }
  const auto specs = rules::accumulate(s, solver.preset());
  SolveCache cache(solver);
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
      ki.hips_r = glm::normalize(glm::conjugate(yaw_quat(ki.yaw)) * h);
      ki.world = &cache.world(ki.pose_id);
      ki.support = supporting_feet(*ki.spec, *ki.world, m.skeleton_);
      ki.airborne = ki.spec->elevation_m > 0.0f;
    }

    Compiled c;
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
      const float dir = sb.turn_dir == score::Side::left ? 1.0f : -1.0f;
      g.yaw_delta = wrap_pi(B.yaw - A.yaw) + dir * static_cast<float>(sb.turns) * 2.0f * kPi;
      ti.turns = sb.turns;
      ti.yaw_change_deg = g.yaw_delta / kDeg;

      // jumps
      if (!A.airborne && B.airborne) g.jump = Jump::take_off;
      if (A.airborne && !B.airborne) g.jump = Jump::landing;
      if (A.airborne && B.airborne)
        m.notes_.push_back({MotionNote::Code::airborne_to_airborne, d, i + 1, kb.pos, 0.0, 0.0});
      if (g.jump != Jump::none) {
        const double T = g.t1 - g.t0;
        const float y_apex = g.jump == Jump::take_off ? kb.pose.root.y : ka.pose.root.y;
        const float y_floor = g.jump == Jump::take_off ? ka.pose.root.y : kb.pose.root.y;
        // the legs leave and meet the floor straight: the floor key's height without its plié
        const rules::PoseSpec& floor_spec = g.jump == Jump::take_off ? *A.spec : sb;
        g.y_ground = y_floor;
        if (floor_spec.plie) {
          rules::PoseSpec straight = floor_spec;
          straight.plie.reset();
          rules::KeyPose sp;
          cache.solve(straight, sp);
          g.y_ground = std::max(y_floor, sp.root.y);
        }
        const float H = y_apex - g.y_ground;
        if (H < 0.005f || T <= 0.0) {
          g.jump = Jump::none;
        } else {
          float gr = Amounts::gravity;
          double tf = std::sqrt(2.0 * H / gr);
          if (tf > 0.75 * T) {
            tf = 0.7 * T;
            gr = static_cast<float>(2.0 * H / (tf * tf));
            m.notes_.push_back(
                {MotionNote::Code::jump_refit, d, i + 1, kb.pos, gr, Amounts::gravity});
          }
          g.gravity = gr;
          g.v0 = static_cast<float>(gr * tf);
          const double tp = std::min(27.0 * Amounts::jump_plie_m / (4.0 * g.v0), T - tf);
          if (g.jump == Jump::take_off) {
            g.y_from = y_floor;
            g.flight0 = g.t1 - tf;
            g.hold_end = g.flight0 - tp;
            g.w0 = g.flight0;
            g.w1 = g.t1;
            ti.take_off_time = g.flight0;
          } else {
            g.y_from = y_apex;
            g.y_to = y_floor;
            g.flight1 = g.t0 + tf;
            g.hold_end = g.flight1 + tp;
            g.w0 = g.t0;
            g.w1 = g.flight1;
            ti.take_off_time = g.flight1;
          }
          ti.jump = g.jump;
          ti.gravity = gr;
        }
      }

      // the pivot: the supporting foot for a turn, else the dancer's place on the floor
      int pivot_side = -1;
      if (sb.turns > 0) {
        for (int k = 0; k < 2 && pivot_side < 0; ++k)
          if (B.support[k]) pivot_side = k;
        for (int k = 0; k < 2 && pivot_side < 0; ++k)
          if (A.support[k]) pivot_side = k;
      }
      auto floor_point = [](glm::vec3 p) { return glm::vec3(p.x, 0.0f, p.z); };
      if (pivot_side >= 0) {
        g.pivot0 = floor_point(A.world->pos[I(kToes[pivot_side])]);
        g.pivot1 = floor_point(B.world->pos[I(kToes[pivot_side])]);
        ti.pivot_on_foot = true;
      } else {
        g.pivot0 = glm::vec3(A.spec->location_x, 0.0f, A.spec->location_z);
        g.pivot1 = glm::vec3(sb.location_x, 0.0f, sb.location_z);
      }
      const glm::quat ya = glm::conjugate(yaw_quat(A.yaw));
      const glm::quat yb = glm::conjugate(yaw_quat(B.yaw));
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
        f.arc = make_arc(f.rot0, f.rot1);
      }

      // the pair's shared data
      PairKey pk;
      pk.a = A.pose_id;
      pk.b = B.pose_id;
      pk.turns = sb.turns;
      pk.jump = static_cast<std::uint8_t>(g.jump);
      std::array<rules::KeyPose, 4> via_pose{};
      std::array<bool, 4> has_via{};
      for (int e = 0; e < 4; ++e) {
        if (!sb.via[e]) continue;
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
        pk.via[e] = cache.solve(vs, via_pose[e]);
        has_via[e] = true;
      }
      auto found = pair_index.find(pk);
      if (found != pair_index.end()) {
        g.pair = found->second;
      } else {
        g.pair = static_cast<std::uint32_t>(c.pairs.size());
        pair_index.emplace(pk, g.pair);
        PairData p;
        p.arcs = static_cast<std::uint32_t>(c.arcs.size());
        c.arcs.push_back(make_arc(A.hips_r, B.hips_r));
        for (std::size_t j = 1; j < kJointCount; ++j)
          c.arcs.push_back(make_arc(ka.pose.local[j], kb.pose.local[j]));
        p.mods_begin = p.mods_end = static_cast<std::uint32_t>(c.mods.size());
        c.pairs.push_back(p);
        m.compile_pair(t, c, g, has_via, via_pose, A.spec, B.spec);
      }
      ti.heavy_dip_m = c.pairs[g.pair].heavy_dip;
      c.segments.push_back(g);
      t.transitions.push_back(ti);
    }
    m.duration_ = std::max(m.duration_, t.keys.back().time);
    m.dancers_.push_back(std::move(t));
    m.compiled_.push_back(std::move(c));
  }
  return m;
}

void Motion::compile_pair(const DancerTrack& t, Compiled& c, const Segment& g,
                          const std::array<bool, 4>& has_via,
                          const std::array<rules::KeyPose, 4>& via_pose, const rules::PoseSpec* sa,
                          const rules::PoseSpec* sb) const {
  PairData& p = c.pairs[g.pair];
  const SlerpArc* arcs = c.arcs.data() + p.arcs;
  const auto& qa = t.keys[g.key].pose.local;
  const auto& qb = t.keys[g.key + 1].pose.local;
  std::vector<Mod> mods;

  // the mid-transition pose without modulations, in the world
  Phase mid;
  mid.u = mid.uw = 0.5f;
  std::array<glm::quat, kJointCount> local{};
  glm::vec3 root{0.0f};
  pose_at(t, c, g, mid, rules::Effort{}, local, root);
  std::array<glm::quat, kJointCount> wr{};
  std::array<glm::vec3, kJointCount> wp{};
  skeleton::forward(skeleton_, local, root, wr, wp);
  std::array<glm::quat, kJointCount> wr_tmp{};
  std::array<glm::vec3, kJointCount> wp_before{}, wp_after{};
  for (float u : {0.45f, 0.55f}) {
    Phase near;
    near.u = near.uw = u;
    pose_at(t, c, g, near, rules::Effort{}, local, root);
    skeleton::forward(skeleton_, local, root, wr_tmp, u < 0.5f ? wp_before : wp_after);
  }
  pose_at(t, c, g, mid, rules::Effort{}, local, root);
  auto parent_rot = [&](J j) { return wr[static_cast<std::size_t>(skeleton::parent(j))]; };
  auto to_parent = [&](J j, const glm::vec3& world_vec) {
    return glm::conjugate(parent_rot(j)) * world_vec;
  };
  auto base = [&](std::size_t j, float u) { return eval_arc(arcs[j], qa[j], qb[j], u); };

  // via points: the limb's mid-transition rotations pass through the via pose's
  for (int e = 0; e < 4; ++e) {
    if (!has_via[e]) continue;
    for (J j : limb_of(static_cast<score::Extremity>(e))) {
      const std::size_t ji = I(j);
      const glm::vec3 w = rotation_log(via_pose[e].local[ji] * glm::conjugate(base(ji, 0.5f)));
      if (glm::length(w) > 1e-6f)
        mods.push_back({static_cast<std::uint8_t>(ji), Mod::Kind::via, w});
    }
  }

  // arms: space detour outward/forward, light weight's lift and Blasis's wrist
  const auto& keys = t.keys;
  const rules::WorldPose wa = rules::world_pose(skeleton_, keys[g.key].pose);
  const rules::WorldPose wb = rules::world_pose(skeleton_, keys[g.key + 1].pose);
  std::array<float, 2> hand_travel{};
  std::array<float, 2> hand_rise{};
  for (int k = 0; k < 2; ++k) {
    const skeleton::Side side = k == 0 ? skeleton::Side::right : skeleton::Side::left;
    const auto aj = skeleton::arm(side);
    const std::size_t up = I(aj.upper), hand = I(aj.hand);
    // travel of the wrist relative to the chest (the arm's own movement)
    auto rel = [&](const rules::WorldPose& w) {
      return glm::conjugate(w.rot[I(J::chest)]) * (w.pos[hand] - w.pos[I(J::chest)]);
    };
    const glm::vec3 delta_body = rel(wb) - rel(wa);
    hand_travel[k] = glm::length(delta_body);
    hand_rise[k] = delta_body.y;
    const float moving = std::clamp(hand_travel[k] / 0.15f, 0.0f, 1.0f);
    if (moving <= 0.0f) continue;
    const glm::vec3 chest_rot_delta = wr[I(J::chest)] * delta_body;  // world direction
    const glm::vec3 h = wp[hand] - wp[up];
    const float hl = glm::length(h);
    if (hl < 0.05f) continue;
    const glm::vec3 hn = h / hl;
    // the detour leaves the plane of the plain path (radius x tangent), away from the body
    const glm::vec3 tangent = perpendicular(wp_after[hand] - wp_before[hand], hn, glm::vec3(0.0f));
    glm::vec3 o = safe_normalize(glm::cross(hn, tangent), glm::vec3(0.0f));
    if (o == glm::vec3(0.0f)) continue;
    const glm::vec3 away = wp[hand] - wp[I(J::chest)] + wr[I(J::chest)] * glm::vec3(0, 0, 0.05f);
    if (glm::dot(o, away) < 0.0f) o = -o;
    const glm::vec3 axis = safe_normalize(glm::cross(hn, o), glm::vec3(0.0f));
    const float angle = moving * Amounts::space_hand_m / hl;
    mods.push_back(
        {static_cast<std::uint8_t>(up), Mod::Kind::space, to_parent(aj.upper, axis * angle)});
    // light: the arm lifts a little
    const glm::vec3 upv = perpendicular(kUp, hn, o);
    const glm::vec3 lift_axis = safe_normalize(glm::cross(hn, upv), glm::vec3(0.0f));
    mods.push_back({static_cast<std::uint8_t>(up), Mod::Kind::light_lift,
                    to_parent(aj.upper, lift_axis * (moving * Amounts::light_lift_deg * kDeg))});
    // Blasis: the hand trails the wrist's travel, then leads, on a half circle
    const std::size_t middle = I(k == 0 ? J::rightMiddleProximal : J::leftMiddleProximal);
    const glm::vec3 fingers = safe_normalize(wr[hand] * skeleton_.offset[middle], hn);
    const glm::vec3 trail = safe_normalize(glm::cross(chest_rot_delta, fingers), glm::vec3(0.0f));
    if (glm::length(trail) > 0.5f) {
      const glm::vec3 circle = safe_normalize(glm::cross(fingers, trail), glm::vec3(0.0f));
      const float amp = moving * Amounts::light_wrist_deg * kDeg;
      mods.push_back({static_cast<std::uint8_t>(hand), Mod::Kind::light_wave,
                      to_parent(aj.hand, trail * amp)});
      mods.push_back({static_cast<std::uint8_t>(hand), Mod::Kind::light_circle,
                      to_parent(aj.hand, circle * (0.5f * amp))});
    }
  }
  // light: the chest lifts
  mods.push_back({static_cast<std::uint8_t>(I(J::chest)), Mod::Kind::light_lift,
                  to_parent(J::chest, wr[I(J::chest)] * glm::vec3(-Amounts::light_chest_deg * kDeg,
                                                                  0.0f, 0.0f))});

  // centre joints: minor rotations on the axes the notation leaves free, the focus following
  // the hand that travels most (turn and tilt towards it, looking up or down with it)
  {
    const int lead = hand_travel[1] > hand_travel[0] ? 1 : 0;
    const float sigma = lead == 1 ? 1.0f : -1.0f;  // + is the dancer's left
    const float look = hand_rise[lead] > 0.02f ? -1.0f : hand_rise[lead] < -0.02f ? 1.0f : 0.0f;
    const float any_motion =
        std::clamp(std::max(hand_travel[0], hand_travel[1]) / 0.15f, 0.0f, 1.0f);
    auto centre = [&](J j, const rules::CentreState& ca, const rules::CentreState& cb, float deg,
                      float turn, float tilt, float bend) {
      const bool turn_free = ca.turn == 0.0f && cb.turn == 0.0f;
      const bool tilt_free = ca.tilt == 0.0f && cb.tilt == 0.0f;
      const bool bend_free = ca.bend == 0.0f && cb.bend == 0.0f;
      // body axes of the joint's parent: turn about +Y (+ left), tilt about -Z (+ left), bend
      // about +X (+ forward); in the joint's own rest frame for the hips
      const glm::vec3 v =
          glm::vec3(bend_free ? bend : 0.0f, turn_free ? turn : 0.0f, tilt_free ? -tilt : 0.0f) *
          (deg * kDeg * any_motion);
      if (v != glm::vec3(0.0f))
        mods.push_back({static_cast<std::uint8_t>(I(j)), Mod::Kind::space, v});
    };
    const float half_head = 0.5f * Amounts::space_head_deg;
    centre(J::neck, sa->head, sb->head, half_head, sigma, 0.6f * sigma, 0.5f * look);
    centre(J::head, sa->head, sb->head, half_head, sigma, 0.6f * sigma, 0.5f * look);
    centre(J::chest, sa->body, sb->body, Amounts::space_chest_deg, sigma, -0.5f * sigma, 0.0f);
    centre(J::spine, sa->body, sb->body, Amounts::space_chest_deg, sigma, -0.5f * sigma, 0.0f);
    centre(J::hips, sa->pelvis, sb->pelvis, Amounts::space_pelvis_deg, -sigma, 0.5f * sigma, 0.0f);
  }

  // a raised leg (supporting in neither key) detours outward, the knee untouched
  for (int k = 0; k < 2; ++k) {
    if (g.jump != Jump::none) break;
    const rules::ExtremityState& ea = sa->ext[rules::ext_index(kFootExt[k])];
    const rules::ExtremityState& eb = sb->ext[rules::ext_index(kFootExt[k])];
    (void)ea;
    (void)eb;
    const std::size_t ul = I(kUpperLeg[k]), ft = I(kFoot[k]);
    if (g.feet[k].floor) continue;
    const glm::vec3 pa = wa.pos[ft] - wa.pos[ul], pb = wb.pos[ft] - wb.pos[ul];
    if (glm::length(pb - pa) < 0.05f) continue;
    // both keys must hold the foot off the floor or on it without weight
    bool supported = false;
    for (const rules::WorldPose* w : {&wa, &wb}) supported |= w->pos[ft].y < 0.09f;
    if (supported) continue;
    const glm::vec3 leg = wp[ft] - wp[ul];
    const glm::vec3 out = glm::vec3(k == 0 ? -1.0f : 1.0f, 0.0f, 0.0f);
    const glm::vec3 o = perpendicular(wr[0] * out, safe_normalize(leg, -kUp), out);
    const glm::vec3 axis =
        safe_normalize(glm::cross(safe_normalize(leg, -kUp), o), glm::vec3(0.0f));
    mods.push_back({static_cast<std::uint8_t>(ul), Mod::Kind::space,
                    glm::conjugate(wr[0]) * axis * (Amounts::space_leg_deg * kDeg)});
  }

  std::stable_sort(mods.begin(), mods.end(),
                   [](const Mod& x, const Mod& y) { return x.joint < y.joint; });

  // fit each modulated joint into its limits at full amplitude (via points are in limits already)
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
          const glm::quat lq = rotation_exp(rv) * base(j, u);
          const auto r = skeleton::clamp(limits_.joint[j], lq);
          const auto r0 = skeleton::clamp(limits_.joint[j], base(j, u));
          excess = std::max(excess, r.excess_deg - r0.excess_deg);
        }
        return excess;
      };
      if (worst(1.0f) > 0.1f) {
        float lo = 0.0f, hi = 1.0f;
        for (int it = 0; it < 6; ++it) {
          const float midv = 0.5f * (lo + hi);
          if (worst(midv) > 0.1f)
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
  c.mods.insert(c.mods.end(), mods.begin(), mods.end());
  p.mods_end = static_cast<std::uint32_t>(c.mods.size());

  // joints whose plain interpolation would leave their limits mid-way are clamped when sampled
  for (std::size_t j = 1; j < I(J::leftThumbMetacarpal); ++j) {
    if (arcs[j].constant) continue;
    for (float u : {0.25f, 0.5f, 0.75f}) {
      if (skeleton::clamp(limits_.joint[j], base(j, u)).excess_deg > 0.05f) {
        p.clamp_mask |= std::uint64_t{1} << j;
        break;
      }
    }
  }

  // heavy: the deepest root dip mid-transition the planted legs take within their limits
  if (g.jump == Jump::none && (g.feet[0].floor || g.feet[1].floor)) {
    auto fits = [&](float dip) {
      p.heavy_dip = dip;
      Phase ph;
      ph.u = ph.uw = 0.5f;
      ph.floor = {g.feet[0].floor, g.feet[1].floor};
      pose_at(t, c, g, ph, rules::Effort{1.0f, 0.0f, 1.0f}, local, root);
      for (int k = 0; k < 2; ++k) {
        if (!g.feet[k].floor) continue;
        for (J j : {kLowerLeg[k], kFoot[k]})
          if (skeleton::clamp(limits_[j], local[I(j)]).excess_deg > 0.1f) return false;
      }
      return true;
    };
    float dip = Amounts::heavy_dip_m;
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
    p.heavy_dip = dip;
  }
}

}  // namespace engine::motion
