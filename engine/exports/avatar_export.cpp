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

}  // namespace

std::optional<tinygltf::Model> build_avatar_model(const motion::Motion& m, const avatar::Rig& rig,
                                                  const AvatarExportOptions& o) {
  if (o.dancer >= m.dancer_count() || !same_body(m.skeleton(), rig.skeleton)) return std::nullopt;
  const double fps = o.fps > 0.0 && std::isfinite(o.fps) ? o.fps : 30.0;
  tinygltf::Model model = rig.model;
  model.animations.clear();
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
