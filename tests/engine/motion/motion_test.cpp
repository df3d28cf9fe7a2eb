// engine/motion/motion.hpp: compiled motion, measured on sampled poses of real scores. Each Laban
// Effort factor's signature, the key poses hit at their times for every effort, ballet paths
// (arcs, via points), turns, jumps, planted feet, the floor and the joint limits.
#include "engine/motion/motion.hpp"

#include <gtest/gtest.h>

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <string>
#include <thread>

#include "engine/score/parser.hpp"

// Counts allocations made while `g_count_allocs` is set (sample() must make none).
namespace {
std::atomic<bool> g_count_allocs{false};
std::atomic<long> g_allocs{0};
}  // namespace
void* operator new(std::size_t n) {
  if (g_count_allocs.load(std::memory_order_relaxed)) g_allocs.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
// the nothrow forms too (std::stable_sort's temporary buffer uses them), so that every new
// pairs with this file's delete (AddressSanitizer checks the pairing)
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_count_allocs.load(std::memory_order_relaxed)) g_allocs.fetch_add(1);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace engine::motion {
namespace {

using J = skeleton::JointId;
constexpr std::size_t I(J j) { return skeleton::index(j); }
constexpr float kRad = 180.0f / 3.14159265f;
constexpr double kFps = 120.0;

struct Compiled {
  std::unique_ptr<rules::Solver> solver;
  std::unique_ptr<Motion> motion;
};

Compiled compile(const std::string& text) {
  auto r = score::parse(text, "test.bmn");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
  Compiled c;
  if (!r.ok()) return c;
  c.solver = std::make_unique<rules::Solver>(skeleton::default_dancer(), skeleton::Profile::ballet,
                                             rules::settings_for(*r.score));
  c.motion = std::make_unique<Motion>(Motion::compile(*r.score, *c.solver));
  return c;
}

struct Pose {
  std::array<glm::quat, skeleton::kJointCount> local{};
  glm::vec3 root{0.0f};
  rules::WorldPose world;
};

Pose sample(const Motion& m, double t, const EffortOverride& e = {}) {
  Pose p;
  m.sample(0, t, e, p.local, p.root);
  rules::KeyPose k;
  k.local = p.local;
  k.root = p.root;
  p.world = rules::world_pose(m.skeleton(), k);
  return p;
}

// The angle between two rotations, accurate for small angles (double, atan2 of the relative
// rotation's vector part).
float angle_deg(const glm::quat& a, const glm::quat& b) {
  const glm::dquat r = glm::conjugate(glm::dquat(a)) * glm::dquat(b);
  const double v = std::sqrt(r.x * r.x + r.y * r.y + r.z * r.z);
  return static_cast<float>(2.0 * std::atan2(v, std::abs(r.w)) * 180.0 / 3.14159265358979323846);
}

EffortOverride effort(float w, float t, float s) {
  EffortOverride e;
  e.weight = w;
  e.time = t;
  e.space = s;
  return e;
}

// 4/4 at 60 bpm: one count is one second, a bar four seconds.
const std::string kHeader = "bmn 1\ntempo 60 bpm\nmeter 4/4\n";

// A class in miniature: port de bras, a plié, a pirouette, a sauté, a tendu, a via path.
const std::string kClass = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
frame at 3
  arms second
bar 2
frame at 1
  arms fifth-en-haut
  plie demi
frame at 3
  arms fifth-en-avant
bar 3
frame at 1
  right-foot 1 0 level support demi-pointe
  left-foot 2.5 0.3 front
  turn 1 right
frame at 3
  feet fifth right
bar 4
frame at 1
  elevation 20
frame at 3
  feet fifth right
bar 5
frame at 1
  right-foot 1 0.4 front touch
  left-foot 1 0 level support
frame at 3
  path right-hand via 4 1 front
  arms fifth-en-haut
bar 6
frame at 1
  feet fifth right
  arms third left
  head turn left 0.4
  facing front-right
)";

// Port de bras only: fifth en bas to fifth en haut and back, feet in fifth.
const std::string kPortDeBras = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
bar 2
frame at 1
  arms fifth-en-haut
bar 3
frame at 1
  arms fifth-en-bas
)";

const Compiled& klass() {
  static const Compiled c = compile(kClass);
  return c;
}

