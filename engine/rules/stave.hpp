// The stave's vertical scale (seed Eq. 1): stave heights 1 (the floor) to 6 (full reach above
// the head) mapped onto a skeleton's rest heights, piecewise linear between its six levels
// (skeleton::Measures::stave), and back.
#pragma once

#include "engine/skeleton/skeleton.hpp"

namespace engine::rules {

// Stave height -> height above the floor in the rest pose; heights outside 1..6 are clamped.
float stave_y(const skeleton::Measures& m, double h);

// Height above the floor -> stave height, the inverse of stave_y (1 below the floor level, 6
// above the top level).
double stave_height(const skeleton::Measures& m, double y);

}  // namespace engine::rules
