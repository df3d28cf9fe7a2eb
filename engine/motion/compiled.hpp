// Compiled motion, internal to engine/motion: the runtime data Motion::compile builds (per pair
// of key poses, per transition, per dancer) and the runtime sampler that reads it
// (sampler.cpp, plant_legs.cpp: no allocation, spans in, caller's buffers out). The offline
// builders are declared in build.hpp. Not part of the public header, so the layout can change
// without recompiling the users of motion.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/motion/curves.hpp"
#include "engine/motion/motion.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::motion::detail {

// ---- tolerances (named once; metres unless the name says otherwise) ----
inline constexpr float kOnFloorTol = 0.01f;       // a solved foot this near the floor bears weight
inline constexpr float kBelowFloorTol = 1e-4f;    // a free foot this far below the floor is raised
inline constexpr float kReachMargin = 1e-5f;      // fraction of the leg's reach kept in hand
inline constexpr float kMinChain = 1e-4f;         // two-bone: ends closer than |a - b| + this
inline constexpr float kOnTarget2 = 1e-10f;       // m^2: an ankle this close is on its target
inline constexpr float kMinModRad = 1e-6f;        // a via modulation below this is dropped
inline constexpr float kMinJumpRise = 0.005f;     // a rise below this is no jump
inline constexpr float kExcessTolDeg = 0.1f;      // a modulation's limit excess allowed, degrees
inline constexpr float kClampExcessDeg = 0.05f;   // a plain slerp's excess that gets clamped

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

// The scale of a modulation of kind `k` at parameter u under effort e.
inline float mod_scale(Mod::Kind k, float u, const rules::Effort& e) {
  switch (k) {
    case Mod::Kind::via:
      return curves::bump(u);
    case Mod::Kind::space:
      return e.space < 0.0f ? -e.space * curves::bump(u) : 0.0f;
    case Mod::Kind::light_lift:
    case Mod::Kind::light_circle:
      return e.weight < 0.0f ? -e.weight * curves::bump(u) : 0.0f;
    case Mod::Kind::light_wave:
      return e.weight < 0.0f ? -e.weight * curves::wave(u) : 0.0f;
  }
  return 0.0f;
}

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
  std::uint32_t arcs = 0;                      // index of kJointCount arcs in Track::arcs
  std::uint32_t mods_begin = 0, mods_end = 0;  // into Track::mods, sorted by joint
  std::uint64_t clamp_mask = 0;                // joints that may leave their limits mid-way
  float heavy_dip = 0.0f;                      // metres at weight +1
};

struct Segment {
  std::uint32_t key = 0;   // from keys[key] to keys[key + 1]
  std::uint32_t pair = 0;  // Track::pairs
  double t0 = 0.0, t1 = 1.0;
  glm::quat hips0{1, 0, 0, 0}, hips1{1, 0, 0, 0};  // the hips without their yaw
  float yaw0 = 0.0f, yaw_delta = 0.0f;             // radians
  glm::vec3 pivot0{0.0f}, pivot1{0.0f};            // on the floor, world
  glm::vec3 rho0{0.0f}, rho1{0.0f};                // root from the pivot, pivot frame
  std::array<FootPath, 2> feet{};                  // Side order: right, left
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

// One dancer's compiled data (DancerTrack holds the keys).
struct Track {
  std::vector<Segment> segments;  // keys.size() - 1
  std::vector<PairData> pairs;
  std::vector<curves::SlerpArc> arcs;
  std::vector<Mod> mods;
};

// What the sampler reads of one dancer: views, so the sampler never owns or allocates.
struct TrackView {
  std::span<const Key> keys;
  std::span<const Segment> segments;
  std::span<const PairData> pairs;
  std::span<const curves::SlerpArc> arcs;
  std::span<const Mod> mods;
};

inline TrackView view(const DancerTrack& d, const Track& t) {
  return {d.keys, t.segments, t.pairs, t.arcs, t.mods};
}

// The body the sampler re-solves the legs on (rig.cpp), per leg in Side order.
struct Rig {
  skeleton::Skeleton skeleton;
  skeleton::Limits limits;
  std::array<glm::vec3, 2> knee_hinge{};      // the knee's hinge axis in the thigh's frame
  std::array<glm::vec3, 2> hip_twist_axis{};  // the hip's twist axis (turnout), thigh's parent
  std::array<float, 2> leg_a{}, leg_b{};      // thigh and shank lengths, m
};

Rig make_rig(const skeleton::Skeleton& s, const skeleton::Limits& l);

// ---- runtime (sampler.cpp, plant_legs.cpp): no allocation ----

// The phase of `time` (inside g's transition) under the time effort factor.
Phase phase_of(const Segment& g, double time, float time_factor);

// The pose of transition g at phase ph under effort e: joint arcs, modulations, the root, the
// clamped joints and the legs re-planted.
void pose_at(const Rig& rig, const TrackView& t, const Segment& g, const Phase& ph,
             const rules::Effort& e, std::span<glm::quat> local, glm::vec3& root);

// Supporting feet to their floor targets, free feet kept above the floor (hips in local[0]).
void plant_legs(const Rig& rig, const Segment& g, const Phase& ph, const glm::vec3& pivot,
                const glm::quat& yaw, std::span<glm::quat> local, glm::vec3& root);

}  // namespace engine::motion::detail

namespace engine::motion {

// What Motion keeps behind its private pointer.
struct Motion::Compiled {
  detail::Rig rig;
  std::vector<detail::Track> tracks;  // per dancer
};

}  // namespace engine::motion
