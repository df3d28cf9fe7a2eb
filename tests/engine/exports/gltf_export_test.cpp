#include "engine/exports/gltf_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "tests/engine/exports/export_fixtures.hpp"

namespace engine::exports {
namespace {

using skeleton::JointId;
using skeleton::kJointCount;

// The GLB written and parsed back: everything below is checked on what a reader sees.
tinygltf::Model round_trip(const std::vector<std::uint8_t>& glb) {
  tinygltf::TinyGLTF io;
  tinygltf::Model m;
  std::string err, warn;
  const bool ok = io.LoadBinaryFromMemory(&m, &err, &warn, glb.data(),
                                          static_cast<unsigned int>(glb.size()), "");
  EXPECT_TRUE(ok) << err;
  return m;
}

std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors.at(static_cast<std::size_t>(accessor));
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  const tinygltf::BufferView& v = m.bufferViews.at(static_cast<std::size_t>(a.bufferView));
  const auto comps = static_cast<std::size_t>(
      tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type)));
  std::vector<float> out(a.count * comps);
  const auto& data = m.buffers.at(static_cast<std::size_t>(v.buffer)).data;
  const std::size_t start = v.byteOffset + a.byteOffset;
  EXPECT_LE(start + out.size() * 4, data.size());
  EXPECT_TRUE(v.byteStride == 0 || v.byteStride == comps * 4);
  std::memcpy(out.data(), data.data() + start, out.size() * 4);
  return out;
}

glm::quat quat_at(const std::vector<float>& v, std::size_t i) {
  return glm::quat(v[i * 4 + 3], v[i * 4 + 0], v[i * 4 + 1], v[i * 4 + 2]);
}

// A glTF LINEAR rotation channel evaluated at time t (slerp between the bracketing keys).
glm::quat evaluate(const std::vector<float>& times, const std::vector<float>& q, double t) {
  if (t <= times.front()) return quat_at(q, 0);
  if (t >= times.back()) return quat_at(q, times.size() - 1);
  std::size_t i = 0;
  while (times[i + 1] <= t) ++i;
  if (times[i] == static_cast<float>(t)) return quat_at(q, i);
  const float u = static_cast<float>((t - times[i]) / (times[i + 1] - times[i]));
  return glm::slerp(quat_at(q, i), quat_at(q, i + 1), u);
}

float angle_between(glm::quat a, glm::quat b) {
  const float d = std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))));
  return 2.0f * std::acos(d);
}

class GltfExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scores_ = new std::vector<std::unique_ptr<testing::Compiled>>(testing::all_scores());
  }
  static void TearDownTestSuite() { delete scores_; }
  static const testing::Compiled& duet() {
    for (const auto& s : *scores_)
      if (s->file.find("duet.bmn") != std::string::npos) return *s;
    ADD_FAILURE() << "tests/engine/exports/data/duet.bmn is missing";
    return *scores_->front();
  }
  static std::vector<std::unique_ptr<testing::Compiled>>* scores_;
};
std::vector<std::unique_ptr<testing::Compiled>>* GltfExportTest::scores_ = nullptr;

TEST_F(GltfExportTest, FindsTheTestScores) { ASSERT_GE(scores_->size(), 2u); }

// The animation a dancer's own channels are in: the first for a solo, 1 + d for an ensemble.
std::size_t own_animation(const tinygltf::Model& m, std::size_t d) {
  return m.animations.size() == 1 ? 0 : 1 + d;
}

TEST_F(GltfExportTest, FirstAnimationHoldsEveryDancerThenOnePerDancer) {
  for (const auto& s : *scores_) {
    const tinygltf::Model m = round_trip(export_glb(s->motion));
    const std::size_t n = s->motion.dancer_count();
    ASSERT_EQ(m.animations.size(), n == 1 ? 1u : 1 + n) << s->file;
    ASSERT_EQ(m.skins.size(), n) << s->file;
    EXPECT_EQ(m.animations[0].name, n == 1 ? s->motion.dancer(0).id : "all dancers");
    // what Blender makes the active action of every armature: every dancer's channels
    EXPECT_EQ(m.animations[0].channels.size(), n * (kJointCount + 1)) << s->file;
    for (std::size_t d = 0; d < n; ++d) {
      EXPECT_EQ(m.animations[own_animation(m, d)].name, s->motion.dancer(d).id);
      EXPECT_EQ(m.nodes[root_node(d)].name, "dancer " + s->motion.dancer(d).id);
      EXPECT_EQ(m.nodes[mesh_node(d)].name, "dancer " + s->motion.dancer(d).id + " mesh");
    }
    EXPECT_EQ(m.nodes.size(), n * kNodesPerDancer);
  }
  EXPECT_EQ(duet().motion.dancer_count(), 2u);
}

