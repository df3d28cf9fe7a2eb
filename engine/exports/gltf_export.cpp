#include "engine/exports/gltf_export.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace engine::exports {
namespace {

using skeleton::JointId;
using skeleton::kJointCount;

// A grid time this close to a key time is replaced by the key time (seconds).
constexpr double kMergeWindow = 1e-3;

// q in double, normalized, with the sign that keeps it closest to `prev` (the previous key).
std::array<double, 4> continuous(const glm::quat& q, const std::array<double, 4>* prev) {
  std::array<double, 4> v{q.x, q.y, q.z, q.w};
  double n = 0.0;
  for (double c : v) n += c * c;
  n = std::sqrt(n);
  if (!(n > 1e-12)) {
    v = {0.0, 0.0, 0.0, 1.0};
    n = 1.0;
  }
  for (double& c : v) c /= n;
  double dot = 0.0;
  if (prev) {
    for (int i = 0; i < 4; ++i) dot += v[i] * (*prev)[i];
  } else {
    dot = v[3];  // the first key: w >= 0
  }
  if (dot < 0.0)
    for (double& c : v) c = -c;
  return v;
}

tinygltf::Value dancer_extras(const motion::DancerTrack& t, int animation, std::size_t slot) {
  tinygltf::Value::Object o;
  o["id"] = tinygltf::Value(t.id);
  o["name"] = tinygltf::Value(t.name);
  o["animation"] = tinygltf::Value(animation);
  o["hips"] = tinygltf::Value(joint_node(slot, JointId::hips));
  o["mesh"] = tinygltf::Value(mesh_node(slot));
  return tinygltf::Value(o);
}

}  // namespace

std::vector<double> sample_times(const motion::Motion& m, std::size_t dancer, double fps) {
  const double duration = std::max(0.0, m.duration());
  std::vector<double> keys;
  for (const motion::Key& k : m.dancer(dancer).keys)
    if (k.time > 0.0 && k.time < duration) keys.push_back(k.time);
  keys.push_back(0.0);
  keys.push_back(duration);
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  std::vector<double> times = keys;
  if (fps > 0.0 && std::isfinite(fps)) {
    for (std::size_t i = 1;; ++i) {
      const double t = static_cast<double>(i) / fps;
      if (t >= duration - kMergeWindow) break;
      const auto it = std::lower_bound(keys.begin(), keys.end(), t);
      const bool near_next = it != keys.end() && *it - t < kMergeWindow;
      const bool near_prev = it != keys.begin() && t - *(it - 1) < kMergeWindow;
      if (!near_next && !near_prev) times.push_back(t);
    }
  }
  std::sort(times.begin(), times.end());
  // Keys are stored as float: keep the times strictly increasing after that rounding too.
  std::vector<double> out;
  for (double t : times)
    if (out.empty() || static_cast<float>(t) > static_cast<float>(out.back())) out.push_back(t);
  return out;
}

