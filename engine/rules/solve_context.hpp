// The solve's shared state and its steps (internal to engine/rules).
//
// Solver::solve_impl (solver.cpp) runs the steps of engine/rules/README.md in order over one
// `Ctx`, on the stack; each step is one file:
//   geometry.cpp  stave heights and offsets (Eq. 1-3), the two-bone placement (Eq. 4-5), yaws
//   torso.cpp     the raised leg's pelvis compensation, the centre joints (Eq. 7)
//   feet.cpp      the feet on the floor, the supporting feet, the root's height
//   legs.cpp      the legs and the fifth's capsule check
//   arms.cpp      the arms, the classical hand, the hands in fifth
//   checks.cpp    the joint limits, the floor
// A step reads the spec and what earlier steps wrote into Work, and writes into Work or the
// warnings; none allocates.
#pragma once

#include <array>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/rules/math.hpp"
#include "engine/rules/pose_identity.hpp"
#include "engine/rules/solver.hpp"
#include "engine/rules/stave.hpp"

namespace engine::rules::detail {

using score::Depth;
using score::Extremity;
using score::FootContact;
using skeleton::JointId;
using skeleton::kJointCount;
using skeleton::Side;
using J = JointId;

constexpr std::size_t I(J j) { return skeleton::index(j); }

inline const glm::vec3 kUp(0, 1, 0), kFront(0, 0, 1), kLeft(1, 0, 0);
inline const glm::quat kIdentity(1, 0, 0, 0);

// ---- tolerances (named once; metres unless the name says degrees) ----
inline constexpr float kReachTol = 1e-4f;           // a shortfall below this is not reported
inline constexpr float kMinChain = 1e-4f;           // two-bone: ends closer than |a - b| + this
inline constexpr float kStraightLegTol = 1e-3f;     // a leg this much short of its reach is bent
inline constexpr float kSupportShortTol = 2e-3f;    // a supporting leg this short is reported
inline constexpr float kWidthTol = 0.1f;            // `level` width disagreement reported (W units)
inline constexpr float kBentKneeDeg = 2.0f;         // thigh-shin angle above which a knee is bent
inline constexpr float kTwistExcessDeg = 0.5f;      // bent supporting hip's twist excess handled
inline constexpr float kElbowSideExcessDeg = 3.0f;  // an elbow side past limits by this: try other
inline constexpr float kElbowSideTol = 1e-3f;       // lateral part of the elbow's horizontal
inline constexpr float kClampWarnDeg = 0.5f;        // a joint clamp reported from this excess
inline constexpr float kFloorTol = 1e-3f;           // below the floor by this: corrected
inline constexpr float kOverlapTol = 1e-3f;         // legs' capsules overlap left: corrected
inline constexpr float kOverlapStep = 0.5e-3f;      // each overlap correction moves this further
inline constexpr float kBackwardDot = -0.9999f;     // a direction this far back: a half turn

// ---- retiré (legs.cpp) ----
inline constexpr double kRetireLowH = 1.7, kRetireHighH = 2.6;  // the foot's stave height band
inline constexpr double kRetireMaxW = 0.25;           // near the centre line
inline constexpr float kToeHalfThickness = 0.01f;     // the toe's tip against the knee's surface
inline constexpr float kRetireKneeForwardDeg = 10.0f; // the knee in front of the hips' line
inline constexpr int kRetireIterations = 4;           // toe-tip placement passes

inline float side_sign(Side s) { return s == Side::left ? 1.0f : -1.0f; }
inline Extremity hand_ext(Side s) {
  return s == Side::left ? Extremity::left_hand : Extremity::right_hand;
}
inline Extremity foot_ext(Side s) {
  return s == Side::left ? Extremity::left_foot : Extremity::right_foot;
}
inline constexpr std::array<Side, 2> kSides{Side::right, Side::left};

// Everything solve() works on, on the stack.
struct Work {
  std::array<glm::quat, kJointCount> want{};  // desired world rotations
  std::array<bool, kJointCount> has_want{};
  std::array<glm::quat, kJointCount> local{};  // fixed local rotations (fingers, toes, ...)
  std::array<bool, kJointCount> has_local{};
  std::array<bool, kJointCount> world_locked{};  // keep the world rotation (feet on the floor)
  glm::quat pelvis_extra{1, 0, 0, 0};  // compensation for a raised leg behind (arabesque)
  score::SourcePos compensation_pos;   // the raised leg that caused it
  std::array<std::array<glm::vec3, 3>, 2> leg{};  // [right, left][hip, knee, ankle] as solved
  std::array<bool, kJointCount> trusted{};  // built inside its range: no clamp needed
  glm::quat F{1, 0, 0, 0};  // facing
  glm::vec3 origin{0.0f};   // the dancer's place on the floor
  glm::vec3 root{0.0f};
  glm::quat hips{1, 0, 0, 0}, spine{1, 0, 0, 0}, chest{1, 0, 0, 0};
  std::array<glm::vec3, 2> wrist{};  // [right, left] as solved by the arms
};

struct FootPlan {
  bool support = false;
  bool on_floor = false;   // support or touch
  bool named = false;      // placed by the feet position rule
  FootContact contact = FootContact::flat;
  glm::vec3 anchor{0.0f};  // flat/demi-pointe: the ball (toe joint) on the floor; pointe and
                           // touch: the toe tips; raised: unused. World space.
  glm::vec3 dir{0, 0, 1};  // the foot's direction on the floor (world, horizontal)
  glm::vec3 ankle{0.0f};   // the ankle target (world)
  float pitch_deg = -1.0f; // demi-pointe's ankle pitch when not the preset's (half-raised heels)
  score::SourcePos pos;
};
using FootPlans = std::array<FootPlan, 2>;  // [right, left]

struct Ctx {
  const Solver& S;
  const skeleton::Skeleton& sk;
  const skeleton::Measures& m;
  const std::array<glm::vec3, kJointCount>& rest;
  const PoseSpec& spec;
  Work& w;
  Warnings& warn;
  float turnout;
  bool airborne;
};

// ---- geometry.cpp ----
// Eq. 1-3 in the frame of the limb's origin: the point's offset (x outward-signed world-aligned
// in the dancer frame) for a limb of reach `l` rooted at rest position `c`. `lateral` is what
// width 1 means. Returns the shortfall (>0 when the point had to be pulled in to the reach).
float stave_offset(const score::StavePoint& p, float y_target, const glm::vec3& c, float l,
                   float lateral, float sx, glm::vec3& out, float* reach_width);
// Two-bone placement: middle joint for a chain root->end with lengths a, b, bending towards
// `bend_dir`. Returns the shortfall if the end was out of reach (then the chain is straight).
float two_bone(const glm::vec3& root, glm::vec3& end, float a, float b, const glm::vec3& bend_dir,
               glm::vec3& middle);
glm::quat yaw(float deg);
// The yaw taking +Z to the horizontal unit direction `dir` (the rotation of a flat foot).
glm::quat yaw_to(const glm::vec3& dir);
// Plantar flexion (about the foot's lateral axis) of the foot whose direction is `dir`.
glm::quat pitch(const glm::vec3& dir, float deg);

// Foot geometry on the floor: the rest vectors from the ankle.
struct FootGeo {
  glm::vec3 ball;  // ankle -> toe joint (rest, foot-local = world at rest)
  glm::vec3 tip;   // ankle -> toe tips
  glm::vec3 heel;  // ankle -> heel point
};
FootGeo foot_geo(const skeleton::Skeleton& sk, Side s);

// ---- torso.cpp ----
float facing_deg(score::Facing f);
// Step 2, computed first: the pelvis tilt a raised leg behind asks for (Work::pelvis_extra).
void compensate_raised_leg(Ctx& c);
// Step 1: head, body and pelvis (Eq. 7).
void solve_centre(Ctx& c);
// World position of a torso-chain joint for the current root and torso rotations.
glm::vec3 torso_pos(const Ctx& c, J j);

// ---- feet.cpp ----
// Step 3: where each foot stands, and how (named positions, explicit supports, relevé, plié).
void plan_feet(Ctx& c, FootPlans& plans);
// Ankle position of a supporting foot for its contact, from its anchor.
glm::vec3 support_ankle(const Ctx& c, Side s, const FootPlan& p, float* ankle_pitch_deg);
// Step 4: the root's height (straight supporting legs, or the plié's depth).
void place_root(Ctx& c, FootPlans& plans);

// ---- legs.cpp ----
// Step 5: both legs (airborne: hanging to their places).
void solve_legs(Ctx& c, FootPlans& plans);
// Step 6: legs that would pass through each other move their feet apart; returns how far.
float separate_legs(Ctx& c, FootPlans& plans);

// ---- arms.cpp ----
// Steps 7 and 8: both arms and the classical hand.
void solve_arms(Ctx& c);
// Step 9: hands in fifth kept apart.
void open_hands(Ctx& c);

// ---- checks.cpp ----
// Step 10: locals from the wanted world rotations, clamped into the joints' ranges.
void resolve_limits(Ctx& c, KeyPose& out);
// The check of a named arabesque's arms against the supporting leg.
void check_arabesque_arms(Ctx& c, const FootPlans& plans);
// Step 11: nothing below the floor; with elevation, the feet's lowest point at its height.
void keep_above_floor(Ctx& c, const FootPlans& plans, KeyPose& out);

}  // namespace engine::rules::detail
