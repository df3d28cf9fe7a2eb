#include "engine/avatar/avatar.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <glm/gtc/quaternion.hpp>

#include "engine/skeleton/gltf_loader.hpp"

namespace engine::avatar {
namespace {

using skeleton::index;
using skeleton::JointId;
using skeleton::kJointCount;
using J = JointId;


// ---- A posed mesh, skinned as glTF viewers skin it (linear blend, bind pose without rotation) --

using Rotations = std::array<glm::quat, kJointCount>;

Rotations bind_pose() {
  Rotations r;
  r.fill(glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  return r;
}
glm::quat about(float degrees, glm::vec3 axis) {
  return glm::angleAxis(glm::radians(degrees), glm::normalize(axis));
}

std::vector<glm::vec3> skin(const Mesh& m, const skeleton::Skeleton& s, const Rotations& local) {
  const auto rest = skeleton::rest_positions(s);
  std::array<glm::quat, kJointCount> world_q;
  std::array<glm::vec3, kJointCount> world_p;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const std::int8_t p = skeleton::parent(static_cast<J>(i));
    if (p == skeleton::kNoParent) {
      world_q[i] = local[i];
      world_p[i] = rest[i];
    } else {
      const auto pi = static_cast<std::size_t>(p);
      world_q[i] = world_q[pi] * local[i];
      world_p[i] = world_p[pi] + world_q[pi] * s.offset[i];
    }
  }
  std::vector<glm::vec3> out(m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    glm::vec3 p(0.0f);
    for (int k = 0; k < 4; ++k) {
      const float w = m.weights[v][k];
      if (w <= 0.0f) continue;
      const std::size_t j = m.joints[v][k];
      p += w * (world_p[j] + world_q[j] * (m.positions[v] - rest[j]));
    }
    out[v] = p;
  }
  return out;
}

// Test poses built here (not by the rule engine), the left side mirrored on the right.
Rotations arms(float raise_deg, float forward_deg, float elbow_deg) {
  Rotations r = bind_pose();
  for (float side : {1.0f, -1.0f}) {
    const J upper = side > 0 ? J::leftUpperArm : J::rightUpperArm;
    const J lower = side > 0 ? J::leftLowerArm : J::rightLowerArm;
    r[index(upper)] = about(-side * forward_deg, {0, 1, 0}) * about(side * raise_deg, {0, 0, 1});
    r[index(lower)] = about(-side * elbow_deg, {0, 1, 0});
  }
  return r;
}
enum class Leg { arabesque, a_la_seconde, devant };
Rotations right_leg(Leg how) {
  Rotations r = bind_pose();
  r[index(J::rightUpperLeg)] = how == Leg::arabesque      ? about(90.0f, {1, 0, 0})
                               : how == Leg::a_la_seconde ? about(-90.0f, {0, 0, 1})
                                                          : about(-90.0f, {1, 0, 0});
  return r;
}

// Triangles of one material, with the vertex indices.
struct Tri {
  std::uint32_t a, b, c;
  Material m;
};
std::vector<Tri> triangles(const Mesh& m) {
  std::vector<Tri> out;
  for (std::size_t k = 0; k < kMaterialCount; ++k) {
    const auto& t = m.triangles[k];
    for (std::size_t i = 0; i + 2 < t.size(); i += 3) {
      out.push_back({t[i], t[i + 1], t[i + 2], static_cast<Material>(k)});
    }
  }
  return out;
}

// Ray o + t d (t > 0) against triangle p0 p1 p2 (Moller-Trumbore); the distance or -1.
float hit(glm::vec3 o, glm::vec3 d, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2) {
  const glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
  const glm::vec3 h = glm::cross(d, e2);
  const float a = glm::dot(e1, h);
  if (std::abs(a) < 1e-12f) return -1.0f;
  const float f = 1.0f / a;
  const glm::vec3 q = o - p0;
  const float u = f * glm::dot(q, h);
  if (u < 0.0f || u > 1.0f) return -1.0f;
  const glm::vec3 qq = glm::cross(q, e1);
  const float v = f * glm::dot(d, qq);
  if (v < 0.0f || u + v > 1.0f) return -1.0f;
  const float t = f * glm::dot(e2, qq);
  return t > 1e-5f ? t : -1.0f;
}

// Whether a triangle shows: a ray from its centroid along its normal leaves the body without
// hitting another triangle of `others` (posed positions).
bool exposed(const std::vector<glm::vec3>& p, const Tri& t, const std::vector<Tri>& others) {
  const glm::vec3 c = (p[t.a] + p[t.b] + p[t.c]) / 3.0f;
  const glm::vec3 n = glm::cross(p[t.b] - p[t.a], p[t.c] - p[t.a]);
  if (glm::length(n) < 1e-12f) return false;
  const glm::vec3 d = glm::normalize(n);
  const glm::vec3 o = c + d * 2e-4f;
  for (const Tri& u : others) {
    if (u.a == t.a && u.b == t.b && u.c == t.c) continue;
    if (hit(o, d, p[u.a], p[u.b], p[u.c]) > 0.0f) return false;
  }
  return true;
}

// How much of a limb's thickness survives at a joint the pose bends: the thinnest the limb is
// (the nearest of its vertices to the bone's axis) between `from` and `to` metres beyond the
// joint along the bone, posed against rest. The limb's vertices are those its own joint
// dominates.
float thickness_kept(const Mesh& m, const skeleton::Skeleton& s, const Rotations& pose, J limb,
                     J child, float from, float to) {
  const auto rest = skeleton::rest_positions(s);
  const std::vector<glm::vec3> p = skin(m, s, pose);
  // posed joint positions: skin a point weighted wholly to the joint
  Mesh probe;
  probe.positions = {rest[index(limb)], rest[index(child)]};
  probe.weights = {glm::vec4(1, 0, 0, 0), glm::vec4(1, 0, 0, 0)};
  probe.joints = {{static_cast<std::uint8_t>(limb), 0, 0, 0},
                  {static_cast<std::uint8_t>(limb), 0, 0, 0}};
  const std::vector<glm::vec3> j = skin(probe, s, pose);
  const glm::vec3 a0 = rest[index(limb)], d0 = glm::normalize(rest[index(child)] - a0);
  const glm::vec3 a1 = j[0], d1 = glm::normalize(j[1] - j[0]);
  float r0 = 1e9f, r1 = 1e9f;
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    float best = 0.0f;
    int at = 0;
    for (int k = 0; k < 4; ++k) {
      if (m.weights[v][k] > best) {
        best = m.weights[v][k];
        at = k;
      }
    }
    if (static_cast<J>(m.joints[v][at]) != limb) continue;
    const float along = glm::dot(m.positions[v] - a0, d0);
    if (along < from || along > to) continue;
    r0 = std::min(r0, glm::length((m.positions[v] - a0) - along * d0));
    const float along1 = glm::dot(p[v] - a1, d1);
    r1 = std::min(r1, glm::length((p[v] - a1) - along1 * d1));
  }
  return r1 / r0;
}

bool arm_joint(J j) {
  return (j >= J::leftShoulder && j <= J::rightHand && j != J::leftShoulder &&
          j != J::rightShoulder) ||
         j >= J::leftThumbMetacarpal;
}

class AvatarTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dancer_ = new skeleton::Skeleton(skeleton::default_dancer());
    mesh_ = new Mesh(build_mesh(*dancer_));
    model_ = new tinygltf::Model(build_model(*dancer_));
  }
  static void TearDownTestSuite() {
    delete dancer_;
    delete mesh_;
    delete model_;
  }
  // The joint with the largest weight on vertex v.
  static J dominant(std::size_t v) {
    const glm::vec4 w = mesh_->weights[v];
    int best = 0;
    for (int i = 1; i < 4; ++i) {
      if (w[i] > w[best]) best = i;
    }
    return static_cast<J>(mesh_->joints[v][best]);
  }
  // The triangles carried by the head (its first vertex's dominant joint).
  static std::vector<Tri> head_triangles() {
    std::vector<Tri> out;
    for (const Tri& t : triangles(*mesh_))
      if (dominant(t.a) == J::head) out.push_back(t);
    return out;
  }
  static skeleton::Skeleton* dancer_;
  static Mesh* mesh_;
  static tinygltf::Model* model_;
};
skeleton::Skeleton* AvatarTest::dancer_ = nullptr;
Mesh* AvatarTest::mesh_ = nullptr;
tinygltf::Model* AvatarTest::model_ = nullptr;

