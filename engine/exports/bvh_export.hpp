// One dancer's motion as BioVision Hierarchy (BVH) text, for `arabesque export --format bvh`
// and `GET /api/scores/{id}/export.bvh`.
//
// The file (a contract; bvh_import.hpp reads it back):
// - Axes are the project's (+Y up, the dancer faces +Z, left = +X), the usual BVH convention:
//   Blender's importer defaults (forward -Z, up Y) stand the dancer up facing the front view.
// - Units: lengths in metres by default (BvhOptions::units_per_metre = 1), which Blender's
//   importer (scale 1.0) takes as metres; 100 writes centimetres for tools that expect them.
//   Angles in degrees. Numbers are fixed-point with 6 decimals ('.' decimal point, any locale).
// - HIERARCHY: the skeleton's 51 joints under their VRM names (or BvhOptions::joint_names: your
//   own avatar's, avatar_export.hpp's bvh_joint_names), depth first from ROOT hips,
//   children in JointId order, indented with tabs. A joint's OFFSET is its rest offset from its
//   parent (Skeleton::offset: the normalized bind pose has no rotation, so the BVH rest pose with
//   all angles 0 is the avatar's bind pose, its hips at the origin). The ROOT's OFFSET is
//   0 0 0. Leaf joints (head, toes, finger ends) close with an End Site at Skeleton::tip.
// - CHANNELS: hips "Xposition Yposition Zposition Zrotation Xrotation Yrotation"; every other
//   joint "Zrotation Xrotation Yrotation". The rotation channels compose in the order written:
//   local = Rz(z) * Rx(x) * Ry(y) (column vectors; so Y is applied first to a child's vector),
//   which is the joint's local rotation relative to the bind pose (skeleton.hpp). The hips'
//   position channels are the root's world position.
//   Why the root's OFFSET is zero: readers disagree on what the root's position channels mean.
//   three.js's BVHLoader adds them to the OFFSET (world = OFFSET + channels); Blender's
//   importer takes them as the absolute position (its pose location is channels - OFFSET from
//   a rest bone placed at OFFSET, so world = channels). With OFFSET 0 both read the channels as
//   the world position.
// - MOTION: frame i at time i / fps for i = 0 .. last_frame(duration, fps), the frame grid of
//   frame_grid.hpp that the glTF export shares (the last frame may lie just past the duration,
//   where the motion holds its last pose); "Frame Time:" is 1 / fps. Frame 0 is time 0, as in
//   the GLB (three.js reads it so). Blender's importer cannot start before frame 1: there the
//   BVH's frame i is Blender frame i + 1 until its keys are moved a frame earlier.
//   Angles are unwrapped from frame to frame (each triple is the equivalent one closest to the
//   previous frame's) so that Euler curves do not jump by 360° or flip through the gimbal
//   alternative; a full turn therefore shows as Yrotation growing past 360.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/motion/motion.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::exports {

struct BvhOptions {
  double fps = 30.0;              // frames per second of score time; finite and > 0
  motion::EffortOverride effort;  // playback override passed to Motion::sample
  std::size_t dancer = 0;         // < Motion::dancer_count()
  double units_per_metre = 1.0;   // 1: metres, 100: centimetres
  // Each joint's name in the HIERARCHY: unique, without whitespace; an empty one (all, by
  // default) is the joint's VRM name.
  std::array<std::string, skeleton::kJointCount> joint_names{};
};

// One frame: every joint's local rotation (relative to the bind pose) and the root position.
struct BvhFrame {
  std::array<glm::quat, skeleton::kJointCount> local{};
  glm::vec3 root{0.0f};
};

// Decomposes a rotation as Rz(z) * Rx(x) * Ry(y); returns {z, x, y} in radians, x in
// [-pi/2, pi/2] (up to rounding at the gimbal, x = ±90°). Composes back to the rotation to
// machine precision everywhere, the gimbal included.
glm::dvec3 euler_zxy(const glm::dquat& q);

// Writes the file for `frames` sampled every `frame_time` seconds (> 0). `names`: empty, or
// kJointCount names as BvhOptions::joint_names.
std::string write_bvh(const skeleton::Skeleton& s, std::span<const BvhFrame> frames,
                      double frame_time, double units_per_metre = 1.0,
                      std::span<const std::string> names = {});

// Samples one dancer of the motion as described above and writes it.
std::string export_bvh(const motion::Motion& m, const BvhOptions& o = {});

}  // namespace engine::exports
