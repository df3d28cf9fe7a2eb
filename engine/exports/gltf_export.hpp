// The animated dancers as glTF 2.0 binary (GLB): the generated avatar (avatar.hpp) plus one
// animation per dancer, for `arabesque export --format glb` and `GET /api/scores/{id}/export.glb`.
//
// Axes and units are glTF's own, which are the project's (engine/skeleton/README.md): +Y up, metres, the
// dancer faces +Z; no axis conversion is applied.
//
// Layout (a contract for viewers and tests; see also avatar.hpp):
// - Every exported dancer gets its own avatar instance: slot k (0-based, in the order of
//   GltfExportOptions::dancers, by default the score's) owns nodes
//   [k * kNodesPerDancer, (k + 1) * kNodesPerDancer): joint JointId(i) is node joint_node(k, i)
//   (named with its VRM name, child of its skeleton parent) and mesh_node(k) is its skinned
//   mesh node, named "dancer <id>". Slot 0 is exactly the avatar's layout (nodes 0..51).
//   Each slot has its own mesh entry ("dancer <id>", sharing the vertex and index accessors of
//   the others) and its own skin ("dancer <id>", skin joint i == JointId i, skeleton = its
//   hips). scenes[0].nodes lists every slot's hips and mesh node; all are scene roots, so no
//   parent transform affects a skinned mesh.
//   Why one instance per dancer: Blender's importer makes one armature per skin and one action
//   per (animation, armature); three.js makes one SkinnedMesh + Skeleton per skin and one
//   AnimationClip per animation that only binds to its own dancer's bones. One skeleton with
//   several animations could show only one dancer at a time.
// - animations[k] is dancer k's animation, named with the dancer's id. For each of the 51
//   joints one LINEAR "rotation" channel (VEC4 float [x, y, z, w], unit length, sign-continuous:
//   consecutive keys have a non-negative dot product, the first has w >= 0) targets
//   joint_node(k, j); one LINEAR "translation" channel (VEC3 float, metres) targets the hips
//   node with the root's world position. The joints' rest rotations are the identity
//   (normalized skeleton), so a key is exactly Motion::sample()'s local rotation.
// - All channels of one dancer share one input accessor (seconds of score time at tempo factor
//   1, strictly increasing, from 0 to Motion::duration()): the times i / fps below the duration,
//   every key pose time of that dancer (a grid time within 1 ms of a key time is replaced by the
//   key time), and the duration itself. A motion of duration 0 has the single key time 0.
// - scenes[0].extras.dancers = [{id, name, animation, hips, mesh}] (node and animation
//   indices); scenes[0].extras.humanoid (the VRM bone map, avatar.hpp) names slot 0's nodes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include <tiny_gltf.h>

#include "engine/avatar/avatar.hpp"
#include "engine/motion/motion.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::exports {

inline constexpr int kNodesPerDancer = static_cast<int>(skeleton::kJointCount) + 1;

constexpr int joint_node(std::size_t slot, skeleton::JointId j) {
  return static_cast<int>(slot) * kNodesPerDancer + static_cast<int>(skeleton::index(j));
}
constexpr int mesh_node(std::size_t slot) {
  return static_cast<int>(slot) * kNodesPerDancer + avatar::kMeshNode;
}

struct GltfExportOptions {
  double fps = 30.0;                 // samples per second of score time; finite and > 0
  motion::EffortOverride effort;     // playback override passed to Motion::sample
  std::vector<std::size_t> dancers;  // dancer indices (< dancer_count()) to export; empty: all
  avatar::AvatarOptions avatar;
};

// The times (seconds) at which dancer `dancer` is sampled, as described above. fps > 0.
std::vector<double> sample_times(const motion::Motion& m, std::size_t dancer, double fps);

// The avatar (built from m.skeleton()) with one animation per exported dancer.
tinygltf::Model build_animated_model(const motion::Motion& m, const GltfExportOptions& o = {});

// build_animated_model() serialized as GLB; empty on failure (tinygltf could not write).
std::vector<std::uint8_t> export_glb(const motion::Motion& m, const GltfExportOptions& o = {});

}  // namespace engine::exports
