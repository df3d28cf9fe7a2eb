#include "engine/avatar/rig.hpp"

#include <cmath>
#include <exception>
#include <fstream>
#include <iterator>
#include <sstream>

#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/matrix_decompose.hpp>

namespace engine::avatar {
namespace {

using skeleton::kJointCount;

void decompose(const tinygltf::Node& n, glm::vec3& t, glm::quat& r, glm::vec3& s) {
  t = glm::vec3(0.0f);
  r = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
  s = glm::vec3(1.0f);
  if (n.matrix.size() == 16) {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k) m[c][k] = static_cast<float>(n.matrix[c * 4 + k]);
    glm::vec3 skew;
    glm::vec4 perspective;
    if (glm::decompose(m, s, r, t, skew, perspective)) r = glm::normalize(r);
    return;
  }
  if (n.translation.size() == 3)
    t = glm::vec3(static_cast<float>(n.translation[0]), static_cast<float>(n.translation[1]),
                  static_cast<float>(n.translation[2]));
  if (n.rotation.size() == 4)
    r = glm::normalize(glm::quat(static_cast<float>(n.rotation[3]),
                                 static_cast<float>(n.rotation[0]),
                                 static_cast<float>(n.rotation[1]),
                                 static_cast<float>(n.rotation[2])));
  if (n.scale.size() == 3)
    s = glm::vec3(static_cast<float>(n.scale[0]), static_cast<float>(n.scale[1]),
                  static_cast<float>(n.scale[2]));
}

glm::mat4 trs(glm::vec3 t, glm::quat r, glm::vec3 s) {
  return glm::translate(glm::mat4(1.0f), t) * glm::mat4_cast(r) * glm::scale(glm::mat4(1.0f), s);
}

std::string mime_of(const std::string& uri, const std::vector<unsigned char>& bytes) {
  if (bytes.size() >= 8 && bytes[0] == 0x89 && bytes[1] == 'P') return "image/png";
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8) return "image/jpeg";
  const auto dot = uri.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : uri.substr(dot + 1);
  if (ext == "png" || ext == "PNG") return "image/png";
  if (ext == "jpg" || ext == "jpeg" || ext == "JPG" || ext == "JPEG") return "image/jpeg";
  return "application/octet-stream";
}

void append_view(tinygltf::Model& m, const std::vector<unsigned char>& bytes, int& view) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView bv;
  bv.buffer = 0;
  bv.byteOffset = buf.size();
  bv.byteLength = bytes.size();
  buf.insert(buf.end(), bytes.begin(), bytes.end());
  m.bufferViews.push_back(bv);
  view = static_cast<int>(m.bufferViews.size()) - 1;
}

// Every buffer into buffers[0] (each 4-byte aligned), so the model can be one GLB; image files
// next to a .gltf become buffer views.
bool embed(tinygltf::Model& m, const std::string& dir, std::string& error) {
  if (m.buffers.empty()) m.buffers.resize(1);
  std::vector<std::size_t> base(m.buffers.size(), 0);
  for (std::size_t b = 1; b < m.buffers.size(); ++b) {
    auto& buf = m.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    base[b] = buf.size();
    buf.insert(buf.end(), m.buffers[b].data.begin(), m.buffers[b].data.end());
  }
  for (auto& bv : m.bufferViews) {
    if (bv.buffer > 0 && static_cast<std::size_t>(bv.buffer) < base.size()) {
      bv.byteOffset += base[static_cast<std::size_t>(bv.buffer)];
      bv.buffer = 0;
    }
  }
  m.buffers.resize(1);
  m.buffers[0].uri.clear();
  for (auto& img : m.images) {
    if (img.bufferView >= 0 || img.uri.empty() || img.uri.rfind("data:", 0) == 0) continue;
    if (dir.empty()) continue;  // from memory: the URI stays a reference
    std::ifstream in(dir + "/" + img.uri, std::ios::binary);
    if (!in) {
      error = "cannot read the image " + img.uri;
      return false;
    }
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    append_view(m, bytes, img.bufferView);
    img.mimeType = mime_of(img.uri, bytes);
    img.uri.clear();
  }
  return true;
}