TEST(Motion, CompilesEveryKeyAndTransition) {
  const Motion& m = *klass().motion;
  ASSERT_EQ(m.dancer_count(), 1u);
  const DancerTrack& t = m.dancer(0);
  ASSERT_EQ(t.keys.size(), 11u);
  EXPECT_EQ(t.transitions.size(), 10u);
  EXPECT_DOUBLE_EQ(m.duration(), 20.0);
  EXPECT_EQ(t.transitions[3].turns, 1u);
  EXPECT_EQ(t.transitions[5].jump, TransitionInfo::Jump::take_off);
  EXPECT_EQ(t.transitions[6].jump, TransitionInfo::Jump::landing);
}

// Key poses land at their notated times, whatever the effort (all modulations vanish there).
TEST(Motion, KeyPosesHitExactlyForEveryEffort) {
  const Motion& m = *klass().motion;
  const DancerTrack& t = m.dancer(0);
  const float grid[] = {-1.0f, -0.5f, 0.0f, 0.5f, 1.0f};
  float worst = 0.0f, worst_root = 0.0f;
  for (float w : grid)
    for (float ti : grid)
      for (float s : grid)
        for (const Key& k : t.keys) {
          std::array<glm::quat, skeleton::kJointCount> local{};
          glm::vec3 root;
          m.sample(0, k.time, effort(w, ti, s), local, root);
          for (std::size_t j = 0; j < skeleton::kJointCount; ++j)
            worst = std::max(worst, angle_deg(local[j], k.pose.local[j]));
          worst_root = std::max(worst_root, glm::length(root - k.pose.root));
        }
  EXPECT_LT(worst, 0.01f);
  EXPECT_LT(worst_root, 1e-4f);
}

// Between keys the pose moves: sampling is not a hold.
TEST(Motion, MovesBetweenKeys) {
  const Motion& m = *klass().motion;
  const Pose p = sample(m, 1.0);
  const auto& a = m.dancer(0).keys[0].pose.local;
  const auto& b = m.dancer(0).keys[1].pose.local;
  const std::size_t ua = I(J::rightUpperArm);
  EXPECT_GT(angle_deg(p.local[ua], a[ua]), 5.0f);
  EXPECT_GT(angle_deg(p.local[ua], b[ua]), 5.0f);
}

glm::vec3 wrist(const Pose& p, skeleton::Side s) { return p.world.pos[I(skeleton::arm(s).hand)]; }

// The shortest ballet path is circular about the joint: the wrist's distance from the shoulder
// stays between the two keys' (their elbows may differ) and the wrist leaves the straight chord
// between the keys.
TEST(Paths, HandMovesOnAnArcAboutTheShoulder) {
  const Motion& m = *klass().motion;
  const auto s = skeleton::Side::right;
  const std::size_t sh = I(skeleton::arm(s).upper);
  const Pose a = sample(m, 0.0), b = sample(m, 2.0);
  const glm::vec3 w0 = wrist(a, s), w1 = wrist(b, s);
  const float r0 = glm::length(w0 - a.world.pos[sh]), r1 = glm::length(w1 - b.world.pos[sh]);
  float off_chord = 0.0f, radius_err = 0.0f;
  for (double t = 0.1; t < 2.0; t += 0.1) {
    const Pose p = sample(m, t, effort(0, 0, 1));  // direct: the shortest path
    const glm::vec3 w = wrist(p, s);
    const float r = glm::length(w - p.world.pos[sh]);
    radius_err = std::max({radius_err, std::min(r0, r1) - r, r - std::max(r0, r1)});
    const glm::vec3 d = glm::normalize(w1 - w0);
    off_chord = std::max(off_chord, glm::length((w - w0) - glm::dot(w - w0, d) * d));
  }
  EXPECT_LT(radius_err, 0.01f);
  EXPECT_GT(off_chord, 0.05f);
}

// `path right-hand via 4 1 front`: the wrist passes the via point (the same point solved as a
// key pose) at the transition's middle, within a few millimetres.
TEST(Paths, ViaPointIsPassed) {
  const std::string with_via = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
bar 2
frame at 1
  path right-hand via 4 1 front
  right-hand 5.5 0.1 front
)";
  // the via point as a key of its own, to know where it is
  const std::string as_key = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
  right-hand 4 1 front
)";
  const Compiled c = compile(with_via), k = compile(as_key);
  const Motion& m = *c.motion;
  const Pose target = sample(*k.motion, 0.0);
  const glm::vec3 want = wrist(target, skeleton::Side::right);
  // time 0 (smoothstep) reaches u = 0.5 at the middle of the transition
  float best = 1e9f;
  for (double t = 1.5; t < 2.5; t += 1.0 / kFps)
    best = std::min(best, glm::length(wrist(sample(m, t), skeleton::Side::right) - want));
  EXPECT_LT(best, 0.004f);
  const Pose mid = sample(m, 2.0);
  EXPECT_LT(glm::length(wrist(mid, skeleton::Side::right) - want), 0.004f);
  // without the via point the hand goes another way
  const std::string without = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
