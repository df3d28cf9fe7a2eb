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

namespace detail {

// A rotation added to one joint during a transition (pre-multiplied in the parent's frame, the
// rotation vector `v` in radians), scaled by a bump shape and by one effort factor.
struct Mod {
  enum class Kind : std::uint8_t {
    via,           // bump(u) x 1: the notated via point
    space,         // bump(u) x max(0, -space): indirect use of space
    light_lift,    // bump(u) x max(0, -weight)
    light_wave,    // wave(u) x max(0, -weight): Blasis's wrist, trailing then leading
    light_circle,  // bump(u) x max(0, -weight): the wrist's half circle
  };
  std::uint8_t joint = 0;
  Kind kind = Kind::via;
  glm::vec3 v{0.0f};
};

// A supporting foot during a transition, in the transition's pivot frame (the root's frame
// before its yaw and its place on the floor).
struct FootPath {
  bool floor = false;                  // re-solved to the floor targets while `active`
  bool world = false;                  // targets in world space (no turn), else pivot frame
  glm::vec3 ball0{0.0f}, ball1{0.0f};  // toe joint (metatarsal heads), pivot frame
  glm::quat rot0{1, 0, 0, 0}, rot1{1, 0, 0, 0};  // the foot's world rotation, pivot frame
  curves::SlerpArc arc;
};

// The data of one pair of key poses, shared by every transition between the same two poses.
struct PairData {
  std::uint32_t arcs = 0;                      // index of kJointCount arcs in Compiled::arcs
  std::uint32_t mods_begin = 0, mods_end = 0;  // into Compiled::mods, sorted by joint
  std::uint64_t clamp_mask = 0;                // joints that may leave their limits mid-way
  float heavy_dip = 0.0f;                      // metres at weight +1
};

struct Segment {
  std::uint32_t key = 0;   // from keys[key] to keys[key + 1]
  std::uint32_t pair = 0;  // Compiled::pairs
  double t0 = 0.0, t1 = 1.0;
  glm::quat hips0{1, 0, 0, 0}, hips1{1, 0, 0, 0};  // the hips without their yaw
  float yaw0 = 0.0f, yaw_delta = 0.0f;             // radians
  glm::vec3 pivot0{0.0f}, pivot1{0.0f};            // on the floor, world
  glm::vec3 rho0{0.0f}, rho1{0.0f};                // root from the pivot, pivot frame
  std::array<FootPath, 2> feet{};                  // skeleton::Side order: right, left
  TransitionInfo::Jump jump = TransitionInfo::Jump::none;
  // jumps: w0..w1 is the part of the transition (seconds) in which the legs and the root's
  // place move (the flight); the root height follows the ballistic profile below
  double w0 = 0.0, w1 = 1.0;
  double hold_end = 0.0, flight0 = 0.0, flight1 = 0.0;  // seconds
  float y_from = 0.0f, y_ground = 0.0f, y_to = 0.0f;    // root heights, m
  float gravity = 9.81f, v0 = 0.0f;                     // m/s^2, take-off speed m/s
};

// Where a sample falls in its transition: the joints' parameter u, the legs' and the root's
// place parameter uw (they differ only around a jump), which feet are held to the floor, and a
// root height that replaces the interpolated one (jumps).
struct Phase {
  float u = 0.0f, uw = 0.0f;
  std::array<bool, 2> floor{};
  bool has_y = false;
  float y = 0.0f;
};

struct Compiled {
  std::vector<Segment> segments;  // keys.size() - 1
  std::vector<PairData> pairs;
  std::vector<curves::SlerpArc> arcs;
  std::vector<Mod> mods;
};

}  // namespace detail

struct DancerTrack {
  std::string id, name;
  std::vector<Key> keys;                    // strictly increasing in time, never empty
  std::vector<TransitionInfo> transitions;  // transitions[i]: the movement into keys[i + 1]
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
  void pose_at(const DancerTrack& t, const detail::Compiled& c, const detail::Segment& seg,
               const detail::Phase& ph, const rules::Effort& e, std::span<glm::quat> local,
               glm::vec3& root) const;

  Timing timing_;
  double duration_ = 0.0;
  std::vector<DancerTrack> dancers_;
  std::vector<detail::Compiled> compiled_;  // per dancer
  std::vector<MotionNote> notes_;
  skeleton::Skeleton skeleton_;
  skeleton::Limits limits_;
  // per leg (Side order): hinge axis of the knee in the thigh's frame, bone offsets
  std::array<glm::vec3, 2> knee_hinge_{};
  std::array<glm::vec3, 2> hip_twist_axis_{};  // the hip's twist axis (turnout), thigh's parent
  std::array<float, 2> leg_a_{}, leg_b_{};     // thigh and shank lengths, m
  void compile_pair(const DancerTrack& t, detail::Compiled& c, const detail::Segment& g,
                    const std::array<bool, 4>& has_via,
                    const std::array<rules::KeyPose, 4>& via_pose, const rules::PoseSpec* sa,
                    const rules::PoseSpec* sb) const;
};

}  // namespace engine::motion
