// bvh_joint_names (avatar_export.hpp): a BVH's joint names taken from the user's own avatar.
#include <set>
#include <string>

#include "engine/exports/avatar_export.hpp"

namespace engine::exports {

std::array<std::string, skeleton::kJointCount> bvh_joint_names(const avatar::Rig& rig) {
  std::array<std::string, skeleton::kJointCount> out;
  std::set<std::string> taken;
  for (std::size_t j = 0; j < skeleton::kJointCount; ++j) {
    const int node = rig.node[j];
    std::string name;
    if (node >= 0 && static_cast<std::size_t>(node) < rig.model.nodes.size())
      name = rig.model.nodes[static_cast<std::size_t>(node)].name;
    for (char& c : name)
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') c = '_';
    if (name.empty()) name = std::string(skeleton::name(static_cast<skeleton::JointId>(j)));
    std::string unique = name;
    for (int n = 2; taken.count(unique); ++n) unique = name + "_" + std::to_string(n);
    taken.insert(unique);
    out[j] = std::move(unique);
  }
  return out;
}

}  // namespace engine::exports