bar 2
frame at 1
  right-hand 5.5 0.1 front
)";
  const Compiled w = compile(without);
  EXPECT_GT(glm::length(wrist(sample(*w.motion, 2.0), skeleton::Side::right) - want), 0.05f);
}

// Total angular speed of the body's joints (degrees per second) sampled at 120 fps.
std::vector<float> angular_speed(const Motion& m, double t0, double t1, const EffortOverride& e) {
  std::vector<float> v;
  Pose prev = sample(m, t0, e);
  for (double t = t0 + 1.0 / kFps; t <= t1 + 1e-9; t += 1.0 / kFps) {
    const Pose p = sample(m, t, e);
    float sum = 0.0f;
    for (std::size_t j = 1; j < I(J::leftThumbMetacarpal); ++j)
      sum += angle_deg(p.local[j], prev.local[j]);
    v.push_back(sum * static_cast<float>(kFps));
    prev = p;
  }
  return v;
}

struct SpeedProfile {
  float peak_at = 0.0f;  // fraction of the transition
  float peak_over_mean = 0.0f;
};
SpeedProfile speed_profile(const std::vector<float>& v) {
  SpeedProfile p;
  float peak = 0.0f, sum = 0.0f;
  for (std::size_t i = 0; i < v.size(); ++i) {
    sum += v[i];
    if (v[i] > peak) {
      peak = v[i];
      p.peak_at = (static_cast<float>(i) + 0.5f) / static_cast<float>(v.size());
    }
  }
  p.peak_over_mean = peak / (sum / static_cast<float>(v.size()));
  return p;
}

// Time: sudden peaks early with a high peak-to-mean ratio; sustained is even.
TEST(Effort, SuddenAttacksEarlySustainedLingers) {
  const Compiled c = compile(kPortDeBras);
  const SpeedProfile sudden = speed_profile(angular_speed(*c.motion, 0.0, 4.0, effort(0, 1, 0)));
  const SpeedProfile sustained =
      speed_profile(angular_speed(*c.motion, 0.0, 4.0, effort(0, -1, 0)));
  const SpeedProfile neutral = speed_profile(angular_speed(*c.motion, 0.0, 4.0, effort(0, 0, 0)));
  EXPECT_LT(sudden.peak_at, 0.3f);
  EXPECT_GT(sustained.peak_at, 0.2f);
  EXPECT_GT(sudden.peak_over_mean, 3.0f);
  EXPECT_LT(sustained.peak_over_mean, 1.45f);
  EXPECT_LT(sustained.peak_over_mean, neutral.peak_over_mean);
  EXPECT_GT(sudden.peak_over_mean, 2.0f * sustained.peak_over_mean);
  RecordProperty("sudden_peak_at", std::to_string(sudden.peak_at));
  RecordProperty("sudden_peak_over_mean", std::to_string(sudden.peak_over_mean));
  RecordProperty("sustained_peak_over_mean", std::to_string(sustained.peak_over_mean));
}

// The score's effort is used unless overridden.
TEST(Effort, ScoreEffortAppliesAndOverrideWins) {
  const std::string sudden = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
bar 2
frame at 1
  arms fifth-en-haut
  effort time 1
)";
  const Compiled c = compile(sudden);
  EXPECT_LT(speed_profile(angular_speed(*c.motion, 0.0, 4.0, {})).peak_at, 0.3f);
  EXPECT_GT(speed_profile(angular_speed(*c.motion, 0.0, 4.0, effort(0, -1, 0))).peak_at, 0.2f);
}

float hand_path(const Motion& m, double t0, double t1, const EffortOverride& e, skeleton::Side s) {
  float len = 0.0f;
  glm::vec3 prev = wrist(sample(m, t0, e), s);
  for (double t = t0 + 1.0 / kFps; t <= t1 + 1e-9; t += 1.0 / kFps) {
    const glm::vec3 w = wrist(sample(m, t, e), s);
    len += glm::length(w - prev);
    prev = w;
  }
  return len;
}

