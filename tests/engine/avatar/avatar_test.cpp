#include "engine/avatar/avatar.hpp"

#include <cmath>
#include <cstring>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "engine/skeleton/gltf_loader.hpp"

namespace engine::avatar {
namespace {

using skeleton::index;
using skeleton::JointId;
using skeleton::kJointCount;
using J = JointId;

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
