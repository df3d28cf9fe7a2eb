// Your own avatar (issue 16, item 4): rigs made here from the project's avatar with other bone
// names, large rest rotations, a rotated centimetre armature and a turned body, written out as
// .gltf, loaded and animated; the exported GLB is then evaluated by this file's own glTF forward
// kinematics (node TRS, not the engine's) and its hands and feet compared with the engine's
// solved positions.
#include "engine/exports/avatar_export.hpp"

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <algorithm>
#include <functional>
#include <set>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "engine/avatar/rig.hpp"
#include "engine/exports/bvh_export.hpp"
#include "engine/exports/bvh_import.hpp"
#include "engine/exports/gltf_export.hpp"
#include "engine/pipeline/pipeline.hpp"
#include "engine/skeleton/gltf_loader.hpp"
#include "tests/engine/avatar/odd_rig.hpp"

namespace engine::exports {
namespace {

using skeleton::JointId;
using skeleton::kJointCount;
using test_support::Naming;

constexpr JointId kEnds[] = {JointId::leftHand, JointId::rightHand, JointId::leftFoot,
                             JointId::rightFoot, JointId::head};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/arabesque-rig-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

avatar::Rig load(Naming naming, const TempDir& dir, float scale = 1.0f) {
  const std::string file = (dir.path / "rig.gltf").string();
  EXPECT_TRUE(test_support::write_gltf(test_support::make_odd_rig(naming, scale), file));
  avatar::RigLoad r = avatar::load_rig(file);
  EXPECT_TRUE(r.rig) << r.error;
  return std::move(*r.rig);
}

pipeline::Result solve(const avatar::Rig* rig) {
  pipeline::Options o;
  o.key_poses = false;
  o.skeleton = rig ? &rig->skeleton : nullptr;
  const std::string path = "tests/engine/exports/data/duet.bmn";
  pipeline::Result r = pipeline::run(read_text(path), path, o);
  EXPECT_TRUE(r.ok());
  return r;
}

// Tightly packed float accessor element `i`.
const float* element(const tinygltf::Model& m, int accessor, std::size_t i, int comps) {
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  return reinterpret_cast<const float*>(m.buffers[0].data.data() + v.byteOffset + a.byteOffset) +
         i * static_cast<std::size_t>(comps);
}

// World matrices of every node at key `frame` of animation 0, by glTF's rules.
std::vector<glm::mat4> evaluate(const tinygltf::Model& m, std::size_t frame) {
  const std::size_t n = m.nodes.size();
  std::vector<glm::vec3> t(n, glm::vec3(0.0f)), s(n, glm::vec3(1.0f));
  std::vector<glm::quat> r(n, glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  for (std::size_t i = 0; i < n; ++i) {
    const auto& node = m.nodes[i];
    EXPECT_TRUE(node.matrix.empty());
    if (node.translation.size() == 3)
      t[i] = glm::vec3(node.translation[0], node.translation[1], node.translation[2]);
    if (node.rotation.size() == 4)
      r[i] = glm::quat(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                       static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2]));
    if (node.scale.size() == 3) s[i] = glm::vec3(node.scale[0], node.scale[1], node.scale[2]);
  }
  const tinygltf::Animation& a = m.animations[0];
  for (const auto& c : a.channels) {
    const int out = a.samplers[static_cast<std::size_t>(c.sampler)].output;
    const auto i = static_cast<std::size_t>(c.target_node);
    if (c.target_path == "rotation") {
      const float* q = element(m, out, frame, 4);
      r[i] = glm::quat(q[3], q[0], q[1], q[2]);
    } else if (c.target_path == "translation") {
      const float* p = element(m, out, frame, 3);
      t[i] = glm::vec3(p[0], p[1], p[2]);
    }
  }
  std::vector<glm::mat4> world(n, glm::mat4(1.0f));
  std::vector<int> parent(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    for (int c : m.nodes[i].children) parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
  std::vector<char> done(n, 0);
  std::function<void(std::size_t)> visit = [&](std::size_t i) {
    if (done[i]) return;
    glm::mat4 p(1.0f);
    if (parent[i] >= 0) {
      visit(static_cast<std::size_t>(parent[i]));
      p = world[static_cast<std::size_t>(parent[i])];
    }
    world[i] = p * glm::translate(glm::mat4(1.0f), t[i]) * glm::mat4_cast(glm::normalize(r[i])) *
               glm::scale(glm::mat4(1.0f), s[i]);
    done[i] = 1;
  };
  for (std::size_t i = 0; i < n; ++i) visit(i);
  return world;
}

// Largest distance, over every frame of the export, between the rig's hands, feet and head
// (in the skeleton's space) and where the engine solved them.
float worst_distance(const avatar::Rig& rig, const motion::Motion& m, const tinygltf::Model& out,
                     double fps, std::size_t dancer = 0, int node_base = 0) {
  const auto times = sample_times(m, fps);
  float worst = 0.0f;
  std::array<glm::quat, kJointCount> local{}, wrot{};
  std::array<glm::vec3, kJointCount> wpos{};
  for (std::size_t f = 0; f < times.size(); f += 3) {
    glm::vec3 root;
    m.sample(dancer, times[f], {}, local, root);
    skeleton::forward(m.skeleton(), local, root, wrot, wpos);
    const auto world = evaluate(out, f);
    for (JointId j : kEnds) {
      const glm::vec3 a(world[static_cast<std::size_t>(rig.node[skeleton::index(j)] + node_base)][3]);
      const glm::vec3 in_skeleton = rig.turn * a - glm::vec3(0.0f, rig.floor_y, 0.0f);
      worst = std::max(worst, glm::distance(in_skeleton, wpos[skeleton::index(j)]));
    }
  }
  return worst;
}

class OddRigTest : public ::testing::TestWithParam<Naming> {};

TEST_P(OddRigTest, HandsAndFeetLandWithin3cmOfTheSolvedPositions) {
  TempDir dir;
  const avatar::Rig rig = load(GetParam(), dir);
  EXPECT_EQ(rig.mapping, GetParam() == Naming::mixamo   ? skeleton::BoneMapping::mixamo
                         : GetParam() == Naming::unreal ? skeleton::BoneMapping::unreal
                         : GetParam() == Naming::unity  ? skeleton::BoneMapping::humanoid_names
                                                        : skeleton::BoneMapping::vrm0);
  for (std::size_t j = 0; j < kJointCount; ++j) EXPECT_GE(rig.node[j], 0) << j;
  const pipeline::Result r = solve(&rig);
  ASSERT_TRUE(r.motion);
  AvatarExportOptions o;
  o.fps = 12;
  const auto bytes = export_avatar_glb(*r.motion, rig, o);
  ASSERT_FALSE(bytes.empty());
  // Read back as a file, as a tool would.
  tinygltf::TinyGLTF io;
  tinygltf::Model out;
  std::string err, warn;
  ASSERT_TRUE(io.LoadBinaryFromMemory(&out, &err, &warn, bytes.data(),
                                      static_cast<unsigned>(bytes.size())))
      << err;
  ASSERT_EQ(out.animations.size(), 1u);
  EXPECT_EQ(out.nodes.size(), rig.model.nodes.size());
  for (std::size_t i = 0; i < out.nodes.size(); ++i)
    EXPECT_EQ(out.nodes[i].name, rig.model.nodes[i].name) << "the rig keeps its own names";
  const float worst = worst_distance(rig, *r.motion, out, o.fps);
  EXPECT_LT(worst, 0.03f);
  RecordProperty("worst_mm", static_cast<int>(worst * 1000.0f));
}

// The same comparison fails when the engine's rotations are copied onto the rig's nodes as they
// are (the viewer's old `?avatar=` did): the rest rotations matter, and the test can tell.
TEST(OddRig, CopyingRotationsAsTheyAreMissesByFarMoreThan3cm) {
  TempDir dir;
  const avatar::Rig rig = load(Naming::mixamo, dir);
  const pipeline::Result r = solve(&rig);
  ASSERT_TRUE(r.motion);
  AvatarExportOptions o;
  o.fps = 12;
  auto model = build_avatar_model(*r.motion, rig, o);
  ASSERT_TRUE(model);
  // Overwrite every rotation key with the engine's own local rotation.
  const auto times = sample_times(*r.motion, o.fps);
  std::array<glm::quat, kJointCount> local{};
  for (std::size_t f = 0; f < times.size(); ++f) {
    glm::vec3 root;
    r.motion->sample(0, times[f], {}, local, root);
    for (const auto& c : model->animations[0].channels) {
      if (c.target_path != "rotation") continue;
      const int j = rig.joint_of[static_cast<std::size_t>(c.target_node)];
      const int acc = model->animations[0].samplers[static_cast<std::size_t>(c.sampler)].output;
      float* q = const_cast<float*>(element(*model, acc, f, 4));
      const glm::quat l = local[static_cast<std::size_t>(j)];
      q[0] = l.x, q[1] = l.y, q[2] = l.z, q[3] = l.w;
    }
  }
  EXPECT_GT(worst_distance(rig, *r.motion, *model, o.fps), 0.3f);
}

INSTANTIATE_TEST_SUITE_P(Namings, OddRigTest,
                         ::testing::Values(Naming::mixamo, Naming::unreal, Naming::unity,
                                           Naming::vrm0));

// The key poses are solved on the avatar's own proportions: a 12% taller avatar's hands and feet
// are where its own limbs put them, scaled from the default dancer's, not the default dancer's.
TEST(OddRig, KeyPosesAreSolvedOnTheAvatarsProportions) {
  TempDir dir;
  const avatar::Rig tall = load(Naming::mixamo, dir, 1.12f);
  const auto mt = skeleton::measure(tall.skeleton);
  const auto md = skeleton::measure(skeleton::default_dancer());
  EXPECT_NEAR(mt.stave[4] / md.stave[4], 1.12f, 0.01f);  // the shoulder line
  const pipeline::Result rt = solve(&tall);
  const pipeline::Result rd = solve(nullptr);
  ASSERT_TRUE(rt.motion && rd.motion);
  std::array<glm::quat, kJointCount> lt{}, ld{}, wr{};
  std::array<glm::vec3, kJointCount> pt{}, pd{};
  glm::vec3 root_t, root_d;
  const double t = rt.motion->dancer(0).keys[0].time;  // the first key pose: standing
  rt.motion->sample(0, t, {}, lt, root_t);
  rd.motion->sample(0, t, {}, ld, root_d);
  skeleton::forward(rt.motion->skeleton(), lt, root_t, wr, pt);
  skeleton::forward(rd.motion->skeleton(), ld, root_d, wr, pd);
  for (JointId j : kEnds) {
    const auto i = skeleton::index(j);
    EXPECT_NEAR(pt[i].y, 1.12f * pd[i].y, 0.02f) << skeleton::name(j);
  }
}

// A duet in your own avatar: a copy of the rig per dancer under its own root, names unique, each
// dancer's animation moving only its copy, and every copy's hands and feet where the engine
// solved that dancer's (animations[0] moves them all).
TEST(OddRig, ADuetInTheAvatarHasACopyPerDancerEachAnimated) {
  TempDir dir;
  const avatar::Rig rig = load(Naming::unreal, dir);
  const pipeline::Result r = solve(&rig);
  ASSERT_TRUE(r.motion);
  ASSERT_EQ(r.motion->dancer_count(), 2u);
  AvatarExportOptions o;
  o.fps = 12;
  const auto bytes = export_avatar_dancers_glb(*r.motion, rig, o);
  ASSERT_FALSE(bytes.empty());
  tinygltf::TinyGLTF io;
  tinygltf::Model out;
  std::string err, warn;
  ASSERT_TRUE(io.LoadBinaryFromMemory(&out, &err, &warn, bytes.data(),
                                      static_cast<unsigned>(bytes.size())))
      << err;
  const std::size_t n = rig.model.nodes.size();
  ASSERT_EQ(out.nodes.size(), 2 * n + 2);
  std::set<std::string> names;
  for (const auto& node : out.nodes)
    if (!node.name.empty()) EXPECT_TRUE(names.insert(node.name).second) << node.name << " twice";
  ASSERT_EQ(out.animations.size(), 3u);
  const std::string a = r.motion->dancer(0).id, b = r.motion->dancer(1).id;
  EXPECT_EQ(out.animations[1].name, a);
  EXPECT_EQ(out.animations[2].name, b);
  EXPECT_EQ(out.skins.size(), 2 * rig.model.skins.size());
  // each dancer's root holds its copy: the nodes its animation moves are under it
  const auto& dancers = out.scenes[0].extras.Get("dancers");
  ASSERT_EQ(dancers.ArrayLen(), 2u);
  std::vector<int> parent(out.nodes.size(), -1);
  for (std::size_t i = 0; i < out.nodes.size(); ++i)
    for (int c : out.nodes[i].children) parent[static_cast<std::size_t>(c)] = static_cast<int>(i);
  auto root_of = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] >= 0) i = parent[static_cast<std::size_t>(i)];
    return i;
  };
  for (int k = 0; k < 2; ++k) {
    const auto& d = dancers.Get(k);
    const int root = d.Get("root").GetNumberAsInt();
    EXPECT_EQ(out.nodes[static_cast<std::size_t>(root)].name, "dancer " + d.Get("id").Get<std::string>());
    EXPECT_EQ(root_of(d.Get("hips").GetNumberAsInt()), root);
    for (const auto& c : out.animations[static_cast<std::size_t>(1 + k)].channels)
      EXPECT_EQ(root_of(c.target_node), root) << "dancer " << k << " node " << c.target_node;
  }
  // the second dancer's copy: its nodes in the rig's order from where its hips are
  const int base = dancers.Get(1).Get("hips").GetNumberAsInt() -
                   rig.node[skeleton::index(JointId::hips)];
  EXPECT_GE(base, static_cast<int>(n));
  EXPECT_EQ(out.nodes[static_cast<std::size_t>(rig.node[skeleton::index(JointId::leftLowerArm)] + base)].name,
            "lowerarm_l_" + b);
  EXPECT_EQ(dancers.Get(0).Get("hips").GetNumberAsInt(), rig.node[skeleton::index(JointId::hips)]);
  EXPECT_LT(worst_distance(rig, *r.motion, out, o.fps, 0, 0), 0.03f);
  EXPECT_LT(worst_distance(rig, *r.motion, out, o.fps, 1, base), 0.03f);
}