// Space, as a viewer sees it (issue 13): indirect visibly different from direct. Teacher's
// tolerance: the hand's path at least 8% longer and the hand at least 8 cm off the direct path
// at its farthest, with both keys where they were.
TEST(Effort, IndirectSpaceIsVisiblyDifferentFromDirect) {
  const Compiled c = compile(kPortDeBras);
  for (auto s : {skeleton::Side::right, skeleton::Side::left}) {
    const float direct = hand_path(*c.motion, 0.0, 4.0, effort(0, 0, 1), s);
    const float indirect = hand_path(*c.motion, 0.0, 4.0, effort(0, 0, -1), s);
    EXPECT_GT(indirect / direct, 1.08f);
    float deviation = 0.0f;
    for (double t = 0.0; t <= 4.0; t += 1.0 / kFps)
      deviation = std::max(deviation, glm::length(wrist(sample(*c.motion, t, effort(0, 0, -1)), s) -
                                                  wrist(sample(*c.motion, t, effort(0, 0, 1)), s)));
    EXPECT_GT(deviation, 0.08f);
    RecordProperty("path_ratio", std::to_string(indirect / direct));
    RecordProperty("peak_deviation_m", std::to_string(deviation));
    for (double key : {0.0, 4.0})
      EXPECT_LT(glm::length(wrist(sample(*c.motion, key, effort(0, 0, -1)), s) -
                            wrist(sample(*c.motion, key, effort(0, 0, 1)), s)),
                1e-4f);
  }
}

// Space: indirect uses more of the space around the body (longer hand paths), the same keys.
TEST(Effort, IndirectHandsTravelFurther) {
  const Compiled c = compile(kPortDeBras);
  for (auto s : {skeleton::Side::right, skeleton::Side::left}) {
    const float direct = hand_path(*c.motion, 0.0, 4.0, effort(0, 0, 1), s);
    const float indirect = hand_path(*c.motion, 0.0, 4.0, effort(0, 0, -1), s);
    EXPECT_GT(indirect, direct * 1.02f);
    RecordProperty("indirect_over_direct", std::to_string(indirect / direct));
  }
  // neutral space is the direct path: the modulation starts below 0
  EXPECT_NEAR(hand_path(*c.motion, 0.0, 4.0, effort(0, 0, 0), skeleton::Side::right),
              hand_path(*c.motion, 0.0, 4.0, effort(0, 0, 1), skeleton::Side::right), 1e-4f);
  // the head moves off the notated axes only when indirect
  const Pose d = sample(*c.motion, 2.0, effort(0, 0, 1));
  const Pose i = sample(*c.motion, 2.0, effort(0, 0, -1));
  EXPECT_LT(angle_deg(d.local[I(J::head)], glm::quat(1, 0, 0, 0)), 0.01f);
  EXPECT_GT(angle_deg(i.local[I(J::head)], glm::quat(1, 0, 0, 0)), 1.0f);
}

float knee_interior_deg(const Pose& p, skeleton::Side s) {
  const auto l = skeleton::leg(s);
  const glm::vec3 u = p.world.pos[I(l.upper)] - p.world.pos[I(l.lower)];
  const glm::vec3 v = p.world.pos[I(l.foot)] - p.world.pos[I(l.lower)];
  return std::acos(std::clamp(glm::dot(glm::normalize(u), glm::normalize(v)), -1.0f, 1.0f)) * kRad;
}

// Weight: heavy deepens the plié through the transition and keeps the wrists firm; light flexes
// the wrists (Blasis).
TEST(Effort, HeavyBendsTheKneesLightFlexesTheWrists) {
  const Compiled c = compile(kPortDeBras);
  auto measure = [&](float w, float& min_knee, float& wrist_range) {
    min_knee = 180.0f;
    wrist_range = 0.0f;
    const auto& k0 = c.motion->dancer(0).keys[0].pose.local;
    const auto& k1 = c.motion->dancer(0).keys[1].pose.local;
    const std::size_t h = I(J::rightHand);
    for (double t = 0.0; t <= 4.0; t += 1.0 / kFps) {
      const Pose p = sample(*c.motion, t, effort(w, 0, 0));
      min_knee = std::min({min_knee, knee_interior_deg(p, skeleton::Side::right),
                           knee_interior_deg(p, skeleton::Side::left)});
      // the wrist's departure from its own interpolation between the keys
      const float u = static_cast<float>(t / 4.0);
      (void)u;
      wrist_range =
          std::max({wrist_range, angle_deg(p.local[h], k0[h]), angle_deg(p.local[h], k1[h])});
    }
  };
  float heavy_knee, heavy_wrist, light_knee, light_wrist;
  measure(1.0f, heavy_knee, heavy_wrist);
  measure(-1.0f, light_knee, light_wrist);
  EXPECT_LT(heavy_knee, light_knee - 10.0f);
  EXPECT_LT(heavy_wrist, light_wrist - 5.0f);
  RecordProperty("heavy_min_knee", std::to_string(heavy_knee));
  RecordProperty("light_min_knee", std::to_string(light_knee));
  RecordProperty("heavy_wrist_range", std::to_string(heavy_wrist));
  RecordProperty("light_wrist_range", std::to_string(light_wrist));
}