TEST_F(AvatarTest, JointNodesFollowTheSkeleton) {
  const tinygltf::Model& m = *model_;
  ASSERT_EQ(m.nodes.size(), kJointCount + 1);
  std::map<int, int> parent_of;
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    for (int c : m.nodes[i].children) {
      EXPECT_FALSE(parent_of.count(c)) << "node " << c << " has two parents";
      parent_of[c] = static_cast<int>(i);
    }
  }
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const auto j = static_cast<J>(i);
    const tinygltf::Node& n = m.nodes[i];
    EXPECT_EQ(n.name, skeleton::name(j));
    EXPECT_TRUE(n.rotation.empty());
    EXPECT_TRUE(n.scale.empty());
    EXPECT_TRUE(n.matrix.empty());
    ASSERT_EQ(n.translation.size(), 3u);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(n.translation[c], dancer_->offset[i][c], 1e-6);
    const std::int8_t p = skeleton::parent(j);
    if (p == skeleton::kNoParent) {
      EXPECT_FALSE(parent_of.count(static_cast<int>(i)));
    } else {
      EXPECT_EQ(parent_of.at(static_cast<int>(i)), p) << n.name;
    }
  }
  const tinygltf::Node& mesh_node = m.nodes[kMeshNode];
  EXPECT_EQ(mesh_node.mesh, 0);
  EXPECT_EQ(mesh_node.skin, 0);
  EXPECT_FALSE(parent_of.count(kMeshNode));
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.scenes[0].nodes, (std::vector<int>{0, kMeshNode}));
}

