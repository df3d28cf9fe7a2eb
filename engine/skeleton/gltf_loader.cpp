#include "engine/skeleton/gltf_loader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <limits>

#include <tiny_gltf.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <glm/mat4x4.hpp>

namespace engine::skeleton {
namespace {

using J = JointId;
using tinygltf::Model;
using tinygltf::Value;

// Estimates used when the avatar has no data, as ratios taken from the default dancer
// (skeleton.cpp), so that a default-proportioned rig without that data still measures the same.
constexpr float kAnkleHeightPerLeg = 0.0824f;  // ankle height / (thigh + shank): 0.07 / 0.85
constexpr float kHeelPerFrontFoot = 0.263f;    // heel behind ankle / (ankle-to-ball + toes)
constexpr float kHalfWidthPerFoot = 0.1875f;   // foot half width / foot length: 0.045 / 0.24
constexpr float kToesPerBall = 0.41f;          // toe length / ankle-to-ball: 0.055 / 0.135
constexpr float kTipPerPhalanx = 0.8f;         // distal phalanx / intermediate phalanx
constexpr float kHeadTopPerHeadAboveShoulder = 1.14f;  // (top - head) / (head - shoulder joint)
constexpr float kHandPerForearm = 0.74f;  // wrist-to-middle-tip / forearm (Winter: 0.108/0.146)

constexpr std::array<J, 13> kRequired = {
    J::hips,         J::spine,         J::head,          J::leftUpperArm, J::leftLowerArm,
    J::leftHand,     J::rightUpperArm, J::rightLowerArm, J::rightHand,    J::leftUpperLeg,
    J::leftLowerLeg, J::leftFoot,      J::rightUpperLeg,
};
constexpr std::array<J, 2> kRequiredMore = {J::rightLowerLeg, J::rightFoot};

bool is_required(J j) {
  return std::find(kRequired.begin(), kRequired.end(), j) != kRequired.end() ||
         std::find(kRequiredMore.begin(), kRequiredMore.end(), j) != kRequiredMore.end();
}

using NodeMap = std::array<int, kJointCount>;

NodeMap empty_map() {
  NodeMap m;
  m.fill(-1);
  return m;
}

const Value* member(const Value& v, const char* key) {
  if (!v.IsObject() || !v.Has(key)) return nullptr;
  return &v.Get(key);
}

int node_index(const Value* v, const Model& model) {
  if (v == nullptr || !v->IsNumber()) return -1;
  const int n = v->GetNumberAsInt();
  return n >= 0 && n < static_cast<int>(model.nodes.size()) ? n : -1;
}

// `humanBones` laid out as VRM 1.0 does: {"hips": {"node": 3}, ...}.
NodeMap map_vrm1_object(const Value& bones, const Model& model) {
  NodeMap m = empty_map();
  if (!bones.IsObject()) return m;
  for (const std::string& key : bones.Keys()) {
    const auto j = from_name(key);
    if (!j) continue;  // upperChest, jaw, eyes: not in the skeleton
    m[index(*j)] = node_index(member(bones.Get(key), "node"), model);
  }
  return m;
}

NodeMap map_vrm1(const Model& model) {
  const auto it = model.extensions.find("VRMC_vrm");
  if (it == model.extensions.end()) return empty_map();
  const Value* humanoid = member(it->second, "humanoid");
  const Value* bones = humanoid ? member(*humanoid, "humanBones") : nullptr;
  return bones ? map_vrm1_object(*bones, model) : empty_map();
}

NodeMap map_vrm0(const Model& model) {
  NodeMap m = empty_map();
  const auto it = model.extensions.find("VRM");
  if (it == model.extensions.end()) return m;
  const Value* humanoid = member(it->second, "humanoid");
  const Value* bones = humanoid ? member(*humanoid, "humanBones") : nullptr;
  if (bones == nullptr || !bones->IsArray()) return m;
  for (std::size_t i = 0; i < bones->ArrayLen(); ++i) {
    const Value& b = bones->Get(static_cast<int>(i));
    const Value* bone = member(b, "bone");
    if (bone == nullptr || !bone->IsString()) continue;
    std::string name = bone->Get<std::string>();
    // VRM 0.x thumbs are Proximal/Intermediate/Distal; VRM 1.0 calls them
    // Metacarpal/Proximal/Distal.
    for (const char* side : {"left", "right"}) {
      const std::string s = side;
      if (name == s + "ThumbProximal") {
        name = s + "ThumbMetacarpal";
      } else if (name == s + "ThumbIntermediate") {
        name = s + "ThumbProximal";
      }
    }
    const auto j = from_name(name);
    if (j) m[index(*j)] = node_index(member(b, "node"), model);
  }
  return m;
}

NodeMap map_extras(const Model& model) {
  for (const auto& scene : model.scenes) {
    const Value* humanoid = member(scene.extras, "humanoid");
    const Value* bones = humanoid ? member(*humanoid, "humanBones") : nullptr;
    if (bones) return map_vrm1_object(*bones, model);
  }
  return empty_map();
}

NodeMap map_by_name(const Model& model) {
  NodeMap m = empty_map();
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const auto j = from_name(model.nodes[n].name);
    if (j && m[index(*j)] < 0) m[index(*j)] = static_cast<int>(n);
  }
  return m;
}

// Strips "mixamorig:", "mixamorig1:", "mixamorig_", "mixamorig" (three.js drops the colon).
std::string_view strip_mixamo_prefix(std::string_view name) {
  constexpr std::string_view kPrefix = "mixamorig";
  if (name.substr(0, kPrefix.size()) != kPrefix) {
    const auto colon = name.rfind(':');  // any other namespace, "Armature:Hips"
    return colon == std::string_view::npos ? name : name.substr(colon + 1);
  }
  name.remove_prefix(kPrefix.size());
  while (!name.empty() && name.front() >= '0' && name.front() <= '9') name.remove_prefix(1);
  if (!name.empty() && (name.front() == ':' || name.front() == '_')) name.remove_prefix(1);
  return name;
}

NodeMap map_mixamo(const Model& model) {
  NodeMap m = empty_map();
  int spine1 = -1;
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const std::string_view bare = strip_mixamo_prefix(model.nodes[n].name);
    if (bare == "Spine1" && spine1 < 0) spine1 = static_cast<int>(n);
    const auto j = mixamo_bone(model.nodes[n].name);
    if (j && m[index(*j)] < 0) m[index(*j)] = static_cast<int>(n);
  }
  if (m[index(J::chest)] < 0) m[index(J::chest)] = spine1;
  return m;
}