// Points of a foot that touch the floor when it stands: heel, ball, toe tips.
std::array<glm::vec3, 3> foot_points(const Pose& p, skeleton::Side s) {
  const auto sk = skeleton::default_dancer();
  const auto l = skeleton::leg(s);
  const glm::vec3 heel = s == skeleton::Side::left ? sk.left_heel : sk.right_heel;
  return {p.world.pos[I(l.foot)] + p.world.rot[I(l.foot)] * heel, p.world.pos[I(l.toes)],
          p.world.pos[I(l.toes)] + p.world.rot[I(l.toes)] * sk.tip[I(l.toes)]};
}

// A foot that supports at the same place in both keys stays planted (under 2 mm), for every
// effort (the heavy dip included); a supporting foot the rules move between keys slides on the
// floor, never above it.
TEST(Feet, SupportingFootStaysPlanted) {
  const Motion& m = *klass().motion;
  const auto& keys = m.dancer(0).keys;
  const float grid[] = {-1.0f, 0.0f, 1.0f};
  float worst = 0.0f, highest_slide = 0.0f;
  double worst_at = 0.0;
  int planted = 0;
  for (std::size_t k = 0; k + 1 < keys.size(); ++k) {
    const Pose a = sample(m, keys[k].time), b = sample(m, keys[k + 1].time);
    for (auto side : {skeleton::Side::right, skeleton::Side::left}) {
      const auto fa = foot_points(a, side), fb = foot_points(b, side);
      bool same = true, on_floor = true;
      for (int i = 0; i < 3; ++i) same &= glm::length(fa[i] - fb[i]) < 1e-3f;
      // standing flat or on demi-pointe in both keys: the heel or the ball (0.02 m above the
      // floor when standing) down in both; a tendu's pointed foot bears no weight
      on_floor = std::min(fa[0].y, fa[1].y - 0.02f) < 0.005f &&
                 std::min(fb[0].y, fb[1].y - 0.02f) < 0.005f;
      if (!on_floor) continue;
      planted += same;
      for (float w : grid)
        for (float ti : grid)
          for (float s : grid)
            for (double t = keys[k].time; t <= keys[k + 1].time; t += 1.0 / 30.0) {
              const Pose p = sample(m, t, effort(w, ti, s));
              const auto fp = foot_points(p, side);
              if (same) {
                for (int i = 0; i < 3; ++i) {
                  if (glm::length(fp[i] - fa[i]) > worst) {
                    worst = glm::length(fp[i] - fa[i]);
                    worst_at = t;
                  }
                }
              } else {
                highest_slide = std::max(highest_slide, std::min({fp[0].y, fp[1].y, fp[2].y}));
              }
            }
    }
  }
  EXPECT_GE(planted, 3);
  EXPECT_LT(worst, 0.002f) << "at " << worst_at;
  EXPECT_LT(highest_slide, 0.01f);
}

// Nothing goes below the floor between key poses (2 mm tolerance), whatever the effort.
TEST(Feet, NothingBelowTheFloor) {
  const Motion& m = *klass().motion;
  const auto sk = skeleton::default_dancer();
  for (float w : {-1.0f, 1.0f})
    for (float s : {-1.0f, 1.0f}) {
      float lowest = 1.0f;
      double at = 0.0;
      for (double t = 0.0; t <= m.duration(); t += 1.0 / kFps) {
        const Pose p = sample(m, t, effort(w, 0.5f, s));
        for (auto side : {skeleton::Side::right, skeleton::Side::left})
          for (const glm::vec3& q : foot_points(p, side))
            if (q.y < lowest) {
              lowest = q.y;
              at = t;
            }
        for (std::size_t j = 0; j < skeleton::kJointCount; ++j)
          if (p.world.pos[j].y < lowest) {
            lowest = p.world.pos[j].y;
            at = t;
          }
      }
      EXPECT_GT(lowest, -0.002f) << "at " << at << " weight " << w << " space " << s;
    }
}

