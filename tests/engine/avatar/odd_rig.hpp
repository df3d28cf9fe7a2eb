// Test support: the project's own avatar re-rigged the way other tools rig a humanoid, so that
// retargeting is tested on a file the project did not lay out itself.
//
// make_odd_rig() takes the default avatar (avatar.hpp) and returns the same body (scaled by
// `scale`, turned to face -Z) under another rig:
// - bone names of `naming` (Mixamo "mixamorig:LeftForeArm", Unreal "lowerarm_l", Unity
//   "Left Lower Arm", or meaningless names "bone_7" with a VRM 0.x humanoid extension that maps
//   them; VRM 0.x thumbs are Proximal/Intermediate/Distal);
// - every joint's bind world rotation a different, large, deterministic rotation (not the
//   identity, so a local rotation copied as it is points the bone the wrong way);
// - an "Armature" root with a 90-degree rotation about X and a scale of 0.01 (translations of
//   the joints in centimetres, as Mixamo's FBX-born rigs have), and, for Unreal, an extra
//   spine_02 between spine_01 and spine_03 that no humanoid bone maps (it must stay rigid);
// - the skin's inverse bind matrices the inverses of those joints' world matrices, the mesh's
//   vertices and normals in that bind pose.
#pragma once

#include <string>

#include <tiny_gltf.h>

namespace test_support {

enum class Naming { mixamo, unreal, unity, vrm0 };

tinygltf::Model make_odd_rig(Naming naming, float scale = 1.0f);

// A rig that is not a humanoid: a chain of eight "tentacle_N" nodes, no mesh, a 4-byte buffer.
tinygltf::Model make_octopus_rig();

// Writes the model as .gltf JSON with its buffer in a .bin next to it (the external-buffer case
// of a glTF file). False when writing failed.
bool write_gltf(const tinygltf::Model& model, const std::string& path);

}  // namespace test_support