TEST_F(AvatarTest, SkinJointsAreTheSkeletonInOrder) {
  const tinygltf::Model& m = *model_;
  ASSERT_EQ(m.skins.size(), 1u);
  const tinygltf::Skin& skin = m.skins[0];
  ASSERT_EQ(skin.joints.size(), kJointCount);
  for (std::size_t i = 0; i < kJointCount; ++i) EXPECT_EQ(skin.joints[i], static_cast<int>(i));
  const tinygltf::Accessor& a = m.accessors[skin.inverseBindMatrices];
  EXPECT_EQ(a.count, kJointCount);
  EXPECT_EQ(a.type, TINYGLTF_TYPE_MAT4);
  const tinygltf::BufferView& bv = m.bufferViews[a.bufferView];
  std::vector<float> ibm(kJointCount * 16);
  std::memcpy(ibm.data(), m.buffers[0].data.data() + bv.byteOffset + a.byteOffset, ibm.size() * 4);
  const auto rest = skeleton::rest_positions(*dancer_);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ibm[i * 16 + 12 + c], -rest[i][c], 1e-6f);
    EXPECT_FLOAT_EQ(ibm[i * 16 + 0], 1.0f);
    EXPECT_FLOAT_EQ(ibm[i * 16 + 15], 1.0f);
  }
}

TEST_F(AvatarTest, WeightsAreNormalizedAndUseAtMostFourJoints) {
  const Mesh& m = *mesh_;
  ASSERT_EQ(m.weights.size(), m.positions.size());
  ASSERT_EQ(m.joints.size(), m.positions.size());
  ASSERT_EQ(m.normals.size(), m.positions.size());
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    const glm::vec4 w = m.weights[v];
    EXPECT_NEAR(w.x + w.y + w.z + w.w, 1.0f, 1e-6f) << "vertex " << v;
    std::set<int> used;
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(w[i], 0.0f);
      EXPECT_LT(m.joints[v][i], kJointCount);
      if (w[i] > 0.0f) {
        EXPECT_TRUE(used.insert(m.joints[v][i]).second) << "vertex " << v;
      }
    }
    EXPECT_NEAR(glm::length(m.normals[v]), 1.0f, 1e-4f);
  }
}

TEST_F(AvatarTest, ModestTriangleCountAndValidIndices) {
  const Mesh& m = *mesh_;
  EXPECT_GT(m.triangle_count(), 5000u);
  EXPECT_LE(m.triangle_count(), 30000u);
  for (const auto& tris : m.triangles) {
    EXPECT_EQ(tris.size() % 3, 0u);
    for (std::uint32_t i : tris) ASSERT_LT(i, m.positions.size());
  }
  for (std::size_t k = 0; k < kMaterialCount; ++k) {
    EXPECT_FALSE(m.triangles[k].empty()) << "material " << k;
  }
  EXPECT_EQ(model_->materials.size(), kMaterialCount);
}

// Item 5 of issue 16: texture coordinates so that a costume texture can be applied.
TEST_F(AvatarTest, EveryVertexHasATextureCoordinateInItsPartsRectangle) {
  const Mesh& m = *mesh_;
  ASSERT_EQ(m.uvs.size(), m.positions.size());
  ASSERT_GT(m.parts.size(), 20u);  // torso, head, limbs, phalanges, face parts
  std::uint32_t next = 0;
  for (const Mesh::Part& p : m.parts) {
    EXPECT_EQ(p.first_vertex, next) << "parts cover the vertices in order";
    next = p.first_vertex + p.vertex_count;
    EXPECT_GE(p.uv_min.x, 0.0f);
    EXPECT_GE(p.uv_min.y, 0.0f);
    EXPECT_LE(p.uv_max.x, 1.0f);
    EXPECT_LE(p.uv_max.y, 1.0f);
    EXPECT_LT(p.uv_min.x, p.uv_max.x);
    EXPECT_LT(p.uv_min.y, p.uv_max.y);
    for (std::uint32_t v = p.first_vertex; v < next; ++v) {
      const glm::vec2 uv = m.uvs[v];
      ASSERT_TRUE(uv.x >= p.uv_min.x - 1e-6f && uv.x <= p.uv_max.x + 1e-6f &&
                  uv.y >= p.uv_min.y - 1e-6f && uv.y <= p.uv_max.y + 1e-6f)
          << "vertex " << v << " at " << uv.x << "," << uv.y;
    }
  }
  EXPECT_EQ(next, m.positions.size());
}

TEST_F(AvatarTest, TheAtlasRectanglesDoNotOverlap) {
  const auto& parts = mesh_->parts;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    for (std::size_t j = i + 1; j < parts.size(); ++j) {
      const auto& a = parts[i];
      const auto& b = parts[j];
      const float gap_x = std::max(b.uv_min.x - a.uv_max.x, a.uv_min.x - b.uv_max.x);
      const float gap_y = std::max(b.uv_min.y - a.uv_max.y, a.uv_min.y - b.uv_max.y);
      EXPECT_GE(std::max(gap_x, gap_y), kAtlasGap * 0.999f) << "parts " << i << " and " << j;
    }
  }
}