// Lower case, without a namespace ("Armature:") and without ' ', '_', '.', '-'.
std::string squeezed(std::string_view name) {
  const auto colon = name.rfind(':');
  if (colon != std::string_view::npos) name.remove_prefix(colon + 1);
  std::string out;
  for (char c : name) {
    if (c == ' ' || c == '_' || c == '.' || c == '-') continue;
    out.push_back(c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c);
  }
  return out;
}

// Unity's humanoid names (HumanBodyBones: "LeftUpperArm", "Left Upper Arm", "left_upper_arm"),
// which are the VRM names in any case and spacing; when the rig has a ThumbIntermediate its
// thumbs are Unity's (and VRM 0.x's) Proximal/Intermediate/Distal, i.e. VRM 1.0's
// Metacarpal/Proximal/Distal.
NodeMap map_humanoid_names(const Model& model) {
  bool unity_thumbs = false;
  for (const auto& n : model.nodes) {
    const std::string q = squeezed(n.name);
    if (q == "leftthumbintermediate" || q == "rightthumbintermediate") unity_thumbs = true;
  }
  std::array<std::string, kJointCount> want;
  for (std::size_t i = 0; i < kJointCount; ++i) want[i] = squeezed(name(static_cast<J>(i)));
  if (unity_thumbs) {
    for (const char* side : {"left", "right"}) {
      const std::string sd = side;
      want[index(*from_name(sd + "ThumbMetacarpal"))] = sd + "thumbproximal";
      want[index(*from_name(sd + "ThumbProximal"))] = sd + "thumbintermediate";
    }
  }
  NodeMap m = empty_map();
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const std::string q = squeezed(model.nodes[n].name);
    for (std::size_t i = 0; i < kJointCount; ++i) {
      if (m[i] < 0 && q == want[i]) m[i] = static_cast<int>(n);
    }
  }
  return m;
}

