#include "engine/skeleton/gltf_loader.hpp"

#include <unistd.h>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace engine::skeleton {
namespace {

using J = JointId;
constexpr float kMm = 1e-3f;
const glm::quat kIdentity(1.0f, 0.0f, 0.0f, 0.0f);

// ---- Building test rigs with tinygltf -------------------------------------------------------

enum class Naming { vrm, mixamo, opaque };  // opaque: "bone_<n>", found only via an extension
enum class Extension { none, vrm1, vrm0 };

struct Rig {
  Naming naming = Naming::vrm;
  std::string mixamo_prefix = "mixamorig:";
  Extension extension = Extension::none;
  float scale = 1.0f;           // the dancer's size relative to default_dancer()
  float armature_scale = 1.0f;  // scale on the armature node; translations are divided by it
  glm::quat armature_rotation = kIdentity;
  bool rotate_bones = false;  // non-identity bind rotations on every bone
  std::vector<J> omit;        // bones the rig does not have
  enum class Mesh { none, box, skinned } mesh = Mesh::box;
};

struct Builder {
  tinygltf::Model model;
  std::vector<unsigned char>& data() { return model.buffers[0].data; }

  int add_accessor(const void* bytes, std::size_t size, std::size_t count, int component,
                   int type) {
    while (data().size() % 4) data().push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = data().size();
    bv.byteLength = size;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data().insert(data().end(), p, p + size);
    model.bufferViews.push_back(bv);
    tinygltf::Accessor a;
    a.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
    a.componentType = component;
    a.type = type;
    a.count = count;
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }
};

std::string node_name(const Rig& rig, J j, std::size_t n) {
  switch (rig.naming) {
    case Naming::vrm:
      return std::string(name(j));
    case Naming::opaque:
      return "bone_" + std::to_string(n);
    case Naming::mixamo:
      break;
  }
  static const std::map<J, std::string> kCentre = {{J::hips, "Hips"},
                                                   {J::spine, "Spine"},
                                                   {J::chest, "Spine2"},
                                                   {J::neck, "Neck"},
                                                   {J::head, "Head"}};
  if (auto it = kCentre.find(j); it != kCentre.end()) return rig.mixamo_prefix + it->second;
  std::string n_(name(j));
  const bool left = n_.rfind("left", 0) == 0;
  std::string rest = n_.substr(left ? 4 : 5);
  static const std::map<std::string, std::string> kSided = {{"Shoulder", "Shoulder"},
                                                            {"UpperArm", "Arm"},
                                                            {"LowerArm", "ForeArm"},
                                                            {"Hand", "Hand"},
                                                            {"UpperLeg", "UpLeg"},
                                                            {"LowerLeg", "Leg"},
                                                            {"Foot", "Foot"},
                                                            {"Toes", "ToeBase"},
                                                            {"ThumbMetacarpal", "HandThumb1"},
                                                            {"ThumbProximal", "HandThumb2"},
                                                            {"ThumbDistal", "HandThumb3"},
                                                            {"IndexProximal", "HandIndex1"},
                                                            {"IndexIntermediate", "HandIndex2"},
                                                            {"IndexDistal", "HandIndex3"},
                                                            {"MiddleProximal", "HandMiddle1"},
                                                            {"MiddleIntermediate", "HandMiddle2"},
                                                            {"MiddleDistal", "HandMiddle3"},
                                                            {"RingProximal", "HandRing1"},
                                                            {"RingIntermediate", "HandRing2"},
                                                            {"RingDistal", "HandRing3"},
                                                            {"LittleProximal", "HandPinky1"},
                                                            {"LittleIntermediate", "HandPinky2"},
                                                            {"LittleDistal", "HandPinky3"}};
  return rig.mixamo_prefix + (left ? "Left" : "Right") + kSided.at(rest);
}

// A rig with the default dancer's joint positions times rig.scale, as nodes under an armature.
tinygltf::Model make_rig(const Rig& rig) {
  const Skeleton d = default_dancer();
  const auto rest = rest_positions(d);
  Builder b;
  b.model.asset.version = "2.0";
  b.model.buffers.resize(1);

  tinygltf::Node armature;
  armature.name = "Armature";
  armature.scale = {rig.armature_scale, rig.armature_scale, rig.armature_scale};
  const glm::quat& ar = rig.armature_rotation;
  armature.rotation = {ar.x, ar.y, ar.z, ar.w};
  b.model.nodes.push_back(armature);
  const float a = rig.armature_scale;

  std::array<int, kJointCount> node{};
  node.fill(-1);
  std::array<glm::quat, kJointCount> world_rot{};
  std::vector<glm::mat4> node_world(1, glm::mat4(1.0f));  // armature space, scale excluded
  auto is_omitted = [&](J j) {
    return std::find(rig.omit.begin(), rig.omit.end(), j) != rig.omit.end();
  };
  auto add_child = [&](int parent_node, glm::quat parent_rot, glm::vec3 parent_pos, glm::vec3 pos,
                       glm::quat rot, const std::string& nm) {
    tinygltf::Node n;
    n.name = nm;
    const glm::vec3 t = glm::inverse(parent_rot) * (pos - parent_pos) / a;
    n.translation = {t.x, t.y, t.z};
    if (rot != kIdentity) n.rotation = {rot.x, rot.y, rot.z, rot.w};
    b.model.nodes.push_back(n);
    const int idx = static_cast<int>(b.model.nodes.size()) - 1;
    b.model.nodes[parent_node].children.push_back(idx);
    return idx;
  };

  for (std::size_t i = 0; i < kJointCount; ++i) {
    const J j = static_cast<J>(i);
    if (is_omitted(j)) continue;
    // Nearest present ancestor.
    std::int8_t p = parent(j);
    while (p != kNoParent && node[static_cast<std::size_t>(p)] < 0) p = parent(static_cast<J>(p));
    const int parent_node = p == kNoParent ? 0 : node[static_cast<std::size_t>(p)];
    const glm::quat parent_rot =
        p == kNoParent ? kIdentity : world_rot[static_cast<std::size_t>(p)];
    const glm::vec3 parent_pos = p == kNoParent ? glm::vec3(0.0f) : rig.scale * rest[p];
    const glm::quat local =
        rig.rotate_bones
            ? glm::angleAxis(0.2f + 0.05f * static_cast<float>(i),
                             glm::normalize(glm::vec3(1.0f, static_cast<float>(i % 3), 2.0f)))
            : kIdentity;
    // Mixamo's Spine1 between spine and chest.
    if (rig.naming == Naming::mixamo && j == J::chest) {
      const glm::vec3 mid = rig.scale * 0.5f * (rest[index(J::spine)] + rest[index(J::chest)]);
      const glm::quat r1 = parent_rot * glm::angleAxis(0.1f, glm::vec3(0.0f, 0.0f, 1.0f));
      const int s1 = add_child(parent_node, parent_rot, parent_pos, mid,
                               rig.rotate_bones ? glm::inverse(parent_rot) * r1 : kIdentity,
                               rig.mixamo_prefix + "Spine1");
      const glm::quat s1_rot = rig.rotate_bones ? r1 : kIdentity;
      node[i] = add_child(s1, s1_rot, mid, rig.scale * rest[i], local,
                          node_name(rig, j, b.model.nodes.size()));
      world_rot[i] = s1_rot * local;
      continue;
    }
    node[i] = add_child(parent_node, parent_rot, parent_pos, rig.scale * rest[i], local,
                        node_name(rig, j, b.model.nodes.size()));
    world_rot[i] = parent_rot * local;
  }
  // Leaf "end" nodes at the head top, toe tips and finger tips.
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (node[i] < 0 || glm::length(d.tip[i]) == 0.0f) continue;
    add_child(node[i], world_rot[i], rig.scale * rest[i], rig.scale * (rest[i] + d.tip[i]),
              kIdentity, node_name(rig, static_cast<J>(i), 0) + "_End");
  }

