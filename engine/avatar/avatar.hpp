// The project's own dancer: a skinned mesh generated from a Skeleton, written as glTF 2.0.
//
// The body is built from swept superelliptic cross-sections along each bone chain (torso, neck,
// head, arms, palms, separate finger and thumb phalanges, legs, feet with a toe segment), with
// per-ring weights blended smoothly across each joint so that knees, elbows, shoulders, wrists,
// knuckles and the ball of the foot bend without tearing; at the hips and the shoulders the blend
// lies on the parent's side of the joint (inside the pelvis, inside the shoulder), so that the
// thigh and the upper arm keep their thickness however far they move. Proportions come from the
// skeleton (default_dancer() gives a 1.68 m classical dancer: a waist, a bust, the trapezius
// falling from the neck to the shoulders, a face with eyes, brows and a mouth); cross-section sizes are
// the default dancer's scaled by the skeleton's height. Materials are plain metallic-roughness
// PBR: skin, leotard, tights, pointe shoes, hair (also the eyes and brows), lips. The leotard's leg
// line is cut on the thigh's own surface, so that it moves with the thigh and nothing of the leg
// shows through the leotard. No downloaded assets. The mesh has texture coordinates (Mesh::uvs,
// TEXCOORD_0: a cylindrical map per body part in one atlas) and every material's base colour
// texture is images[0] "costume", one white texel: replace that image (laid out as Mesh::parts)
// to dress the dancer; its colour multiplies the material's.
//
// Model layout (a contract for exporters that add animations):
//   nodes[i] for i < kJointCount is joint JointId(i), named with its VRM name, child of its
//     skeleton.hpp parent, translation = Skeleton::offset[i], no rotation or scale;
//   nodes[kMeshNode] is the skinned mesh node ("dancer"), a scene root with no transform;
//   skins[0] lists the joint nodes in JointId order (skin joint k == JointId k), inverse bind
//     matrices = translation by -rest_position;
//   scenes[0].nodes = {0 (hips), kMeshNode}; scenes[0].extras.humanoid.humanBones.<name>.node
//     maps every VRM bone to its node (the VRMC_vrm 1.0 layout, as extras: no extension);
//   images[0] / textures[0] "costume" (a white PNG in a buffer view, clamped, mipmapped) is
//     every material's baseColorTexture, read through TEXCOORD_0;
//   buffers[0] holds all binary data. append_accessor() adds data there; an exporter then adds
//     its animations and calls write_glb().
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "engine/skeleton/skeleton.hpp"

namespace engine::avatar {

inline constexpr int kMeshNode = static_cast<int>(skeleton::kJointCount);

enum class Material : std::uint8_t { skin, leotard, tights, shoes, hair, lips };
inline constexpr std::size_t kMaterialCount = 6;
// The gap between two parts' rectangles in the texture atlas (Mesh::uvs), in texture units:
// four texels of a 1024-pixel texture, so mipmaps do not bleed one part into another.
inline constexpr float kAtlasGap = 4.0f / 1024.0f;

struct AvatarOptions {
  std::string name = "Arabesque dancer";
  // Base colours as linear RGB (glTF baseColorFactor; sRGB of roughly #EEC2A6 skin, #1F2A5C
  // leotard, #F6D2CE tights, #F3BDB4 satin shoes, #3A2418 hair, #B86A66 lips).
  glm::vec3 skin{0.855f, 0.540f, 0.381f};
  glm::vec3 leotard{0.014f, 0.024f, 0.107f};
  glm::vec3 tights{0.922f, 0.644f, 0.617f};
  glm::vec3 shoes{0.896f, 0.509f, 0.456f};
  glm::vec3 hair{0.042f, 0.018f, 0.009f};
  glm::vec3 lips{0.479f, 0.144f, 0.133f};
  // Vertices around a limb; the torso and head use 4/3 of it, fingers a third. 12..48.
  int segments = 24;
  bool hair_bun = true;
};

// The generated mesh in the bind pose (world space, metres), before it becomes glTF.
struct Mesh {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // unit length
  // Up to four skeleton joints per vertex (JointId values) and their weights, which sum to 1;
  // unused slots have weight 0 and joint 0.
  std::vector<std::array<std::uint8_t, 4>> joints;
  std::vector<glm::vec4> weights;
  // Texture coordinates (glTF TEXCOORD_0: origin at the image's top left, v downward), all in
  // [0, 1]: every body part (one swept tube: the torso, the neck, the head, each eye, brow, the
  // bun, each upper arm, forearm, palm, phalanx, leg and foot) has its own rectangle of the
  // atlas (`parts`), mapped cylindrically: u goes once around the part (a seam where the
  // column at u = 0 is repeated at u = 1), v along it from its start (nearest the hips or, for
  // the head's parts, its lower end) to its end, caps included. Every rectangle is the part's
  // largest perimeter by its length at one scale, so a fabric texture has the same density
  // on every part; rectangles do not overlap and are kAtlasGap apart.
  std::vector<glm::vec2> uvs;
  struct Part {
    std::uint32_t first_vertex = 0, vertex_count = 0;
    glm::vec2 uv_min{0.0f}, uv_max{0.0f};  // the part's rectangle in the atlas
  };
  std::vector<Part> parts;  // in build order
  // Triangles (three vertex indices each, counter-clockwise seen from outside) per Material.
  std::array<std::vector<std::uint32_t>, kMaterialCount> triangles;

  std::size_t triangle_count() const;
};

Mesh build_mesh(const skeleton::Skeleton& s, const AvatarOptions& options = {});

// The avatar as a glTF model (see the layout above), ready for write_glb() or for an exporter to
// add animations to.
tinygltf::Model build_model(const skeleton::Skeleton& s, const AvatarOptions& options = {});

// Serializes a model as GLB (buffers[0] becomes the BIN chunk). Empty on failure.
std::vector<std::uint8_t> write_glb(const tinygltf::Model& model);

// build_model() then write_glb().
std::vector<std::uint8_t> build_glb(const skeleton::Skeleton& s, const AvatarOptions& options = {});

// Appends tightly packed float data to buffers[0] (4-byte aligned, its own bufferView, no
// target) and returns the new accessor's index. `type` is TINYGLTF_TYPE_SCALAR, _VEC3, _VEC4 or
// _MAT4; values.size() must be a multiple of its component count. With `min_max`, the accessor
// carries per-component min and max (required for animation sampler inputs).
int append_accessor(tinygltf::Model& model, std::span<const float> values, int type, bool min_max);

}  // namespace engine::avatar
