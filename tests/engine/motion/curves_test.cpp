// engine/motion/curves.hpp: the time warps are monotonic, C1 and pinned at the keys; sudden
// attacks early and sustained keeps an even speed; the trig-free slerp matches glm's.
#include "engine/motion/curves.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace engine::motion::curves {
namespace {

constexpr int kSteps = 2000;

float speed(float s, float factor) {
  constexpr float h = 1e-4f;
  return (warp(std::min(1.0f, s + h), factor) - warp(std::max(0.0f, s - h), factor)) /
         (std::min(1.0f, s + h) - std::max(0.0f, s - h));
}

TEST(Warp, PinnedMonotonicAndFlatAtTheKeys) {
  for (float f = -1.0f; f <= 1.0f; f += 0.25f) {
    EXPECT_EQ(warp(0.0f, f), 0.0f) << f;
    EXPECT_NEAR(warp(1.0f, f), 1.0f, 1e-6f) << f;
    float prev = 0.0f;
    for (int i = 1; i <= kSteps; ++i) {
      const float u = warp(static_cast<float>(i) / kSteps, f);
      EXPECT_GE(u, prev - 1e-6f) << f;
      prev = u;
    }
    EXPECT_LT(speed(0.0005f, f), 0.05f) << f;
    EXPECT_LT(speed(0.9995f, f), 0.05f) << f;
  }
}

// No jump in speed anywhere: the speed changes by a bounded amount per step.
TEST(Warp, SpeedIsContinuous) {
  for (float f : {-1.0f, -0.4f, 0.0f, 0.6f, 1.0f}) {
    float prev = speed(0.0f, f);
    for (int i = 1; i <= 500; ++i) {
      const float v = speed(static_cast<float>(i) / 500.0f, f);
      EXPECT_LT(std::abs(v - prev), 0.25f) << f << " at " << i;
      prev = v;
    }
  }
}

struct Profile {
  float peak = 0.0f, peak_at = 0.0f;
};
Profile profile(float factor) {
  Profile p;
  for (int i = 0; i <= kSteps; ++i) {
    const float s = static_cast<float>(i) / kSteps;
    const float v = speed(s, factor);
    if (v > p.peak) {
      p.peak = v;
      p.peak_at = s;
    }
  }
  return p;  // mean speed is 1 by construction
}

TEST(Warp, SuddenAttacksEarlySustainedIsEven) {
  const Profile sudden = profile(1.0f), sustained = profile(-1.0f), neutral = profile(0.0f);
  EXPECT_LT(sudden.peak_at, 0.3f);
  EXPECT_GT(sudden.peak, 4.0f);
  EXPECT_NEAR(neutral.peak, 1.5f, 0.01f);
  EXPECT_NEAR(sustained.peak, 1.25f, 0.01f);
  EXPECT_GT(sustained.peak_at, 0.2f);
  EXPECT_LT(sustained.peak_at, 0.8f);
  // the settle after the attack is quieter than the neutral movement's middle
  EXPECT_LT(speed(0.6f, 1.0f), 0.5f);
  // the blend is continuous in the factor
  EXPECT_NEAR(warp(0.3f, 0.5f), 0.5f * (warp(0.3f, 0.0f) + warp(0.3f, 1.0f)), 1e-6f);
}

TEST(Bumps, VanishAtTheKeys) {
  EXPECT_EQ(bump(0.0f), 0.0f);
  EXPECT_EQ(bump(1.0f), 0.0f);
  EXPECT_FLOAT_EQ(bump(0.5f), 1.0f);
  EXPECT_EQ(wave(0.0f), 0.0f);
  EXPECT_EQ(wave(1.0f), 0.0f);
  EXPECT_NEAR(wave(0.5f), 0.0f, 1e-6f);
  float hi = 0.0f, lo = 0.0f;
  for (int i = 0; i <= kSteps; ++i) {
    hi = std::max(hi, wave(static_cast<float>(i) / kSteps));
    lo = std::min(lo, wave(static_cast<float>(i) / kSteps));
  }
  EXPECT_NEAR(hi, 1.0f, 1e-3f);
  EXPECT_NEAR(lo, -1.0f, 1e-3f);
}

TEST(Trig, SincosMatchesTheLibrary) {
  for (float x = -60.0f; x < 60.0f; x += 0.0371f) {
    float s, c;
    sincos(x, s, c);
    EXPECT_NEAR(s, std::sin(x), 2e-6f) << x;
    EXPECT_NEAR(c, std::cos(x), 2e-6f) << x;
  }
  for (float x = 0.0f; x <= kPi / 2; x += 0.01f) EXPECT_NEAR(sin_half_pi(x), std::sin(x), 2e-7f);
}

TEST(Slerp, MatchesGlmAndHitsTheEnds) {
  const glm::quat qs[] = {glm::angleAxis(0.3f, glm::normalize(glm::vec3(1, 2, 3))),
                          glm::angleAxis(2.9f, glm::normalize(glm::vec3(-1, 0.5f, 0))),
                          glm::angleAxis(-1.2f, glm::vec3(0, 1, 0)),
                          glm::angleAxis(0.30001f, glm::normalize(glm::vec3(1, 2, 3)))};
  for (const auto& a : qs) {
    for (const auto& b : qs) {
      const SlerpArc arc = make_arc(a, b);
      const glm::quat b_near = glm::dot(a, b) < 0 ? -b : b;
      for (float u = 0.0f; u <= 1.0f; u += 0.05f) {
        const glm::quat got = eval_arc(arc, a, b, u);
        const glm::quat want = glm::slerp(a, b_near, u);
        EXPECT_GT(std::abs(glm::dot(got, want)), 1.0f - 1e-6f);
        EXPECT_NEAR(glm::length(got), 1.0f, 1e-5f);
      }
      EXPECT_GT(std::abs(glm::dot(eval_arc(arc, a, b, 0.0f), a)), 1.0f - 1e-6f);
      EXPECT_GT(std::abs(glm::dot(eval_arc(arc, a, b, 1.0f), b)), 1.0f - 1e-6f);
    }
  }
}

TEST(RotationVector, ExpInvertsLog) {
  const glm::quat q = glm::angleAxis(1.1f, glm::normalize(glm::vec3(0.2f, -1, 0.4f)));
  const glm::quat back = rotation_exp(rotation_log(q));
  EXPECT_GT(std::abs(glm::dot(q, back)), 1.0f - 1e-6f);
  EXPECT_NEAR(yaw_of(yaw_quat(0.7f)), 0.7f, 1e-6f);
}

}  // namespace
}  // namespace engine::motion::curves