  b.model.scenes.resize(1);
  b.model.scenes[0].nodes = {0};
  b.model.defaultScene = 0;

  // World (armature space, before its scale) of each joint: rotation world_rot, position rest*s.
  auto joint_world = [&](std::size_t i) {
    return glm::translate(glm::mat4(1.0f), rig.scale * rest[i]) * glm::mat4_cast(world_rot[i]);
  };

  if (rig.mesh == Rig::Mesh::box) {
    // An unskinned box from the floor to the top of the head, 0.2 m wide and deep.
    std::vector<float> pos;
    for (int k = 0; k < 8; ++k) {
      pos.push_back(rig.scale * ((k & 1) ? 0.1f : -0.1f) / a);
      pos.push_back(rig.scale * ((k & 2) ? 1.68f : 0.0f) / a);
      pos.push_back(rig.scale * ((k & 4) ? 0.1f : -0.1f) / a);
    }
    const int acc = b.add_accessor(pos.data(), pos.size() * 4, 8, TINYGLTF_COMPONENT_TYPE_FLOAT,
                                   TINYGLTF_TYPE_VEC3);
    b.model.accessors[acc].minValues = {-0.1 * rig.scale / a, 0.0, -0.1 * rig.scale / a};
    b.model.accessors[acc].maxValues = {0.1 * rig.scale / a, 1.68 * rig.scale / a,
                                        0.1 * rig.scale / a};
    tinygltf::Mesh mesh;
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = acc;
    prim.mode = TINYGLTF_MODE_POINTS;
    mesh.primitives.push_back(prim);
    b.model.meshes.push_back(mesh);
    tinygltf::Node mn;
    mn.name = "Body";
    mn.mesh = 0;
    b.model.nodes.push_back(mn);
    b.model.nodes[0].children.push_back(static_cast<int>(b.model.nodes.size()) - 1);
  } else if (rig.mesh == Rig::Mesh::skinned) {
    // Skinned soles (heel, ball sides, toe tip) on each foot and a head-top vertex, in the mesh
    // node's space (the mesh node hangs under the armature, so coordinates are in its units).
    struct V {
      glm::vec3 p;
      J joint;
    };
    std::vector<V> vs;
    for (Side side : {Side::left, Side::right}) {
      const LegJoints l = leg(side);
      const glm::vec3 ankle = rest[index(l.foot)];
      const glm::vec3 ball = rest[index(l.toes)];
      const glm::vec3 heel = ankle + (side == Side::left ? d.left_heel : d.right_heel);
      vs.push_back({heel, l.foot});
      vs.push_back({glm::vec3(ball.x + d.foot_half_width, 0.0f, ball.z), l.foot});
      vs.push_back({glm::vec3(ball.x - d.foot_half_width, 0.0f, ball.z), l.foot});
    }
    vs.push_back({rest[index(J::head)] + d.tip[index(J::head)], J::head});
    std::vector<float> pos, wts;
    std::vector<std::uint8_t> jts;
    tinygltf::Skin skin;
    std::map<J, int> slot;
    for (const V& v : vs) {
      const glm::vec3 p = rig.scale * v.p / a;
      pos.insert(pos.end(), {p.x, p.y, p.z});
      if (!slot.count(v.joint)) {
        slot[v.joint] = static_cast<int>(skin.joints.size());
        skin.joints.push_back(node[index(v.joint)]);
      }
      jts.insert(jts.end(), {static_cast<std::uint8_t>(slot[v.joint]), 0, 0, 0});
      wts.insert(wts.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
    std::vector<float> ibm;
    for (int jn : skin.joints) {
      std::size_t ji = 0;
      while (node[ji] != jn) ++ji;
      // Joint world (with the armature's scale) inverted, times the mesh node's world (the
      // armature's scale too: the mesh node is its child).
      const glm::mat4 sc = glm::scale(glm::mat4(1.0f), glm::vec3(a));
      const glm::mat4 jw = sc * glm::translate(glm::mat4(1.0f), rest[ji] * rig.scale / a) *
                           glm::mat4_cast(world_rot[ji]);
      const glm::mat4 m = glm::inverse(jw) * sc;
      ibm.insert(ibm.end(), glm::value_ptr(m), glm::value_ptr(m) + 16);
      (void)joint_world;
    }
    const std::size_t n = vs.size();
    tinygltf::Primitive prim;
    prim.attributes["POSITION"] = b.add_accessor(pos.data(), pos.size() * 4, n,
                                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
    prim.attributes["JOINTS_0"] = b.add_accessor(
        jts.data(), jts.size(), n, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_TYPE_VEC4);
    prim.attributes["WEIGHTS_0"] = b.add_accessor(
        wts.data(), wts.size() * 4, n, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4);
    prim.mode = TINYGLTF_MODE_POINTS;
    skin.inverseBindMatrices = b.add_accessor(ibm.data(), ibm.size() * 4, skin.joints.size(),
                                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4);
    b.model.skins.push_back(skin);
    tinygltf::Mesh mesh;
    mesh.primitives.push_back(prim);
    b.model.meshes.push_back(mesh);
    tinygltf::Node mn;
    mn.name = "Body";
    mn.mesh = 0;
    mn.skin = 0;
    b.model.nodes.push_back(mn);
    b.model.nodes[0].children.push_back(static_cast<int>(b.model.nodes.size()) - 1);
  }
  if (b.data().empty()) b.data().resize(4);  // a buffer may not be empty

  if (rig.extension == Extension::vrm1) {
    tinygltf::Value::Object bones;
    for (std::size_t i = 0; i < kJointCount; ++i) {
      if (node[i] < 0) continue;
      tinygltf::Value::Object bone;
      bone["node"] = tinygltf::Value(node[i]);
      bones[std::string(name(static_cast<J>(i)))] = tinygltf::Value(bone);
    }
    tinygltf::Value::Object humanoid;
    humanoid["humanBones"] = tinygltf::Value(bones);
    tinygltf::Value::Object vrm;
    vrm["specVersion"] = tinygltf::Value(std::string("1.0"));
    vrm["humanoid"] = tinygltf::Value(humanoid);
    b.model.extensions["VRMC_vrm"] = tinygltf::Value(vrm);
    b.model.extensionsUsed.push_back("VRMC_vrm");
  } else if (rig.extension == Extension::vrm0) {
    tinygltf::Value::Array bones;
    for (std::size_t i = 0; i < kJointCount; ++i) {
      if (node[i] < 0) continue;
      std::string n(name(static_cast<J>(i)));
      // VRM 0.x thumb names.
      for (std::string side : {"left", "right"}) {
        if (n == side + "ThumbProximal") n = side + "ThumbIntermediate";
        if (n == side + "ThumbMetacarpal") n = side + "ThumbProximal";
      }
      tinygltf::Value::Object bone;
      bone["bone"] = tinygltf::Value(n);
      bone["node"] = tinygltf::Value(node[i]);
      bones.push_back(tinygltf::Value(bone));
    }
    tinygltf::Value::Object humanoid;
    humanoid["humanBones"] = tinygltf::Value(bones);
    tinygltf::Value::Object vrm;
    vrm["humanoid"] = tinygltf::Value(humanoid);
    b.model.extensions["VRM"] = tinygltf::Value(vrm);
    b.model.extensionsUsed.push_back("VRM");
  }
  return b.model;
}

class GltfLoaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("arabesque_gltf_loader_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string write(const tinygltf::Model& m, const std::string& file) {
    const std::string path = (dir_ / file).string();
    tinygltf::TinyGLTF io;
    const bool glb = file.size() > 4 && file.substr(file.size() - 4) == ".glb";
    EXPECT_TRUE(io.WriteGltfSceneToFile(&m, path, true, true, !glb, glb)) << path;
    return path;
  }

  LoadResult load(const Rig& rig, const std::string& file = "rig.glb") {
    return load_gltf(write(make_rig(rig), file));
  }

  std::filesystem::path dir_;
};

void expect_near(glm::vec3 a, glm::vec3 b, float tol, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, tol) << what;
  EXPECT_NEAR(a.y, b.y, tol) << what;
  EXPECT_NEAR(a.z, b.z, tol) << what;
}

// Every present joint's offset and tip, the heels and the measures equal the default dancer's
// times `scale`.
void expect_default_dancer(const LoadResult& r, float scale = 1.0f) {
  ASSERT_TRUE(r.ok()) << r.error;
  const Skeleton& s = *r.skeleton;
  const Skeleton d = default_dancer();
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (!s.present[i]) continue;
    const std::string n(name(static_cast<J>(i)));
    expect_near(s.offset[i], scale * d.offset[i], kMm, n + " offset");
    expect_near(s.tip[i], scale * d.tip[i], kMm, n + " tip");
  }
  expect_near(s.left_heel, scale * d.left_heel, kMm, "left heel");
  expect_near(s.right_heel, scale * d.right_heel, kMm, "right heel");
  EXPECT_NEAR(s.foot_half_width, scale * d.foot_half_width, kMm);
  const Measures m = measure(s);
  const Measures md = measure(d);
  for (int k = 1; k <= 6; ++k) EXPECT_NEAR(m.stave[k], scale * md.stave[k], kMm) << "stave " << k;
  EXPECT_NEAR(m.height, scale * md.height, kMm);
  EXPECT_NEAR(m.left_arm.reach(), scale * md.left_arm.reach(), kMm);
  EXPECT_NEAR(m.right_leg.reach(), scale * md.right_leg.reach(), kMm);
  EXPECT_NEAR(m.left_arm.lateral_reach, scale * md.left_arm.lateral_reach, kMm);
  EXPECT_NEAR(m.foot.ankle_height, scale * md.foot.ankle_height, kMm);
  EXPECT_NEAR(m.foot.length(), scale * md.foot.length(), kMm);
  EXPECT_NEAR(m.hand_length, scale * md.hand_length, kMm);
}

