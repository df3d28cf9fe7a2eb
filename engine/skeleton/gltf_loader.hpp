// Loads a humanoid avatar from a glTF 2.0 file (.gltf or .glb) into a normalized Skeleton.
//
// Bones are found, in this order of preference, by
//   1. the VRM 1.0 humanoid (`extensions.VRMC_vrm.humanoid.humanBones.<name>.node`),
//   2. the VRM 0.x humanoid (`extensions.VRM.humanoid.humanBones[] = {bone, node}`; its thumb
//      bones thumbProximal/Intermediate/Distal become Metacarpal/Proximal/Distal, as VRM 1.0
//      renamed them),
//   3. the humanoid table this project writes into its own avatars
//      (`scenes[s].extras.humanoid.humanBones.<name>.node`, the VRM 1.0 layout),
//   4. node names equal to the VRM 1.0 names ("hips", "leftUpperArm", ...),
//   5. Unity's humanoid names (HumanBodyBones: "LeftUpperArm", "Left Upper Arm"; any case,
//      spaces, '_', '.', '-' and a "namespace:" ignored), which are the VRM names; a rig with
//      ThumbIntermediate bones has Unity's (VRM 0.x's) thumb names,
//   6. Mixamo names, with or without a `mixamorig:` / `mixamorig1:` / `mixamorig_` prefix
//      (see mixamo_bone() for the table),
//   7. the Unreal Engine mannequin's names (UE4/UE5: pelvis, spine_01, clavicle_l, upperarm_l,
//      lowerarm_l, hand_l, thigh_l, calf_l, foot_l, ball_l, thumb_01_l (the metacarpal),
//      index_01_l ... pinky_03_l; the chest is the spine_NN that carries the clavicles).
// The first source that yields every required bone wins; when none does, the error names the
// missing bones of the source that came closest (all the required bones for a rig that matches
// none: "not a humanoid: no bone for hips, spine, ...").
//
// Normalization (skeleton.hpp): bind world transforms are the scene's node transforms (TRS or
// matrix, including any armature scale such as Mixamo's 0.01). Each present joint's `offset` is
// its world position minus that of its nearest present ancestor in the skeleton.hpp hierarchy;
// `bind_rotation` is the node's own local rotation, untouched. The avatar is turned about +Y by
// a multiple of 90 degrees so that it faces +Z (facing is read from the toes' direction, or from
// the left-right axis of hips and shoulders when there are no toe bones), and lifted so that the
// floor (the lowest mesh vertex, or an estimate without a mesh) is at y = 0. x and z of the hips
// stay where the avatar has them after the turn.
//
// Required bones: hips, spine, head, left/right upper arm, lower arm, hand, upper leg, lower leg,
// foot. Optional (present = false when missing, offset zero): chest, neck, shoulders, toes,
// fingers. See gltf_loader.cpp for how tips, heels and the foot width are found or estimated.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/skeleton/skeleton.hpp"

namespace tinygltf {
class Model;
}

namespace engine::skeleton {

// Which table found the bones.
enum class BoneMapping : std::uint8_t {
  none,
  vrm1,
  vrm0,
  extras,
  vrm_names,
  mixamo,
  humanoid_names,  // Unity
  unreal,
};
std::string_view to_string(BoneMapping m);

struct LoadResult {
  // Set when the load succeeded; then `error` is empty.
  std::optional<Skeleton> skeleton;
  // One line in plain words, starting with the source name, when the load failed.
  std::string error;
  // Things the loader had to guess or fix (a turned avatar, an estimated heel, ...).
  std::vector<std::string> warnings;
  BoneMapping mapping = BoneMapping::none;
  // glTF node index of each joint, -1 for joints the avatar does not have. An exporter that
  // writes animation back into the source avatar targets these nodes.
  std::array<int, kJointCount> node{};
  // Rotation about +Y (degrees, 0/90/180/270) applied to make the avatar face +Z.
  float yaw_correction_deg = 0.0f;
  // The floor's height after that turn, subtracted from every y: the skeleton's space is
  // skeleton = turn * avatar world - (0, floor_y, 0).
  float floor_y = 0.0f;

  bool ok() const { return skeleton.has_value(); }
};

// Loads a .gltf (external buffers resolved next to the file) or .glb. Never throws. With
// `model`, a successful load also hands over the parsed file (images not decoded).
LoadResult load_gltf(const std::string& path, tinygltf::Model* model = nullptr);

// Loads from bytes in memory (GLB when they start with "glTF", else glTF JSON; a JSON file may
// only reference embedded data: URIs). `source` names the avatar in errors and Skeleton::source.
// Never throws.
LoadResult load_gltf_memory(std::span<const std::uint8_t> bytes, std::string_view source,
                            tinygltf::Model* model = nullptr);

// The VRM joint a Mixamo bone name stands for ("mixamorig:LeftForeArm" -> leftLowerArm), with or
// without the prefix. Spine -> spine and Spine2 -> chest (Spine2 carries the neck and shoulders,
// so chest->neck and chest->shoulder stay rigid bones of the source rig); Spine1 maps to nothing
// and is left at its bind rotation (Spine1 -> chest only when the rig has no Spine2).
// Returns nullopt for other names (Spine1, HeadTop_End, LeftToe_End, LeftHandIndex4, ...).
std::optional<JointId> mixamo_bone(std::string_view node_name);

}  // namespace engine::skeleton