// `arabesque export --avatar FILE -o x.bvh`: the BVH's joints are the avatar's own bones, by
// their names (Unity's "Left Upper Arm" as one token), with the avatar's proportions; read back
// by the BVH reader, every joint has its rig node's name and the offsets the rig's skeleton.
TEST(OddRig, ABvhOfTheAvatarNamesItsOwnBones) {
  TempDir dir;
  const avatar::Rig rig = load(Naming::unity, dir, 1.08f);
  const pipeline::Result r = solve(&rig);
  ASSERT_TRUE(r.motion);
  BvhOptions o;
  o.fps = 10;
  o.joint_names = bvh_joint_names(rig);
  const BvhReadResult read = read_bvh(export_bvh(*r.motion, o));
  ASSERT_TRUE(read.file) << read.error;
  const BvhFile& b = *read.file;
  ASSERT_EQ(b.joints.size(), kJointCount);
  std::set<std::string> names;
  int own = 0;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int node = rig.node[j];
    const std::string vrm(skeleton::name(static_cast<JointId>(j)));
    std::string want = node >= 0 ? rig.model.nodes[static_cast<std::size_t>(node)].name : vrm;
    std::replace(want.begin(), want.end(), ' ', '_');
    const int at = b.find(want);
    ASSERT_GE(at, 0) << vrm << " as " << want;
    EXPECT_TRUE(names.insert(want).second) << want << " twice";
    if (node >= 0) ++own;
    if (j > 0) {
      EXPECT_LT(glm::length(b.joints[static_cast<std::size_t>(at)].offset -
                            glm::dvec3(r.motion->skeleton().offset[j])),
                1e-5)
          << want;
    }
  }
  EXPECT_GE(own, 40) << "most joints are the rig's own bones";
  EXPECT_GE(b.find("Left_Upper_Arm"), 0);
  EXPECT_EQ(b.find("leftUpperArm"), -1) << "not under its VRM name";
  EXPECT_EQ(b.joints[0].name, rig.model.nodes[static_cast<std::size_t>(rig.node[0])].name);
  // and the proportions are the avatar's, 8% over the default dancer's
  const auto lower_arm = skeleton::index(JointId::leftLowerArm);
  EXPECT_NEAR(glm::length(r.motion->skeleton().offset[lower_arm]) /
                  glm::length(skeleton::default_dancer().offset[lower_arm]),
              1.08, 0.01);
}