TEST_F(GltfLoaderTest, VrmNamedTPoseRig) {
  const LoadResult r = load(Rig{}, "rig.gltf");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mapping, BoneMapping::vrm_names);
  EXPECT_EQ(r.yaw_correction_deg, 0.0f);
  expect_default_dancer(r);
  const Skeleton& s = *r.skeleton;
  EXPECT_EQ(s.source, "rig.gltf");
  for (std::size_t i = 0; i < kJointCount; ++i) {
    EXPECT_TRUE(s.present[i]) << name(static_cast<J>(i));
    EXPECT_GE(r.node[i], 0);
    EXPECT_NEAR(s.bind_rotation[i].w, 1.0f, 1e-6f);
  }
  // Exact numbers, not only agreement with the default dancer.
  EXPECT_NEAR(s.offset[index(J::hips)].y, 0.95f, kMm);
  EXPECT_NEAR(measure(s).stave[5], 1.68f, kMm);
}

TEST_F(GltfLoaderTest, ScaledRigScalesTheStaves) {
  Rig rig;
  rig.scale = 1.1f;
  const LoadResult r = load(rig, "tall.glb");
  expect_default_dancer(r, 1.1f);
  const Measures m = measure(*r.skeleton);
  const Measures md = measure(default_dancer());
  for (int k = 2; k <= 6; ++k) EXPECT_NEAR(m.stave[k], 1.1f * md.stave[k], kMm);
}

