// The frame grid every animated export (glTF, BVH) samples on, so that frame numbers mean the
// same time in every file: frame i is at i / fps seconds of score time (tempo factor 1), for
// i = 0 .. last_frame(), frame 0 at time 0. The last frame is the first one at or after the
// duration (it may lie up to one frame past it, where the motion holds its last pose).
#pragma once

#include <cstddef>

namespace engine::exports {

// ceil(duration * fps), ignoring a rounding excess of 1e-9 frames; 0 for a duration <= 0.
// fps finite and > 0.
std::size_t last_frame(double duration, double fps);

// i / fps.
inline double frame_time(std::size_t i, double fps) { return static_cast<double>(i) / fps; }

}  // namespace engine::exports
