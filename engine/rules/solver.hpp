// The key-pose solver: a PoseSpec in, joint-local rotations and the root out (seed paper §4).
//
// A Solver is built once per (skeleton, profile, settings) and is then immutable: solve() is a
// const, allocation-free function that may run on many threads at once.
//
// Output contract: KeyPose::local[j] is joint j's rotation relative to the bind pose (see
// skeleton.hpp), KeyPose::root the hips' world position in metres. Every rule that had to change
// what the score asked (a clamped joint, an unreachable point, a lifted foot, legs that would
// pass through each other, hands too close) adds a Warning tied to the statement's line.
#pragma once

#include <array>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/rules/pose_spec.hpp"
#include "engine/rules/preset.hpp"
#include "engine/rules/warning.hpp"
#include "engine/score/diagnostics.hpp"
#include "engine/skeleton/limits.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::rules {

struct KeyPose {
  std::array<glm::quat, skeleton::kJointCount> local{};
  glm::vec3 root{0.0f};
  Warnings warnings;
};

// World transforms of a solved pose, for checks, tests and the pose JSON.
struct WorldPose {
  std::array<glm::quat, skeleton::kJointCount> rot{};
  std::array<glm::vec3, skeleton::kJointCount> pos{};
};
WorldPose world_pose(const skeleton::Skeleton& s, const KeyPose& k);

// Capsule radii used for the legs' intersection check (metres), from the default avatar's mesh.
struct LegRadii {
  float thigh_top = 0.070f, knee = 0.040f, calf = 0.045f, ankle = 0.028f;
};

class Solver {
 public:
  Solver(const skeleton::Skeleton& s, skeleton::Profile profile, const Settings& settings);

  void solve(const PoseSpec& spec, KeyPose& out) const;

  const skeleton::Skeleton& skeleton() const { return skel_; }
  const skeleton::Measures& measures() const { return m_; }
  const skeleton::Limits& limits() const { return limits_; }
  const Preset& preset() const { return preset_; }
  const Settings& settings() const { return settings_; }
  float rounded_chord() const { return rounded_chord_; }
  // The elbow angle of a rounded arm: its named position's, shifted by a score's `rounded`, or
  // the settings' for an arm placed by a sign.
  float elbow_deg(const ExtremityState& e) const;
  // The shoulder-to-wrist distance of an arm with that elbow angle.
  float chord(float elbow_deg) const;
  // Capsule radii of the legs' intersection check.
  const LegRadii& leg_radii() const { return radii_; }
  // The preset's classical hand as local rotations of the finger joints (identity elsewhere).
  const std::array<glm::quat, skeleton::kJointCount>& hand_pose() const { return hand_; }
  // Ankle plantar flexion of a pointed foot: in line with the shin on this skeleton's foot.
  float pointed_ankle_deg() const { return pointed_ankle_deg_; }
  // The ankle's pitch on demi-pointe that puts this skeleton's foot at the preset's angle.
  float demi_pointe_pitch_deg() const { return demi_pointe_pitch_deg_; }

  // An unreachable point is an error (not only a warning) when it misses by more than this
  // fraction of the limb's reach: the score then asks for a position no dancer can take.
  static constexpr float kUnreachableErrorFraction = 0.10f;
  bool is_error(const Warning& w) const;

  // Extra front-to-back distance (metres) between the feet of a named crossed position so the
  // standing legs only touch (measured by the capsule check when the solver is built).
  float named_feet_gap(score::FeetPosition p, score::Side front) const;

 private:
  // solve(); returns how far the capsule check moved the feet apart (metres)
  float solve_impl(const PoseSpec& spec, KeyPose& out) const;

  skeleton::Skeleton skel_;
  skeleton::Measures m_;
  skeleton::Limits limits_;
  const Preset& preset_;
  Settings settings_;
  std::array<glm::vec3, skeleton::kJointCount> rest_{};
  float rounded_chord_ = 0.0f;  // shoulder-to-wrist distance of a rounded arm
  LegRadii radii_;
  std::array<glm::quat, skeleton::kJointCount> hand_{};
  float pointed_ankle_deg_ = 70.0f;
  float demi_pointe_pitch_deg_ = 40.0f;
  std::array<float, 10> named_gap_{};  // [FeetPosition * 2 + (front == left)]
};

}  // namespace engine::rules

namespace engine::rules {

struct KeyPoseAt {
  const score::Frame* frame = nullptr;  // into the Score (bar, count, source position)
  KeyPose pose;
};

// Every dancer's key poses, result[i] for header.dancers[i], in time order.
std::vector<std::vector<KeyPoseAt>> solve_key_poses(const score::Score& s, const Solver& solver);

// The rules' corrections of one key pose as diagnostics of the score's file: an unreachable
// position beyond Solver::is_error is an error (the score is rejected), every other correction
// a warning. Appends to the two lists.
void append_rule_diagnostics(const score::Score& s, const Solver& solver, const Warnings& w,
                             std::vector<score::Diagnostic>& errors,
                             std::vector<score::Diagnostic>& warnings);

}  // namespace engine::rules