TEST_F(GltfLoaderTest, MixamoRigWithArmatureScaleAndBindRotations) {
  Rig rig;
  rig.naming = Naming::mixamo;
  rig.armature_scale = 0.01f;  // translations in centimetres
  rig.rotate_bones = true;
  rig.mesh = Rig::Mesh::skinned;
  const LoadResult r = load(rig, "mixamo.glb");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mapping, BoneMapping::mixamo);
  expect_default_dancer(r);
  const Skeleton& s = *r.skeleton;
  for (std::size_t i = 0; i < kJointCount; ++i) EXPECT_TRUE(s.present[i]);
  // bind_rotation is the node's own local rotation.
  const glm::quat q3 = glm::angleAxis(0.2f + 0.05f * 3.0f, glm::normalize(glm::vec3(1, 0, 2)));
  EXPECT_NEAR(std::abs(glm::dot(s.bind_rotation[index(J::neck)], q3)), 1.0f, 1e-5f);
  EXPECT_LT(std::abs(s.bind_rotation[index(J::leftHand)].w), 0.9999f);
}

TEST_F(GltfLoaderTest, MixamoPrefixes) {
  for (const std::string prefix : {"mixamorig1:", "", "mixamorig_"}) {
    Rig rig;
    rig.naming = Naming::mixamo;
    rig.mixamo_prefix = prefix;
    const LoadResult r = load(rig);
    ASSERT_TRUE(r.ok()) << prefix << ": " << r.error;
    EXPECT_EQ(r.mapping, BoneMapping::mixamo) << prefix;
    expect_default_dancer(r);
  }
}

