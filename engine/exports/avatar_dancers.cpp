// build_avatar_dancers_model (avatar_export.hpp): several dancers in the user's own avatar, one
// copy of its node tree per dancer, merged from one build_avatar_model() per dancer.
//
// Every per-dancer model is the same rig model (its animations dropped the same way) with the
// dancer's animation appended: its nodes, meshes, skins and the accessors before the first one
// the animation uses are identical in all of them. The merge therefore keeps dancer 0's model,
// shares its meshes, materials, textures and images, and appends for each further dancer its
// nodes (skin indices shifted), its skins (joints shifted) and its animation's accessors and
// buffer views (their bytes copied into buffers[0]).
#include <algorithm>
#include <cstring>

#include "engine/exports/avatar_export.hpp"

namespace engine::exports {

namespace {

// The first accessor the model's last animation uses (those before it are the rig's).
int first_animation_accessor(const tinygltf::Model& m) {
  int first = static_cast<int>(m.accessors.size());
  for (const auto& s : m.animations.back().samplers) first = std::min({first, s.input, s.output});
  return first;
}

// Appends accessor `i` of `from` (and its buffer view and bytes) to `to`; returns its index.
int copy_accessor(const tinygltf::Model& from, int i, tinygltf::Model& to) {
  tinygltf::Accessor a = from.accessors[static_cast<std::size_t>(i)];
  const tinygltf::BufferView& v = from.bufferViews[static_cast<std::size_t>(a.bufferView)];
  auto& data = to.buffers[0].data;
  while (data.size() % 4) data.push_back(0);
  tinygltf::BufferView nv = v;
  nv.buffer = 0;
  nv.byteOffset = data.size();
  const auto& src = from.buffers[static_cast<std::size_t>(v.buffer)].data;
  data.insert(data.end(), src.begin() + static_cast<std::ptrdiff_t>(v.byteOffset),
              src.begin() + static_cast<std::ptrdiff_t>(v.byteOffset + v.byteLength));
  to.bufferViews.push_back(nv);
  a.bufferView = static_cast<int>(to.bufferViews.size()) - 1;
  to.accessors.push_back(a);
  return static_cast<int>(to.accessors.size()) - 1;
}

bool skinned_mesh(const tinygltf::Node& n) { return n.mesh >= 0 && n.skin >= 0; }

}  // namespace

std::optional<tinygltf::Model> build_avatar_dancers_model(const motion::Motion& m,
                                                          const avatar::Rig& rig,
                                                          const AvatarExportOptions& o,
                                                          std::vector<std::size_t> dancers) {
  if (dancers.empty())
    for (std::size_t d = 0; d < m.dancer_count(); ++d) dancers.push_back(d);
  std::vector<tinygltf::Model> each;
  for (std::size_t d : dancers) {
    AvatarExportOptions od = o;
    od.dancer = d;
    auto model = build_avatar_model(m, rig, od);
    if (!model || model->animations.size() != 1 || model->buffers.empty()) return std::nullopt;
    each.push_back(std::move(*model));
  }
  tinygltf::Model out = each[0];
  const std::size_t nodes = out.nodes.size(), skins = out.skins.size();
  const int scene_index = out.defaultScene >= 0 ? out.defaultScene : 0;
  const std::vector<int> roots = out.scenes[static_cast<std::size_t>(scene_index)].nodes;
  std::vector<int> scene_nodes;
  tinygltf::Animation all;
  all.name = "all dancers";
  all.extras = out.animations[0].extras;
  tinygltf::Value::Array ids, listed;
  out.animations.clear();
  for (std::size_t k = 0; k < each.size(); ++k) {
    const tinygltf::Model& mk = each[k];
    const motion::DancerTrack& track = m.dancer(dancers[k]);
    const int node_base = k == 0 ? 0 : static_cast<int>(out.nodes.size());
    const int skin_base = k == 0 ? 0 : static_cast<int>(out.skins.size());
    if (k > 0) {
      for (std::size_t i = 0; i < nodes; ++i) {
        tinygltf::Node n = mk.nodes[i];
        for (int& c : n.children) c += node_base;
        if (n.skin >= 0) n.skin += skin_base;
        out.nodes.push_back(std::move(n));
      }
      for (std::size_t i = 0; i < skins; ++i) {
        tinygltf::Skin s = mk.skins[i];
        for (int& j : s.joints) j += node_base;
        if (s.skeleton >= 0) s.skeleton += node_base;
        out.skins.push_back(std::move(s));
      }
    }
    // names unique per dancer: every node of dancer k ends in "_<id>"
    for (std::size_t i = 0; i < nodes; ++i) {
      auto& n = out.nodes[static_cast<std::size_t>(node_base) + i];
      if (!n.name.empty()) n.name += "_" + track.id;
    }
    // the dancer's root: the tree's roots under one node, skinned meshes kept at the scene root
    tinygltf::Node root;
    root.name = "dancer " + track.id;
    for (int r : roots) {
      if (skinned_mesh(out.nodes[static_cast<std::size_t>(r + node_base)]))
        scene_nodes.push_back(r + node_base);
      else
        root.children.push_back(r + node_base);
    }
    out.nodes.push_back(std::move(root));
    scene_nodes.push_back(static_cast<int>(out.nodes.size()) - 1);

    // the dancer's animation, its accessors copied (dancer 0's are in place already)
    tinygltf::Animation a = mk.animations[0];
    if (k > 0) {
      const int first = first_animation_accessor(mk);
      std::vector<int> map(mk.accessors.size(), -1);
      for (auto& s : a.samplers)
        for (int* acc : {&s.input, &s.output}) {
          if (*acc < first) continue;
          auto& mapped = map[static_cast<std::size_t>(*acc)];
          if (mapped < 0) mapped = copy_accessor(mk, *acc, out);
          *acc = mapped;
        }
      for (auto& c : a.channels) c.target_node += node_base;
    }
    for (const auto& c : a.channels) {
      tinygltf::AnimationChannel cc = c;
      all.samplers.push_back(a.samplers[static_cast<std::size_t>(c.sampler)]);
      cc.sampler = static_cast<int>(all.samplers.size()) - 1;
      all.channels.push_back(cc);
    }
    a.name = track.id;
    out.animations.push_back(std::move(a));
    ids.push_back(tinygltf::Value(track.id));
    tinygltf::Value::Object d;
    d["id"] = tinygltf::Value(track.id);
    d["name"] = tinygltf::Value(track.name);
    d["animation"] = tinygltf::Value(static_cast<int>(k) + 1);
    d["hips"] = tinygltf::Value(rig.node[skeleton::index(skeleton::JointId::hips)] + node_base);
    d["root"] = tinygltf::Value(static_cast<int>(out.nodes.size()) - 1);
    listed.push_back(tinygltf::Value(d));
  }
  if (all.extras.IsObject()) {
    auto ex = all.extras.Get<tinygltf::Value::Object>();
    ex["dancers"] = tinygltf::Value(ids);
    all.extras = tinygltf::Value(ex);
  }
  out.animations.insert(out.animations.begin(), std::move(all));
  auto& scene = out.scenes[static_cast<std::size_t>(scene_index)];
  scene.nodes = scene_nodes;
  tinygltf::Value::Object extras;
  if (scene.extras.IsObject()) extras = scene.extras.Get<tinygltf::Value::Object>();
  extras["dancers"] = tinygltf::Value(listed);
  scene.extras = tinygltf::Value(extras);
  return out;
}

std::vector<std::uint8_t> export_avatar_dancers_glb(const motion::Motion& m, const avatar::Rig& rig,
                                                    const AvatarExportOptions& o,
                                                    std::vector<std::size_t> dancers) {
  const auto model = build_avatar_dancers_model(m, rig, o, std::move(dancers));
  return model ? avatar::write_rig_glb(*model) : std::vector<std::uint8_t>{};
}

}  // namespace engine::exports