// No joint leaves its limits (skeleton::clamp) on the way between keys, for extreme efforts.
TEST(Limits, NoJointLimitExceeded) {
  const Motion& m = *klass().motion;
  const skeleton::Limits& L = klass().solver->limits();
  for (float w : {-1.0f, 1.0f})
    for (float s : {-1.0f, 1.0f}) {
      float worst = 0.0f;
      std::size_t worst_j = 0;
      double at = 0.0;
      for (double t = 0.0; t <= m.duration(); t += 1.0 / 60.0) {
        const Pose p = sample(m, t, effort(w, 1.0f, s));
        for (std::size_t j = 1; j < skeleton::kJointCount; ++j) {
          const float e = skeleton::clamp(L.joint[j], p.local[j]).excess_deg;
          if (e > worst) {
            worst = e;
            worst_j = j;
            at = t;
          }
        }
      }
      EXPECT_LT(worst, 0.5f) << skeleton::name(static_cast<J>(worst_j)) << " at " << at
                             << " weight " << w << " space " << s;
    }
}

// Within 60 ms of a take-off or a touch-down (the legs straighten against the floor there; see
// engine/motion/README.md, "Known limits").
bool near_jump(const Motion& m, double t) {
  for (const TransitionInfo& ti : m.dancer(0).transitions)
    if (ti.jump != TransitionInfo::Jump::none && std::abs(t - ti.take_off_time) < 0.06) return true;
  return false;
}

// No jumps: at 120 fps every joint and the root change by a bounded amount per frame, and the
// change itself changes smoothly (no step in velocity).
TEST(Continuity, NoJumpsBetweenFrames) {
  const Motion& m = *klass().motion;
  for (float ti : {-1.0f, 0.0f, 1.0f}) {
    const EffortOverride e = effort(-1.0f, ti, -1.0f);
    Pose prev = sample(m, 0.0, e);
    std::array<float, skeleton::kJointCount> prev_step{};
    float prev_root_step = 0.0f;
    float worst_step = 0.0f, worst_accel = 0.0f, worst_root_accel = 0.0f;
    double at = 0.0;
    std::size_t at_j = 0;
    for (double t = 1.0 / kFps; t <= m.duration(); t += 1.0 / kFps) {
      const Pose p = sample(m, t, e);
      if (near_jump(m, t)) {
        prev = p;
        prev_step.fill(0.0f);
        prev_root_step = 0.0f;
        for (std::size_t j = 1; j < skeleton::kJointCount; ++j)
          prev_step[j] = angle_deg(p.local[j], sample(m, t - 1.0 / kFps, e).local[j]);
        prev_root_step = glm::length(p.root - sample(m, t - 1.0 / kFps, e).root);
        continue;
      }
      for (std::size_t j = 1; j < skeleton::kJointCount; ++j) {
        const float step = angle_deg(p.local[j], prev.local[j]);
        worst_step = std::max(worst_step, step);
        if (std::abs(step - prev_step[j]) > worst_accel) {
          worst_accel = std::abs(step - prev_step[j]);
          at = t;
          at_j = j;
        }
        prev_step[j] = step;
      }
      const float rs = glm::length(p.root - prev.root);
      worst_root_accel = std::max(worst_root_accel, std::abs(rs - prev_root_step));
      prev_root_step = rs;
      prev = p;
    }
    EXPECT_LT(worst_step, 20.0f) << ti;
    EXPECT_LT(worst_accel, 6.0f) << ti << " at " << at << " "
                                 << skeleton::name(static_cast<J>(at_j));
    EXPECT_LT(worst_root_accel, 0.003f) << ti;  // 3 mm per frame per frame
  }
}

// turn N: N whole turns about the supporting foot; total yaw = N x 360 plus the facing change.
TEST(Turns, TotalYawIsWholeTurnsPlusFacing) {
  for (const auto& [turns, dir, facing, want] :
       std::vector<std::tuple<int, std::string, std::string, float>>{
           {1, "right", "front", -360.0f},
           {2, "left", "front", 720.0f},
           {1, "right", "right", -450.0f},
           {1, "left", "right", 270.0f}}) {
    const std::string text = kHeader + R"(bar 1
frame at 1
  feet fifth right
  arms fifth-en-bas
frame at 3
  right-foot 1 0 level support demi-pointe
  left-foot 2.5 0.3 front
  arms fifth-en-avant
  turn )" + std::to_string(turns) +
                             " " + dir + "\n  facing " + facing + "\n";
    const Compiled c = compile(text);
    const Motion& m = *c.motion;
    EXPECT_NEAR(m.dancer(0).transitions[0].yaw_change_deg, want, 0.01);
    // measured on the sampled hips, unwrapped frame to frame
    float total = 0.0f, prev = curves::yaw_of(sample(m, 0.0).local[0]);
    glm::vec3 ball0 = sample(m, 0.0).world.pos[I(J::rightToes)];
    float ball_drift = 0.0f;
    for (double t = 1.0 / kFps; t <= 2.0 + 1e-9; t += 1.0 / kFps) {
      const Pose p = sample(m, t);
      const float y = curves::yaw_of(p.local[0]);
      float d = y - prev;
      while (d > curves::kPi) d -= 2 * curves::kPi;
      while (d < -curves::kPi) d += 2 * curves::kPi;
      total += d;
      prev = y;
      const glm::vec3 b = p.world.pos[I(J::rightToes)];
      ball_drift = std::max(ball_drift, std::hypot(b.x - ball0.x, b.z - ball0.z));
    }
    EXPECT_NEAR(total * kRad, want, 0.5f) << turns << " " << dir << " " << facing;
    // the supporting foot pivots where it stands (the rules move it from fifth to the centre)
    const glm::vec3 b1 = sample(m, 2.0).world.pos[I(J::rightToes)];
    EXPECT_LT(ball_drift, std::hypot(b1.x - ball0.x, b1.z - ball0.z) + 0.002f);
  }
}

