#include "engine/exports/avatar_export.hpp"

#include <array>
#include <cmath>

#include "engine/avatar/avatar.hpp"
#include "engine/exports/frame_grid.hpp"
#include "engine/exports/gltf_export.hpp"

namespace engine::exports {

namespace {

bool same_body(const skeleton::Skeleton& a, const skeleton::Skeleton& b) {
  for (std::size_t j = 0; j < skeleton::kJointCount; ++j) {
    if (a.present[j] != b.present[j] || glm::length(a.offset[j] - b.offset[j]) > 1e-6f)
      return false;
  }
  return true;
}

// Removes the file's own animations and the accessors and buffer views only they used (their
// bytes stay in the buffer, unreferenced), renumbering every reference to the ones kept.
void drop_animations(tinygltf::Model& m) {
  std::vector<char> anim_acc(m.accessors.size(), 0), used_acc(m.accessors.size(), 0);
  auto mark = [](std::vector<char>& v, int i) {
    if (i >= 0 && static_cast<std::size_t>(i) < v.size()) v[static_cast<std::size_t>(i)] = 1;
  };
  for (const auto& a : m.animations)
    for (const auto& s : a.samplers) mark(anim_acc, s.input), mark(anim_acc, s.output);
  m.animations.clear();
  for (const auto& mesh : m.meshes)
    for (const auto& p : mesh.primitives) {
      mark(used_acc, p.indices);
      for (const auto& [k, v] : p.attributes) mark(used_acc, v);
      for (const auto& t : p.targets)
        for (const auto& [k, v] : t) mark(used_acc, v);
    }
  for (const auto& skin : m.skins) mark(used_acc, skin.inverseBindMatrices);
  std::vector<int> acc_map(m.accessors.size(), -1);
  std::vector<tinygltf::Accessor> kept;
  std::vector<char> dropped_view(m.bufferViews.size(), 0), used_view(m.bufferViews.size(), 0);
  for (std::size_t i = 0; i < m.accessors.size(); ++i) {
    if (anim_acc[i] && !used_acc[i]) {
      mark(dropped_view, m.accessors[i].bufferView);
      continue;
    }
    acc_map[i] = static_cast<int>(kept.size());
    kept.push_back(std::move(m.accessors[i]));
  }
  m.accessors = std::move(kept);
  auto remap_acc = [&](int& i) {
    if (i >= 0 && static_cast<std::size_t>(i) < acc_map.size()) i = acc_map[static_cast<std::size_t>(i)];
  };
  for (auto& mesh : m.meshes)
    for (auto& p : mesh.primitives) {
      remap_acc(p.indices);
      for (auto& [k, v] : p.attributes) remap_acc(v);
      for (auto& t : p.targets)
        for (auto& [k, v] : t) remap_acc(v);
    }
  for (auto& skin : m.skins) remap_acc(skin.inverseBindMatrices);
  for (const auto& a : m.accessors) {
    mark(used_view, a.bufferView);
    if (a.sparse.isSparse) mark(used_view, a.sparse.indices.bufferView), mark(used_view, a.sparse.values.bufferView);
  }
  for (const auto& img : m.images) mark(used_view, img.bufferView);
  std::vector<int> view_map(m.bufferViews.size(), -1);
  std::vector<tinygltf::BufferView> views;
  for (std::size_t i = 0; i < m.bufferViews.size(); ++i) {
    if (dropped_view[i] && !used_view[i]) continue;
    view_map[i] = static_cast<int>(views.size());
    views.push_back(std::move(m.bufferViews[i]));
  }
  m.bufferViews = std::move(views);
  auto remap_view = [&](int& i) {
    if (i >= 0 && static_cast<std::size_t>(i) < view_map.size()) i = view_map[static_cast<std::size_t>(i)];
  };
  for (auto& a : m.accessors) {
    remap_view(a.bufferView);
    if (a.sparse.isSparse) remap_view(a.sparse.indices.bufferView), remap_view(a.sparse.values.bufferView);
  }
  for (auto& img : m.images) remap_view(img.bufferView);
}

}  // namespace

std::optional<tinygltf::Model> build_avatar_model(const motion::Motion& m, const avatar::Rig& rig,
                                                  const AvatarExportOptions& o) {
  if (o.dancer >= m.dancer_count() || !same_body(m.skeleton(), rig.skeleton)) return std::nullopt;
  const double fps = o.fps > 0.0 && std::isfinite(o.fps) ? o.fps : 30.0;
  tinygltf::Model model = rig.model;
  drop_animations(model);
  if (model.scenes.empty()) {
    tinygltf::Scene scene;
    for (std::size_t i = 0; i < rig.parent.size(); ++i)
      if (rig.parent[i] < 0) scene.nodes.push_back(static_cast<int>(i));
    model.scenes.push_back(scene);
    model.defaultScene = 0;
  }

  const std::vector<double> times = sample_times(m, fps);
  const std::size_t n = times.size();
  std::vector<float> input(n);
  for (std::size_t i = 0; i < n; ++i) input[i] = static_cast<float>(times[i]);
  const int in_acc = avatar::append_accessor(model, input, TINYGLTF_TYPE_SCALAR, true);

  std::vector<int> driven;
  for (std::size_t i = 0; i < rig.joint_of.size(); ++i)
    if (rig.joint_of[i] >= 0) driven.push_back(static_cast<int>(i));
  std::vector<std::vector<float>> rot(driven.size(), std::vector<float>(n * 4));
  std::vector<std::array<double, 4>> prev(driven.size());
  std::vector<float> hips(n * 3);
  std::array<glm::quat, skeleton::kJointCount> local{};
  avatar::RigPose pose;
  for (std::size_t i = 0; i < n; ++i) {
    glm::vec3 root(0.0f);
    m.sample(o.dancer, times[i], o.effort, local, root);
    avatar::pose_rig(rig, local, root, pose);
    for (std::size_t k = 0; k < driven.size(); ++k) {
      prev[k] = continuous(pose.rotation[static_cast<std::size_t>(driven[k])],
                           i > 0 ? &prev[k] : nullptr);
      for (int c = 0; c < 4; ++c) rot[k][i * 4 + c] = static_cast<float>(prev[k][c]);
    }
    for (int c = 0; c < 3; ++c) hips[i * 3 + c] = pose.hips_translation[c];
  }

  const motion::DancerTrack& track = m.dancer(o.dancer);
  tinygltf::Animation anim;
  anim.name = track.id;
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
  const int hips_node = rig.node[skeleton::index(skeleton::JointId::hips)];
  channel(hips_node, "translation", avatar::append_accessor(model, hips, TINYGLTF_TYPE_VEC3, false));
  for (std::size_t k = 0; k < driven.size(); ++k)
    channel(driven[k], "rotation", avatar::append_accessor(model, rot[k], TINYGLTF_TYPE_VEC4, false));

  const double duration = std::max(0.0, m.duration());
  const std::vector<const motion::DancerTrack*> tracks{&track};
  tinygltf::Value::Object ex = timeline(tracks, fps, duration).Get<tinygltf::Value::Object>();
  tinygltf::Value::Array ids;
  ids.push_back(tinygltf::Value(track.id));
  ex["dancers"] = tinygltf::Value(ids);
  anim.extras = tinygltf::Value(ex);
  model.animations.push_back(std::move(anim));

  auto& scene = model.scenes[static_cast<std::size_t>(model.defaultScene >= 0 ? model.defaultScene : 0)];
  tinygltf::Value::Object extras;
  if (scene.extras.IsObject()) extras = scene.extras.Get<tinygltf::Value::Object>();
  const tinygltf::Value times_extras = timeline(tracks, fps, duration);
  for (const auto& [k, v] : times_extras.Get<tinygltf::Value::Object>()) extras[k] = v;
  tinygltf::Value::Object d;
  d["id"] = tinygltf::Value(track.id);
  d["name"] = tinygltf::Value(track.name);
  d["animation"] = tinygltf::Value(0);
  d["hips"] = tinygltf::Value(hips_node);
  tinygltf::Value::Array dancers;
  dancers.push_back(tinygltf::Value(d));
  extras["dancers"] = tinygltf::Value(dancers);
  scene.extras = tinygltf::Value(extras);
  return model;
}

std::vector<std::uint8_t> export_avatar_glb(const motion::Motion& m, const avatar::Rig& rig,
                                            const AvatarExportOptions& o) {
  const auto model = build_avatar_model(m, rig, o);
  return model ? avatar::write_rig_glb(*model) : std::vector<std::uint8_t>{};
}

}  // namespace engine::exports
