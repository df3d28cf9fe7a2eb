#include "engine/exports/frame_grid.hpp"

#include <cmath>

namespace engine::exports {

std::size_t last_frame(double duration, double fps) {
  if (!(duration > 0.0) || !(fps > 0.0) || !std::isfinite(duration * fps)) return 0;
  return static_cast<std::size_t>(std::ceil(duration * fps - 1e-9));
}

}  // namespace engine::exports