// The Unreal Engine mannequin's names (UE4 and UE5, any case): pelvis, spine_01.., neck_01,
// head, clavicle_l, upperarm_l, lowerarm_l, hand_l, thigh_l, calf_l, foot_l, ball_l,
// thumb_01_l.. (01 is VRM's metacarpal), index_01_l.., middle_, ring_, pinky_. spine_01 is the
// spine and the chest is the spine_NN that carries the clavicles (else the highest spine_NN),
// so the spine bones between them stay rigid bones of the source rig, as with Mixamo's Spine1.
NodeMap map_unreal(const Model& model) {
  struct Entry {
    const char* base;
    J left, right;
  };
  // clang-format off
  static constexpr Entry kSided[] = {
      {"clavicle", J::leftShoulder, J::rightShoulder},
      {"upperarm", J::leftUpperArm, J::rightUpperArm},
      {"lowerarm", J::leftLowerArm, J::rightLowerArm},
      {"hand", J::leftHand, J::rightHand},
      {"thigh", J::leftUpperLeg, J::rightUpperLeg},
      {"calf", J::leftLowerLeg, J::rightLowerLeg},
      {"foot", J::leftFoot, J::rightFoot},
      {"ball", J::leftToes, J::rightToes},
      {"thumb01", J::leftThumbMetacarpal, J::rightThumbMetacarpal},
      {"thumb02", J::leftThumbProximal, J::rightThumbProximal},
      {"thumb03", J::leftThumbDistal, J::rightThumbDistal},
      {"index01", J::leftIndexProximal, J::rightIndexProximal},
      {"index02", J::leftIndexIntermediate, J::rightIndexIntermediate},
      {"index03", J::leftIndexDistal, J::rightIndexDistal},
      {"middle01", J::leftMiddleProximal, J::rightMiddleProximal},
      {"middle02", J::leftMiddleIntermediate, J::rightMiddleIntermediate},
      {"middle03", J::leftMiddleDistal, J::rightMiddleDistal},
      {"ring01", J::leftRingProximal, J::rightRingProximal},
      {"ring02", J::leftRingIntermediate, J::rightRingIntermediate},
      {"ring03", J::leftRingDistal, J::rightRingDistal},
      {"pinky01", J::leftLittleProximal, J::rightLittleProximal},
      {"pinky02", J::leftLittleIntermediate, J::rightLittleIntermediate},
      {"pinky03", J::leftLittleDistal, J::rightLittleDistal},
  };
  // clang-format on
  NodeMap m = empty_map();
  auto set = [&](J j, std::size_t n) {
    if (m[index(j)] < 0) m[index(j)] = static_cast<int>(n);
  };
  std::vector<std::pair<int, std::size_t>> spines;  // (NN, node)
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const std::string q = squeezed(model.nodes[n].name);
    if (q == "pelvis") set(J::hips, n);
    if (q == "neck01") set(J::neck, n);
    if (q == "head") set(J::head, n);
    if (q.size() == 7 && q.compare(0, 5, "spine") == 0 && q[5] >= '0' && q[5] <= '9' &&
        q[6] >= '0' && q[6] <= '9')
      spines.emplace_back((q[5] - '0') * 10 + (q[6] - '0'), n);
    if (q.size() < 2) continue;
    const char last = q.back();
    if (last != 'l' && last != 'r') continue;
    const std::string base = q.substr(0, q.size() - 1);
    for (const Entry& e : kSided) {
      if (base == e.base) set(last == 'l' ? e.left : e.right, n);
    }
  }
  std::sort(spines.begin(), spines.end());
  if (!spines.empty()) {
    set(J::spine, spines.front().second);
    std::size_t chest = spines.size() > 1 ? spines.back().second : model.nodes.size();
    const int clavicle = m[index(J::leftShoulder)];
    for (const auto& [nn, node] : spines) {
      for (int c : model.nodes[node].children)
        if (c == clavicle && node != spines.front().second) chest = node;
    }
    if (chest < model.nodes.size()) set(J::chest, chest);
  }
  return m;
}

int count_required(const NodeMap& m) {
  int n = 0;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (m[i] >= 0 && is_required(static_cast<J>(i))) ++n;
  }
  return n;
}

std::string missing_required(const NodeMap& m) {
  std::string out;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (m[i] < 0 && is_required(static_cast<J>(i))) {
      if (!out.empty()) out += ", ";
      out += name(static_cast<J>(i));
    }
  }
  return out;
}

glm::mat4 local_matrix(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m[c][r] = static_cast<float>(node.matrix[c * 4 + r]);
    }
    return m;
  }
  glm::mat4 m(1.0f);
  if (node.translation.size() == 3) {
    m = glm::translate(m, glm::vec3(static_cast<float>(node.translation[0]),
                                    static_cast<float>(node.translation[1]),
                                    static_cast<float>(node.translation[2])));
  }
  if (node.rotation.size() == 4) {
    const glm::quat q(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                      static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2]));
    m = m * glm::mat4_cast(glm::normalize(q));
  }
  if (node.scale.size() == 3) {
    m = glm::scale(m,
                   glm::vec3(static_cast<float>(node.scale[0]), static_cast<float>(node.scale[1]),
                             static_cast<float>(node.scale[2])));
  }
  return m;
}

glm::quat local_rotation(const tinygltf::Node& node) {
  if (node.matrix.size() == 16) {
    const glm::mat4 m = local_matrix(node);
    glm::mat3 r(m);
    for (int c = 0; c < 3; ++c) {
      const float len = glm::length(r[c]);
      if (len > 0.0f) r[c] /= len;
    }
    return glm::normalize(glm::quat_cast(r));
  }
  if (node.rotation.size() == 4) {
    return glm::normalize(
        glm::quat(static_cast<float>(node.rotation[3]), static_cast<float>(node.rotation[0]),
                  static_cast<float>(node.rotation[1]), static_cast<float>(node.rotation[2])));
  }
  return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
}

struct NodeGraph {
  std::vector<int> parent;
  std::vector<glm::mat4> world;
};

// World matrices of every node. Nodes that are nobody's child are roots (whether or not a scene
// lists them); a node reached twice (an invalid graph) keeps its first transform.
NodeGraph world_transforms(const Model& model) {
  const std::size_t n = model.nodes.size();
  NodeGraph g;
  g.parent.assign(n, -1);
  g.world.assign(n, glm::mat4(1.0f));
  for (std::size_t i = 0; i < n; ++i) {
    for (int c : model.nodes[i].children) {
      if (c >= 0 && static_cast<std::size_t>(c) < n && g.parent[c] < 0 &&
          c != static_cast<int>(i)) {
        g.parent[c] = static_cast<int>(i);
      }
    }
  }
  std::vector<char> done(n, 0);
  std::vector<int> stack;
  for (std::size_t root = 0; root < n; ++root) {
    if (g.parent[root] >= 0) continue;
    g.world[root] = local_matrix(model.nodes[root]);
    done[root] = 1;
    stack.push_back(static_cast<int>(root));
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      for (int c : model.nodes[p].children) {
        if (c < 0 || static_cast<std::size_t>(c) >= n || done[c] || g.parent[c] != p) continue;
        g.world[c] = g.world[p] * local_matrix(model.nodes[c]);
        done[c] = 1;
        stack.push_back(c);
      }
    }
  }
  return g;
}