TEST_F(GltfExportTest, EachDancerHasItsOwnRootSkeletonAndSkinnedInstance) {
  const auto& s = duet();
  const tinygltf::Model m = round_trip(export_glb(s.motion));
  std::set<int> scene_roots(m.scenes[0].nodes.begin(), m.scenes[0].nodes.end());
  EXPECT_EQ(scene_roots.size(), 2 * s.motion.dancer_count());
  std::set<int> all_joints;
  for (std::size_t d = 0; d < s.motion.dancer_count(); ++d) {
    const std::string id = s.motion.dancer(d).id;
    const tinygltf::Node& root = m.nodes[root_node(d)];
    EXPECT_TRUE(scene_roots.count(root_node(d)));
    EXPECT_EQ(root.children, std::vector<int>{joint_node(d, JointId::hips)});
    EXPECT_TRUE(root.translation.empty() && root.rotation.empty() && root.matrix.empty());
    EXPECT_LT(root.mesh, 0);
    const tinygltf::Node& mn = m.nodes[mesh_node(d)];
    ASSERT_GE(mn.skin, 0);
    ASSERT_GE(mn.mesh, 0);
    EXPECT_TRUE(mn.translation.empty() && mn.rotation.empty() && mn.matrix.empty());
    EXPECT_TRUE(scene_roots.count(mesh_node(d)));  // a skinned mesh's node at the scene root
    EXPECT_FALSE(scene_roots.count(joint_node(d, JointId::hips)));
    const tinygltf::Skin& skin = m.skins[static_cast<std::size_t>(mn.skin)];
    EXPECT_EQ(skin.skeleton, joint_node(d, JointId::hips));
    ASSERT_EQ(skin.joints.size(), kJointCount);
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const auto jid = static_cast<JointId>(j);
      EXPECT_EQ(skin.joints[j], joint_node(d, jid));
      EXPECT_TRUE(all_joints.insert(skin.joints[j]).second) << "joint node shared by two skins";
      const tinygltf::Node& jn = m.nodes[joint_node(d, jid)];
      EXPECT_EQ(jn.name, id + "_" + std::string(skeleton::name(jid)));
      const auto p = skeleton::parent(jid);
      if (p != skeleton::kNoParent) {
        const auto& kids = m.nodes[joint_node(d, static_cast<JointId>(p))].children;
        EXPECT_NE(std::find(kids.begin(), kids.end(), joint_node(d, jid)), kids.end());
      }
    }
  }
  std::set<std::string> names;
  for (const auto& n : m.nodes) EXPECT_TRUE(names.insert(n.name).second) << n.name << " twice";
  // Distinct mesh entries (Blender: one mesh object per armature) over the same vertex data.
  ASSERT_EQ(m.meshes.size(), 2u);
  EXPECT_EQ(m.meshes[0].primitives[0].attributes.at("POSITION"),
            m.meshes[1].primitives[0].attributes.at("POSITION"));
  const auto& extras = m.scenes[0].extras.Get("dancers");
  ASSERT_TRUE(extras.IsArray());
  ASSERT_EQ(extras.ArrayLen(), 2u);
  EXPECT_EQ(extras.Get(1).Get("id").Get<std::string>(), "D");
  EXPECT_EQ(extras.Get(1).Get("root").Get<int>(), root_node(1));
  EXPECT_EQ(extras.Get(1).Get("hips").Get<int>(), joint_node(1, JointId::hips));
  EXPECT_EQ(extras.Get(1).Get("animation").Get<int>(), 2);
  // the bone map names slot 0's joints
  const auto& hips = m.scenes[0].extras.Get("humanoid").Get("humanBones").Get("hips");
  EXPECT_EQ(hips.Get("node").Get<int>(), joint_node(0, JointId::hips));
}

TEST_F(GltfExportTest, ASoloKeepsTheVrmNames) {
  const auto c = testing::compile_file("tests/engine/exports/data/solo.bmn");
  ASSERT_TRUE(c);
  const tinygltf::Model m = round_trip(export_glb(c->motion));
  for (std::size_t j = 0; j < kJointCount; ++j)
    EXPECT_EQ(m.nodes[joint_node(0, static_cast<JointId>(j))].name,
              skeleton::name(static_cast<JointId>(j)));
}

