// Stave geometry (seed Eq. 1-3), the two-bone placement (Eq. 4-5) and the floor's rotations.
#include "engine/rules/solve_context.hpp"

#include <algorithm>
#include <cmath>

namespace engine::rules::detail {

// Eq. 1-3 in the frame of the limb's origin: the point's offset (x outward-signed world-aligned
// in the dancer frame) for a limb of reach `l` rooted at rest position `c`. `lateral` is what
// width 1 means. Returns the shortfall (>0 when the point had to be pulled in to the reach).
float stave_offset(const score::StavePoint& p, float y_target, const glm::vec3& c, float l,
                   float lateral, float sx, glm::vec3& out, float* reach_width) {
  const float dy = y_target - c.y;
  float shortfall = 0.0f;
  if (p.depth == Depth::level) {
    float dy2 = dy;
    if (std::abs(dy2) > l) {
      shortfall = std::abs(dy2) - l;
      dy2 = std::copysign(l, dy2);
    }
    const float dx = std::sqrt(std::max(0.0f, l * l - dy2 * dy2));  // Eq. 2
    const float dir = p.width < 0 ? -1.0f : 1.0f;
    out = glm::vec3(sx * dir * dx, dy2, 0.0f);
    if (reach_width) *reach_width = (std::abs(c.x) * dir + dx) / lateral * dir;
    return shortfall;
  }
  const float x_centre = static_cast<float>(p.width) * lateral;  // from the centre line
  float dx = sx * x_centre - c.x;                                // from the limb's origin
  float dy2 = dy;
  float rem = l * l - dx * dx - dy2 * dy2;
  if (rem < 0.0f) {
    const float planar = std::sqrt(dx * dx + dy2 * dy2);
    shortfall = planar - l;
    dx *= l / planar;
    dy2 *= l / planar;
    rem = 0.0f;
  }
  const float dz = std::sqrt(rem) * (p.depth == Depth::front ? 1.0f : -1.0f);  // Eq. 3
  out = glm::vec3(dx, dy2, dz);
  return shortfall;
}

glm::quat yaw(float deg) { return axis_angle(kUp, deg * kDeg); }

glm::quat yaw_to(const glm::vec3& dir) {
  const float dz = dir.z, dx = dir.x;
  if (dz < kBackwardDot) return glm::quat(0, 0, 1, 0);
  return glm::normalize(glm::quat(1.0f + dz, 0.0f, dx, 0.0f));
}

glm::quat pitch(const glm::vec3& dir, float deg) {
  // cross(up, dir) points to the foot's left; a positive turn about it lowers the toes
  const glm::vec3 lateral = glm::normalize(glm::cross(kUp, dir));
  return axis_angle(lateral, deg * kDeg);
}

float two_bone(const glm::vec3& root, glm::vec3& end, float a, float b, const glm::vec3& bend_dir,
               glm::vec3& middle) {
  glm::vec3 d = end - root;
  float dist = glm::length(d);
  float shortfall = 0.0f;
  const float maxr = a + b, minr = std::abs(a - b) + kMinChain;
  const glm::vec3 dn = safe_normalize(d, glm::vec3(0, -1, 0));
  if (dist > maxr) {
    shortfall = dist - maxr;
    dist = maxr;
    end = root + dn * maxr;
  } else if (dist < minr) {
    dist = minr;
    end = root + dn * minr;
  }
  const float along = (dist * dist + a * a - b * b) / (2.0f * dist);  // Eq. 4 (see bmn-text.md)
  const float h = std::sqrt(std::max(0.0f, a * a - along * along));   // Eq. 5
  const glm::vec3 v = perpendicular(bend_dir, dn, any_perpendicular(dn));
  middle = root + dn * along + v * h;
  return shortfall;
}

FootGeo foot_geo(const skeleton::Skeleton& sk, Side s) {
  const auto lj = skeleton::leg(s);
  FootGeo g;
  g.ball = sk.offset[I(lj.toes)];
  g.tip = g.ball + sk.tip[I(lj.toes)];
  g.heel = s == Side::left ? sk.left_heel : sk.right_heel;
  return g;
}

}  // namespace engine::rules::detail