// One texture density everywhere (a fabric's weave is the same size on the torso and on a
// finger), and no triangle spans the seam (which would smear the whole texture across it).
TEST_F(AvatarTest, TextureDensityIsEvenAndNoTriangleCrossesTheSeam) {
  const Mesh& m = *mesh_;
  std::vector<float> part_width(m.positions.size());
  for (const Mesh::Part& p : m.parts)
    for (std::uint32_t v = p.first_vertex; v < p.first_vertex + p.vertex_count; ++v)
      part_width[v] = p.uv_max.x - p.uv_min.x;
  std::vector<float> ratio;
  std::size_t seam_crossing = 0;
  for (const auto& tris : m.triangles) {
    for (std::size_t i = 0; i + 2 < tris.size(); i += 3) {
      const glm::vec3 a = m.positions[tris[i]], b = m.positions[tris[i + 1]],
                      c = m.positions[tris[i + 2]];
      const glm::vec2 ua = m.uvs[tris[i]], ub = m.uvs[tris[i + 1]], uc = m.uvs[tris[i + 2]];
      const float area3 = 0.5f * glm::length(glm::cross(b - a, c - a));
      const glm::vec2 e1 = ub - ua, e2 = uc - ua;
      const float area2 = 0.5f * std::abs(e1.x * e2.y - e1.y * e2.x);
      if (area3 > 1e-9f) ratio.push_back(area2 / area3);
      const float du = std::max({std::abs(e1.x), std::abs(e2.x), std::abs(ub.x - uc.x)});
      // a triangle between the last column and the first would span most of the part's width
      // (a cap's pole, at u = 0.5 of its part, spans half of it)
      if (du > 0.75f * part_width[tris[i]]) ++seam_crossing;
    }
  }
  ASSERT_FALSE(ratio.empty());
  std::vector<float> sorted = ratio;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const float median = sorted[sorted.size() / 2];
  std::size_t even = 0;
  for (float r : ratio) even += r > 0.5f * median && r < 2.0f * median;
  // the caps and the tapering of a part (its rectangle is its widest ring) stretch the rest
  EXPECT_GT(static_cast<double>(even) / static_cast<double>(ratio.size()), 0.85)
      << "median " << median;
  EXPECT_EQ(seam_crossing, 0u);
}

// The seam duplicates vertices; their normals must agree or the shading shows a line.
TEST_F(AvatarTest, SeamVerticesShareTheirNormals) {
  const Mesh& m = *mesh_;
  std::size_t pairs = 0;
  for (const Mesh::Part& p : m.parts) {
    std::map<std::tuple<float, float, float>, std::uint32_t> seen;
    for (std::uint32_t v = p.first_vertex; v < p.first_vertex + p.vertex_count; ++v) {
      const glm::vec3 q = m.positions[v];
      auto [it, fresh] = seen.emplace(std::make_tuple(q.x, q.y, q.z), v);
      if (fresh) continue;
      ++pairs;
      EXPECT_LT(glm::length(m.normals[it->second] - m.normals[v]), 1e-5f) << "vertex " << v;
      EXPECT_NE(m.uvs[it->second].x, m.uvs[v].x) << "a duplicate vertex is a seam copy";
    }
  }
  EXPECT_GT(pairs, 100u);
}