// One exported dancer: a VRM 1.0 model (VRMC_vrm with every bone and a licence); several: not.
TEST_F(GltfExportTest, AOneDancerExportCarriesVrmcVrm) {
  const auto& s = duet();
  GltfExportOptions o;
  o.dancers = {1};
  const tinygltf::Model m = round_trip(export_glb(s.motion, o));
  ASSERT_EQ(m.extensionsUsed, std::vector<std::string>{"VRMC_vrm"});
  ASSERT_TRUE(m.extensions.count("VRMC_vrm"));
  const tinygltf::Value& vrm = m.extensions.at("VRMC_vrm");
  EXPECT_EQ(vrm.Get("specVersion").Get<std::string>(), "1.0");
  const tinygltf::Value& meta = vrm.Get("meta");
  EXPECT_FALSE(meta.Get("name").Get<std::string>().empty());
  EXPECT_GE(meta.Get("authors").ArrayLen(), 1u);
  EXPECT_EQ(meta.Get("licenseUrl").Get<std::string>(), "https://vrm.dev/licenses/1.0/");
  const tinygltf::Value& bones = vrm.Get("humanoid").Get("humanBones");
  ASSERT_EQ(bones.Keys().size(), kJointCount);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const auto id = static_cast<JointId>(j);
    EXPECT_EQ(bones.Get(std::string(skeleton::name(id))).Get("node").GetNumberAsInt(),
              joint_node(0, id));
  }
  const tinygltf::Model both = round_trip(export_glb(s.motion));
  EXPECT_TRUE(both.extensionsUsed.empty());
  EXPECT_FALSE(both.extensions.count("VRMC_vrm"));
}

TEST_F(GltfExportTest, ChannelsTargetTheRightNodes) {
  const auto& s = duet();
  const tinygltf::Model m = round_trip(export_glb(s.motion));
  for (std::size_t d = 0; d < s.motion.dancer_count(); ++d) {
    const tinygltf::Animation& a = m.animations[own_animation(m, d)];
    ASSERT_EQ(a.channels.size(), kJointCount + 1);
    std::set<int> rotated;
    int translated = 0;
    for (const auto& c : a.channels) {
      EXPECT_GE(c.target_node, joint_node(d, JointId::hips));
      EXPECT_LT(c.target_node, joint_node(d, JointId::hips) + static_cast<int>(kJointCount));
      const tinygltf::AnimationSampler& smp = a.samplers.at(static_cast<std::size_t>(c.sampler));
      EXPECT_EQ(smp.interpolation, "LINEAR");
      if (c.target_path == "rotation") {
        EXPECT_TRUE(rotated.insert(c.target_node).second);
        EXPECT_EQ(m.accessors[static_cast<std::size_t>(smp.output)].type, TINYGLTF_TYPE_VEC4);
      } else {
        EXPECT_EQ(c.target_path, "translation");
        EXPECT_EQ(c.target_node, joint_node(d, JointId::hips));
        EXPECT_EQ(m.accessors[static_cast<std::size_t>(smp.output)].type, TINYGLTF_TYPE_VEC3);
        ++translated;
      }
    }
    EXPECT_EQ(rotated.size(), kJointCount);
    EXPECT_EQ(translated, 1);
  }
  // the first animation holds each dancer's channels with the same accessors
  std::set<std::pair<int, std::string>> targets;
  for (const auto& c : m.animations[0].channels) {
    EXPECT_TRUE(targets.insert({c.target_node, c.target_path}).second);
    const int out = m.animations[0].samplers[static_cast<std::size_t>(c.sampler)].output;
    bool found = false;
    for (std::size_t d = 0; d < s.motion.dancer_count(); ++d)
      for (const auto& oc : m.animations[1 + d].channels)
        if (oc.target_node == c.target_node && oc.target_path == c.target_path)
          found = m.animations[1 + d].samplers[static_cast<std::size_t>(oc.sampler)].output == out;
    EXPECT_TRUE(found) << c.target_node << " " << c.target_path;
  }
}