tinygltf::Model build_animated_model(const motion::Motion& m, const GltfExportOptions& o) {
  tinygltf::Model model = avatar::build_model(m.skeleton(), o.avatar);
  model.asset.generator = "Arabesque exporter";

  std::vector<std::size_t> dancers = o.dancers;
  if (dancers.empty())
    for (std::size_t d = 0; d < m.dancer_count(); ++d) dancers.push_back(d);

  // Slot 0 is the avatar as built; every further slot copies its nodes, mesh and skin.
  const tinygltf::Mesh base_mesh = model.meshes[0];
  const tinygltf::Skin base_skin = model.skins[0];
  const std::vector<tinygltf::Node> base_nodes(model.nodes.begin(),
                                               model.nodes.begin() + kNodesPerDancer);
  model.scenes[0].nodes.clear();
  tinygltf::Value::Array extras_dancers;
  for (std::size_t slot = 0; slot < dancers.size(); ++slot) {
    const motion::DancerTrack& track = m.dancer(dancers[slot]);
    const std::string label = "dancer " + track.id;
    const int shift = static_cast<int>(slot) * kNodesPerDancer;
    if (slot > 0) {
      for (tinygltf::Node n : base_nodes) {
        for (int& c : n.children) c += shift;
        if (n.mesh >= 0) n.mesh = static_cast<int>(model.meshes.size());
        if (n.skin >= 0) n.skin = static_cast<int>(model.skins.size());
        model.nodes.push_back(std::move(n));
      }
      model.meshes.push_back(base_mesh);
      tinygltf::Skin skin = base_skin;
      for (int& j : skin.joints) j += shift;
      skin.skeleton = joint_node(slot, JointId::hips);
      model.skins.push_back(std::move(skin));
    }
    tinygltf::Node& mn = model.nodes[static_cast<std::size_t>(mesh_node(slot))];
    mn.name = label;
    model.meshes[static_cast<std::size_t>(mn.mesh)].name = label;
    model.skins[static_cast<std::size_t>(mn.skin)].name = label;
    model.scenes[0].nodes.push_back(joint_node(slot, JointId::hips));
    model.scenes[0].nodes.push_back(mesh_node(slot));

    // Sample the motion.
    const std::vector<double> times = sample_times(m, dancers[slot], o.fps);
    const std::size_t n = times.size();
    std::vector<float> input(n);
    std::vector<std::vector<float>> rot(kJointCount, std::vector<float>(n * 4));
    std::vector<float> root(n * 3);
    std::array<glm::quat, kJointCount> local{};
    std::array<std::array<double, 4>, kJointCount> prev{};
    for (std::size_t i = 0; i < n; ++i) {
      input[i] = static_cast<float>(times[i]);
      glm::vec3 r(0.0f);
      m.sample(dancers[slot], times[i], o.effort, local, r);
      for (std::size_t j = 0; j < kJointCount; ++j) {
        prev[j] = continuous(local[j], i > 0 ? &prev[j] : nullptr);
        for (int c = 0; c < 4; ++c) rot[j][i * 4 + c] = static_cast<float>(prev[j][c]);
      }
      root[i * 3 + 0] = r.x;
      root[i * 3 + 1] = r.y;
      root[i * 3 + 2] = r.z;
    }

    tinygltf::Animation anim;
    anim.name = track.id;
    const int in_acc = avatar::append_accessor(model, input, TINYGLTF_TYPE_SCALAR, true);
    auto channel = [&](int node, const char* path, int output) {
      tinygltf::AnimationSampler s;
      s.input = in_acc;
      s.output = output;
      s.interpolation = "LINEAR";
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel c;
      c.sampler = static_cast<int>(anim.samplers.size()) - 1;
      c.target_node = node;
      c.target_path = path;
      anim.channels.push_back(c);
    };
    channel(joint_node(slot, JointId::hips), "translation",
            avatar::append_accessor(model, root, TINYGLTF_TYPE_VEC3, false));
    for (std::size_t j = 0; j < kJointCount; ++j) {
      channel(joint_node(slot, static_cast<JointId>(j)), "rotation",
              avatar::append_accessor(model, rot[j], TINYGLTF_TYPE_VEC4, false));
    }
    tinygltf::Value::Object anim_extras;
    anim_extras["fps"] = tinygltf::Value(o.fps);
    anim_extras["dancer"] = tinygltf::Value(track.id);
    anim.extras = tinygltf::Value(anim_extras);
    model.animations.push_back(std::move(anim));
    extras_dancers.push_back(
        dancer_extras(track, static_cast<int>(model.animations.size()) - 1, slot));
  }
  if (dancers.empty()) {  // no dancer to export: the bare avatar stays in the scene
    model.scenes[0].nodes = {joint_node(0, JointId::hips), mesh_node(0)};
  }

  tinygltf::Value::Object extras;
  if (model.scenes[0].extras.IsObject())
    extras = model.scenes[0].extras.Get<tinygltf::Value::Object>();
  extras["dancers"] = tinygltf::Value(extras_dancers);
  model.scenes[0].extras = tinygltf::Value(extras);
  return model;
}

std::vector<std::uint8_t> export_glb(const motion::Motion& m, const GltfExportOptions& o) {
  return avatar::write_glb(build_animated_model(m, o));
}

}  // namespace engine::exports