// A rig that is not a humanoid: the error names the bones it lacks.
TEST(OddRig, ANonHumanoidRigIsRefusedNamingTheMissingBones) {
  const tinygltf::Model m = test_support::make_octopus_rig();
  TempDir dir;
  const std::string file = (dir.path / "octopus.gltf").string();
  ASSERT_TRUE(test_support::write_gltf(m, file));
  const avatar::RigLoad r = avatar::load_rig(file);
  EXPECT_FALSE(r.rig);
  EXPECT_NE(r.error.find("octopus.gltf"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("not a humanoid"), std::string::npos) << r.error;
  for (const char* bone : {"hips", "spine", "head", "leftHand", "rightFoot"})
    EXPECT_NE(r.error.find(bone), std::string::npos) << bone << " in: " << r.error;

  // A humanoid that lacks its hands: only those are named.
  tinygltf::Model handless = test_support::make_odd_rig(Naming::unreal);
  for (auto& n : handless.nodes)
    if (n.name == "hand_l" || n.name == "hand_r") n.name = "paddle";
  const std::string file2 = (dir.path / "handless.gltf").string();
  ASSERT_TRUE(test_support::write_gltf(handless, file2));
  const avatar::RigLoad r2 = avatar::load_rig(file2);
  EXPECT_FALSE(r2.rig);
  EXPECT_NE(r2.error.find("no bone for leftHand, rightHand"), std::string::npos) << r2.error;
  EXPECT_EQ(r2.error.find("leftUpperArm"), std::string::npos) << r2.error;
}

}  // namespace
}  // namespace engine::exports
