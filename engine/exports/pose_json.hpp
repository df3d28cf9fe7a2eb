// The pose JSON of `arabesque pose` and `GET /api/scores/{id}/poses`: format arabesque.pose/1
// (engine/exports/README.md). Positions are world metres, rotations joint-local relative to the bind pose,
// written [x, y, z, w]; numbers are rounded to 6 decimals (0.001 mm, 1e-6 of a quaternion).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/motion/timing.hpp"
#include "engine/rules/solver.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::exports {

struct DancerPose {
  std::string_view id;
  const rules::KeyPose* pose = nullptr;  // not owned
};

struct PoseFrame {
  double time = 0.0;  // seconds from the start
  std::uint32_t bar = 1;
  double count = 1.0;
  bool key = false;
  std::vector<DancerPose> dancers;
};

// The key poses of a score as frames: one per distinct key time, each listing the dancers that
// have a key pose then (key: true). `keys` is rules::solve_key_poses' result, which the frames
// point into (not owned).
std::vector<PoseFrame> key_frames(const score::Score& s, const motion::Timing& timing,
                                  const std::vector<std::vector<rules::KeyPoseAt>>& keys);

// Writes the whole document. `file` names the score in each warning's place ("file:line:col").
std::string pose_json(const skeleton::Skeleton& s, std::span<const PoseFrame> frames,
                      std::string_view file);

}  // namespace engine::exports
