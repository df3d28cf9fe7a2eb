// An avatar brought by the user (any glTF 2.0 / VRM 0.x / VRM 1.0 humanoid, a Mixamo, Unity or
// Unreal rig: gltf_loader.hpp finds its bones) and how the engine's poses reach its own nodes.
//
// The engine solves and plays on the rig's normalized skeleton (Rig::skeleton, measured by the
// loader: the rig's own proportions), whose joints have identity bind rotations and whose space
// is the project's (engine/skeleton/README.md):
//   skeleton space = turn * rig world - (0, floor_y, 0),
// `turn` a rotation about +Y by a multiple of 90 degrees (gltf_loader.hpp). Retargeting a pose
// (local rotations relative to the bind pose, the root's position) onto the rig's nodes:
//   - W(j), the joint's world rotation in skeleton space (skeleton::forward), rotates the bone
//     away from its bind direction; in the rig's space that is D(j) = turn^-1 * W(j) * turn;
//   - a node mapped to joint j takes the world rotation D(j) * B(n), B(n) its bind world
//     rotation, so its local rotation is P(n)^-1 * D(j) * B(n) with P(n) its parent's posed
//     world rotation: the rig's rest rotations (whatever their axes) are kept, only the motion
//     away from the bind pose is applied;
//   - every other node keeps its bind local transform (Mixamo's Spine1, an Unreal spine_02, a
//     twist bone, the armature), so it moves rigidly with its nearest mapped ancestor;
//   - the hips node's local translation puts it at turn^-1 * (root + (0, floor_y, 0)) under its
//     parent's posed world matrix; other nodes keep their bind translations (the rig's bones).
// Since the skeleton's offsets were measured from the same nodes, every mapped joint then lies
// where skeleton::forward puts it (in rig space), up to float rounding. Scales along the rig's
// chains must be uniform per node (Mixamo's 0.01 armature is; a non-uniform scale shears).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <tiny_gltf.h>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "engine/skeleton/gltf_loader.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::avatar {

struct Rig {
  // The file as read, with every buffer merged into buffers[0] and image files next to a .gltf
  // embedded as buffer views, so that it can be written back as one GLB; images are never
  // decoded.
  tinygltf::Model model;
  skeleton::Skeleton skeleton;  // what the rules solve on
  skeleton::BoneMapping mapping = skeleton::BoneMapping::none;
  std::array<int, skeleton::kJointCount> node{};  // glTF node of each joint, -1 when absent
  std::vector<std::string> warnings;              // the loader's
  glm::quat turn{1.0f, 0.0f, 0.0f, 0.0f};
  float floor_y = 0.0f;
  // Per glTF node: parent (-1 for a root), the bind local transform and world rotation.
  std::vector<int> parent;
  std::vector<int> order;  // every node, parents before children
  std::vector<glm::vec3> bind_translation, bind_scale;
  std::vector<glm::quat> bind_rotation, bind_world_rotation;
  std::vector<int> joint_of;  // per node: the JointId it drives, -1 for none
};

struct RigLoad {
  std::optional<Rig> rig;
  std::string error;  // one line starting with the file's name when the load failed
};

// Reads a .glb, .vrm or .gltf (external buffers and images next to it). Never throws.
RigLoad load_rig(const std::string& path);
// From bytes (GLB or glTF JSON with embedded data only); `source` names it in errors.
RigLoad load_rig_memory(std::span<const std::uint8_t> bytes, std::string_view source);

// One pose on the rig's nodes: every node's local rotation (its bind rotation when it is not
// driven) and the hips node's local translation.
struct RigPose {
  std::vector<glm::quat> rotation;
  glm::vec3 hips_translation{0.0f};
};

// `local` has kJointCount entries (relative to the bind pose), `root` is the hips' position in
// skeleton space. `out` is resized to the rig's node count.
void pose_rig(const Rig& rig, std::span<const glm::quat> local, glm::vec3 root, RigPose& out);

// Writes a model (a Rig's, with animations added) as GLB, keeping every image as it is (its
// buffer view, or its URI; nothing is re-encoded). Empty on failure.
std::vector<std::uint8_t> write_rig_glb(const tinygltf::Model& model);

}  // namespace engine::avatar