// elevation: the root flies on a parabola of g = 9.81 m/s^2, with a demi-plié before take-off
// and after landing.
TEST(Elevation, BallisticFlightThroughPlie) {
  const Motion& m = *klass().motion;
  const TransitionInfo& up = m.dancer(0).transitions[5];
  const TransitionInfo& down = m.dancer(0).transitions[6];
  ASSERT_EQ(up.jump, TransitionInfo::Jump::take_off);
  ASSERT_EQ(down.jump, TransitionInfo::Jump::landing);
  EXPECT_NEAR(up.gravity, 9.81, 1e-5);
  const double t0 = up.take_off_time, t1 = down.take_off_time;  // take-off, touch-down
  ASSERT_LT(t0, 12.0);
  ASSERT_GT(t1, 12.0);
  // least squares y = a t^2 + b t + c over the flight
  double s[5] = {}, r[3] = {};
  int n = 0;
  std::vector<std::pair<double, double>> pts;
  for (double t = t0 + 0.01; t < t1 - 0.01; t += 1.0 / 240.0) {
    const double y = sample(m, t).root.y, x = t - 12.0;
    pts.emplace_back(x, y);
    double p = 1.0;
    for (int k = 0; k < 5; ++k, p *= x) s[k] += p;
    r[0] += y;
    r[1] += x * y;
    r[2] += x * x * y;
    ++n;
  }
  ASSERT_GT(n, 20);
  // normal equations [s0 s1 s2; s1 s2 s3; s2 s3 s4] [c b a] = r
  const double A[3][3] = {{s[0], s[1], s[2]}, {s[1], s[2], s[3]}, {s[2], s[3], s[4]}};
  auto det3 = [](const double M[3][3]) {
    return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
           M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
  };
  const double D = det3(A);
  double coef[3];
  for (int c = 0; c < 3; ++c) {
    double B[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) B[i][j] = j == c ? r[i] : A[i][j];
    coef[c] = det3(B) / D;
  }
  EXPECT_NEAR(coef[2], -9.81 / 2, 0.05);
  double resid = 0.0;
  for (auto [x, y] : pts)
    resid = std::max(resid, std::abs(coef[0] + coef[1] * x + coef[2] * x * x - y));
  EXPECT_LT(resid, 0.001);
  // demi-plié before take-off and after landing: the root dips below standing
  const float standing = m.dancer(0).keys[5].pose.root.y;
  float before = 10.0f, after = 10.0f;
  for (double t = 10.0; t < t0; t += 1.0 / kFps) before = std::min(before, sample(m, t).root.y);
  for (double t = t1; t < 14.0; t += 1.0 / kFps) after = std::min(after, sample(m, t).root.y);
  EXPECT_LT(before, standing - 0.04f);
  EXPECT_LT(after, standing - 0.04f);
  // the feet leave the floor only in flight
  for (double t = 10.0; t < t0 - 0.01; t += 0.05)
    EXPECT_LT(foot_points(sample(m, t), skeleton::Side::right)[0].y, 0.003f) << t;
}

// A jump notated too quickly for real gravity is refitted to the time, and reported.
TEST(Elevation, TooShortATimeIsRefittedAndReported) {
  const std::string text = "bmn 1\ntempo 200 bpm\n" + std::string(R"(bar 1
frame at 1
  feet fifth right
frame at 2
  elevation 60
frame at 3
  feet fifth right
)");
  const Compiled c = compile(text);
  const Motion& m = *c.motion;
  ASSERT_FALSE(m.notes().empty());
  EXPECT_EQ(m.notes()[0].code, MotionNote::Code::jump_refit);
  EXPECT_GT(m.notes()[0].value, 9.81);
  EXPECT_EQ(m.notes()[0].pos.line, 6u);
  EXPECT_GT(m.dancer(0).transitions[0].gravity, 9.81);
}