// Reads an accessor as `comps` floats per element (normalized integers are mapped to [0, 1],
// plain integers converted). Returns false (and nothing) for sparse or malformed accessors.
bool read_accessor(const Model& model, int index_, int comps, std::vector<float>& out) {
  out.clear();
  if (index_ < 0 || index_ >= static_cast<int>(model.accessors.size())) return false;
  const tinygltf::Accessor& a = model.accessors[index_];
  if (a.sparse.isSparse || a.bufferView < 0 ||
      a.bufferView >= static_cast<int>(model.bufferViews.size())) {
    return false;
  }
  const int have = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
  const int csize = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
  if (have < comps || csize <= 0) return false;
  const tinygltf::BufferView& bv = model.bufferViews[a.bufferView];
  if (bv.buffer < 0 || bv.buffer >= static_cast<int>(model.buffers.size())) return false;
  const std::vector<unsigned char>& data = model.buffers[bv.buffer].data;
  const std::size_t stride = bv.byteStride > 0 ? bv.byteStride : std::size_t(have) * csize;
  const std::size_t begin = bv.byteOffset + a.byteOffset;
  if (a.count == 0) return true;
  const std::size_t last = begin + stride * (a.count - 1) + std::size_t(have) * csize;
  if (last > data.size() || last > bv.byteOffset + bv.byteLength) return false;
  out.resize(a.count * comps);
  for (std::size_t e = 0; e < a.count; ++e) {
    const unsigned char* p = data.data() + begin + stride * e;
    for (int c = 0; c < comps; ++c) {
      const unsigned char* q = p + std::size_t(c) * csize;
      float v = 0.0f;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          std::memcpy(&v, q, 4);
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          v = a.normalized ? q[0] / 255.0f : q[0];
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t u;
          std::memcpy(&u, q, 2);
          v = a.normalized ? u / 65535.0f : u;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          std::uint32_t u;
          std::memcpy(&u, q, 4);
          v = static_cast<float>(u);
          break;
        }
        default:
          return false;
      }
      out[e * comps + c] = v;
    }
  }
  return true;
}

// A mesh vertex in the bind pose, world space, with the joint that dominates it (-1 unskinned).
struct BindVertex {
  glm::vec3 p;
  int node;  // glTF node index of the joint with the largest weight, or -1
};

// Every mesh vertex in the bind pose: skinned primitives through joint world * inverse bind
// matrix, unskinned ones through their node's world matrix. Morph targets are ignored.
std::vector<BindVertex> bind_vertices(const Model& model, const NodeGraph& g) {
  std::vector<BindVertex> out;
  std::vector<float> pos, joints, weights, ibm;
  for (std::size_t n = 0; n < model.nodes.size(); ++n) {
    const tinygltf::Node& node = model.nodes[n];
    if (node.mesh < 0 || node.mesh >= static_cast<int>(model.meshes.size())) continue;
    const tinygltf::Skin* skin = node.skin >= 0 && node.skin < static_cast<int>(model.skins.size())
                                     ? &model.skins[node.skin]
                                     : nullptr;
    std::vector<glm::mat4> joint_mats;
    if (skin) {
      const bool have_ibm = read_accessor(model, skin->inverseBindMatrices, 16, ibm) &&
                            ibm.size() == skin->joints.size() * 16;
      for (std::size_t k = 0; k < skin->joints.size(); ++k) {
        const int jn = skin->joints[k];
        const glm::mat4 jw =
            jn >= 0 && jn < static_cast<int>(g.world.size()) ? g.world[jn] : glm::mat4(1.0f);
        joint_mats.push_back(have_ibm ? jw * glm::make_mat4(&ibm[k * 16]) : jw);
      }
    }
    for (const tinygltf::Primitive& prim : model.meshes[node.mesh].primitives) {
      const auto pit = prim.attributes.find("POSITION");
      if (pit == prim.attributes.end() || !read_accessor(model, pit->second, 3, pos)) continue;
      const std::size_t count = pos.size() / 3;
      bool skinned = false;
      if (skin) {
        const auto jit = prim.attributes.find("JOINTS_0");
        const auto wit = prim.attributes.find("WEIGHTS_0");
        skinned = jit != prim.attributes.end() && wit != prim.attributes.end() &&
                  read_accessor(model, jit->second, 4, joints) &&
                  read_accessor(model, wit->second, 4, weights) && joints.size() == count * 4 &&
                  weights.size() == count * 4;
      }
      for (std::size_t v = 0; v < count; ++v) {
        const glm::vec4 p(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], 1.0f);
        if (!skinned) {
          out.push_back({glm::vec3(g.world[n] * p), -1});
          continue;
        }
        glm::vec4 acc(0.0f);
        float best = -1.0f, total = 0.0f;
        int best_node = -1;
        for (int k = 0; k < 4; ++k) {
          const float w = weights[v * 4 + k];
          const auto ji = static_cast<std::size_t>(joints[v * 4 + k]);
          if (w <= 0.0f || ji >= joint_mats.size()) continue;
          acc += w * (joint_mats[ji] * p);
          total += w;
          if (w > best) {
            best = w;
            best_node = skin->joints[ji];
          }
        }
        if (total <= 0.0f) continue;
        out.push_back({glm::vec3(acc) / total, best_node});
      }
    }
  }
  return out;
}

