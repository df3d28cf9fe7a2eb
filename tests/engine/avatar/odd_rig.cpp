#include "tests/engine/avatar/odd_rig.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "engine/avatar/avatar.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace test_support {
namespace {

using engine::skeleton::JointId;
using engine::skeleton::kJointCount;

// Mixamo's names for the 51 joints in JointId order (without the "mixamorig:" prefix).
std::string mixamo_name(std::size_t j) {
  static const char* kCentre[] = {"Hips", "Spine", "Spine2", "Neck", "Head"};
  if (j < 5) return kCentre[j];
  static const char* kArm[] = {"Shoulder", "Arm", "ForeArm", "Hand"};
  static const char* kLeg[] = {"UpLeg", "Leg", "Foot", "ToeBase"};
  static const char* kFinger[] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};
  if (j < 13) return std::string(j < 9 ? "Left" : "Right") + kArm[(j - 5) % 4];
  if (j < 21) return std::string(j < 17 ? "Left" : "Right") + kLeg[(j - 13) % 4];
  const std::size_t f = j - 21;  // 15 per hand
  const std::string side = f < 15 ? "Left" : "Right";
  return side + "Hand" + kFinger[(f % 15) / 3] + std::to_string(f % 3 + 1);
}

std::string unreal_name(std::size_t j) {
  static const char* kCentre[] = {"pelvis", "spine_01", "spine_03", "neck_01", "head"};
  if (j < 5) return kCentre[j];
  static const char* kArm[] = {"clavicle", "upperarm", "lowerarm", "hand"};
  static const char* kLeg[] = {"thigh", "calf", "foot", "ball"};
  static const char* kFinger[] = {"thumb", "index", "middle", "ring", "pinky"};
  if (j < 13) return std::string(kArm[(j - 5) % 4]) + (j < 9 ? "_l" : "_r");
  if (j < 21) return std::string(kLeg[(j - 13) % 4]) + (j < 17 ? "_l" : "_r");
  const std::size_t f = j - 21;
  return std::string(kFinger[(f % 15) / 3]) + "_0" + std::to_string(f % 3 + 1) +
         (f < 15 ? "_l" : "_r");
}

// VRM 1.0 name -> VRM 0.x / Unity name (thumbs renamed).
std::string vrm0_name(std::size_t j) {
  std::string n(engine::skeleton::name(static_cast<JointId>(j)));
  for (const char* side : {"left", "right"}) {
    const std::string s = side;
    if (n == s + "ThumbMetacarpal") return s + "ThumbProximal";
    if (n == s + "ThumbProximal") return s + "ThumbIntermediate";
  }
  return n;
}

// "leftUpperArm" -> "Left Upper Arm" (Unity's display names).
std::string unity_name(std::size_t j) {
  const std::string n = vrm0_name(j);
  std::string out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    char c = n[i];
    if (i == 0) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    else if (std::isupper(static_cast<unsigned char>(c))) out.push_back(' ');
    out.push_back(c);
  }
  return out;
}

// A large rotation that differs per joint: 60..170 degrees about a tilted axis.
glm::quat odd_rotation(std::size_t j) {
  const float a = 0.7f * static_cast<float>(j) + 0.3f;
  const glm::vec3 axis = glm::normalize(glm::vec3(std::sin(a), std::cos(1.3f * a), 0.5f + std::sin(2.1f * a)));
  const float angle = glm::radians(60.0f + static_cast<float>((j * 37) % 110));
  return glm::angleAxis(angle, axis);
}

void set_trs(tinygltf::Node& n, glm::vec3 t, glm::quat r, glm::vec3 s) {
  n.translation = {t.x, t.y, t.z};
  n.rotation = {r.x, r.y, r.z, r.w};
  n.scale = {s.x, s.y, s.z};
}

glm::mat4 trs(glm::vec3 t, glm::quat r, glm::vec3 s) {
  return glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1.0f), s);
}

}  // namespace