TEST_F(GltfLoaderTest, MixamoNameTable) {
  EXPECT_EQ(mixamo_bone("mixamorig:Hips"), J::hips);
  EXPECT_EQ(mixamo_bone("mixamorig:Spine"), J::spine);
  EXPECT_EQ(mixamo_bone("mixamorig:Spine1"), std::nullopt);
  EXPECT_EQ(mixamo_bone("mixamorig:Spine2"), J::chest);
  EXPECT_EQ(mixamo_bone("mixamorig:LeftArm"), J::leftUpperArm);
  EXPECT_EQ(mixamo_bone("mixamorig:RightForeArm"), J::rightLowerArm);
  EXPECT_EQ(mixamo_bone("mixamorig2:LeftUpLeg"), J::leftUpperLeg);
  EXPECT_EQ(mixamo_bone("LeftLeg"), J::leftLowerLeg);
  EXPECT_EQ(mixamo_bone("mixamorigRightToeBase"), J::rightToes);
  EXPECT_EQ(mixamo_bone("mixamorig:LeftHandThumb1"), J::leftThumbMetacarpal);
  EXPECT_EQ(mixamo_bone("mixamorig:LeftHandThumb3"), J::leftThumbDistal);
  EXPECT_EQ(mixamo_bone("mixamorig:RightHandPinky2"), J::rightLittleIntermediate);
  EXPECT_EQ(mixamo_bone("mixamorig:LeftHandIndex4"), std::nullopt);
  EXPECT_EQ(mixamo_bone("mixamorig:LeftToe_End"), std::nullopt);
  EXPECT_EQ(mixamo_bone("mixamorig:HeadTop_End"), std::nullopt);
}

