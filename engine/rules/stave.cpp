#include "engine/rules/stave.hpp"

#include <algorithm>
#include <cmath>

namespace engine::rules {

float stave_y(const skeleton::Measures& m, double h) {
  const double hc = std::clamp(h, 1.0, 6.0);
  const int lo = std::min(5, static_cast<int>(std::floor(hc)));
  const double p = hc - lo;  // Eq. 1
  return static_cast<float>(m.stave[lo] + p * (m.stave[lo + 1] - m.stave[lo]));
}

double stave_height(const skeleton::Measures& m, double y) {
  if (y <= m.stave[1]) return 1.0;
  for (int i = 1; i < 6; ++i)
    if (y <= m.stave[i + 1]) return i + (y - m.stave[i]) / (m.stave[i + 1] - m.stave[i]);
  return 6.0;
}

}  // namespace engine::rules
