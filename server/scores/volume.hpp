// The space a dancer takes over a whole score, for the rehearsal page's default framing (the
// notation's per-dancer "volume", server/scores/notation.hpp).
//
// Contract:
//  - The axis-aligned box (stage metres, the motion's frame: +Y up, +Z towards the audience)
//    around every joint of the dancer's sampled motion at the score's default Effort, from time 0
//    to the last key pose: at every key pose and at least every kVolumeStepS seconds between
//    (fewer for a long score: at most kVolumeMaxSamples samples a dancer), so it holds the travel
//    across the stage, jumps and raised arms.
//  - Joints, not the skin: a viewer adds the body's reach beyond them (the fingertips, the
//    skin's width) and its margins; `head_y` is the head joint's highest point, which the top of
//    the head is above.
//  - Pure: no I/O, no allocation per sample.
#pragma once

#include <cstddef>

#include <glm/vec3.hpp>

#include "engine/motion/motion.hpp"

namespace server::scores {

inline constexpr double kVolumeStepS = 1.0 / 30.0;
inline constexpr std::size_t kVolumeMaxSamples = 20000;

struct Volume {
  glm::vec3 min{0.0f}, max{0.0f};
  float head_y = 0.0f;
};

// `dancer` < motion.dancer_count().
Volume dancer_volume(const engine::motion::Motion& motion, std::size_t dancer);

}  // namespace server::scores