TEST_F(GltfLoaderTest, RigFacingMinusZIsTurnedAround) {
  Rig rig;
  rig.armature_rotation = glm::angleAxis(glm::pi<float>(), glm::vec3(0, 1, 0));
  const LoadResult r = load(rig);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_NEAR(r.yaw_correction_deg, 180.0f, 0.01f);
  EXPECT_FALSE(r.warnings.empty());
  expect_default_dancer(r);
  EXPECT_GT(rest_positions(*r.skeleton)[index(J::leftHand)].x, 0.5f);  // left is +X again
}

TEST_F(GltfLoaderTest, VrmOneExtensionWithOpaqueNodeNames) {
  Rig rig;
  rig.naming = Naming::opaque;
  rig.extension = Extension::vrm1;
  const LoadResult r = load(rig);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mapping, BoneMapping::vrm1);
  expect_default_dancer(r);
}

TEST_F(GltfLoaderTest, VrmZeroExtensionRenamesThumbs) {
  Rig rig;
  rig.naming = Naming::opaque;
  rig.extension = Extension::vrm0;
  const LoadResult r = load(rig, "old.gltf");
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(r.mapping, BoneMapping::vrm0);
  expect_default_dancer(r);
  EXPECT_TRUE(r.skeleton->present[index(J::leftThumbMetacarpal)]);
}

