// One dancer's motion written into the user's own avatar (avatar/rig.hpp), as GLB, for
// `arabesque export --avatar FILE --format glb` and the service's exports under `serve --avatar`.
//
// The file is the avatar's own glTF (its nodes, names, meshes, skins, materials, images and
// extensions, a VRM's VRMC_vrm or VRM included), with every buffer merged into the GLB's one
// BIN chunk, its own animations replaced (with the accessors and buffer views only they used)
// by one animation named with the dancer's id:
// - one LINEAR "rotation" channel for every node the rig maps to a joint (the retargeted local
//   rotation of rig.hpp, which keeps the node's rest rotation), and one LINEAR "translation"
//   channel on the hips node; nodes that are not mapped are not animated and keep their rest
//   transform. Keys are unit quaternions [x, y, z, w], sign-continuous (the first with w >= 0);
//   a mapped node written as a matrix in the source is written as TRS (glTF animates TRS only);
// - keys on the frame grid of frame_grid.hpp at AvatarExportOptions::fps, one input accessor;
// - the timing extras of gltf_export.hpp on the animation and on scenes[0] (fps, frame_start,
//   frame_end, duration, markers; the animation's also lists `dancers`), and
//   scenes[0].extras.dancers = [{id, name, animation: 0, hips}] (hips: its node).
// The motion must have been compiled on rig.skeleton (the rules solved on the avatar's own
// proportions), else nothing is written.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "engine/avatar/rig.hpp"
#include "engine/motion/motion.hpp"

namespace engine::exports {

struct AvatarExportOptions {
  double fps = 30.0;              // finite and > 0
  motion::EffortOverride effort;  // playback override passed to Motion::sample
  std::size_t dancer = 0;         // < Motion::dancer_count() (build_avatar_model)
};

// The avatar's model with the dancer's animation; nullopt when the motion was not compiled on
// the rig's skeleton or `dancer` is out of range.
std::optional<tinygltf::Model> build_avatar_model(const motion::Motion& m, const avatar::Rig& rig,
                                                  const AvatarExportOptions& o = {});

// Several dancers (`dancers`, in that order; empty: every dancer) in one model
// (avatar_dancers.cpp): one copy of the avatar's node tree per dancer under its own root node
// "dancer <id>" (a skinned mesh that is a root of the avatar's scene stays at the scene's root,
// as glTF's validator asks), every node's name ending in "_<id>" so that names are unique; the
// meshes, materials and images are shared, each copy has its own skins. animations[0] ("all
// dancers") moves every dancer, animations[1 + k] dancer k alone (named with its id), each as
// build_avatar_model() writes it; scenes[0].extras.dancers = [{id, name, animation, hips,
// root}]. nullopt as build_avatar_model().
std::optional<tinygltf::Model> build_avatar_dancers_model(const motion::Motion& m,
                                                          const avatar::Rig& rig,
                                                          const AvatarExportOptions& o = {},
                                                          std::vector<std::size_t> dancers = {});
// build_avatar_dancers_model() as GLB; empty on failure.
std::vector<std::uint8_t> export_avatar_dancers_glb(const motion::Motion& m, const avatar::Rig& rig,
                                                    const AvatarExportOptions& o = {},
                                                    std::vector<std::size_t> dancers = {});

// The joints' names for a BVH of the avatar (BvhOptions::joint_names): each mapped joint its
// node's name, with every whitespace character made '_' (BVH names are single tokens; Unity's
// "Left Upper Arm" becomes "Left_Upper_Arm"); a joint the rig lacks, or an empty node name, the
// joint's VRM name. A name taken already (by an earlier joint in JointId order) gets "_2", "_3",
// ... so that every name is unique.
std::array<std::string, skeleton::kJointCount> bvh_joint_names(const avatar::Rig& rig);

// build_avatar_model() as GLB; empty on failure.
std::vector<std::uint8_t> export_avatar_glb(const motion::Motion& m, const avatar::Rig& rig,
                                            const AvatarExportOptions& o = {});

}  // namespace engine::exports
