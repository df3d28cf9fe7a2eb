#include "server/scores/volume.hpp"

#include <algorithm>
#include <array>

#include <glm/common.hpp>
#include <glm/gtc/quaternion.hpp>

#include "engine/skeleton/skeleton.hpp"

namespace server::scores {

Volume dancer_volume(const engine::motion::Motion& motion, std::size_t dancer) {
  namespace sk = engine::skeleton;
  const auto& skeleton = motion.skeleton();
  const double duration = std::max(0.0, motion.duration());
  const double step = std::max(kVolumeStepS, duration / static_cast<double>(kVolumeMaxSamples));
  std::array<glm::quat, sk::kJointCount> local{};
  std::array<glm::quat, sk::kJointCount> rot{};
  std::array<glm::vec3, sk::kJointCount> pos{};
  glm::vec3 root{0.0f};
  Volume v{glm::vec3(1e30f), glm::vec3(-1e30f), -1e30f};
  const std::size_t head = sk::index(sk::JointId::head);
  auto add = [&](double t) {
    motion.sample(dancer, t, {}, local, root);
    sk::forward(skeleton, local, root, rot, pos);
    for (const auto& p : pos) {
      v.min = glm::min(v.min, p);
      v.max = glm::max(v.max, p);
    }
    v.head_y = std::max(v.head_y, pos[head].y);
  };
  for (double t = 0.0; t < duration; t += step) add(t);
  add(duration);
  for (const auto& k : motion.dancer(dancer).keys) add(k.time);
  return v;
}

}  // namespace server::scores