RigLoad finish(skeleton::LoadResult r, tinygltf::Model model, const std::string& dir) {
  RigLoad out;
  if (!r.ok()) {
    out.error = r.error;
    return out;
  }
  Rig rig;
  rig.skeleton = std::move(*r.skeleton);
  rig.mapping = r.mapping;
  rig.node = r.node;
  rig.warnings = std::move(r.warnings);
  rig.turn = glm::angleAxis(glm::radians(r.yaw_correction_deg), glm::vec3(0.0f, 1.0f, 0.0f));
  rig.floor_y = r.floor_y;
  std::string error;
  if (!embed(model, dir, error)) {
    out.error = rig.skeleton.source + ": " + error;
    return out;
  }
  const std::size_t n = model.nodes.size();
  rig.parent.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && static_cast<std::size_t>(c) < n && rig.parent[c] < 0 &&
          c != static_cast<int>(i))
        rig.parent[c] = static_cast<int>(i);
  rig.bind_translation.resize(n);
  rig.bind_scale.resize(n);
  rig.bind_rotation.resize(n);
  rig.bind_world_rotation.resize(n);
  rig.joint_of.assign(n, -1);
  for (std::size_t j = 0; j < kJointCount; ++j)
    if (rig.node[j] >= 0) rig.joint_of[static_cast<std::size_t>(rig.node[j])] = static_cast<int>(j);
  for (std::size_t i = 0; i < n; ++i)
    decompose(model.nodes[i], rig.bind_translation[i], rig.bind_rotation[i], rig.bind_scale[i]);
  // Parents first (the same traversal as the loader: a node reached twice keeps its first).
  std::vector<char> done(n, 0);
  for (std::size_t root = 0; root < n; ++root) {
    if (rig.parent[root] >= 0) continue;
    std::vector<int> stack{static_cast<int>(root)};
    done[root] = 1;
    while (!stack.empty()) {
      const int p = stack.back();
      stack.pop_back();
      rig.order.push_back(p);
      const glm::quat pw = rig.parent[p] >= 0 ? rig.bind_world_rotation[rig.parent[p]]
                                              : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
      rig.bind_world_rotation[p] = glm::normalize(pw * rig.bind_rotation[p]);
      for (int c : model.nodes[p].children) {
        if (c < 0 || static_cast<std::size_t>(c) >= n || done[c] || rig.parent[c] != p) continue;
        done[c] = 1;
        stack.push_back(c);
      }
    }
  }
  // Driven nodes are animated, which glTF allows only on TRS nodes.
  for (std::size_t i = 0; i < n; ++i) {
    tinygltf::Node& node = model.nodes[i];
    if (rig.joint_of[i] < 0 || node.matrix.size() != 16) continue;
    node.matrix.clear();
    const glm::vec3 t = rig.bind_translation[i], s = rig.bind_scale[i];
    const glm::quat q = rig.bind_rotation[i];
    node.translation = {t.x, t.y, t.z};
    node.rotation = {q.x, q.y, q.z, q.w};
    node.scale = {s.x, s.y, s.z};
  }
  rig.model = std::move(model);
  out.rig = std::move(rig);
  return out;
}

bool keep_image(const std::string*, const std::string*, const tinygltf::Image*, bool, std::string*,
                void*) {
  return false;  // not written: the image keeps its own URI (or its buffer view)
}

}  // namespace

RigLoad load_rig(const std::string& path) {
  try {
    tinygltf::Model model;
    skeleton::LoadResult r = skeleton::load_gltf(path, &model);
    const auto slash = path.find_last_of('/');
    const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
    return finish(std::move(r), std::move(model), dir);
  } catch (const std::exception& e) {
    RigLoad out;
    out.error = path + ": " + e.what();
    return out;
  }
}

RigLoad load_rig_memory(std::span<const std::uint8_t> bytes, std::string_view source) {
  try {
    tinygltf::Model model;
    skeleton::LoadResult r = skeleton::load_gltf_memory(bytes, source, &model);
    return finish(std::move(r), std::move(model), "");
  } catch (const std::exception& e) {
    RigLoad out;
    out.error = std::string(source) + ": " + e.what();
    return out;
  }
}

void pose_rig(const Rig& rig, std::span<const glm::quat> local, glm::vec3 root, RigPose& out) {
  std::array<glm::quat, kJointCount> wrot;
  std::array<glm::vec3, kJointCount> wpos;
  skeleton::forward(rig.skeleton, local, root, wrot, wpos);
  const std::size_t n = rig.parent.size();
  out.rotation.resize(n);
  std::vector<glm::quat> world(n);
  std::vector<glm::mat4> matrix(n);
  const glm::quat back = glm::inverse(rig.turn);
  const int hips = rig.node[skeleton::index(skeleton::JointId::hips)];
  const glm::vec3 hips_world = back * (root + glm::vec3(0.0f, rig.floor_y, 0.0f));
  out.hips_translation = hips >= 0 ? rig.bind_translation[static_cast<std::size_t>(hips)]
                                   : glm::vec3(0.0f);
  for (int node : rig.order) {
    const auto i = static_cast<std::size_t>(node);
    const int p = rig.parent[i];
    const glm::quat pw = p >= 0 ? world[static_cast<std::size_t>(p)] : glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
    const glm::mat4 pm = p >= 0 ? matrix[static_cast<std::size_t>(p)] : glm::mat4(1.0f);
    const int j = rig.joint_of[i];
    glm::quat q = rig.bind_rotation[i];
    if (j >= 0) {
      const glm::quat d = back * wrot[static_cast<std::size_t>(j)] * rig.turn;
      q = glm::normalize(glm::inverse(pw) * d * rig.bind_world_rotation[i]);
    }
    glm::vec3 t = rig.bind_translation[i];
    if (node == hips) {
      t = glm::vec3(glm::inverse(pm) * glm::vec4(hips_world, 1.0f));
      out.hips_translation = t;
    }
    out.rotation[i] = q;
    world[i] = glm::normalize(pw * q);
    matrix[i] = pm * trs(t, q, rig.bind_scale[i]);
  }
}

std::vector<std::uint8_t> write_rig_glb(const tinygltf::Model& model) {
  tinygltf::TinyGLTF io;
  io.SetImageWriter(keep_image, nullptr);
  std::ostringstream out;
  if (!io.WriteGltfSceneToStream(&model, out, false, true) || !out) return {};
  const std::string bytes = out.str();
  return std::vector<std::uint8_t>(bytes.begin(), bytes.end());
}

}  // namespace engine::avatar