TEST_F(GltfLoaderTest, OptionalBonesMayBeMissing) {
  Rig rig;
  rig.omit = {J::chest, J::neck, J::leftShoulder, J::rightShoulder, J::leftToes, J::rightToes};
  for (std::size_t i = index(J::leftThumbMetacarpal); i < kJointCount; ++i) {
    rig.omit.push_back(static_cast<J>(i));
  }
  const LoadResult r = load(rig);
  ASSERT_TRUE(r.ok()) << r.error;
  const Skeleton& s = *r.skeleton;
  for (J j : rig.omit) {
    EXPECT_FALSE(s.present[index(j)]) << name(j);
    EXPECT_EQ(r.node[index(j)], -1);
    if (j != J::leftToes && j != J::rightToes && j != J::leftMiddleDistal &&
        j != J::rightMiddleDistal) {
      EXPECT_EQ(glm::length(s.offset[index(j)]), 0.0f) << name(j);
    }
  }
  // The rest positions of present joints are unchanged: offsets bridge the missing ones.
  const auto rest = rest_positions(s);
  const auto rest_d = rest_positions(default_dancer());
  for (J j : {J::head, J::leftUpperArm, J::rightHand, J::leftFoot}) {
    expect_near(rest[index(j)], rest_d[index(j)], kMm, std::string(name(j)));
  }
  const Measures m = measure(s);
  const Measures md = measure(default_dancer());
  for (int k = 1; k <= 6; ++k) EXPECT_NEAR(m.stave[k], md.stave[k], kMm) << "stave " << k;
  EXPECT_GT(m.foot.length(), 0.15f);
  EXPECT_GT(m.hand_length, 0.1f);
}

TEST_F(GltfLoaderTest, MissingRequiredBoneIsAClearError) {
  Rig rig;
  rig.omit = {J::leftHand};
  const LoadResult r = load(rig, "handless.glb");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("handless.glb"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("leftHand"), std::string::npos) << r.error;
  EXPECT_EQ(r.error.find("rightHand"), std::string::npos) << r.error;
}

TEST_F(GltfLoaderTest, GarbageIsAnError) {
  const std::string path = (dir_ / "garbage.glb").string();
  {
    std::ofstream out(path, std::ios::binary);
    std::uint32_t x = 12345;
    for (int i = 0; i < 4096; ++i) {
      x = x * 1664525u + 1013904223u;
      out.put(static_cast<char>(x >> 24));
    }
  }
  LoadResult r = load_gltf(path);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind(path, 0), 0u) << r.error;

  const std::string fake = "glTF\x02\x00\x00\x00garbage";
  r = load_gltf_memory(std::span(reinterpret_cast<const std::uint8_t*>(fake.data()), fake.size()),
                       "fake.glb");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error.rfind("fake.glb: ", 0), 0u) << r.error;

  const std::string json = "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{\"name\": \"x\"}]}";
  r = load_gltf_memory(std::span(reinterpret_cast<const std::uint8_t*>(json.data()), json.size()),
                       "empty.gltf");
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("not a humanoid: no bone for hips, spine, head"), std::string::npos)
      << r.error;

  r = load_gltf_memory({}, "nothing.glb");
  EXPECT_FALSE(r.ok());
  r = load_gltf((dir_ / "does-not-exist.glb").string());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.error.find("cannot open"), std::string::npos) << r.error;
}

}  // namespace
}  // namespace engine::skeleton
