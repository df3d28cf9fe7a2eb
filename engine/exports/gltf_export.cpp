#include "engine/exports/gltf_export.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "engine/exports/frame_grid.hpp"

namespace engine::exports {
namespace {

using skeleton::JointId;
using skeleton::kJointCount;

}  // namespace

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

namespace {

tinygltf::Value dancer_extras(const motion::DancerTrack& t, int animation, std::size_t slot) {
  tinygltf::Value::Object o;
  o["id"] = tinygltf::Value(t.id);
  o["name"] = tinygltf::Value(t.name);
  o["animation"] = tinygltf::Value(animation);
  o["root"] = tinygltf::Value(root_node(slot));
  o["hips"] = tinygltf::Value(joint_node(slot, JointId::hips));
  o["mesh"] = tinygltf::Value(mesh_node(slot));
  return tinygltf::Value(o);
}

struct Marker {
  double time;
  const motion::DancerTrack* track;
  const motion::Key* key;
};

}  // namespace

tinygltf::Value timeline(const std::vector<const motion::DancerTrack*>& tracks, double fps,
                         double duration) {
  std::vector<Marker> markers;
  for (const motion::DancerTrack* t : tracks)
    for (const motion::Key& k : t->keys) markers.push_back({k.time, t, &k});
  std::stable_sort(markers.begin(), markers.end(),
                   [](const Marker& a, const Marker& b) { return a.time < b.time; });
  tinygltf::Value::Array list;
  for (const Marker& mk : markers) {
    tinygltf::Value::Object o;
    char count[32];
    std::snprintf(count, sizeof count, "%g", mk.key->count);
    o["name"] = tinygltf::Value(mk.track->id + " bar " + std::to_string(mk.key->bar) + " count " +
                                count);
    o["dancer"] = tinygltf::Value(mk.track->id);
    o["bar"] = tinygltf::Value(static_cast<int>(mk.key->bar));
    o["count"] = tinygltf::Value(mk.key->count);
    o["time"] = tinygltf::Value(mk.time);
    o["frame"] = tinygltf::Value(mk.time * fps);
    list.push_back(tinygltf::Value(o));
  }
  tinygltf::Value::Object o;
  o["fps"] = tinygltf::Value(fps);
  o["frame_start"] = tinygltf::Value(0);
  o["frame_end"] = tinygltf::Value(static_cast<int>(last_frame(duration, fps)));
  o["duration"] = tinygltf::Value(duration);
  o["markers"] = tinygltf::Value(list);
  return tinygltf::Value(o);
}

namespace {

// Moves a node's child references by `shift` (an avatar node copied into a dancer's slot).
void shift_nodes(tinygltf::Node& n, int shift) {
  for (int& c : n.children) c += shift;
}

// The VRMC_vrm 1.0 extension (gltf_export.hpp): the humanoid bone map and the meta.
void add_vrm(tinygltf::Model& model, const tinygltf::Value::Object& humanoid, const VrmMeta& v) {
  tinygltf::Value::Object meta;
  meta["name"] = tinygltf::Value(v.name);
  tinygltf::Value::Array authors;
  authors.push_back(tinygltf::Value(v.author));
  meta["authors"] = tinygltf::Value(authors);
  meta["licenseUrl"] = tinygltf::Value(v.license_url);
  meta["avatarPermission"] = tinygltf::Value(v.avatar_permission);
  meta["commercialUsage"] = tinygltf::Value(v.commercial_usage);
  meta["creditNotation"] = tinygltf::Value(v.credit_notation);
  meta["allowRedistribution"] = tinygltf::Value(v.allow_redistribution);
  meta["modification"] = tinygltf::Value(v.modification);
  meta["allowExcessivelyViolentUsage"] = tinygltf::Value(false);
  meta["allowExcessivelySexualUsage"] = tinygltf::Value(false);
  meta["allowPoliticalOrReligiousUsage"] = tinygltf::Value(false);
  meta["allowAntisocialOrHateUsage"] = tinygltf::Value(false);
  tinygltf::Value::Object vrm;
  vrm["specVersion"] = tinygltf::Value(std::string("1.0"));
  vrm["meta"] = tinygltf::Value(meta);
  vrm["humanoid"] = tinygltf::Value(humanoid);
  model.extensions["VRMC_vrm"] = tinygltf::Value(vrm);
  model.extensionsUsed.push_back("VRMC_vrm");
}

}  // namespace

std::vector<double> sample_times(const motion::Motion& m, double fps) {
  const std::size_t last = last_frame(std::max(0.0, m.duration()), fps);
  std::vector<double> out(last + 1);
  for (std::size_t i = 0; i <= last; ++i) out[i] = frame_time(i, fps);
  return out;
}

tinygltf::Model build_animated_model(const motion::Motion& m, const GltfExportOptions& o) {
  const double fps = o.fps > 0.0 && std::isfinite(o.fps) ? o.fps : 30.0;
  const tinygltf::Model avatar_model = avatar::build_model(m.skeleton(), o.avatar);
  tinygltf::Model model = avatar_model;
  model.asset.generator = "Arabesque exporter";
  model.nodes.clear();
  model.meshes.clear();
  model.skins.clear();
  model.scenes[0].nodes.clear();

  std::vector<std::size_t> dancers = o.dancers;
  if (dancers.empty())
    for (std::size_t d = 0; d < m.dancer_count(); ++d) dancers.push_back(d);
  const bool qualified = dancers.size() > 1;

  // The avatar's nodes 0..kMeshNode become slot k's nodes 1..kMeshNode+1 after its root node.
  const tinygltf::Mesh& base_mesh = avatar_model.meshes[0];
  const tinygltf::Skin& base_skin = avatar_model.skins[0];
  const std::size_t slots = std::max<std::size_t>(dancers.size(), 1);  // no dancer: the avatar
  for (std::size_t slot = 0; slot < slots; ++slot) {
    const motion::DancerTrack* track = dancers.empty() ? nullptr : &m.dancer(dancers[slot]);
    const std::string label = track ? "dancer " + track->id : "dancer";
    const int shift = root_node(slot) + 1;
    tinygltf::Node root;
    root.name = label;
    root.children = {joint_node(slot, JointId::hips)};
    model.nodes.push_back(root);
    for (std::size_t i = 0; i <= static_cast<std::size_t>(avatar::kMeshNode); ++i) {
      tinygltf::Node n = avatar_model.nodes[i];
      shift_nodes(n, shift);
      if (n.mesh >= 0) {
        n.mesh = static_cast<int>(model.meshes.size());
        n.skin = static_cast<int>(model.skins.size());
        n.name = label + " mesh";
      } else if (qualified) {
        n.name = track->id + "_" + n.name;
      }
      model.nodes.push_back(std::move(n));
    }
    tinygltf::Mesh mesh = base_mesh;
    mesh.name = label;
    model.meshes.push_back(std::move(mesh));
    tinygltf::Skin skin = base_skin;
    for (int& j : skin.joints) j += shift;
    skin.skeleton = joint_node(slot, JointId::hips);
    skin.name = label;
    model.skins.push_back(std::move(skin));
    model.scenes[0].nodes.push_back(root_node(slot));
    model.scenes[0].nodes.push_back(mesh_node(slot));
  }

  // The bone map names slot 0's nodes.
  tinygltf::Value::Object extras;
  if (model.scenes[0].extras.IsObject())
    extras = model.scenes[0].extras.Get<tinygltf::Value::Object>();
  if (extras.count("humanoid") && extras["humanoid"].Has("humanBones")) {
    tinygltf::Value::Object humanoid = extras["humanoid"].Get<tinygltf::Value::Object>();
    tinygltf::Value::Object bones = humanoid["humanBones"].Get<tinygltf::Value::Object>();
    for (auto& [name, bone] : bones) {
      tinygltf::Value::Object b = bone.Get<tinygltf::Value::Object>();
      b["node"] = tinygltf::Value(b["node"].GetNumberAsInt() + 1);
      bone = tinygltf::Value(b);
    }
    humanoid["humanBones"] = tinygltf::Value(bones);
    extras["humanoid"] = tinygltf::Value(humanoid);
    if (dancers.size() == 1) add_vrm(model, humanoid, o.vrm);
  }

  // One input accessor: the frame grid.
  const std::vector<double> times = sample_times(m, fps);
  const double duration = std::max(0.0, m.duration());
  const std::size_t n = times.size();
  std::vector<float> input(n);
  for (std::size_t i = 0; i < n; ++i) input[i] = static_cast<float>(times[i]);
  const int in_acc =
      dancers.empty() ? -1 : avatar::append_accessor(model, input, TINYGLTF_TYPE_SCALAR, true);

  // Per dancer: its channels' samplers (accessors), added to every animation that holds it.
  struct Track {
    int node;
    const char* path;
    int output;
  };
  std::vector<std::vector<Track>> per_dancer;
  std::vector<const motion::DancerTrack*> tracks;
  for (std::size_t slot = 0; slot < dancers.size(); ++slot) {
    tracks.push_back(&m.dancer(dancers[slot]));
    std::vector<std::vector<float>> rot(kJointCount, std::vector<float>(n * 4));
    std::vector<float> root(n * 3);
    std::array<glm::quat, kJointCount> local{};
    std::array<std::array<double, 4>, kJointCount> prev{};
    for (std::size_t i = 0; i < n; ++i) {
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
    std::vector<Track> t;
    t.push_back({joint_node(slot, JointId::hips), "translation",
                 avatar::append_accessor(model, root, TINYGLTF_TYPE_VEC3, false)});
    for (std::size_t j = 0; j < kJointCount; ++j)
      t.push_back({joint_node(slot, static_cast<JointId>(j)), "rotation",
                   avatar::append_accessor(model, rot[j], TINYGLTF_TYPE_VEC4, false)});
    per_dancer.push_back(std::move(t));
  }

  auto add_animation = [&](const std::string& name, const std::vector<std::size_t>& slots_in) {
    tinygltf::Animation anim;
    anim.name = name;
    std::vector<const motion::DancerTrack*> held;
    for (std::size_t slot : slots_in) {
      held.push_back(tracks[slot]);
      for (const Track& t : per_dancer[slot]) {
        tinygltf::AnimationSampler s;
        s.input = in_acc;
        s.output = t.output;
        s.interpolation = "LINEAR";
        anim.samplers.push_back(s);
        tinygltf::AnimationChannel c;
        c.sampler = static_cast<int>(anim.samplers.size()) - 1;
        c.target_node = t.node;
        c.target_path = t.path;
        anim.channels.push_back(c);
      }
    }
    tinygltf::Value::Object ex = timeline(held, fps, duration).Get<tinygltf::Value::Object>();
    tinygltf::Value::Array ids;
    for (const auto* t : held) ids.push_back(tinygltf::Value(t->id));
    ex["dancers"] = tinygltf::Value(ids);
    anim.extras = tinygltf::Value(ex);
    model.animations.push_back(std::move(anim));
    return static_cast<int>(model.animations.size()) - 1;
  };

  tinygltf::Value::Array extras_dancers;
  if (!dancers.empty()) {
    std::vector<std::size_t> all(dancers.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
    const int first = add_animation(qualified ? "all dancers" : tracks[0]->id, all);
    for (std::size_t slot = 0; slot < dancers.size(); ++slot) {
      const int own = qualified ? add_animation(tracks[slot]->id, {slot}) : first;
      extras_dancers.push_back(dancer_extras(*tracks[slot], own, slot));
    }
  }

  const tinygltf::Value::Object t = timeline(tracks, fps, duration).Get<tinygltf::Value::Object>();
  for (const auto& [k, v] : t) extras[k] = v;
  extras["dancers"] = tinygltf::Value(extras_dancers);
  model.scenes[0].extras = tinygltf::Value(extras);
  return model;
}

std::vector<std::uint8_t> export_glb(const motion::Motion& m, const GltfExportOptions& o) {
  return avatar::write_glb(build_animated_model(m, o));
}

}  // namespace engine::exports
