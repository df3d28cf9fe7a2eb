// The curves the motion sampler is made of: the Laban Effort time warps (seed paper §6,
// Figure 14), the bumps that carry the space and weight modulations, and trig-free slerp.
//
// Contract: every function here is pure, allocation-free and branch-light, for use once per
// joint per sample. Parameters s and u are the normalized time of a transition, 0 at the key it
// leaves and 1 at the key it arrives at; inputs outside [0, 1] are clamped.
// - Time warps u(s) are monotonic, u(0) = 0, u(1) = 1, and have zero slope at both ends, so the
//   motion is C1 across key poses whatever effort neighbouring transitions use.
// - Bumps are 0 with zero slope at u = 0 and u = 1: a modulation scaled by one vanishes at the
// keys.
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace engine::motion::curves {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kDeg = kPi / 180.0f;

inline float clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }

// Smoothstep 3x^2 - 2x^3: the neutral (time 0) warp; peak speed 1.5 at the middle.
inline float smoothstep(float x) {
  x = clamp01(x);
  return x * x * (3.0f - 2.0f * x);
}

// Smootherstep 6x^5 - 15x^4 + 10x^3 (C2); its slope 30x^2(1-x)^2 peaks at 1.875.
inline float smootherstep(float x) {
  x = clamp01(x);
  return x * x * x * (x * (6.0f * x - 15.0f) + 10.0f);
}

// Shape constants of the time warps (documented in engine/motion/README.md).
struct WarpShape {
  // sustained: speed ramps up over `sustain_ramp` of the transition (a smootherstep-shaped
  // acceleration), holds a constant plateau of 1 / (1 - ramp), ramps down symmetrically.
  static constexpr float sustain_ramp = 0.2f;
  // sudden: an attack covering `attack_share` of the path within the first `attack_width` of the
  // time (its own smooth acceleration and deceleration), overlapped by a quiet settle covering
  // the rest from `settle_start` to the end.
  static constexpr float attack_share = 0.8f;
  static constexpr float attack_width = 0.3f;
  static constexpr float settle_start = 0.15f;
};

// Sustained: an even, lingering speed with gentle ease at both ends.
inline float warp_sustained(float s) {
  constexpr float r = WarpShape::sustain_ramp;
  constexpr float h = 1.0f / (1.0f - r);
  s = clamp01(s);
  // integral of smootherstep on [0, x]: x^6 - 3x^5 + 2.5x^4 (0.5 at x = 1)
  auto ramp = [](float x) { return x * x * x * x * (x * (x - 3.0f) + 2.5f); };
  if (s < r) return h * r * ramp(s / r);
  if (s > 1.0f - r) return 1.0f - h * r * ramp((1.0f - s) / r);
  return h * (0.5f * r + (s - r));
}

// Sudden: an accented early attack, then a quieter settle into the key (Figure 14).
inline float warp_sudden(float s) {
  constexpr float a = WarpShape::attack_share, w = WarpShape::attack_width;
  constexpr float d = WarpShape::settle_start;
  s = clamp01(s);
  return a * smootherstep(s / w) + (1.0f - a) * smootherstep((s - d) / (1.0f - d));
}

// The time warp for a Laban time factor in -1 (sustained) .. +1 (sudden): a convex blend of the
// neutral smoothstep and the extreme the factor leans to, by |factor|.
inline float warp(float s, float time_factor) {
  const float t = std::clamp(time_factor, -1.0f, 1.0f);
  const float n = smoothstep(s);
  if (t == 0.0f) return n;
  const float x = t > 0.0f ? warp_sudden(s) : warp_sustained(s);
  const float k = std::abs(t);
  return (1.0f - k) * n + k * x;
}

// 16u^2(1-u)^2: 1 at u = 0.5.
inline float bump(float u) {
  u = clamp01(u);
  const float v = u * (1.0f - u);
  return 16.0f * v * v;
}

// 25*sqrt(5) u^2(1-u)^2(1-2u): an S-wave, +1 at u ~ 0.276, -1 at u ~ 0.724 (Blasis's wrist: the
// hand trails, then leads).
inline float wave(float u) {
  u = clamp01(u);
  const float v = u * (1.0f - u);
  return 55.9016994f * v * v * (1.0f - 2.0f * u);
}

// sin x for x in [0, pi/2] (Taylor to x^11; error below 6e-8).
inline float sin_half_pi(float x) {
  const float x2 = x * x;
  return x * (1.0f + x2 * (-1.0f / 6.0f +
                           x2 * (1.0f / 120.0f +
                                 x2 * (-1.0f / 5040.0f +
                                       x2 * (1.0f / 362880.0f + x2 * (-1.0f / 39916800.0f))))));
}

