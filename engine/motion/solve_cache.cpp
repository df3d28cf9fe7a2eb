#include "engine/motion/build.hpp"

namespace engine::motion::detail {

const rules::WorldPose& SolveCache::world(std::uint32_t id) {
  Entry& e = entries_[id];
  if (!e.world) e.world = rules::world_pose(solver_.skeleton(), e.pose);
  return *e.world;
}

std::uint32_t SolveCache::solve(const rules::PoseSpec& spec, rules::KeyPose& out) {
  rules::SolveKey key = rules::solve_key(spec);
  auto it = index_.find(key);
  if (it == index_.end()) {
    Entry e;
    solver_.solve(spec, e.pose);
    e.pos = rules::source_positions(spec);
    entries_.push_back(e);
    it = index_.emplace(key, static_cast<std::uint32_t>(entries_.size() - 1)).first;
    out = entries_.back().pose;
    return it->second;
  }
  const Entry& e = entries_[it->second];
  out = e.pose;
  const auto now = rules::source_positions(spec);
  for (std::uint8_t w = 0; w < out.warnings.count; ++w) {
    auto& wp = out.warnings.items[w].pos;
    for (std::size_t f = 0; f < e.pos.size(); ++f) {
      if (e.pos[f] == wp) {
        wp = now[f];
        break;
      }
    }
  }
  return it->second;
}

}  // namespace engine::motion::detail