// The child of `node` that is not a mapped bone, has no children of its own, and lies farthest
// from it ("HeadTop_End", "LeftToe_End", "LeftHandIndex4"); -1 if none.
int leaf_child(const Model& model, const NodeGraph& g, int node, const NodeMap& map) {
  if (node < 0) return -1;
  int best = -1;
  float best_d = 1e-5f;
  for (int c : model.nodes[node].children) {
    if (c < 0 || c >= static_cast<int>(model.nodes.size()) || g.parent[c] != node) continue;
    if (std::find(map.begin(), map.end(), c) != map.end()) continue;
    if (!model.nodes[c].children.empty()) continue;
    const float d = glm::distance(glm::vec3(g.world[c][3]), glm::vec3(g.world[node][3]));
    if (d > best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

float horizontal_length(glm::vec3 v) { return std::hypot(v.x, v.z); }

LoadResult fail(std::string_view source, const std::string& why) {
  LoadResult r;
  r.node.fill(-1);
  r.error = std::string(source) + ": " + why;
  return r;
}

LoadResult build(const Model& model, std::string_view source) {
  LoadResult r;
  r.node.fill(-1);

  // 1. Bone mapping.
  struct Candidate {
    BoneMapping kind;
    NodeMap map;
  };
  const std::array<Candidate, 7> candidates = {
      {{BoneMapping::vrm1, map_vrm1(model)},
       {BoneMapping::vrm0, map_vrm0(model)},
       {BoneMapping::extras, map_extras(model)},
       {BoneMapping::vrm_names, map_by_name(model)},
       {BoneMapping::humanoid_names, map_humanoid_names(model)},
       {BoneMapping::mixamo, map_mixamo(model)},
       {BoneMapping::unreal, map_unreal(model)}}};
  const int need = static_cast<int>(kRequired.size() + kRequiredMore.size());
  const Candidate* chosen = nullptr;
  const Candidate* closest = &candidates[0];
  for (const Candidate& c : candidates) {
    const int have = count_required(c.map);
    if (have == need) {
      chosen = &c;
      break;
    }
    if (have > count_required(closest->map)) closest = &c;
  }
  if (chosen == nullptr) {
    if (count_required(closest->map) == 0) {
      return fail(source,
                  "not a humanoid: no bone for " + missing_required(closest->map) +
                      " (looked for a VRMC_vrm or VRM 0.x humanoid and for VRM, Unity, Mixamo "
                      "and Unreal bone names)");
    }
    return fail(source, "the avatar has no bone for " + missing_required(closest->map) +
                            " (bones matched by " + std::string(to_string(closest->kind)) + ")");
  }
  const NodeMap& map = chosen->map;
  r.mapping = chosen->kind;
  r.node = map;

  // 2. Bind pose in world space.
  const NodeGraph g = world_transforms(model);
  std::array<glm::vec3, kJointCount> world{};
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (map[i] >= 0) world[i] = glm::vec3(g.world[map[i]][3]);
  }
  auto at = [&](J j) { return world[index(j)]; };
  auto has = [&](J j) { return map[index(j)] >= 0; };
  for (J j : {J::leftLowerArm, J::leftHand, J::rightLowerArm, J::rightHand, J::leftLowerLeg,
              J::leftFoot, J::rightLowerLeg, J::rightFoot}) {
    const J p = static_cast<J>(parent(j));
    if (glm::distance(at(j), at(p)) < 1e-4f) {
      return fail(source, "bone " + std::string(name(p)) + " has zero length in the bind pose");
    }
  }

  // 3. Facing: turn about +Y by a multiple of 90 degrees so that the avatar faces +Z.
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  const glm::vec3 lateral =
      (at(J::leftUpperLeg) - at(J::rightUpperLeg)) + (at(J::leftUpperArm) - at(J::rightUpperArm));
  glm::vec3 forward = glm::cross(lateral, up);
  bool from_toes = false;
  if (has(J::leftToes) && has(J::rightToes)) {
    const glm::vec3 t = (at(J::leftToes) - at(J::leftFoot)) + (at(J::rightToes) - at(J::rightFoot));
    if (horizontal_length(t) > 1e-4f) {
      forward = t;
      from_toes = true;
    }
  }
  float yaw = 0.0f;
  if (horizontal_length(forward) > 1e-6f) {
    const float raw = std::atan2(forward.x, forward.z);  // 0 when facing +Z
    const float quarter = glm::half_pi<float>();
    yaw = std::round(raw / quarter) * quarter;
  }
  const glm::quat turn = glm::angleAxis(-yaw, up);
  r.yaw_correction_deg = std::fmod(glm::degrees(-yaw) + 360.0f, 360.0f);
  if (r.yaw_correction_deg > 359.5f) r.yaw_correction_deg = 0.0f;
  if (r.yaw_correction_deg != 0.0f) {
    r.warnings.push_back("turned the avatar " +
                         std::to_string(static_cast<int>(std::lround(r.yaw_correction_deg))) +
                         " degrees about +Y to face +Z (read from the " +
                         (from_toes ? "toes" : "hips and shoulders") + ")");
  }
  for (auto& p : world) p = turn * p;
  if ((turn * lateral).x <= 0.0f) {
    r.warnings.push_back("the avatar's left bones are not on its left (+X) side");
  }
  if (at(J::head).y <= at(J::hips).y) {
    r.warnings.push_back("the head is not above the hips: is the avatar +Y up?");
  }

  std::vector<BindVertex> verts = bind_vertices(model, g);
  for (auto& v : verts) v.p = turn * v.p;

  Skeleton s;
  s.source = std::string(source);
  s.bind_rotation.fill(glm::quat(1.0f, 0.0f, 0.0f, 0.0f));
  for (std::size_t i = 0; i < kJointCount; ++i) {
    s.present[i] = map[i] >= 0;
    if (s.present[i]) s.bind_rotation[i] = local_rotation(model.nodes[map[i]]);
  }

  // 4. The floor: the lowest vertex, else the lowest toe tip or an estimated ankle height.
  const float leg_length = 0.5f * (glm::distance(at(J::leftUpperLeg), at(J::leftLowerLeg)) +
                                   glm::distance(at(J::leftLowerLeg), at(J::leftFoot)) +
                                   glm::distance(at(J::rightUpperLeg), at(J::rightLowerLeg)) +
                                   glm::distance(at(J::rightLowerLeg), at(J::rightFoot)));
  auto tip_node_pos = [&](J j) -> std::optional<glm::vec3> {
    const int leaf = leaf_child(model, g, map[index(j)], map);
    if (leaf < 0) return std::nullopt;
    return turn * glm::vec3(g.world[leaf][3]);
  };
  float floor_y = std::numeric_limits<float>::max();
  if (!verts.empty()) {
    for (const auto& v : verts) floor_y = std::min(floor_y, v.p.y);
  } else {
    floor_y = std::min(at(J::leftFoot).y, at(J::rightFoot).y) - kAnkleHeightPerLeg * leg_length;
    for (J t : {J::leftToes, J::rightToes}) {
      if (auto p = tip_node_pos(t)) floor_y = std::min(floor_y, p->y);
    }
    r.warnings.push_back("no mesh: the floor is estimated from the feet");
  }
  for (auto& p : world) p.y -= floor_y;
  for (auto& v : verts) v.p.y -= floor_y;
  r.floor_y = floor_y;

  // 5. Offsets from the nearest present ancestor.
  for (std::size_t i = 0; i < kJointCount; ++i) {
    if (!s.present[i]) continue;
    std::int8_t p = parent(static_cast<J>(i));
    while (p != kNoParent && !s.present[static_cast<std::size_t>(p)]) {
      p = parent(static_cast<J>(p));
    }
    s.offset[i] = p == kNoParent ? world[i] : world[i] - world[static_cast<std::size_t>(p)];
  }

  auto dominated_by = [&](const BindVertex& v, J j) {
    return v.node >= 0 && v.node == map[index(j)];
  };

  // 6. Head top: the highest vertex above the head joint within the shoulders' half-width of it
  //    horizontally, else a leaf child ("HeadTop_End"), else an estimate.
  {
    const glm::vec3 head = at(J::head);
    const float radius = 0.5f * horizontal_length(at(J::leftUpperArm) - at(J::rightUpperArm));
    float top = -1.0f;
    for (const auto& v : verts) {
      if (v.p.y > head.y && horizontal_length(v.p - head) < radius) top = std::max(top, v.p.y);
    }
    if (top > head.y) {
      s.tip[index(J::head)] = glm::vec3(0.0f, top - head.y, 0.0f);
    } else if (auto p = tip_node_pos(J::head)) {
      s.tip[index(J::head)] = glm::vec3(*p - head) - glm::vec3(0.0f, floor_y, 0.0f);
    } else {
      const float sh = 0.5f * (at(J::leftUpperArm).y + at(J::rightUpperArm).y);
      s.tip[index(J::head)] =
          glm::vec3(0.0f, kHeadTopPerHeadAboveShoulder * std::max(0.05f, head.y - sh), 0.0f);
      r.warnings.push_back("head top estimated from the neck length");
    }
  }

  // 7. Feet: toe tips, heels, width.
  float foot_length_sum = 0.0f, half_width_sum = 0.0f;
  int half_width_n = 0;
  for (Side side : {Side::left, Side::right}) {
    const LegJoints l = leg(side);
    const glm::vec3 ankle = at(l.foot);
    glm::vec3 fwd_dir(0.0f, 0.0f, 1.0f);
    float ball = 0.0f;
    glm::vec3 toe_tip_world;
    if (has(l.toes)) {
      const glm::vec3 toes = at(l.toes);
      ball = horizontal_length(toes - ankle);
      if (ball > 1e-4f)
        fwd_dir = glm::normalize(glm::vec3(toes.x - ankle.x, 0.0f, toes.z - ankle.z));
      if (auto p = tip_node_pos(l.toes)) {
        toe_tip_world = *p - glm::vec3(0.0f, floor_y, 0.0f);
      } else {
        float front = -1.0f;
        for (const auto& v : verts) {
          if (dominated_by(v, l.toes)) front = std::max(front, glm::dot(v.p - toes, fwd_dir));
        }
        if (front <= 0.0f) {
          front = kToesPerBall * ball;
          r.warnings.push_back(std::string(name(l.toes)) + " tip estimated from the foot length");
        }
        toe_tip_world = toes + fwd_dir * front + glm::vec3(0.0f, -0.6f * toes.y, 0.0f);
      }
      s.tip[index(l.toes)] = toe_tip_world - toes;
    } else {
      // No toe bone: the toes joint stays absent (offset zero, at the ankle) and its tip holds
      // the front of the foot from the ankle, so measure() still sees the foot's length.
      float front = -1.0f;
      for (const auto& v : verts) {
        if (dominated_by(v, l.foot)) front = std::max(front, v.p.z - ankle.z);
      }
      if (front <= 0.0f) front = 0.35f * glm::distance(at(l.lower), ankle);
      toe_tip_world = ankle + glm::vec3(0.0f, -ankle.y, front);
      s.tip[index(l.toes)] = toe_tip_world - ankle;
    }
    const float front_len = horizontal_length(toe_tip_world - ankle);
    // Heel: the rearmost vertex of the foot, else a ratio of the front of the foot.
    float back = -1.0f;
    float xmin = 1e9f, xmax = -1e9f;
    for (const auto& v : verts) {
      if (dominated_by(v, l.foot) || (has(l.toes) && dominated_by(v, l.toes))) {
        back = std::max(back, -glm::dot(v.p - ankle, fwd_dir));
        const float across = glm::dot(v.p - ankle, glm::vec3(fwd_dir.z, 0.0f, -fwd_dir.x));
        xmin = std::min(xmin, across);
        xmax = std::max(xmax, across);
      }
    }
    if (back <= 0.0f) {
      back = kHeelPerFrontFoot * front_len;
    } else {
      half_width_sum += 0.5f * (xmax - xmin);
      ++half_width_n;
    }
    const glm::vec3 heel = -fwd_dir * back + glm::vec3(0.0f, -ankle.y, 0.0f);
    (side == Side::left ? s.left_heel : s.right_heel) = heel;
    foot_length_sum += back + front_len;
  }
  s.foot_half_width = half_width_n > 0 ? half_width_sum / static_cast<float>(half_width_n)
                                       : kHalfWidthPerFoot * 0.5f * foot_length_sum;

  // 8. Finger tips: a leaf child ("LeftHandIndex4"), else the last phalanx continued.
  bool estimated_finger = false;
  for (std::size_t i = index(J::leftThumbMetacarpal); i < kJointCount; ++i) {
    const J j = static_cast<J>(i);
    const std::string_view n = name(j);
    if (!s.present[i] || n.substr(n.size() - 6) != "Distal") continue;
    if (auto p = tip_node_pos(j)) {
      s.tip[i] = *p - glm::vec3(0.0f, floor_y, 0.0f) - world[i];
    } else {
      s.tip[i] = kTipPerPhalanx * s.offset[i];
      estimated_finger = true;
    }
  }
  if (estimated_finger) r.warnings.push_back("finger tips estimated from the phalanges");
  // Without a middle finger, hand length comes from a leaf child of the hand or the forearm.
  for (Side side : {Side::left, Side::right}) {
    const J hand = arm(side).hand;
    const J mid = side == Side::left ? J::leftMiddleDistal : J::rightMiddleDistal;
    if (s.present[index(mid)]) continue;
    const glm::vec3 wrist = at(hand);
    glm::vec3 dir = wrist - at(arm(side).lower);
    glm::vec3 end = wrist + kHandPerForearm * dir;
    if (auto p = tip_node_pos(hand)) end = *p - glm::vec3(0.0f, floor_y, 0.0f);
    // The absent middle finger sits at the wrist (zero offsets), so its tip is from the wrist.
    s.tip[index(mid)] = end - wrist;
  }

  r.skeleton = std::move(s);
  return r;
}

bool noop_image_loader(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                       const unsigned char*, int, void*) {
  return true;  // images are not needed for the skeleton
}

LoadResult load(std::span<const std::uint8_t> bytes, std::string_view source,
                const std::string& base_dir, tinygltf::Model* model_out) {
  try {
    if (bytes.empty()) return fail(source, "the file is empty");
    if (bytes.size() > std::numeric_limits<unsigned int>::max()) {
      return fail(source, "the file is too large");
    }
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(noop_image_loader, nullptr);
    Model model;
    std::string err, warn;
    const bool glb = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    const auto len = static_cast<unsigned int>(bytes.size());
    const bool ok =
        glb ? loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), len, base_dir)
            : loader.LoadASCIIFromString(
                  &model, &err, &warn, reinterpret_cast<const char*>(bytes.data()), len, base_dir);
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
      std::replace(err.begin(), err.end(), '\n', ' ');
      return fail(source, "not a readable glTF file: " + (err.empty() ? "unknown error" : err));
    }
    LoadResult r = build(model, source);
    if (model_out && r.ok()) *model_out = std::move(model);
    return r;
  } catch (const std::exception& e) {
    return fail(source, std::string("not a readable glTF file: ") + e.what());
  } catch (...) {
    return fail(source, "not a readable glTF file");
  }
}

}  // namespace