TEST_F(GltfExportTest, KeysLieOnTheFrameGrid) {
  for (const auto& s : *scores_) {
    for (double fps : {24.0, 30.0}) {
      GltfExportOptions o;
      o.fps = fps;
      const tinygltf::Model m = round_trip(export_glb(s->motion, o));
      const std::size_t last = static_cast<std::size_t>(std::ceil(s->motion.duration() * fps - 1e-9));
      for (const auto& a : m.animations) {
        const int input = a.samplers[0].input;
        for (const auto& smp : a.samplers) EXPECT_EQ(smp.input, input);  // one time axis
        const std::vector<float> t = floats(m, input);
        ASSERT_EQ(t.size(), last + 1) << s->file << " at " << fps;
        for (std::size_t i = 0; i < t.size(); ++i)
          ASSERT_EQ(t[i], static_cast<float>(static_cast<double>(i) / fps)) << s->file << " " << i;
        EXPECT_GE(static_cast<double>(t.back()), s->motion.duration() - 1e-6);
        EXPECT_LT(static_cast<double>(t.back()), s->motion.duration() + 1.0 / fps);
        const auto& acc = m.accessors[static_cast<std::size_t>(input)];
        ASSERT_EQ(acc.minValues.size(), 1u);
        EXPECT_EQ(acc.minValues[0], 0.0);
        EXPECT_FLOAT_EQ(static_cast<float>(acc.maxValues[0]), t.back());
      }
    }
  }
}

// The key poses' exact times as markers, with the frame range a Blender user sets.
TEST_F(GltfExportTest, KeyPoseTimesAreMarkers) {
  const auto& s = duet();
  GltfExportOptions o;
  o.fps = 24;
  const tinygltf::Model m = round_trip(export_glb(s.motion, o));
  const std::size_t last = static_cast<std::size_t>(std::ceil(s.motion.duration() * 24 - 1e-9));
  auto check = [&](const tinygltf::Value& ex, const std::vector<std::size_t>& dancers) {
    ASSERT_TRUE(ex.IsObject());
    EXPECT_EQ(ex.Get("fps").GetNumberAsDouble(), 24.0);
    EXPECT_EQ(ex.Get("frame_start").GetNumberAsInt(), 0);
    EXPECT_EQ(ex.Get("frame_end").GetNumberAsInt(), static_cast<int>(last));
    EXPECT_DOUBLE_EQ(ex.Get("duration").GetNumberAsDouble(), s.motion.duration());
    const auto& markers = ex.Get("markers");
    std::size_t keys = 0;
    for (std::size_t d : dancers) keys += s.motion.dancer(d).keys.size();
    ASSERT_EQ(markers.ArrayLen(), keys);
    double prev = -1.0;
    for (std::size_t i = 0; i < markers.ArrayLen(); ++i) {
      const auto& mk = markers.Get(static_cast<int>(i));
      const double t = mk.Get("time").GetNumberAsDouble();
      EXPECT_GE(t, prev);
      prev = t;
      EXPECT_DOUBLE_EQ(mk.Get("frame").GetNumberAsDouble(), t * 24.0);
      const std::string who = mk.Get("dancer").Get<std::string>();
      bool found = false;
      for (std::size_t d : dancers)
        for (const auto& k : s.motion.dancer(d).keys)
          found = found || (s.motion.dancer(d).id == who && k.time == t &&
                            static_cast<int>(k.bar) == mk.Get("bar").GetNumberAsInt() &&
                            k.count == mk.Get("count").GetNumberAsDouble());
      EXPECT_TRUE(found) << who << " at " << t;
    }
  };
  check(m.scenes[0].extras, {0, 1});
  check(m.animations[0].extras, {0, 1});
  check(m.animations[1].extras, {0});
  check(m.animations[2].extras, {1});
}

TEST_F(GltfExportTest, RotationsAreUnitAndSignContinuous) {
  for (const auto& s : *scores_) {
    const tinygltf::Model m = round_trip(export_glb(s->motion));
    for (const auto& a : m.animations) {
      for (const auto& c : a.channels) {
        if (c.target_path != "rotation") continue;
        const std::vector<float> q =
            floats(m, a.samplers[static_cast<std::size_t>(c.sampler)].output);
        for (std::size_t i = 0; i < q.size() / 4; ++i) {
          const glm::quat v = quat_at(q, i);
          ASSERT_NEAR(glm::length(v), 1.0f, 1e-6f);
          if (i == 0) {
            EXPECT_GE(v.w, 0.0f);
          } else {
            EXPECT_GE(glm::dot(v, quat_at(q, i - 1)), 0.0f);
          }
        }
      }
    }
  }
}

