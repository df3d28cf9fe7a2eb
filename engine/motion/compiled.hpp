// The layout of compiled motion (internal to engine/motion): what Motion::compile prepares per
// pair of key poses and per transition, and what Motion::sample reads. Not part of the public
// header, so the data can change without recompiling the users of motion.hpp.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/motion/curves.hpp"
#include "engine/motion/motion.hpp"

namespace engine::motion {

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

}  // namespace engine::motion
