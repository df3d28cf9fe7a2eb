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

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/motion/curves.hpp"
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
  rules::Effort effort;  // the effort of the movement into this key
  score::SourcePos pos;  // the frame's line
};

// What compile decided about the movement into keys[i + 1] (DancerTrack::transitions[i]).
struct TransitionInfo {
  std::uint32_t turns = 0;      // notated whole turns
  double yaw_change_deg = 0.0;  // total rotation about the vertical, + to the dancer's left
  bool pivot_on_foot = false;   // the root turns about the supporting foot (a turn)
  enum class Jump : std::uint8_t { none, take_off, landing } jump = Jump::none;
  double take_off_time = 0.0;  // seconds (take_off: leaves the floor; landing: touches down)
  double gravity = 0.0;        // m/s^2 of the flight (9.81 unless refitted), 0 without a jump
  float heavy_dip_m = 0.0f;    // root dip at weight +1 mid-transition (feasible within limits)
};

// Something compile had to decide that the score did not say, tied to the frame's line.
struct MotionNote {
  enum class Code : std::uint8_t {
    jump_refit,            // the notated time is too short for a 9.81 m/s^2 flight: value = g used
    airborne_to_airborne,  // two airborne keys in a row: the root is interpolated, not ballistic
  } code{};
  std::size_t dancer = 0, key = 0;  // the key the movement goes into
  score::SourcePos pos;
  double value = 0.0, limit = 0.0;
};

struct DancerTrack {
  std::string id, name;
  std::vector<Key> keys;                    // strictly increasing in time, never empty
  std::vector<TransitionInfo> transitions;  // transitions[i]: the movement into keys[i + 1]
};

class Motion {
 public:
  Motion();
  Motion(const Motion&);
  Motion(Motion&&) noexcept;
  Motion& operator=(const Motion&);
  Motion& operator=(Motion&&) noexcept;
  ~Motion();

  // Solves and prepares every dancer of the score. The solver is used only during compile.
  static Motion compile(const score::Score& s, const rules::Solver& solver);

  double duration() const { return duration_; }  // the last key's time
  const Timing& timing() const { return timing_; }
  std::size_t dancer_count() const { return dancers_.size(); }
  const DancerTrack& dancer(std::size_t i) const { return dancers_[i]; }
  // The body the motion was compiled for (an empty skeleton for a default-constructed Motion).
  const skeleton::Skeleton& skeleton() const;

  // `local` has skeleton::kJointCount entries. `dancer` < dancer_count(). Output quaternions
  // have w >= 0 (the solver's convention).
  void sample(std::size_t dancer, double time, const EffortOverride& override,
              std::span<glm::quat> local, glm::vec3& root) const;

  // What compile had to decide on its own (jump timing refits, ...), in score order per dancer.
  const std::vector<MotionNote>& notes() const { return notes_; }

  // The effort in force for the movement into keys[k] of `dancer` under `override`.
  rules::Effort effort_at(std::size_t dancer, std::size_t k, const EffortOverride& o) const;

  // Compile-time constants of the effort mappings (engine/motion/README.md).
  struct Amounts {
    static constexpr float space_hand_m = 0.35f;   // hand detour at space -1
    static constexpr float space_leg_deg = 6.0f;    // raised leg detour at space -1
    static constexpr float space_head_deg = 6.0f;   // head+neck minor axes at space -1
    static constexpr float space_chest_deg = 3.0f;  // chest and spine, each
    static constexpr float space_pelvis_deg = 2.0f;
    static constexpr float heavy_dip_m = 0.05f;      // root dip at weight +1 (feet planted)
    static constexpr float light_wrist_deg = 25.0f;  // Blasis's wrist wave at weight -1
    static constexpr float light_lift_deg = 5.0f;    // upper arms lift at weight -1
    static constexpr float light_chest_deg = 1.5f;   // chest lifts (extends) at weight -1
    static constexpr float jump_plie_m = 0.08f;      // take-off / landing demi-plié depth
    static constexpr float gravity = 9.81f;
  };

 private:
  struct Compiled;  // the runtime data, laid out in engine/motion/compiled.hpp

  Timing timing_;
  double duration_ = 0.0;
  std::vector<DancerTrack> dancers_;
  std::vector<MotionNote> notes_;
  std::shared_ptr<const Compiled> compiled_;  // immutable once compiled, shared by copies
};

}  // namespace engine::motion
