// The pose JSON of `arabesque pose` and `GET /api/scores/{id}/poses`: format arabesque.pose/1
// (interfaces.md). Positions are world metres, rotations joint-local relative to the bind pose,
// written [x, y, z, w]; numbers are rounded to 6 decimals (0.001 mm, 1e-6 of a quaternion).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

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

// Writes the whole document. `file` names the score in each warning's place ("file:line:col").
std::string pose_json(const skeleton::Skeleton& s, std::span<const PoseFrame> frames,
                      std::string_view file);

}  // namespace engine::exports