// sin and cos of any angle (radians): reduction to [-pi/4, pi/4] and minimax-grade polynomials.
inline void sincos(float x, float& s, float& c) {
  const double q = std::nearbyint(static_cast<double>(x) * (2.0 / 3.14159265358979323846));
  const float r = static_cast<float>(static_cast<double>(x) - q * (3.14159265358979323846 / 2.0));
  const float r2 = r * r;
  const float sp = r * (1.0f + r2 * (-1.0f / 6.0f + r2 * (1.0f / 120.0f + r2 * (-1.0f / 5040.0f))));
  const float cp =
      1.0f + r2 * (-0.5f + r2 * (1.0f / 24.0f + r2 * (-1.0f / 720.0f + r2 * (1.0f / 40320.0f))));
  const long quadrant = static_cast<long>(q) & 3;
  switch (quadrant) {
    case 0:
      s = sp;
      c = cp;
      break;
    case 1:
      s = cp;
      c = -sp;
      break;
    case 2:
      s = -sp;
      c = -cp;
      break;
    default:
      s = -cp;
      c = sp;
      break;
  }
}

// Precomputed slerp from q0 to q1: the angle and the hemisphere are found once (compile time);
// evaluation is two polynomial sines and a blend, and returns q0 at u = 0 and q1 at u = 1 (the
// same hemisphere as q1 up to its sign) within float rounding.
struct SlerpArc {
  float theta = 0.0f;     // half the rotation angle between q0 and q1, radians, 0 .. pi/2
  float inv_sin = 0.0f;   // 1 / sin(theta); 0 for a (near) zero arc: then linear blend
  float sign = 1.0f;      // -1: q1 is taken negated (the shorter way)
  bool constant = false;  // q0 == q1: nothing to interpolate
};

// ---- tolerances ----
inline constexpr float kLinearArc = 1e-4f;      // radians: a shorter arc is blended linearly
inline constexpr float kTinyRotation2 = 1e-16f;  // rad^2: exp() below this is first order
inline constexpr float kTinyLog = 1e-9f;         // |xyz| of a quaternion below this: log is 2 xyz

inline SlerpArc make_arc(const glm::quat& q0, const glm::quat& q1) {
  SlerpArc a;
  if (q0 == q1) {
    a.constant = true;
    return a;
  }
  float d = glm::dot(q0, q1);
  if (d < 0.0f) {
    a.sign = -1.0f;
    d = -d;
  }
  d = std::min(d, 1.0f);
  a.theta = std::acos(d);
  if (a.theta > kLinearArc) a.inv_sin = 1.0f / sin_half_pi(a.theta);
  return a;
}

inline glm::quat eval_arc(const SlerpArc& a, const glm::quat& q0, const glm::quat& q1, float u) {
  if (a.constant) return q0;
  float w0, w1;
  if (a.inv_sin == 0.0f) {
    w0 = 1.0f - u;
    w1 = u;
  } else {
    w0 = sin_half_pi((1.0f - u) * a.theta) * a.inv_sin;
    w1 = sin_half_pi(u * a.theta) * a.inv_sin;
  }
  w1 *= a.sign;
  glm::quat q(w0 * q0.w + w1 * q1.w, w0 * q0.x + w1 * q1.x, w0 * q0.y + w1 * q1.y,
              w0 * q0.z + w1 * q1.z);
  if (a.inv_sin == 0.0f) q = glm::normalize(q);
  return q;
}

// exp of a rotation vector (axis * angle, radians): the quaternion of that rotation.
inline glm::quat rotation_exp(const glm::vec3& v) {
  const float l2 = v.x * v.x + v.y * v.y + v.z * v.z;
  if (l2 < kTinyRotation2) return glm::quat(1.0f, 0.5f * v.x, 0.5f * v.y, 0.5f * v.z);
  const float l = std::sqrt(l2);
  float s, c;
  sincos(0.5f * l, s, c);
  const float k = s / l;
  return glm::quat(c, k * v.x, k * v.y, k * v.z);
}

// log of a unit quaternion: its rotation vector (the shorter way round).
inline glm::vec3 rotation_log(glm::quat q) {
  if (q.w < 0.0f) q = -q;
  const glm::vec3 v(q.x, q.y, q.z);
  const float s = std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z);
  if (s < kTinyLog) return 2.0f * v;
  const float angle = 2.0f * std::atan2(s, q.w);
  return v * (angle / s);
}

// Yaw about +Y of a rotation's twist about +Y, radians (positive turns to the dancer's left).
inline float yaw_of(const glm::quat& q) { return 2.0f * std::atan2(q.y, q.w); }

inline glm::quat yaw_quat(float radians) {
  float s, c;
  sincos(0.5f * radians, s, c);
  return glm::quat(c, 0.0f, s, 0.0f);
}

}  // namespace engine::motion::curves