// The decoded animation reproduces Motion::sample at every frame, and between frames is the
// linear interpolation of its neighbours.
TEST_F(GltfExportTest, DecodedPosesEqualTheSampledMotion) {
  for (const auto& s : *scores_) {
    const motion::Motion& mo = s->motion;
    const tinygltf::Model m = round_trip(export_glb(mo));
    for (std::size_t d = 0; d < mo.dancer_count(); ++d) {
      const auto& a = m.animations[own_animation(m, d)];
      std::vector<float> t;
      std::array<std::vector<float>, kJointCount> rot;
      std::vector<float> root;
      for (const auto& c : a.channels) {
        const auto& smp = a.samplers[static_cast<std::size_t>(c.sampler)];
        t = floats(m, smp.input);
        const int j = c.target_node - joint_node(d, JointId::hips);
        if (c.target_path == "rotation")
          rot[static_cast<std::size_t>(j)] = floats(m, smp.output);
        else
          root = floats(m, smp.output);
      }
      const std::vector<double> times = sample_times(mo, 30.0);
      ASSERT_EQ(times.size(), t.size());
      std::array<glm::quat, kJointCount> local{};
      for (std::size_t i = 0; i < times.size(); ++i) {
        glm::vec3 r;
        mo.sample(d, times[i], {}, local, r);
        for (std::size_t j = 0; j < kJointCount; ++j) {
          const glm::quat g = quat_at(rot[j], i);
          glm::quat e = glm::normalize(local[j]);
          if (glm::dot(e, g) < 0.0f) e = -e;
          for (int c = 0; c < 4; ++c)
            ASSERT_NEAR(g[c], e[c], 1e-5f)
                << s->file << " dancer " << d << " joint "
                << skeleton::name(static_cast<JointId>(j)) << " frame " << i;
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(root[i * 3 + c], r[c], 1e-5f);
      }
      // halfway between two frames: the slerp of the two
      if (t.size() > 2) {
        const double mid = 0.5 * (times[1] + times[2]);
        const glm::quat g = evaluate(t, rot[1], mid);
        EXPECT_LT(angle_between(g, glm::slerp(quat_at(rot[1], 1), quat_at(rot[1], 2), 0.5f)), 1e-4f);
      }
    }
  }
}

TEST_F(GltfExportTest, DancerSelectionAndEffortOverride) {
  const auto& s = duet();
  GltfExportOptions o;
  o.dancers = {1};
  o.fps = 12;
  o.effort.time = 1.0f;
  const tinygltf::Model m = round_trip(export_glb(s.motion, o));
  ASSERT_EQ(m.animations.size(), 1u);
  EXPECT_EQ(m.animations[0].name, "D");
  ASSERT_EQ(m.skins.size(), 1u);
  EXPECT_EQ(m.nodes[joint_node(0, JointId::hips)].name, "hips");  // one dancer: plain names
  const auto& a = m.animations[0];
  const std::vector<float> t = floats(m, a.samplers[0].input);
  EXPECT_EQ(t.size(), static_cast<std::size_t>(std::ceil(s.motion.duration() * 12.0 - 1e-9)) + 1);
  // channel 1 is joint 0 (hips) rotation: compare one mid-motion keyframe with the override
  const auto& c = a.channels[1];
  ASSERT_EQ(c.target_path, "rotation");
  const std::vector<float> q = floats(m, a.samplers[static_cast<std::size_t>(c.sampler)].output);
  const std::size_t i = t.size() / 2;
  std::array<glm::quat, kJointCount> local{};
  glm::vec3 r;
  s.motion.sample(1, t[i], o.effort, local, r);
  EXPECT_LT(angle_between(quat_at(q, i), local[0]), 1e-3f);
}

TEST(SampleTimes, TheFrameGridFromZeroToTheFirstFrameAtOrPastTheEnd) {
  const auto c = testing::compile_file("tests/engine/exports/data/solo.bmn");
  ASSERT_TRUE(c);
  const auto t = sample_times(c->motion, 30.0);
  ASSERT_GE(t.size(), 2u);
  EXPECT_EQ(t.front(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_EQ(t[i], static_cast<double>(i) / 30.0);
  EXPECT_GE(t.back(), c->motion.duration() - 1e-9);
  EXPECT_LT(t[t.size() - 2], c->motion.duration());
}

}  // namespace
}  // namespace engine::exports
