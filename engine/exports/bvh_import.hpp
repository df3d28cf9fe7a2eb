// A BVH reader: any hierarchy, any channel layout (0, 3 or 6 channels per joint in any order),
// as written by bvh_export.hpp and by common mocap tools. Used by the round-trip tests and for
// importing motion.
//
// Contract: read_bvh() never throws and never reads past the text; a malformed file comes back
// as an error message "line N: ..." with no partial result. Numbers are read as written (file
// units, degrees); rotation channels compose in the order written (R = R(c1) * R(c2) * R(c3)),
// the usual BVH reading (Blender's too).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace engine::exports {

enum class BvhChannel : unsigned char {
  Xposition,
  Yposition,
  Zposition,
  Xrotation,
  Yrotation,
  Zrotation
};

std::string_view channel_name(BvhChannel c);  // "Xposition" ...

struct BvhJoint {
  std::string name;
  int parent = -1;  // index into BvhFile::joints, -1 for a ROOT
  glm::dvec3 offset{0.0};
  std::vector<BvhChannel> channels;
  std::optional<glm::dvec3> end_site;  // the End Site's offset, if the joint has one
  std::size_t first_channel = 0;       // index of channels[0] in a frame's values
};

struct BvhFile {
  std::vector<BvhJoint> joints;  // in file order (parents precede children)
  double frame_time = 0.0;       // seconds
  std::size_t channel_count = 0;
  std::vector<std::vector<double>> frames;  // each has channel_count values

  // Joint index by name, -1 if absent.
  int find(std::string_view name) const;
};

struct BvhReadResult {
  std::optional<BvhFile> file;
  std::string error;  // set when file is empty
};

// Limits: at most 1024 joints, 10 million values.
BvhReadResult read_bvh(std::string_view text);

// Joint `j`'s local transform in frame `f` (< frames.size()): the composed rotation channels
// (identity without any) and the position channels (zero for absent ones; for the root of a
// file from bvh_export.hpp, the absolute position).
glm::dquat local_rotation(const BvhFile& b, std::size_t f, std::size_t j);
glm::dvec3 local_position(const BvhFile& b, std::size_t f, std::size_t j);

}  // namespace engine::exports