TEST_F(AvatarTest, EveryPrimitiveCarriesTexcoord0) {
  for (const auto& prim : model_->meshes[0].primitives) {
    ASSERT_TRUE(prim.attributes.count("TEXCOORD_0"));
    const auto& acc = model_->accessors[static_cast<std::size_t>(prim.attributes.at("TEXCOORD_0"))];
    EXPECT_EQ(acc.type, TINYGLTF_TYPE_VEC2);
    EXPECT_EQ(acc.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    EXPECT_EQ(acc.count, mesh_->positions.size());
  }
}

// The UVs are used: every material reads the costume texture (one white texel until replaced).
TEST_F(AvatarTest, EveryMaterialReadsTheCostumeTexture) {
  ASSERT_EQ(model_->images.size(), 1u);
  EXPECT_EQ(model_->images[0].name, "costume");
  EXPECT_EQ(model_->images[0].mimeType, "image/png");
  EXPECT_GE(model_->images[0].bufferView, 0);
  ASSERT_EQ(model_->textures.size(), 1u);
  EXPECT_EQ(model_->textures[0].source, 0);
  for (const auto& m : model_->materials) {
    EXPECT_EQ(m.pbrMetallicRoughness.baseColorTexture.index, 0) << m.name;
    EXPECT_EQ(m.pbrMetallicRoughness.baseColorTexture.texCoord, 0) << m.name;
  }
}

TEST_F(AvatarTest, BoundsMatchTheSkeleton) {
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const glm::vec3& p : mesh_->positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  EXPECT_NEAR(lo.y, 0.0f, 0.003f);   // soles on the floor
  EXPECT_NEAR(hi.y, 1.68f, 0.012f);  // top of the head
  const skeleton::Measures m = skeleton::measure(*dancer_);
  EXPECT_NEAR(hi.x, m.left_arm.lateral_reach + m.hand_length, 0.01f);  // finger tips, T-pose
  EXPECT_NEAR(lo.x, -hi.x, 1e-4f);                                     // symmetric
  EXPECT_GT(hi.z, 0.18f);                                              // toes point forward
  EXPECT_LT(lo.z, -0.10f);                                             // bun, heels, glutes behind
}

TEST_F(AvatarTest, LeftRightSymmetric) {
  // Every vertex has a mirror image (the mesh is built the same way on both sides).
  std::multiset<std::tuple<int, int, int>> pts;
  auto key = [](glm::vec3 p) {
    return std::make_tuple(static_cast<int>(std::lround(p.x * 2e3f)),
                           static_cast<int>(std::lround(p.y * 2e3f)),
                           static_cast<int>(std::lround(p.z * 2e3f)));
  };
  std::size_t matched = 0;
  for (const glm::vec3& p : mesh_->positions) pts.insert(key(p));
  for (const glm::vec3& p : mesh_->positions) {
    matched += pts.count(key(glm::vec3(-p.x, p.y, p.z))) > 0;
  }
  EXPECT_GT(matched, mesh_->positions.size() * 95 / 100);
}

TEST_F(AvatarTest, FingersAreWeightedToFingerJoints) {
  const auto rest = skeleton::rest_positions(*dancer_);
  std::map<J, int> count;
  for (std::size_t v = 0; v < mesh_->positions.size(); ++v) ++count[dominant(v)];
  for (std::size_t i = index(J::leftThumbMetacarpal); i < kJointCount; ++i) {
    const auto j = static_cast<J>(i);
    EXPECT_GE(count[j], 16) << skeleton::name(j);
  }
  // Distal finger geometry reaches past the joint toward the tip, and stays on its side.
  for (std::size_t v = 0; v < mesh_->positions.size(); ++v) {
    const J j = dominant(v);
    if (j == J::leftIndexDistal) {
      EXPECT_GT(mesh_->positions[v].x, rest[index(J::leftIndexIntermediate)].x);
    }
    if (j == J::rightLittleDistal) {
      EXPECT_LT(mesh_->positions[v].x, -0.7f);
    }
  }
}

TEST_F(AvatarTest, ToesAreWeightedToTheToeJoints) {
  const auto rest = skeleton::rest_positions(*dancer_);
  for (J toes : {J::leftToes, J::rightToes}) {
    int n = 0;
    float front = -1.0f;
    for (std::size_t v = 0; v < mesh_->positions.size(); ++v) {
      if (dominant(v) != toes) continue;
      ++n;
      const glm::vec3 p = mesh_->positions[v];
      EXPECT_GT(p.z, rest[index(toes)].z - 0.02f);
      EXPECT_LT(p.y, 0.06f);
      front = std::max(front, p.z);
    }
    EXPECT_GE(n, 40) << skeleton::name(toes);
    const float tip = (rest[index(toes)] + dancer_->tip[index(toes)]).z;
    EXPECT_NEAR(front, tip, 0.01f);
  }
  // The heel and the ankle move with the foot, the knee region with the lower leg.
  int heel = 0;
  for (std::size_t v = 0; v < mesh_->positions.size(); ++v) {
    const glm::vec3 p = mesh_->positions[v];
    if (p.x > 0.0f && p.z < -0.03f && p.y < 0.04f) {
      EXPECT_EQ(dominant(v), J::leftFoot);
      ++heel;
    }
  }
  EXPECT_GT(heel, 10);
}

TEST_F(AvatarTest, JointsBlendAcrossKneesAndElbows) {
  const auto rest = skeleton::rest_positions(*dancer_);
  int knee_blend = 0, elbow_blend = 0;
  const glm::vec3 knee = rest[index(J::leftLowerLeg)];
  const glm::vec3 elbow = rest[index(J::rightLowerArm)];
  for (std::size_t v = 0; v < mesh_->positions.size(); ++v) {
    const glm::vec3 p = mesh_->positions[v];
    const glm::vec4 w = mesh_->weights[v];
    const bool mixed = w.y > 0.1f;
    if (mixed && glm::distance(p, knee) < 0.08f) ++knee_blend;
    if (mixed && glm::distance(p, elbow) < 0.06f) ++elbow_blend;
  }
  EXPECT_GT(knee_blend, 20);
  EXPECT_GT(elbow_blend, 20);
}

// Nothing of the legs (tights) or bare skin shows on the trunk above the hip joints: the leotard
// covers the pelvis whatever the thigh does (the thigh's top used to poke through the leotard at
// both hips, and a raised thigh showed its tights over the leotard's edge).
TEST_F(AvatarTest, TheLeotardCoversThePelvisInEveryLegPosition) {
  const auto rest = skeleton::rest_positions(*dancer_);
  const float hip_y = rest[index(J::leftUpperLeg)].y;
  const float waist_y = rest[index(J::spine)].y;
  const std::vector<Tri> all = triangles(*mesh_);
  // the trunk: triangles of the body (not the arms) whose rest centroid lies above the hip
  // joints and below the waist; the candidates a ray can hit: all but the arms
  std::vector<Tri> trunk, near;
  for (const Tri& t : all) {
    const glm::vec3 c = (mesh_->positions[t.a] + mesh_->positions[t.b] + mesh_->positions[t.c]) / 3.0f;
    if (arm_joint(dominant(t.a))) continue;
    if (c.y > 0.35f && c.y < waist_y + 0.15f) near.push_back(t);
    if (c.y > hip_y + 0.005f && c.y < waist_y && std::abs(c.x) < 0.25f) trunk.push_back(t);
  }
  ASSERT_GT(trunk.size(), 500u);
  struct Case {
    const char* name;
    Rotations pose;
  };
  for (const Case& k : {Case{"bind pose", bind_pose()}, Case{"arabesque", right_leg(Leg::arabesque)},
                        Case{"a la seconde", right_leg(Leg::a_la_seconde)},
                        Case{"devant", right_leg(Leg::devant)}}) {
    const std::vector<glm::vec3> p = skin(*mesh_, *dancer_, k.pose);
    int shown = 0, bare = 0;
    for (const Tri& t : trunk) {
      if (t.m == Material::leotard) continue;
      if (!exposed(p, t, near)) continue;
      ++shown;
      if (t.m == Material::skin) ++bare;
    }
    EXPECT_EQ(shown, 0) << k.name << ": " << shown << " tights or skin triangles show on the trunk ("
                        << bare << " skin)";
  }
}

// A face a teacher can read the eyeline from: two eyes and two brows (dark, hair-coloured) on the
// front of the face, visible from the front, below the hairline, a brow above each eye with skin
// between them.
TEST_F(AvatarTest, TheFaceHasEyesAndBrows) {
  const auto rest = skeleton::rest_positions(*dancer_);
  const glm::vec3 head = rest[index(J::head)];
  const float top = dancer_->tip[index(J::head)].y;
  const std::vector<Tri> head_tris = head_triangles();
  // hair-coloured triangles facing the audience on the face (between chin and hairline)
  std::map<int, std::vector<float>> heights;  // side (+1 left, -1 right) -> centroid heights
  for (const Tri& t : head_tris) {
    if (t.m != Material::hair) continue;
    const glm::vec3 c = (mesh_->positions[t.a] + mesh_->positions[t.b] + mesh_->positions[t.c]) / 3.0f;
    if (c.y > head.y + 0.58f * top || c.z < head.z + 0.065f) continue;
    if (std::abs(c.x) < 0.012f || std::abs(c.x) > 0.05f) continue;
    const glm::vec3 n = glm::cross(mesh_->positions[t.b] - mesh_->positions[t.a],
                                   mesh_->positions[t.c] - mesh_->positions[t.a]);
    if (glm::normalize(n).z < 0.5f) continue;
    if (!exposed(mesh_->positions, t, head_tris)) continue;
    heights[c.x > 0.0f ? 1 : -1].push_back(c.y);
  }
  for (int side : {1, -1}) {
    std::vector<float>& h = heights[side];
    ASSERT_GE(h.size(), 8u) << "side " << side << ": no eye or brow on the face";
    std::sort(h.begin(), h.end());
    // two bands, eye below and brow above, with a gap of at least 6 mm between them
    float gap = 0.0f, at = 0.0f;
    for (std::size_t i = 1; i < h.size(); ++i) {
      if (h[i] - h[i - 1] > gap) {
        gap = h[i] - h[i - 1];
        at = 0.5f * (h[i] + h[i - 1]);
      }
    }
    EXPECT_GT(gap, 0.006f) << "side " << side << ": eye and brow are not apart";
    const auto below = std::count_if(h.begin(), h.end(), [&](float y) { return y < at; });
    EXPECT_GE(below, 4) << "side " << side << ": an eye";
    EXPECT_GE(static_cast<long>(h.size()) - below, 4) << "side " << side << ": a brow";
    // the eyes sit about halfway between the chin and the crown
    EXPECT_GT(h.front(), head.y + 0.18f * top);
    EXPECT_LT(h.front(), head.y + 0.42f * top);
  }
}

// A mouth below the nose: lip-coloured triangles on the face, visible from the front, centred,
// about 4 cm wide, between the chin and the nose's base.
TEST_F(AvatarTest, TheFaceHasAMouth) {
  const auto rest = skeleton::rest_positions(*dancer_);
  const glm::vec3 head = rest[index(J::head)];
  const float top = dancer_->tip[index(J::head)].y;
  const std::vector<Tri> head_tris = head_triangles();
  float lo_x = 1.0f, hi_x = -1.0f, lo_y = 1e3f, hi_y = -1e3f;
  int seen = 0;
  for (const Tri& t : head_tris) {
    if (t.m != Material::lips) continue;
    const glm::vec3 c = (mesh_->positions[t.a] + mesh_->positions[t.b] + mesh_->positions[t.c]) / 3.0f;
    const glm::vec3 n = glm::cross(mesh_->positions[t.b] - mesh_->positions[t.a],
                                   mesh_->positions[t.c] - mesh_->positions[t.a]);
    if (glm::normalize(n).z < 0.5f || !exposed(mesh_->positions, t, head_tris)) continue;
    ++seen;
    lo_x = std::min(lo_x, c.x), hi_x = std::max(hi_x, c.x);
    lo_y = std::min(lo_y, c.y), hi_y = std::max(hi_y, c.y);
  }
  ASSERT_GE(seen, 8) << "no mouth on the face";
  EXPECT_NEAR(0.5f * (lo_x + hi_x), 0.0f, 0.004f);
  EXPECT_GT(hi_x - lo_x, 0.025f);
  EXPECT_LT(hi_x - lo_x, 0.06f);
  EXPECT_GT(lo_y, head.y + 0.03f * top);   // above the chin
  EXPECT_LT(hi_y, head.y + 0.21f * top);   // below the nose's base
}

// A waist and a chest instead of a tube: the torso's width across, per height band (half widths
// of the trunk's silhouette from the front, the arms and the legs left out), and its depth in
// profile at the bust against the waist.
TEST_F(AvatarTest, TheTorsoHasAWaistAChestAndHips) {
  const auto rest = skeleton::rest_positions(*dancer_);
  const float hip_y = rest[index(J::leftUpperLeg)].y;
  const float waist_y = rest[index(J::spine)].y;
  const float chest_y = rest[index(J::chest)].y;
  const float shoulder_y = rest[index(J::leftUpperArm)].y;
  auto band = [&](float y0, float y1, bool widest, auto measure) {
    float best = widest ? 0.0f : 1e9f;
    for (float y = y0; y <= y1; y += 0.005f) {
      float w = 0.0f;
      for (std::size_t v = 0; v < mesh_->positions.size(); ++v) {
        const glm::vec3 p = mesh_->positions[v];
        const J j = dominant(v);
        if (std::abs(p.y - y) > 0.007f || arm_joint(j)) continue;
        if (j == J::leftShoulder || j == J::rightShoulder) continue;
        w = std::max(w, measure(p));
      }
      best = widest ? std::max(best, w) : std::min(best, w);
    }
    return best;
  };
  auto across = [](glm::vec3 p) { return std::abs(p.x); };
  auto front = [](glm::vec3 p) { return std::abs(p.x) < 0.05f ? p.z : 0.0f; };
  const float waist = band(waist_y - 0.03f, waist_y + 0.05f, false, across);
  const float chest = band(chest_y, shoulder_y - 0.08f, true, across);
  const float hips = band(hip_y - 0.02f, hip_y + 0.04f, true, across);
  EXPECT_LT(waist / chest, 0.78f) << "waist " << waist << ", chest " << chest;
  EXPECT_LT(waist / hips, 0.72f) << "waist " << waist << ", hips " << hips;
  EXPECT_GT(waist / hips, 0.6f) << "waist " << waist << ", hips " << hips;
  const float waist_front = band(waist_y - 0.02f, waist_y + 0.04f, false, front);
  const float bust_front = band(chest_y, shoulder_y - 0.06f, true, front);
  EXPECT_GT(bust_front - waist_front, 0.035f) << "bust " << bust_front << ", waist " << waist_front;
}

// Shoulders down. From the front, the shoulder line falls from the neck to the shoulder joint
// (a cap at the shoulder joint higher than the trapezius beside the neck reads as raised
// shoulders), whatever the arms do; raising the arms (fifth en haut) lifts the surface beside
// the neck by less than 1 cm, and the neck keeps at least 5 cm of visible length above it.
TEST_F(AvatarTest, TheShouldersStayDownWhenTheArmsRise) {
  const auto rest = skeleton::rest_positions(*dancer_);
  const float head_y = rest[index(J::head)].y;
  const float joint_x = rest[index(J::leftUpperArm)].x;
  // the highest point of the body (not the head, not the forearm or the hand) with |x| in
  // [x0, x1], near the frontal plane (the neck is narrower than x0)
  auto top = [&](const std::vector<glm::vec3>& p, float x0, float x1) {
    float y = 0.0f;
    for (std::size_t v = 0; v < p.size(); ++v) {
      const J j = dominant(v);
      if (j == J::head) continue;
      if (j != J::leftUpperArm && j != J::rightUpperArm && arm_joint(j)) continue;
      const float x = std::abs(p[v].x);
      if (x < x0 || x > x1 || std::abs(p[v].z) > 0.08f) continue;
      y = std::max(y, p[v].y);
    }
    return y;
  };
  const std::vector<glm::vec3> bas = skin(*mesh_, *dancer_, arms(-75.0f, 15.0f, 30.0f));
  const float beside_neck = top(bas, 0.075f, 0.11f);
  struct Case {
    const char* name;
    Rotations pose;
    bool arm_down;  // the arm's top is below the shoulder line
  };
  for (const Case& k : {Case{"bras bas", arms(-75.0f, 15.0f, 30.0f), true},
                        Case{"second", arms(-12.0f, 15.0f, 15.0f), true},
                        Case{"bind (T)", bind_pose(), true},
                        Case{"en haut", arms(70.0f, 20.0f, 40.0f), false},
                        Case{"high", arms(85.0f, 10.0f, 20.0f), false}}) {
    const std::vector<glm::vec3> p = skin(*mesh_, *dancer_, k.pose);
    const float neck_side = top(p, 0.075f, 0.11f);
    EXPECT_LT(neck_side - beside_neck, 0.01f)
        << k.name << ": the surface beside the neck rises " << (neck_side - beside_neck) * 100 << " cm";
    EXPECT_GT(head_y - neck_side, 0.05f) << k.name << ": " << (head_y - neck_side) * 100 << " cm of neck show";
    if (k.arm_down) {
      const float cap = top(p, joint_x - 0.015f, joint_x + 0.02f);
      EXPECT_LT(cap, neck_side - 0.005f) << k.name << ": the shoulder cap (" << cap
                                         << ") is not below the shoulder line beside the neck ("
                                         << neck_side << ")";
    }
  }
}

// Clean skinning at the hips and the shoulders: a limb bent far from the bind pose (the thigh in
// arabesque, à la seconde and devant at 90°, the upper arm in bras bas and raised en haut) keeps
// at least 85 % of its thickness in the first 8 cm beyond the joint (linear blending across the
// joint pinched the thigh to about 55 % and the raised arm to about 60 %).
TEST_F(AvatarTest, HipsAndShouldersKeepTheirThicknessWhenBent) {
  for (Leg how : {Leg::arabesque, Leg::a_la_seconde, Leg::devant}) {
    const float kept = thickness_kept(*mesh_, *dancer_, right_leg(how), J::rightUpperLeg,
                                      J::rightLowerLeg, 0.0f, 0.08f);
    EXPECT_GT(kept, 0.85f) << "thigh, leg " << static_cast<int>(how);
  }
  for (float raise : {-75.0f, 70.0f, 85.0f}) {
    const float kept = thickness_kept(*mesh_, *dancer_, arms(raise, 15.0f, 20.0f), J::leftUpperArm,
                                      J::leftLowerArm, 0.0f, 0.08f);
    EXPECT_GT(kept, 0.85f) << "upper arm raised " << raise << "°";
  }
}

TEST_F(AvatarTest, GlbRoundTripsThroughTheLoader) {
  const std::vector<std::uint8_t> glb = build_glb(*dancer_);
  ASSERT_GT(glb.size(), 1000u);
  EXPECT_EQ(std::memcmp(glb.data(), "glTF", 4), 0);
  const skeleton::LoadResult r = skeleton::load_gltf_memory(glb, "dancer.glb");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mapping, skeleton::BoneMapping::extras);
  EXPECT_EQ(r.yaw_correction_deg, 0.0f);
  const skeleton::Skeleton& s = *r.skeleton;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_TRUE(s.present[i]);
    EXPECT_NEAR(glm::distance(s.offset[i], dancer_->offset[i]), 0.0f, 1e-3f)
        << skeleton::name(static_cast<J>(i));
  }
  const skeleton::Measures a = skeleton::measure(s);
  const skeleton::Measures b = skeleton::measure(*dancer_);
  for (int k = 2; k <= 4; ++k) EXPECT_NEAR(a.stave[k], b.stave[k], 1e-3f);
  EXPECT_NEAR(a.height, b.height, 0.012f);
  EXPECT_NEAR(a.foot.length(), b.foot.length(), 0.015f);
}