std::string_view to_string(BoneMapping m) {
  switch (m) {
    case BoneMapping::none:
      return "none";
    case BoneMapping::vrm1:
      return "the VRMC_vrm humanoid";
    case BoneMapping::vrm0:
      return "the VRM 0.x humanoid";
    case BoneMapping::extras:
      return "the scene's humanoid extras";
    case BoneMapping::vrm_names:
      return "VRM node names";
    case BoneMapping::mixamo:
      return "Mixamo node names";
    case BoneMapping::humanoid_names:
      return "Unity humanoid node names";
    case BoneMapping::unreal:
      return "Unreal mannequin node names";
  }
  return "none";
}

std::optional<JointId> mixamo_bone(std::string_view node_name) {
  const std::string_view n = strip_mixamo_prefix(node_name);
  struct Entry {
    std::string_view mixamo;
    J left, right;
  };
  // clang-format off
  static constexpr Entry kSided[] = {
    {"Shoulder", J::leftShoulder, J::rightShoulder},
    {"Arm", J::leftUpperArm, J::rightUpperArm},
    {"ForeArm", J::leftLowerArm, J::rightLowerArm},
    {"Hand", J::leftHand, J::rightHand},
    {"UpLeg", J::leftUpperLeg, J::rightUpperLeg},
    {"Leg", J::leftLowerLeg, J::rightLowerLeg},
    {"Foot", J::leftFoot, J::rightFoot},
    {"ToeBase", J::leftToes, J::rightToes},
    {"HandThumb1", J::leftThumbMetacarpal, J::rightThumbMetacarpal},
    {"HandThumb2", J::leftThumbProximal, J::rightThumbProximal},
    {"HandThumb3", J::leftThumbDistal, J::rightThumbDistal},
    {"HandIndex1", J::leftIndexProximal, J::rightIndexProximal},
    {"HandIndex2", J::leftIndexIntermediate, J::rightIndexIntermediate},
    {"HandIndex3", J::leftIndexDistal, J::rightIndexDistal},
    {"HandMiddle1", J::leftMiddleProximal, J::rightMiddleProximal},
    {"HandMiddle2", J::leftMiddleIntermediate, J::rightMiddleIntermediate},
    {"HandMiddle3", J::leftMiddleDistal, J::rightMiddleDistal},
    {"HandRing1", J::leftRingProximal, J::rightRingProximal},
    {"HandRing2", J::leftRingIntermediate, J::rightRingIntermediate},
    {"HandRing3", J::leftRingDistal, J::rightRingDistal},
    {"HandPinky1", J::leftLittleProximal, J::rightLittleProximal},
    {"HandPinky2", J::leftLittleIntermediate, J::rightLittleIntermediate},
    {"HandPinky3", J::leftLittleDistal, J::rightLittleDistal},
  };
  // clang-format on
  if (n == "Hips") return J::hips;
  if (n == "Spine") return J::spine;
  if (n == "Spine2") return J::chest;
  if (n == "Neck") return J::neck;
  if (n == "Head") return J::head;
  for (const char* side : {"Left", "Right"}) {
    const std::string_view s = side;
    if (n.substr(0, s.size()) != s) continue;
    const std::string_view rest = n.substr(s.size());
    for (const Entry& e : kSided) {
      if (rest == e.mixamo) return s == "Left" ? e.left : e.right;
    }
  }
  return std::nullopt;
}

LoadResult load_gltf(const std::string& path, tinygltf::Model* model) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(path, "cannot open the file");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) return fail(path, "cannot read the file");
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? std::string() : path.substr(0, slash);
  const std::string file = slash == std::string::npos ? path : path.substr(slash + 1);
  LoadResult r = load(bytes, file, dir, model);
  if (!r.error.empty()) r.error = path + r.error.substr(file.size());
  return r;
}

LoadResult load_gltf_memory(std::span<const std::uint8_t> bytes, std::string_view source,
                            tinygltf::Model* model) {
  return load(bytes, source, "", model);
}

}  // namespace engine::skeleton