// Facing and location travel the dancer across the floor.
TEST(Travel, LocationAndFacingMoveTheDancer) {
  const std::string text = kHeader + R"(bar 1
frame at 1
  feet fifth right
frame at 3
  feet fifth right
  location 1.5 -1
  facing left
)";
  const Compiled c = compile(text);
  const Motion& m = *c.motion;
  const Pose mid = sample(m, 1.0);
  EXPECT_NEAR(mid.root.x, 0.75f, 0.1f);
  EXPECT_NEAR(mid.root.z, -0.5f, 0.1f);
  EXPECT_NEAR(curves::yaw_of(mid.local[0]) * kRad, 45.0f, 3.0f);
  const Pose end = sample(m, 2.0);
  EXPECT_NEAR(end.root.x, 1.5f, 0.01f);
  EXPECT_NEAR(end.root.z, -1.0f, 0.01f);
}

TEST(Sample, DeterministicThreadSafeAndAllocationFree) {
  const Motion& m = *klass().motion;
  std::array<glm::quat, skeleton::kJointCount> a{}, b{};
  glm::vec3 ra, rb;
  g_allocs = 0;
  g_count_allocs = true;
  for (double t = -1.0; t < m.duration() + 1.0; t += 0.01) m.sample(0, t, effort(-1, 1, -1), a, ra);
  g_count_allocs = false;
  EXPECT_EQ(g_allocs.load(), 0);
  m.sample(0, 7.3, {}, a, ra);
  m.sample(0, 7.3, {}, b, rb);
  EXPECT_EQ(a, b);
  EXPECT_EQ(ra, rb);
  std::atomic<int> mismatches{0};
  auto worker = [&] {
    std::array<glm::quat, skeleton::kJointCount> l{};
    glm::vec3 r;
    for (int i = 0; i < 2000; ++i) {
      m.sample(0, 7.3, {}, l, r);
      if (l != a || r != ra) ++mismatches;
    }
  };
  std::thread t1(worker), t2(worker);
  t1.join();
  t2.join();
  EXPECT_EQ(mismatches.load(), 0);
}

TEST(Sample, HoldsBeforeTheFirstAndAfterTheLastKey) {
  const Motion& m = *klass().motion;
  const auto& keys = m.dancer(0).keys;
  const Pose before = sample(m, -5.0), after = sample(m, m.duration() + 5.0);
  for (std::size_t j = 0; j < skeleton::kJointCount; ++j) {
    EXPECT_EQ(before.local[j], keys.front().pose.local[j]);
    EXPECT_EQ(after.local[j], keys.back().pose.local[j]);
  }
}

// A copy (and a moved-to Motion) samples exactly as the original, after the original is gone:
// the compiled data a copy shares is owned, not borrowed.
TEST(Sample, CopiesSampleAsTheOriginalOutlivingIt) {
  auto original = std::make_unique<Motion>(*klass().motion);
  const Motion copy = *original;
  Motion moved = std::move(*original);
  original.reset();
  const Motion& m = *klass().motion;
  for (double t = 0.05; t < m.duration(); t += 0.37) {
    const Pose want = sample(m, t, effort(-1, 1, -1));
    for (const Motion* other : {&copy, static_cast<const Motion*>(&moved)}) {
      const Pose got = sample(*other, t, effort(-1, 1, -1));
      ASSERT_EQ(got.local, want.local) << t;
      ASSERT_EQ(got.root, want.root) << t;
    }
  }
}

// Repeated poses are solved once, but each keeps its own warnings' lines.
TEST(Compile, RepeatedPosesKeepTheirOwnWarningLines) {
  const std::string text = kHeader + R"(bar 1
frame at 1
  arms second
  right-hand 6 1 level
frame at 2
  arms fifth-en-bas
frame at 3
  arms second
  right-hand 6 1 level
)";
  const Compiled c = compile(text);
  const auto& keys = c.motion->dancer(0).keys;
  ASSERT_GT(keys[0].pose.warnings.count, 0);
  ASSERT_EQ(keys[2].pose.warnings.count, keys[0].pose.warnings.count);
  EXPECT_EQ(keys[0].pose.warnings.items[0].pos.line, 7u);
  EXPECT_EQ(keys[2].pose.warnings.items[0].pos.line, 12u);
  for (std::size_t j = 0; j < skeleton::kJointCount; ++j)
    EXPECT_EQ(keys[0].pose.local[j], keys[2].pose.local[j]);
}

}  // namespace
}  // namespace engine::motion