tinygltf::Model make_odd_rig(Naming naming, float scale) {
  const engine::skeleton::Skeleton dancer = engine::skeleton::default_dancer();
  tinygltf::Model model = engine::avatar::build_model(dancer);
  model.scenes[0].extras = tinygltf::Value();  // no project humanoid table: the names must do
  const auto rest = engine::skeleton::rest_positions(dancer);
  // The body's placement: scaled, facing -Z.
  const glm::quat face = glm::angleAxis(glm::pi<float>(), glm::vec3(0, 1, 0));
  auto place = [&](glm::vec3 p) { return face * (p * scale); };

  // Armature: rotation about X, centimetres.
  const glm::quat arm_r = glm::angleAxis(glm::half_pi<float>(), glm::vec3(1, 0, 0));
  const float arm_s = 0.01f;
  const glm::mat4 armature = trs(glm::vec3(0.0f), arm_r, glm::vec3(arm_s));

  std::array<glm::quat, kJointCount> wrot;  // bind world rotations
  std::array<glm::mat4, kJointCount> wmat;
  for (std::size_t j = 0; j < kJointCount; ++j) wrot[j] = odd_rotation(j);

  std::vector<tinygltf::Node> nodes(kJointCount);
  const int armature_node = static_cast<int>(kJointCount) + 1;  // after the mesh node
  int extra_spine = -1;
  for (std::size_t j = 0; j < kJointCount; ++j) {
    tinygltf::Node& n = nodes[j];
    switch (naming) {
      case Naming::mixamo: n.name = "mixamorig:" + mixamo_name(j); break;
      case Naming::unreal: n.name = unreal_name(j); break;
      case Naming::unity: n.name = unity_name(j); break;
      case Naming::vrm0: n.name = "bone_" + std::to_string(j * 7 % 53); break;
    }
  }
  // Parents (the skeleton's), with Unreal's spine_02 inserted above the chest.
  std::vector<int> parent(kJointCount + 3, -1);
  for (std::size_t j = 0; j < kJointCount; ++j)
    parent[j] = engine::skeleton::parent(static_cast<JointId>(j));
  parent[0] = armature_node;
  std::vector<glm::vec3> world_pos(kJointCount);
  for (std::size_t j = 0; j < kJointCount; ++j) world_pos[j] = place(rest[j]);
  glm::mat4 extra_mat(1.0f);
  if (naming == Naming::unreal) {
    extra_spine = armature_node + 1;
    parent[static_cast<std::size_t>(extra_spine)] = static_cast<int>(engine::skeleton::index(JointId::spine));
    parent[engine::skeleton::index(JointId::chest)] = extra_spine;
  }
  // World matrices (joints carry the armature's 0.01 scale, as Mixamo's bones do).
  auto world_of = [&](int node) -> glm::mat4 {
    if (node == armature_node) return armature;
    if (node == extra_spine) return extra_mat;
    return wmat[static_cast<std::size_t>(node)];
  };
  const glm::vec3 unit(arm_s);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    wmat[j] = trs(world_pos[j], wrot[j], unit);
    if (j == engine::skeleton::index(JointId::spine) && extra_spine >= 0) {
      const glm::vec3 mid = 0.5f * (world_pos[j] + place(rest[engine::skeleton::index(JointId::chest)]));
      extra_mat = trs(mid, odd_rotation(60), unit);
    }
  }
  auto local_of = [&](const glm::mat4& world, int p) {
    return glm::inverse(world_of(p)) * world;
  };
  auto set_local = [&](tinygltf::Node& n, const glm::mat4& local) {
    const glm::vec3 t(local[3]);
    glm::mat3 r(local);
    const float s = glm::length(r[0]);
    for (int c = 0; c < 3; ++c) r[c] /= glm::length(r[c]);
    set_trs(n, t, glm::normalize(glm::quat_cast(r)), glm::vec3(s));
  };
  for (std::size_t j = 0; j < kJointCount; ++j) {
    set_local(nodes[j], local_of(wmat[j], parent[j]));
    nodes[j].children.clear();
  }
  tinygltf::Node extra;
  if (extra_spine >= 0) {
    extra.name = "spine_02";
    set_local(extra, local_of(extra_mat, parent[static_cast<std::size_t>(extra_spine)]));
  }
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int p = parent[j];
    if (p == armature_node) continue;
    if (p == extra_spine) extra.children.push_back(static_cast<int>(j));
    else nodes[static_cast<std::size_t>(p)].children.push_back(static_cast<int>(j));
  }
  if (extra_spine >= 0) nodes[engine::skeleton::index(JointId::spine)].children.push_back(extra_spine);

  tinygltf::Node mesh_node = model.nodes[kJointCount];  // the skinned mesh, a scene root
  tinygltf::Node arm;
  arm.name = "Armature";
  set_trs(arm, glm::vec3(0.0f), arm_r, glm::vec3(arm_s));
  arm.children = {0};
  model.nodes = nodes;
  model.nodes.push_back(mesh_node);
  model.nodes.push_back(arm);
  if (extra_spine >= 0) model.nodes.push_back(extra);
  model.scenes[0].nodes = {armature_node, static_cast<int>(kJointCount)};

  // Skin: inverse bind matrices of the new joint matrices.
  tinygltf::Skin& skin = model.skins[0];
  skin.skeleton = armature_node;
  const tinygltf::Accessor& ibm_acc = model.accessors[static_cast<std::size_t>(skin.inverseBindMatrices)];
  const tinygltf::BufferView& ibm_view = model.bufferViews[static_cast<std::size_t>(ibm_acc.bufferView)];
  float* ibm = reinterpret_cast<float*>(model.buffers[0].data.data() + ibm_view.byteOffset + ibm_acc.byteOffset);
  for (std::size_t j = 0; j < kJointCount; ++j) {
    glm::mat4 inv = glm::inverse(wmat[j]);
    inv[0][3] = inv[1][3] = inv[2][3] = 0.0f;  // glTF: an affine matrix, exactly
    inv[3][3] = 1.0f;
    std::memcpy(ibm + j * 16, glm::value_ptr(inv), 64);
  }
  // Vertices and normals in the new bind pose.
  const auto& prim = model.meshes[0].primitives[0];
  for (const char* attr : {"POSITION", "NORMAL"}) {
    tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(prim.attributes.at(attr))];
    const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    float* v = reinterpret_cast<float*>(model.buffers[0].data.data() + view.byteOffset + acc.byteOffset);
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (std::size_t i = 0; i < acc.count; ++i) {
      glm::vec3 p(v[i * 3], v[i * 3 + 1], v[i * 3 + 2]);
      p = std::strcmp(attr, "POSITION") == 0 ? place(p) : face * p;
      std::memcpy(v + i * 3, glm::value_ptr(p), 12);
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    if (std::strcmp(attr, "POSITION") == 0) {
      acc.minValues = {lo.x, lo.y, lo.z};
      acc.maxValues = {hi.x, hi.y, hi.z};
    }
  }
  if (naming == Naming::vrm0) {
    tinygltf::Value::Array bones;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      tinygltf::Value::Object b;
      b["bone"] = tinygltf::Value(vrm0_name(j));
      b["node"] = tinygltf::Value(static_cast<int>(j));
      bones.push_back(tinygltf::Value(b));
    }
    tinygltf::Value::Object humanoid;
    humanoid["humanBones"] = tinygltf::Value(bones);
    tinygltf::Value::Object vrm;
    vrm["humanoid"] = tinygltf::Value(humanoid);
    vrm["specVersion"] = tinygltf::Value(std::string("0.0"));
    model.extensions["VRM"] = tinygltf::Value(vrm);
    model.extensionsUsed.push_back("VRM");
  }
  model.asset.generator = "Arabesque test rig";
  return model;
}

bool write_gltf(const tinygltf::Model& model, const std::string& path) {
  tinygltf::Model m = model;
  const auto slash = path.find_last_of('/');
  std::string bin = path.substr(slash == std::string::npos ? 0 : slash + 1);
  const auto dot = bin.rfind('.');
  bin = (dot == std::string::npos ? bin : bin.substr(0, dot)) + ".bin";
  m.buffers[0].uri = bin;
  tinygltf::TinyGLTF io;
  return io.WriteGltfSceneToFile(&m, path, false, false, true, false);
}

tinygltf::Model make_octopus_rig() {
  tinygltf::Model m;
  m.asset.version = "2.0";
  for (int i = 0; i < 8; ++i) {
    tinygltf::Node n;
    n.name = "tentacle_" + std::to_string(i);
    n.translation = {0.0, 0.2, 0.0};
    if (i < 7) n.children = {i + 1};
    m.nodes.push_back(n);
  }
  m.scenes.resize(1);
  m.scenes[0].nodes = {0};
  m.buffers.resize(1);
  m.buffers[0].data = {0, 0, 0, 0};
  return m;
}

}  // namespace test_support
