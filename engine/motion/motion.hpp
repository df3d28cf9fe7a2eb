// Compiled motion: a score compiled once into immutable runtime data per dancer, sampled cheaply
// at any time (the ozz-animation split between authoring and runtime data).
//
// Contract:
// - Motion::compile() does all the work that depends on the score: it solves every key pose,
//   times them (timing.hpp) and prepares each transition (paths, turns, travel, effort).
// - sample() writes every joint's local rotation (relative to the bind pose, see skeleton.hpp)
//   and the root position for one dancer at one score time, into the caller's buffers. It does
//   not allocate, is deterministic, and is safe to call from many threads at once.
// - Score time is seconds at the notated tempo. Playback at a tempo factor f samples at
//   score time = f × elapsed time: nothing is recompiled.
// - At a key pose's time the sampled pose is that key pose (within float rounding) whatever the
//   effort; before the first key the first pose holds, after the last the last holds.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/motion/timing.hpp"
#include "engine/rules/solver.hpp"
#include "engine/score/ast.hpp"

namespace engine::motion {

// A playback override of the score's effort; an empty factor keeps the score's.
struct EffortOverride {
  std::optional<float> weight, time, space;  // each -1..1
};

struct Key {
  double time = 0.0;  // seconds from the start at tempo factor 1
  std::uint32_t bar = 1;
  double count = 1.0;
  rules::KeyPose pose;
  rules::Effort effort;     // the effort of the movement into this key
  score::SourcePos pos;     // the frame's line
};

struct DancerTrack {
  std::string id, name;
  std::vector<Key> keys;  // strictly increasing in time, never empty
};

class Motion {
 public:
  // Solves and prepares every dancer of the score. The solver is used only during compile.
  static Motion compile(const score::Score& s, const rules::Solver& solver);

  double duration() const { return duration_; }  // the last key's time
  const Timing& timing() const { return timing_; }
  std::size_t dancer_count() const { return dancers_.size(); }
  const DancerTrack& dancer(std::size_t i) const { return dancers_[i]; }
  const skeleton::Skeleton& skeleton() const { return skeleton_; }

  // `local` has skeleton::kJointCount entries. `dancer` < dancer_count().
  void sample(std::size_t dancer, double time, const EffortOverride& override,
              std::span<glm::quat> local, glm::vec3& root) const;

 private:
  Timing timing_;
  double duration_ = 0.0;
  std::vector<DancerTrack> dancers_;
  skeleton::Skeleton skeleton_;
};

}  // namespace engine::motion
