// The animated dancers as glTF 2.0 binary (GLB): one generated avatar (avatar.hpp) per dancer and
// their animations, for `arabesque export --format glb` and `GET /api/scores/{id}/export.glb`.
//
// Axes and units are glTF's own, which are the project's (engine/skeleton/README.md): +Y up, metres, the
// dancer faces +Z; no axis conversion is applied.
//
// Layout (a contract for viewers and tests; see also avatar.hpp):
// - Every exported dancer gets its own avatar instance: slot k (0-based, in the order of
//   GltfExportOptions::dancers, by default the score's) owns nodes
//   [k * kNodesPerDancer, (k + 1) * kNodesPerDancer):
//   - root_node(k), named "dancer <id>", no transform, a scene root: the dancer's own node,
//     whose only child is the hips (so the joints of different dancers never share a parent);
//   - joint JointId(i) is node joint_node(k, i), child of its skeleton parent (the hips, of the
//     root node), translation = the skeleton's rest offset. Names: with one exported dancer the
//     VRM name ("hips"); with several, "<dancer id>_<VRM name>" ("B_hips"), so that every
//     node name in the file is unique (dancer ids are [A-Za-z][A-Za-z0-9_-]*, VRM names have no
//     '_', so the name splits at its last '_');
//   - mesh_node(k), the skinned mesh node "dancer <id> mesh", a scene root with no transform
//     (glTF: a skinned mesh's node transform is ignored, the validator wants it at the root).
//   Each slot has its own mesh entry ("dancer <id>", sharing the vertex and index accessors of
//   the others) and its own skin ("dancer <id>", skin joint i == JointId i, skeleton = its
//   hips). scenes[0].nodes = {root_node(0), mesh_node(0), root_node(1), mesh_node(1), ...}.
//   Readers then give each dancer its own skeleton: three.js one SkinnedMesh + Skeleton per
//   skin, Blender's importer one armature per skin, placed at the deepest common ancestor of
//   the skin's joints that is not a joint (the dancer's root node); with the joints of two skins
//   directly in the scene, both skins' common ancestor is the scene and Blender makes a single
//   armature of both.
// - Frames: every key of every channel lies on the frame grid of frame_grid.hpp at
//   GltfExportOptions::fps: the times i / fps for i = 0 .. last_frame(duration, fps), one input
//   accessor shared by every channel of every animation. Blender's importer places a key at
//   time t on frame t * (scene frame rate), so with the scene's frame rate set to fps every key
//   is on a whole frame, frame i of the GLB is frame i of the BVH (bvh_export.hpp) at the same
//   fps, and the scene's end frame is last_frame.
// - animations[0] (named with the dancer's id when one dancer is exported, else "all dancers")
//   animates every exported dancer: the animation importers play first (Blender makes it the
//   active action of every armature; a three.js clip binds to every dancer's bones). With
//   several dancers, animations[1 + k] animates dancer k alone, named with its id, with the
//   same samplers' accessors. Per dancer and joint one LINEAR "rotation" channel (VEC4 float
//   [x, y, z, w], unit length, sign-continuous: consecutive keys have a non-negative dot
//   product, the first has w >= 0) targets joint_node(k, j); one LINEAR "translation" channel
//   (VEC3 float, metres) targets the hips with the root's world position (the root node has no
//   transform). The joints' rest rotations are the identity (normalized skeleton), so a key is
//   exactly Motion::sample()'s local rotation at that frame's time.
// - The timing as extras, on every animation and on scenes[0]:
//   {"fps", "frame_start": 0, "frame_end": last_frame, "duration" (seconds),
//    "markers": [{"name": "<id> bar B count C", "dancer", "bar", "count", "time" (the key
//    pose's exact time, seconds), "frame" (time * fps, not rounded)}]} with one marker per key
//   pose of each dancer the animation (or, on the scene, the file) holds, in time order; an
//   animation's extras also list its "dancers" (ids).
// - scenes[0].extras.dancers = [{id, name, animation, root, hips, mesh}] (node and animation
//   indices, `animation` the dancer's own one); scenes[0].extras.humanoid (the VRM bone map,
//   avatar.hpp) names slot 0's nodes.
// - With exactly one exported dancer the file is also a VRM 1.0 model: the root extension
//   VRMC_vrm (listed in extensionsUsed) holds specVersion "1.0", humanoid.humanBones (every
//   joint by its VRM name -> its node; the skeleton's names are VRM 1.0 bone names) and meta
//   (GltfExportOptions::vrm: name, authors, licenseUrl and the usage permissions). A file with
//   several dancers has no VRMC_vrm: a VRM describes one avatar.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "engine/avatar/avatar.hpp"
#include "engine/motion/motion.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::exports {

inline constexpr int kNodesPerDancer = static_cast<int>(skeleton::kJointCount) + 2;

constexpr int root_node(std::size_t slot) { return static_cast<int>(slot) * kNodesPerDancer; }
constexpr int joint_node(std::size_t slot, skeleton::JointId j) {
  return root_node(slot) + 1 + static_cast<int>(skeleton::index(j));
}
constexpr int mesh_node(std::size_t slot) { return root_node(slot) + 1 + avatar::kMeshNode; }

// VRMC_vrm 1.0 meta (https://github.com/vrm-c/vrm-specification, VRMC_vrm-1.0/meta.md): who
// made the avatar and what its licence allows. The defaults are the VRM Public License 1.0 with
// the project's own generated dancer free to use, change and share with credit.
struct VrmMeta {
  std::string name = "Arabesque dancer";
  std::string author = "Arabesque";
  std::string license_url = "https://vrm.dev/licenses/1.0/";
  std::string avatar_permission = "everyone";  // onlyAuthor | onlySeparatelyLicensedPerson | everyone
  std::string commercial_usage = "corporation";  // personalNonProfit | personalProfit | corporation
  std::string credit_notation = "required";      // required | unnecessary
  bool allow_redistribution = true;
  std::string modification = "allowModificationRedistribution";  // prohibited | allowModification
};

struct GltfExportOptions {
  double fps = 30.0;                 // frames per second of score time; finite and > 0
  motion::EffortOverride effort;     // playback override passed to Motion::sample
  std::vector<std::size_t> dancers;  // dancer indices (< dancer_count()) to export; empty: all
  avatar::AvatarOptions avatar;
  VrmMeta vrm;  // written when exactly one dancer is exported
};

// The times (seconds) at which every dancer is sampled: the frame grid, as described above.
// fps finite and > 0.
std::vector<double> sample_times(const motion::Motion& m, double fps);

// The avatar (built from m.skeleton()) with one animation per exported dancer.
tinygltf::Model build_animated_model(const motion::Motion& m, const GltfExportOptions& o = {});

// Shared with avatar_export.hpp:
// q in double, normalized, with the sign that keeps it closest to `prev` (the previous key;
// none: w >= 0).
std::array<double, 4> continuous(const glm::quat& q, const std::array<double, 4>* prev);
// The timing extras described above ({fps, frame_start, frame_end, duration, markers}) for the
// key poses of `tracks`.
tinygltf::Value timeline(const std::vector<const motion::DancerTrack*>& tracks, double fps,
                         double duration);

// build_animated_model() serialized as GLB; empty on failure (tinygltf could not write).
std::vector<std::uint8_t> export_glb(const motion::Motion& m, const GltfExportOptions& o = {});

}  // namespace engine::exports