TEST_F(AvatarTest, FollowsATallerSkeleton) {
  skeleton::Skeleton tall = *dancer_;
  for (auto& o : tall.offset) o *= 1.1f;
  for (auto& t : tall.tip) t *= 1.1f;
  tall.left_heel *= 1.1f;
  tall.right_heel *= 1.1f;
  const Mesh m = build_mesh(tall);
  float top = 0.0f, bottom = 1.0f;
  for (const glm::vec3& p : m.positions) {
    top = std::max(top, p.y);
    bottom = std::min(bottom, p.y);
  }
  EXPECT_NEAR(top, 1.1f * 1.68f, 0.015f);
  EXPECT_NEAR(bottom, 0.0f, 0.003f);
}

TEST_F(AvatarTest, AppendAccessorForAnimations) {
  tinygltf::Model m = build_model(*dancer_);
  const std::size_t before = m.buffers[0].data.size();
  const float times[] = {0.0f, 0.5f, 1.0f};
  const int acc = append_accessor(m, times, TINYGLTF_TYPE_SCALAR, true);
  EXPECT_EQ(m.accessors[acc].count, 3u);
  EXPECT_EQ(m.accessors[acc].minValues, std::vector<double>{0.0});
  EXPECT_EQ(m.accessors[acc].maxValues, std::vector<double>{1.0});
  EXPECT_EQ(m.bufferViews[m.accessors[acc].bufferView].byteOffset % 4, 0u);
  EXPECT_GE(m.buffers[0].data.size(), before + 12);
  EXPECT_FALSE(write_glb(m).empty());
}

}  // namespace
}  // namespace engine::avatar
