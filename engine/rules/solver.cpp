// The solve as a pipeline of the steps in engine/rules/README.md (one file per step, see
// solve_context.hpp), the solver's per-skeleton constants, and a whole score's key poses.
#include "engine/rules/solver.hpp"

#include <algorithm>
#include <cmath>

#include "engine/rules/solve_context.hpp"

namespace engine::rules {

using namespace detail;

WorldPose world_pose(const skeleton::Skeleton& s, const KeyPose& k) {
  WorldPose w;
  skeleton::forward(s, k.local, k.root, w.rot, w.pos);
  return w;
}

Solver::Solver(const skeleton::Skeleton& s, skeleton::Profile profile, const Settings& settings)
    : skel_(s),
      m_(skeleton::measure(s)),
      limits_(skeleton::make_limits(s, profile)),
      preset_(rules::preset(settings.style)),
      settings_(settings),
      rest_(skeleton::rest_positions(s)) {
  const float a = m_.left_arm.upper, b = m_.left_arm.lower;
  const float interior = std::clamp(settings_.rounded_deg, 120.0f, 180.0f) * kDeg;
  rounded_chord_ = std::sqrt(std::max(0.0f, a * a + b * b - 2 * a * b * std::cos(interior)));
  // a pointed foot continues the shin: the ankle-to-ball line turned down to vertical
  {
    const glm::vec3 ball = s.offset[I(J::leftToes)];
    const float ball_below_deg = std::atan2(-ball.y, std::hypot(ball.x, ball.z)) / kDeg;
    pointed_ankle_deg_ = 90.0f - ball_below_deg + (preset_.pointed_ankle_deg - 70.0f);
    // standing flat the ankle-to-ball line already slopes down by ball_below_deg
    demi_pointe_pitch_deg_ = std::max(0.0f, preset_.demi_pointe_foot_deg - ball_below_deg);
  }
  hand_.fill(glm::quat(1, 0, 0, 0));
  // the classical hand of the preset, as local finger rotations (constant per solver)
  const HandShape& hs = preset_.hand;
  for (bool left : {true, false}) {
    const J base = left ? J::leftIndexProximal : J::rightIndexProximal;
    for (int f = 0; f < 4; ++f) {
      for (int k = 0; k < 3; ++k) {
        const J j = static_cast<J>(I(base) + static_cast<std::size_t>(f * 3 + k));
        skeleton::SwingTwist st;
        st.swing_a = hs.flex[static_cast<std::size_t>(f)][static_cast<std::size_t>(k)];
        if (k == 0) st.swing_b = hs.spread[static_cast<std::size_t>(f)];
        hand_[I(j)] = skeleton::clamp(limits_[j], skeleton::compose(limits_[j], st)).q;
      }
    }
    const J tm = left ? J::leftThumbMetacarpal : J::rightThumbMetacarpal;
    const J tp = left ? J::leftThumbProximal : J::rightThumbProximal;
    const J td = left ? J::leftThumbDistal : J::rightThumbDistal;
    skeleton::SwingTwist st;
    st.swing_b = -hs.thumb_opposition;  // towards the palm
    hand_[I(tm)] = skeleton::clamp(limits_[tm], skeleton::compose(limits_[tm], st)).q;
    st = {};
    st.swing_a = hs.thumb_proximal;
    hand_[I(tp)] = skeleton::clamp(limits_[tp], skeleton::compose(limits_[tp], st)).q;
    st = {};
    st.swing_a = hs.thumb_distal;
    hand_[I(td)] = skeleton::clamp(limits_[td], skeleton::compose(limits_[td], st)).q;
  }
  // the named crossed positions, standing: how far apart front to back the legs need the feet
  named_gap_.fill(0.0f);
  for (auto pos : {score::FeetPosition::third, score::FeetPosition::fourth,
                   score::FeetPosition::fifth}) {
    for (auto side : {score::Side::right, score::Side::left}) {
      PoseSpec spec = rest_spec(preset_);
      spec.feet->position = pos;
      spec.feet->front = side;
      KeyPose tmp;
      named_gap_[static_cast<std::size_t>(pos) * 2 + (side == score::Side::left ? 1 : 0)] =
          solve_impl(spec, tmp);
    }
  }
}

float Solver::elbow_deg(const ExtremityState& e) const {
  const float deg = e.elbow_deg > 0.0f ? e.elbow_deg + (settings_.rounded_deg - preset_.rounded_deg)
                                       : settings_.rounded_deg;
  return std::clamp(deg, 90.0f, 180.0f);
}

float Solver::chord(float elbow_deg) const {
  const float a = m_.left_arm.upper, b = m_.left_arm.lower;
  const float interior = std::clamp(elbow_deg, 90.0f, 180.0f) * kDeg;
  return std::sqrt(std::max(0.0f, a * a + b * b - 2 * a * b * std::cos(interior)));
}

bool Solver::is_error(const Warning& w) const {
  if (w.code != WarningCode::unreachable) return false;
  return w.value > kUnreachableErrorFraction * w.limit;
}

void Solver::solve(const PoseSpec& spec, KeyPose& out) const { solve_impl(spec, out); }

float Solver::named_feet_gap(score::FeetPosition p, score::Side front) const {
  return named_gap_[static_cast<std::size_t>(p) * 2 + (front == score::Side::left ? 1 : 0)];
}

float Solver::solve_impl(const PoseSpec& spec, KeyPose& out) const {
  out.warnings = Warnings{};
  Work w;
  w.F = yaw(facing_deg(spec.facing));
  w.origin = glm::vec3(spec.location_x, 0.0f, spec.location_z);
  w.root = glm::vec3(spec.location_x, rest_[I(J::hips)].y, spec.location_z);
  Ctx c{*this, skel_, m_, rest_, spec, w, out.warnings,
        std::clamp(settings_.turnout_deg, 0.0f, 90.0f), spec.elevation_m > 0.0f};
  FootPlans plans{};

  compensate_raised_leg(c);                         // 2. raised leg behind (tilts the pelvis)
  solve_centre(c);                                  // 1. centre joints
  plan_feet(c, plans);                              // 3. feet on the floor
  place_root(c, plans);                             // 4. the root
  solve_legs(c, plans);                             // 5. legs
  const float feet_moved = separate_legs(c, plans); // 6. the fifth's legs
  solve_arms(c);                                    // 7, 8. arms, the classical hand
  open_hands(c);                                    // 9. hands in fifth
  check_arabesque_arms(c, plans);                   // 9b. a named arabesque's arms
  resolve_limits(c, out);                           // 10. limits
  keep_above_floor(c, plans, out);                  // 11. the floor
  return feet_moved;
}

}  // namespace engine::rules

namespace engine::rules {

std::vector<std::vector<KeyPoseAt>> solve_key_poses(const score::Score& s, const Solver& solver) {
  const auto specs = accumulate(s, solver.preset());
  std::vector<std::vector<KeyPoseAt>> out(specs.size());
  for (std::size_t d = 0; d < specs.size(); ++d) {
    out[d].resize(specs[d].size());
    for (std::size_t k = 0; k < specs[d].size(); ++k) {
      out[d][k].frame = specs[d][k].frame;
      solver.solve(specs[d][k].spec, out[d][k].pose);
    }
  }
  return out;
}

void append_rule_diagnostics(const score::Score& s, const Solver& solver, const Warnings& w,
                             std::vector<score::Diagnostic>& errors,
                             std::vector<score::Diagnostic>& warnings) {
  for (const Warning& wn : w) {
    score::Diagnostic d;
    d.file = s.file;
    d.pos = wn.pos;
    d.message = describe(wn);
    if (solver.is_error(wn)) {
      d.severity = score::Severity::error;
      errors.push_back(std::move(d));
    } else {
      d.severity = score::Severity::warning;
      warnings.push_back(std::move(d));
    }
  }
}

}  // namespace engine::rules
