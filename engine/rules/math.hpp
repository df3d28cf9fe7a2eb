// The engine's geometry toolbox: small vector and rotation helpers shared by the rules and the
// motion (angles in radians unless a name says degrees).
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

namespace engine::rules::detail {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kDeg = kPi / 180.0f;

// ---- tolerances of the helpers below ----
inline constexpr float kMinLength = 1e-7f;        // a vector shorter than this has no direction
inline constexpr float kOppositeDot = -0.99999f;  // unit vectors this opposite: a half turn
inline constexpr float kDegenerate2 = 1e-12f;     // a squared length below this: a point

inline glm::vec3 safe_normalize(const glm::vec3& v, const glm::vec3& fallback) {
  const float l = glm::length(v);
  return l > kMinLength ? v / l : fallback;
}

// Component of v perpendicular to the unit vector axis, normalized (fallback if parallel).
inline glm::vec3 perpendicular(const glm::vec3& v, const glm::vec3& axis, const glm::vec3& fallback) {
  return safe_normalize(v - glm::dot(v, axis) * axis, fallback);
}

// Any unit vector perpendicular to the unit vector a.
inline glm::vec3 any_perpendicular(const glm::vec3& a) {
  const glm::vec3 h = std::abs(a.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
  return glm::normalize(glm::cross(a, h));
}

// The rotation taking the frame (r, s) to (d, t): r and d are bone directions, s and t reference
// directions (made perpendicular to r and d here). All inputs non-zero.
inline glm::quat frame_rotation(const glm::vec3& r, const glm::vec3& s, const glm::vec3& d,
                                const glm::vec3& t) {
  const glm::vec3 r1 = glm::normalize(r);
  const glm::vec3 s1 = perpendicular(s, r1, any_perpendicular(r1));
  const glm::vec3 d1 = glm::normalize(d);
  const glm::vec3 t1 = perpendicular(t, d1, any_perpendicular(d1));
  const glm::mat3 from(r1, s1, glm::cross(r1, s1));
  const glm::mat3 to(d1, t1, glm::cross(d1, t1));
  return glm::normalize(glm::quat_cast(to * glm::transpose(from)));
}

// Rotation about `axis` (unit) by `radians`.
inline glm::quat axis_angle(const glm::vec3& axis, float radians) {
  return glm::angleAxis(radians, axis);
}

// Shortest rotation taking unit vector a to unit vector b.
inline glm::quat shortest_arc(const glm::vec3& a, const glm::vec3& b) {
  const float d = glm::dot(a, b);
  if (d < kOppositeDot) return glm::angleAxis(kPi, any_perpendicular(a));
  const glm::vec3 axis = glm::cross(a, b);
  return glm::normalize(glm::quat(1.0f + d, axis.x, axis.y, axis.z));
}

// The two-bone law of cosines: the middle joint's flexion (radians, 0 straight) of a chain with
// bones a and b whose ends are d apart, in the half-angle form, well conditioned near straight.
inline float two_bone_flexion(float a, float b, float d) {
  const float r = std::max(0.0f, (a + b - d) * (a + b + d)) / (4.0f * a * b);
  return 2.0f * std::asin(std::sqrt(std::min(1.0f, r)));
}

inline float angle_between_deg(const glm::vec3& a, const glm::vec3& b) {
  const float c = glm::dot(glm::normalize(a), glm::normalize(b));
  return std::acos(std::clamp(c, -1.0f, 1.0f)) / kDeg;
}

// Closest distance between segments [p0,p1] and [q0,q1]; s and t get the parameters.
inline float segment_distance(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& q0,
                              const glm::vec3& q1, float& s, float& t) {
  const glm::vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const float a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  const float c = glm::dot(d1, r), b = glm::dot(d1, d2);
  const float denom = a * e - b * b;
  s = denom > kDegenerate2 ? std::clamp((b * f - c * e) / denom, 0.0f, 1.0f) : 0.0f;
  t = e > kDegenerate2 ? (b * s + f) / e : 0.0f;
  if (t < 0.0f) {
    t = 0.0f;
    s = a > kDegenerate2 ? std::clamp(-c / a, 0.0f, 1.0f) : 0.0f;
  } else if (t > 1.0f) {
    t = 1.0f;
    s = a > kDegenerate2 ? std::clamp((b - c) / a, 0.0f, 1.0f) : 0.0f;
  }
  return glm::length((p0 + d1 * s) - (q0 + d2 * t));
}

}  // namespace engine::rules::detail
