// engine/rules/solver.hpp: the canonical poses of the seed paper §2.2, asserted from joint world
// positions, and the metamorphic properties of the rules.
#include "engine/rules/solver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "engine/score/parser.hpp"

namespace engine::rules {
namespace {

using skeleton::JointId;
using J = skeleton::JointId;
constexpr std::size_t I(J j) { return skeleton::index(j); }
constexpr float kDeg = 3.14159265f / 180.0f;

struct Solved {
  score::Score score;
  std::vector<KeyPoseAt> keys;
  std::vector<WorldPose> world;
};

// Parses a score (header + frames) and solves dancer A's key poses on the default dancer.
Solved solve_text(const std::string& text, std::optional<float> turnout = {}) {
  auto r = score::parse(text, "test.bmn");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
  Solved s;
  if (!r.ok()) return s;
  s.score = *r.score;
  const Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet,
                      settings_for(s.score, turnout));
  auto all = solve_key_poses(s.score, solver);
  s.keys = all.at(0);
  for (const auto& k : s.keys) s.world.push_back(world_pose(solver.skeleton(), k.pose));
  return s;
}

// One frame with the given pose lines.
Solved one(const std::string& lines, const std::string& header = "") {
  return solve_text("bmn 1\n" + header + "bar 1\nframe at 1\n" + lines);
}

glm::vec3 P(const WorldPose& w, J j) { return w.pos[I(j)]; }
glm::vec3 tip(const WorldPose& w, J j) {
  return w.pos[I(j)] + w.rot[I(j)] * skeleton::default_dancer().tip[I(j)];
}
glm::vec3 heel(const WorldPose& w, skeleton::Side s) {
  const auto sk = skeleton::default_dancer();
  const J f = s == skeleton::Side::left ? J::leftFoot : J::rightFoot;
  return w.pos[I(f)] + w.rot[I(f)] * (s == skeleton::Side::left ? sk.left_heel : sk.right_heel);
}

float elbow_angle(const WorldPose& w, skeleton::Side s) {
  const auto a = skeleton::arm(s);
  const glm::vec3 u = P(w, a.upper) - P(w, a.lower), v = P(w, a.hand) - P(w, a.lower);
  return std::acos(std::clamp(glm::dot(glm::normalize(u), glm::normalize(v)), -1.0f, 1.0f)) / kDeg;
}

const skeleton::Measures& M() {
  static const skeleton::Measures m = skeleton::measure(skeleton::default_dancer());
  return m;
}

// The lowest point of the body: joints, bone tips and heels.
float lowest(const WorldPose& w) {
  float lo = 1e9f;
  const auto sk = skeleton::default_dancer();
  for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
    lo = std::min(lo, w.pos[i].y);
    lo = std::min(lo, (w.pos[i] + w.rot[i] * sk.tip[i]).y);
  }
  lo = std::min({lo, heel(w, skeleton::Side::left).y, heel(w, skeleton::Side::right).y});
  return lo;
}

// A foot flat on the floor: heel, ball and toe tips at their standing heights within 5 mm.
void expect_flat(const WorldPose& w, skeleton::Side s) {
  const auto lj = skeleton::leg(s);
  const auto rest = skeleton::rest_positions(skeleton::default_dancer());
  EXPECT_NEAR(heel(w, s).y, 0.0f, 0.005f);
  EXPECT_NEAR(P(w, lj.toes).y, rest[I(lj.toes)].y, 0.005f);
  EXPECT_NEAR(P(w, lj.foot).y, rest[I(lj.foot)].y, 0.005f);
  EXPECT_NEAR(tip(w, lj.toes).y, (rest[I(lj.toes)] + skeleton::default_dancer().tip[I(lj.toes)]).y,
              0.005f);
}

// The foot's direction on the floor, heel to toe tips, in degrees from +Z (+ towards +X).
float foot_yaw(const WorldPose& w, skeleton::Side s) {
  const glm::vec3 d = tip(w, skeleton::leg(s).toes) - heel(w, s);
  return std::atan2(d.x, d.z) / kDeg;
}

// ---- arms ----

TEST(Arms, RoundedArmsHoldTheirPositionsElbowAngleAndTheElbowContinuesTheSlope) {
  using score::ArmPosition;
  const std::pair<const char*, ArmPosition> all[] = {
      {"first", ArmPosition::first},           {"second", ArmPosition::second},
      {"demi-seconde", ArmPosition::demi_seconde}, {"fifth-en-bas", ArmPosition::fifth_en_bas},
      {"fifth-en-avant", ArmPosition::fifth_en_avant}, {"fifth-en-haut", ArmPosition::fifth_en_haut}};
  for (const auto& [pos, id] : all) {
    SCOPED_TRACE(pos);
    const Solved s = one(std::string("  arms ") + pos + "\n");
    ASSERT_EQ(s.world.size(), 1u);
    const WorldPose& w = s.world[0];
    const auto& target = preset(score::Style::cecchetti).arms[static_cast<std::size_t>(id)][0];
    for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
      EXPECT_NEAR(elbow_angle(w, side), target.elbow_deg, 0.5f);
      // the elbow leaves the shoulder-wrist line horizontally (neither dropped nor raised), or
      // turned up about it by the position's elbow_lift_deg (en haut): the offset's angle above
      // the horizontal direction perpendicular to the line
      const auto a = skeleton::arm(side);
      const glm::vec3 sh = P(w, a.upper), wr = P(w, a.hand), el = P(w, a.lower);
      const glm::vec3 u = glm::normalize(wr - sh);
      const glm::vec3 inner = sh + u * glm::dot(el - sh, u);
      const glm::vec3 off = glm::normalize(el - inner);
      const glm::vec3 horizontal = glm::normalize(glm::cross(glm::vec3(0, 1, 0), u));
      const glm::vec3 raise = glm::normalize(glm::vec3(0, 1, 0) - u * u.y);
      const float lift = std::atan2(glm::dot(off, raise), std::abs(glm::dot(off, horizontal))) / kDeg;
      EXPECT_NEAR(lift, target.elbow_lift_deg, 1.5f)
          << "elbow offset " << off.x << "," << off.y << "," << off.z;
    }
  }
}

TEST(Arms, TheFifthsThreeDerivativesRiseFromBelowTheWaistToAboveTheHead) {
  const auto bas = one("  arms fifth-en-bas\n").world.at(0);
  const auto avant = one("  arms fifth-en-avant\n").world.at(0);
  const auto haut = one("  arms fifth-en-haut\n").world.at(0);
  for (J h : {J::leftHand, J::rightHand}) {
    EXPECT_LT(P(bas, h).y, M().stave[3]);
    EXPECT_GT(P(avant, h).y, M().stave[3]);
    EXPECT_LT(P(avant, h).y, M().stave[4]);
    EXPECT_GT(P(haut, h).y, M().stave[5]);
    // all in front of the body
    EXPECT_GT(P(bas, h).z, 0.05f);
    EXPECT_GT(P(avant, h).z, 0.3f);
    EXPECT_GT(P(haut, h).z, 0.05f);
  }
  // both arms at shoulder width or less in front: the hands (knuckles) within the shoulders
  // (the rounder arms of en avant and en haut put the wrists a little outside, the hands curving
  // in)
  for (const auto& w : {bas, avant, haut}) {
    EXPECT_LT(std::abs(P(w, J::leftMiddleProximal).x), std::abs(P(w, J::leftUpperArm).x) + 0.01f);
    EXPECT_GT(P(w, J::leftMiddleProximal).x, 0.0f);  // not crossed
  }
}

TEST(Arms, HandsInFifthAreFarEnoughApart) {
  for (const char* pos : {"fifth-en-bas", "fifth-en-avant", "fifth-en-haut"}) {
    const auto w = one(std::string("  arms ") + pos + "\n").world.at(0);
    EXPECT_GE(glm::length(tip(w, J::leftMiddleDistal) - tip(w, J::rightMiddleDistal)), 0.05f - 1e-3f)
        << pos;
  }
}

TEST(Arms, SecondSlopesDownToTheSideWithTheHandsInTheLineOfSight) {
  const auto w = one("  arms second\n").world.at(0);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    const auto a = skeleton::arm(side);
    EXPECT_LT(P(w, a.hand).y, P(w, a.upper).y);        // never past the shoulder line
    EXPECT_GT(P(w, a.hand).z, P(w, a.upper).z + 0.1f);  // in front of the body's plane
    EXPECT_GT(std::abs(P(w, a.hand).x), 0.5f);          // out to the side
  }
}

TEST(Arms, FirstHoldsTheHandsNearTheOutsideOfTheThighs) {
  const auto w = one("  arms first\n").world.at(0);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    const auto a = skeleton::arm(side);
    EXPECT_LT(P(w, a.hand).y, M().stave[3]);
    EXPECT_GT(std::abs(P(w, a.hand).x), std::abs(P(w, skeleton::leg(side).upper).x));
  }
}

TEST(Arms, ThirdAndFourthCombineFifthWithDemiSecondeOrSecond) {
  const auto avant = one("  arms fifth-en-avant\n").world.at(0);
  const auto haut = one("  arms fifth-en-haut\n").world.at(0);
  const auto second = one("  arms second\n").world.at(0);
  const auto demi = one("  arms demi-seconde\n").world.at(0);
  const auto third = one("  arms third right\n").world.at(0);
  const auto fourth_avant = one("  arms fourth-en-avant left\n").world.at(0);
  const auto fourth_haut = one("  arms fourth-en-haut right\n").world.at(0);
  auto near = [](glm::vec3 a, glm::vec3 b) { return glm::length(a - b) < 0.002f; };
  EXPECT_TRUE(near(P(third, J::rightHand), P(avant, J::rightHand)));
  EXPECT_TRUE(near(P(third, J::leftHand), P(demi, J::leftHand)));
  EXPECT_TRUE(near(P(fourth_avant, J::leftHand), P(avant, J::leftHand)));
  EXPECT_TRUE(near(P(fourth_avant, J::rightHand), P(second, J::rightHand)));
  EXPECT_TRUE(near(P(fourth_haut, J::rightHand), P(haut, J::rightHand)));
  EXPECT_TRUE(near(P(fourth_haut, J::leftHand), P(second, J::leftHand)));
}

TEST(Arms, ArabesqueArmsAreStraight) {
  for (const char* a : {"first-arabesque", "second-arabesque", "third-arabesque"}) {
    const auto w = one(std::string("  arms ") + a + " right\n").world.at(0);
    EXPECT_GT(elbow_angle(w, skeleton::Side::left), 178.0f) << a;
    EXPECT_GT(elbow_angle(w, skeleton::Side::right), 178.0f) << a;
  }
}

TEST(Arms, TheThreeArabesquesPlaceTheArmsAsTheManualSays) {
  const auto first = one("  arms first-arabesque right\n").world.at(0);
  // front arm raised in line and above the shoulder line; the other below, level or behind
  EXPECT_GT(P(first, J::rightHand).y, P(first, J::rightUpperArm).y);
  EXPECT_GT(P(first, J::rightHand).z, 0.4f);
  EXPECT_LT(P(first, J::leftHand).y, P(first, J::leftUpperArm).y);
  EXPECT_LE(P(first, J::leftHand).z, P(first, J::leftUpperArm).z + 0.01f);
  const auto second = one("  arms second-arabesque left\n").world.at(0);
  // front arm just above the shoulder line; the back arm below and behind
  EXPECT_GT(P(second, J::leftHand).y, P(second, J::leftUpperArm).y);
  EXPECT_GT(P(second, J::leftHand).z, 0.4f);
  EXPECT_LT(P(second, J::rightHand).y, P(second, J::rightUpperArm).y);
  EXPECT_LT(P(second, J::rightHand).z, P(second, J::rightUpperArm).z - 0.2f);
  const auto third = one("  arms third-arabesque right\n").world.at(0);
  // both arms in front, one higher than the other
  EXPECT_GT(P(third, J::rightHand).z, 0.3f);
  EXPECT_GT(P(third, J::leftHand).z, 0.3f);
  EXPECT_GT(P(third, J::rightHand).y, P(third, J::leftHand).y + 0.1f);
}

TEST(Arms, AClassicalHandCurlsItsFingersTowardsThePalm) {
  const auto w = one("  arms second\n").world.at(0);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    const J wrist = skeleton::arm(side).hand;
    const J mid = side == skeleton::Side::left ? J::leftMiddleDistal : J::rightMiddleDistal;
    const J knuckle = side == skeleton::Side::left ? J::leftMiddleProximal : J::rightMiddleProximal;
    const glm::vec3 palm = w.rot[I(wrist)] * glm::vec3(0, -1, 0);
    const glm::vec3 along = glm::normalize(P(w, knuckle) - P(w, wrist));
    // the finger tip lies towards the palm side of the hand's line
    const float towards_palm = glm::dot(tip(w, mid) - P(w, knuckle), palm);
    EXPECT_GT(towards_palm, 0.02f);
    // and the fingers still point on along the hand (not a fist)
    EXPECT_GT(glm::dot(tip(w, mid) - P(w, knuckle), along), 0.03f);
  }
}

// ---- feet ----

TEST(Feet, FirstHeelsTogetherFeetTurnedOutByTheTurnout) {
  for (float turnout : {90.0f, 70.0f, 45.0f}) {
    const auto s = solve_text("bmn 1\nbar 1\nframe at 1\n  feet first\n", turnout);
    const auto& w = s.world.at(0);
    EXPECT_LT(glm::length(heel(w, skeleton::Side::left) - heel(w, skeleton::Side::right)), 0.03f);
    EXPECT_NEAR(foot_yaw(w, skeleton::Side::left), turnout, 1.0f);
    EXPECT_NEAR(foot_yaw(w, skeleton::Side::right), -turnout, 1.0f);
    expect_flat(w, skeleton::Side::left);
    expect_flat(w, skeleton::Side::right);
    EXPECT_GE(lowest(w), -0.001f);
  }
}

TEST(Feet, SecondHeelsUnderTheShoulders) {
  const auto w = one("  feet second\n").world.at(0);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    EXPECT_NEAR(heel(w, side).x, P(w, skeleton::arm(side).upper).x, 0.02f);
    expect_flat(w, side);
  }
  EXPECT_GE(lowest(w), -0.001f);
}

TEST(Feet, FifthFrontHeelAtTheBigToeJointOfTheBackFoot) {
  for (const char* side : {"right", "left"}) {
    const auto w = one(std::string("  feet fifth ") + side + "\n").world.at(0);
    const bool right_front = std::string(side) == "right";
    const auto front = right_front ? skeleton::Side::right : skeleton::Side::left;
    const auto back = right_front ? skeleton::Side::left : skeleton::Side::right;
    const glm::vec3 bh = heel(w, back), bt = P(w, skeleton::leg(back).toes);
    const glm::vec3 axis = glm::normalize(glm::vec3(bt.x - bh.x, 0, bt.z - bh.z));
    const float front_heel_along = glm::dot(heel(w, front) - bh, axis);
    const float toe_joint_along = glm::dot(bt - bh, axis);
    EXPECT_NEAR(front_heel_along, toe_joint_along, 0.015f) << side;
    EXPECT_GT(heel(w, front).z, bh.z);  // the front foot is in front
    expect_flat(w, front);
    expect_flat(w, back);
    EXPECT_GE(lowest(w), -0.001f);
  }
}

TEST(Feet, ThirdCrossesToTheMiddleOfTheOtherFoot) {
  const auto w = one("  feet third right\n").world.at(0);
  const glm::vec3 bh = heel(w, skeleton::Side::left), bt = P(w, J::leftToes);
  const glm::vec3 axis = glm::normalize(glm::vec3(bt.x - bh.x, 0, bt.z - bh.z));
  const float foot_mid = 0.5f * glm::dot(tip(w, J::leftToes) - bh, axis);
  EXPECT_NEAR(glm::dot(heel(w, skeleton::Side::right) - bh, axis), foot_mid, 0.03f);
}

TEST(Feet, FourthSeparatesTheFeetAboutOneFootLength) {
  const auto w = one("  feet fourth right\n").world.at(0);
  const float dz = heel(w, skeleton::Side::right).z - heel(w, skeleton::Side::left).z;
  EXPECT_GT(dz, 0.8f * M().foot.length());
  EXPECT_LT(dz, 1.8f * M().foot.length());
  expect_flat(w, skeleton::Side::left);
  expect_flat(w, skeleton::Side::right);
}

TEST(Feet, HipsCentredOverTheFeet) {
  for (const char* f : {"first", "second", "third right", "fourth left", "fifth right"}) {
    const auto w = one(std::string("  feet ") + f + "\n").world.at(0);
    const float mid = 0.5f * (P(w, J::leftFoot).x + P(w, J::rightFoot).x);
    EXPECT_NEAR(P(w, J::hips).x, mid, 0.01f) << f;
  }
}

TEST(Feet, LegsInFifthDoNotPassThroughEachOther) {
  const auto s = one("  feet fifth right\n");
  const auto& w = s.world.at(0);
  // shins: at least the two calves' radii apart, less the 1 cm of soft tissue that compresses
  const float d = [&] {
    const glm::vec3 l0 = P(w, J::leftLowerLeg), l1 = P(w, J::leftFoot);
    const glm::vec3 r0 = P(w, J::rightLowerLeg), r1 = P(w, J::rightFoot);
    // sample both segments
    float best = 1e9f;
    for (int i = 0; i <= 20; ++i)
      for (int k = 0; k <= 20; ++k)
        best = std::min(best, glm::length((l0 + (l1 - l0) * (static_cast<float>(i) / 20.0f)) - (r0 + (r1 - r0) * (static_cast<float>(k) / 20.0f))));
    return best;
  }();
  EXPECT_GT(d, 2 * 0.028f - 0.010f);
  // the named fifth is as close as the legs allow, so its own correction is silent
  for (const auto& wn : s.keys[0].pose.warnings) EXPECT_NE(wn.code, WarningCode::legs_intersect);
}

TEST(Feet, ExplicitlyNotatedFeetThatWouldCrossThroughEachOtherAreCorrectedAndReported) {
  // each foot crossed past the centre line, side by side: the legs would pass through each other
  const auto s = one("  right-foot 1 -0.05 level support\n  left-foot 1 -0.05 level support\n");
  bool warned = false;
  for (const auto& wn : s.keys.at(0).pose.warnings)
    if (wn.code == WarningCode::legs_intersect) {
      warned = true;
      EXPECT_EQ(wn.pos.line, 4u);
      EXPECT_GT(wn.value, 0.0f);
    }
  EXPECT_TRUE(warned);
}

// ---- supporting leg, relevé, plié, the floor ----

TEST(Support, TheSupportingFootStandsFlatAndTheRootIsMovedToIt) {
  const auto w = one("  right-foot 1 0 level support flat\n  left-foot 2.5 0.5 level\n").world.at(0);
  expect_flat(w, skeleton::Side::right);
  // the supporting leg is straight
  const glm::vec3 h = P(w, J::rightUpperLeg), k = P(w, J::rightLowerLeg), a = P(w, J::rightFoot);
  EXPECT_GT(std::acos(glm::dot(glm::normalize(h - k), glm::normalize(a - k))) / kDeg, 178.0f);
  EXPECT_GE(lowest(w), -0.001f);
}

TEST(Support, DemiPlieBendsTheKneesOverTheToesWithTheHeelsDown) {
  const auto straight = one("  feet first\n").world.at(0);
  const auto plie = one("  feet first\n  plie demi\n").world.at(0);
  EXPECT_LT(P(plie, J::hips).y, P(straight, J::hips).y - 0.05f);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    expect_flat(plie, side);
    const auto lj = skeleton::leg(side);
    // knee travels in the direction the foot points
    const glm::vec3 knee_out = P(plie, lj.lower) - 0.5f * (P(plie, lj.upper) + P(plie, lj.foot));
    const glm::vec3 foot_dir = tip(plie, lj.toes) - heel(plie, side);
    EXPECT_GT(glm::dot(glm::normalize(glm::vec3(knee_out.x, 0, knee_out.z)),
                       glm::normalize(glm::vec3(foot_dir.x, 0, foot_dir.z))),
              0.9f);
  }
}

TEST(Support, ReleveRisesOnDemiPointeThroughTheToeJoint) {
  const auto w = one("  feet fifth right\n  releve demi\n").world.at(0);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    const auto lj = skeleton::leg(side);
    EXPECT_GT(heel(w, side).y, 0.05f);                // heel lifted
    EXPECT_NEAR(tip(w, lj.toes).y, 0.008f, 0.006f);   // toes on the floor
    EXPECT_GT(P(w, lj.foot).y, 0.12f);                // ankle high
  }
  EXPECT_GE(lowest(w), -0.001f);
}

TEST(Support, PointeStandsOnTheToeTipsWithTheFootInLineWithTheShin) {
  const auto w = one("  feet first\n  releve full\n").world.at(0);
  for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
    const auto lj = skeleton::leg(side);
    EXPECT_NEAR(tip(w, lj.toes).y, 0.0f, 0.004f);
    const glm::vec3 shin = P(w, lj.foot) - P(w, lj.lower);
    const glm::vec3 foot = tip(w, lj.toes) - P(w, lj.foot);
    EXPECT_GT(glm::dot(glm::normalize(shin), glm::normalize(foot)), 0.95f);
  }
  EXPECT_GE(lowest(w), -0.001f);
}

TEST(Support, ARaisedFootPointsThroughTheToeJointAndStaysAboveTheFloor) {
  const auto s = one("  right-foot 1 0 level support flat\n  left-foot 1.3 0.3 front\n");
  const auto& w = s.world.at(0);
  const glm::vec3 shin = P(w, J::leftFoot) - P(w, J::leftLowerLeg);
  const glm::vec3 foot = tip(w, J::leftToes) - P(w, J::leftFoot);
  EXPECT_GT(glm::dot(glm::normalize(shin), glm::normalize(foot)), 0.7f);  // pointed
  EXPECT_GE(lowest(w), -0.001f);
  const glm::quat toes = s.keys[0].pose.local[I(J::leftToes)];
  EXPECT_LT(std::abs(toes.w), 0.9999f);  // the toe joint takes part
}

TEST(Support, TenduTouchesTheFloorWithTheToeTipsAndAStraightLeg) {
  const auto w = one("  feet fifth right\n  right-foot 1 0.6 level touch\n").world.at(0);
  EXPECT_NEAR(tip(w, J::rightToes).y, 0.0f, 0.004f);
  const glm::vec3 h = P(w, J::rightUpperLeg), k = P(w, J::rightLowerLeg), a = P(w, J::rightFoot);
  EXPECT_GT(std::acos(glm::dot(glm::normalize(h - k), glm::normalize(a - k))) / kDeg, 178.0f);
  EXPECT_LT(tip(w, J::rightToes).x, -0.3f);  // out to the dancer's right
  expect_flat(w, skeleton::Side::left);
}

TEST(Support, ElevationLiftsTheLowestPointOfTheFeetToTheNotatedHeight) {
  const auto w = one("  feet fifth right\n  elevation 25\n").world.at(0);
  EXPECT_NEAR(lowest(w), 0.25f, 0.002f);
}

// ---- head, body and pelvis: Eq. 7 ----

TEST(Centre, HeadTurnAndTiltCombineInTheRightOrder) {
  // q = turn * tilt * bend: the head inclines about its own turned line, so the face still
  // looks out horizontally, turned by the full turn amount
  const auto w = one("  head turn left 0.5, tilt left 0.5\n").world.at(0);
  const glm::vec3 face = w.rot[I(J::head)] * glm::vec3(0, 0, 1);
  EXPECT_NEAR(face.y, 0.0f, 0.01f);
  EXPECT_GT(face.x, 0.3f);  // turned to the dancer's left (+X)
  const glm::vec3 ear = w.rot[I(J::head)] * glm::vec3(1, 0, 0);
  EXPECT_LT(ear.y, -0.1f);  // inclined to the left: the left ear drops
  const auto back = one("  head bend back 1\n").world.at(0);
  EXPECT_GT((back.rot[I(J::head)] * glm::vec3(0, 0, 1)).y, 0.3f);
}

TEST(Centre, TheHeadStandsUprightWhenSquare) {
  const auto w = one("  head square\n").world.at(0);
  const glm::vec3 up = tip(w, J::head) - P(w, J::head);
  EXPECT_GT(glm::normalize(up).y, 0.999f);  // Blasis: perpendicular, in equilibrium
}

TEST(Centre, BodyAndPelvisRotateAboveAndBelowTheWaist) {
  const auto w = one("  body bend forward 0.5\n").world.at(0);
  const glm::vec3 chest_up = w.rot[I(J::chest)] * glm::vec3(0, 1, 0);
  EXPECT_GT(chest_up.z, 0.3f);
  const glm::vec3 hips_up = w.rot[I(J::hips)] * glm::vec3(0, 1, 0);
  EXPECT_GT(hips_up.y, 0.999f);  // the pelvis stays square
}

// ---- metamorphic properties ----

std::string mirror_text(std::string t) {
  auto swap_words = [&](const std::string& a, const std::string& b) {
    const std::string tmp = "\x01";
    for (auto [from, to] : {std::pair{a, tmp}, std::pair{b, a}, std::pair{tmp, b}}) {
      std::size_t p = 0;
      while ((p = t.find(from, p)) != std::string::npos) {
        t.replace(p, from.size(), to);
        p += to.size();
      }
    }
  };
  swap_words("right", "left");
  return t;
}

TEST(Metamorphic, AMirroredScoreGivesTheMirroredPose) {
  const std::string text =
      "bmn 1\nbar 1\nframe at 1\n  feet fifth right\n  arms fourth-en-haut right\n"
      "  head turn right 0.4, tilt right 0.3\nframe at 3\n  arms first-arabesque left\n"
      "  left-foot 1 0 level support flat\n  right-foot 3 0 behind\n  body tilt left 0.2\n"
      "frame at 4\n  right-hand 4.5 0.4 front\n  left-elbow 3.5 0.6 level\n  left-hand 3 0.3 front\n"
      "  right-foot 1 0.6 level touch\n  left-foot 1 0 level support\n  plie demi\n";
  const auto a = solve_text(text);
  const auto b = solve_text(mirror_text(text));
  ASSERT_EQ(a.world.size(), 3u);
  ASSERT_EQ(b.world.size(), 3u);
  for (std::size_t k = 0; k < a.world.size(); ++k) {
    for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
      const J j = static_cast<J>(i);
      const glm::vec3 pa = a.world[k].pos[i];
      const glm::vec3 pb = b.world[k].pos[I(skeleton::mirror(j))];
      EXPECT_NEAR(pa.x, -pb.x, 0.001f) << "frame " << k << " " << skeleton::name(j);
      EXPECT_NEAR(pa.y, pb.y, 0.001f) << "frame " << k << " " << skeleton::name(j);
      EXPECT_NEAR(pa.z, pb.z, 0.001f) << "frame " << k << " " << skeleton::name(j);
    }
  }
}

TEST(Metamorphic, TurnoutChangedByNTurnsTheFeetByN) {
  const std::string text = "bmn 1\nbar 1\nframe at 1\n  feet first\nframe at 2\n  feet second\n";
  const auto a = solve_text(text, 80.0f);
  for (float n : {-30.0f, -10.0f, 5.0f}) {
    const auto b = solve_text(text, 80.0f + n);
    for (std::size_t k = 0; k < 2; ++k) {
      EXPECT_NEAR(foot_yaw(b.world[k], skeleton::Side::left) -
                      foot_yaw(a.world[k], skeleton::Side::left),
                  n, 0.5f);
      EXPECT_NEAR(foot_yaw(b.world[k], skeleton::Side::right) -
                      foot_yaw(a.world[k], skeleton::Side::right),
                  -n, 0.5f);
    }
  }
}

TEST(Metamorphic, TurnoutIsCarriedMostlyByTheHip) {
  const auto w = solve_text("bmn 1\nbar 1\nframe at 1\n  feet first\n", 80.0f).world.at(0);
  // the patella faces out by the hip's share; the foot by the whole turnout
  const glm::vec3 patella = w.rot[I(J::leftUpperLeg)] * glm::vec3(0, 0, 1);
  const float knee_yaw = std::atan2(patella.x, patella.z) / kDeg;
  EXPECT_NEAR(knee_yaw, 0.75f * 80.0f, 3.0f);
  EXPECT_NEAR(foot_yaw(w, skeleton::Side::left), 80.0f, 1.0f);
}

// Eq. 1-3: a notated extremity is reached within 1 mm.
TEST(Metamorphic, ANotatedExtremityIsReachedWithin1mm) {
  const auto m = M();
  const float chord = [&] {
    const float a = m.left_arm.upper, b = m.left_arm.lower;
    return std::sqrt(a * a + b * b - 2 * a * b * std::cos(154.0f * kDeg));
  }();
  struct Case {
    double h, w;
    const char* depth;
  };
  for (Case c : {Case{4, 0.5, "front"}, Case{3.5, 0.9, "front"}, Case{5.5, 0.3, "front"},
                 Case{3.4, 0.8, "behind"}, Case{2.7, 0.3, "front"}, Case{4.2, 0.85, "behind"}}) {
    char line[128];
    std::snprintf(line, sizeof line, "  right-hand %.2f %.2f %s\n  left-hand %.2f %.2f %s\n", c.h,
                  c.w, c.depth, c.h, c.w, c.depth);
    const auto s = one(line);
    const auto& w = s.world.at(0);
    // a reachable point within the joints' ranges: the rules change nothing
    EXPECT_EQ(s.keys[0].pose.warnings.count, 0) << line << describe(s.keys[0].pose.warnings.items[0]);
    // Eq. 1: height between the stave lines
    const int lo = static_cast<int>(c.h);
    const float y = m.stave[static_cast<std::size_t>(lo)] + static_cast<float>(c.h - lo) *
                                           (m.stave[static_cast<std::size_t>(lo) + 1] - m.stave[static_cast<std::size_t>(lo)]);
    for (auto side : {skeleton::Side::left, skeleton::Side::right}) {
      const glm::vec3 wrist = P(w, skeleton::arm(side).hand);
      const glm::vec3 sh = P(w, skeleton::arm(side).upper);
      const float sx = side == skeleton::Side::left ? 1.0f : -1.0f;
      EXPECT_NEAR(wrist.y, y, 0.001f) << line;
      EXPECT_NEAR(wrist.x, sx * static_cast<float>(c.w) * m.arm(side).lateral_reach, 0.001f) << line;
      EXPECT_NEAR(glm::length(wrist - sh), chord, 0.001f) << line;  // Eq. 3: the fixed length
      EXPECT_EQ(wrist.z > sh.z, std::string(c.depth) == "front") << line;
    }
  }
}

// ---- warnings and limits ----

TEST(Warnings, AClampedJointIsReportedAtItsScoreLine) {
  // an arabesque leg higher than hip and pelvis allow
  const auto s = solve_text(
      "bmn 1\nbar 1\nframe at 1\n  right-foot 1 0 level support flat\n  left-foot 4 0 behind\n");
  bool found = false;
  for (const auto& w : s.keys.at(0).pose.warnings)
    if (w.code == WarningCode::joint_limit) {
      found = true;
      EXPECT_EQ(w.pos.line, 5u);
      EXPECT_FALSE(describe(w).empty());
    }
  EXPECT_TRUE(found);
}

TEST(Warnings, AnUnreachablePointIsPulledToTheReachAndReported) {
  const auto s = one("  right-hand 5 1 front\n");
  bool found = false;
  for (const auto& w : s.keys.at(0).pose.warnings)
    if (w.code == WarningCode::unreachable) {
      found = true;
      EXPECT_EQ(w.pos.line, 4u);
      EXPECT_GT(w.value, 0.0f);
    }
  EXPECT_TRUE(found);
}

TEST(Limits, EverySolvedJointLiesWithinItsLimits) {
  const std::string text =
      "bmn 1\nbar 1\nframe at 1\n  feet fifth right\n  arms fifth-en-haut\n"
      "frame at 2\n  arms second\n  feet second\n  plie grand\nframe at 3\n  arms third-arabesque left\n"
      "  left-foot 1 0 level support\n  right-foot 3 0 behind\n  head turn left, bend back 0.5\n"
      "frame at 4\n  feet fourth left\n  releve full\n  arms fourth-en-avant right\n";
  const auto s = solve_text(text);
  const auto lim = skeleton::make_limits(skeleton::default_dancer(), skeleton::Profile::ballet);
  for (const auto& k : s.keys) {
    for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
      const auto r = skeleton::clamp(lim.joint[i], k.pose.local[i]);
      EXPECT_LT(r.excess_deg, 0.6f) << skeleton::name(static_cast<J>(i));
      EXPECT_NEAR(glm::length(k.pose.local[i]), 1.0f, 1e-4f);
    }
  }
}

TEST(Robustness, ExtremeButValidSignsGiveFiniteNormalizedPoses) {
  const char* lines[] = {
      "  right-hand 6 1 front\n  left-hand 1 -1 behind\n",
      "  right-foot 6 1 front\n  left-foot 6 -1 behind\n",
      "  right-elbow 6 1 level\n  right-hand 1 -1 front\n",
      "  right-knee 1 1 front\n  right-foot 6 0 front\n  left-foot 1 0 level support pointe\n",
      "  body bend forward 1, turn left 1, tilt right 1\n  pelvis bend back 1\n  head bend forward 1\n",
      "  elevation 200\n  feet fifth left\n",
  };
  for (const char* l : lines) {
    const auto s = one(l);
    ASSERT_EQ(s.keys.size(), 1u) << l;
    for (const auto& q : s.keys[0].pose.local) {
      EXPECT_TRUE(std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)) << l;
      EXPECT_NEAR(glm::length(q), 1.0f, 1e-4f) << l;
    }
    EXPECT_GE(lowest(s.world[0]), -0.001f) << l;
  }
}

TEST(Presets, VaganovaAndRadDifferFromCecchetti) {
  const auto c = one("  arms second\n  feet first\n", "style cecchetti\n").world.at(0);
  const auto v = one("  arms second\n  feet first\n", "style vaganova\n").world.at(0);
  const auto r = one("  arms second\n  feet first\n", "style rad\n").world.at(0);
  // second: Vaganova's longer line, RAD's rounder arm
  EXPECT_NEAR(elbow_angle(c, skeleton::Side::left), 156.0f, 0.5f);
  EXPECT_NEAR(elbow_angle(v, skeleton::Side::left), 162.0f, 0.5f);
  EXPECT_NEAR(elbow_angle(r, skeleton::Side::left), 155.0f, 0.5f);
  EXPECT_NEAR(foot_yaw(r, skeleton::Side::left), 80.0f, 1.0f);
  EXPECT_NEAR(foot_yaw(c, skeleton::Side::left), 90.0f, 1.0f);
  // Vaganova's `first` is Cecchetti's fifth en avant
  const auto vf = one("  arms first\n", "style vaganova\n").world.at(0);
  const auto ca = one("  arms fifth-en-avant\n", "style cecchetti\n").world.at(0);
  EXPECT_NEAR(P(vf, J::leftHand).z, P(ca, J::leftHand).z, 0.05f);
  EXPECT_GT(P(vf, J::leftHand).z, 0.3f);
}

// A hand in contact goes where the preset puts it (Preset::hand_on_hip, hand_on_shoulder; the
// body's frame, from the shoulder's rest place): on the hip to the millimetre, on the shoulder
// within the arm's limits (the bent elbow's limit leaves the wrist about 2-3 cm short).
TEST(HandContact, TheWristGoesWhereThePresetPutsIt) {
  const Preset& pr = preset(score::Style::cecchetti);
  const auto sk = skeleton::default_dancer();
  const auto rest = skeleton::rest_positions(sk);
  const skeleton::Measures m = skeleton::measure(sk);
  struct Case {
    const char* line;
    skeleton::Side side;
    const HandContactPlace& place;
    bool hip;
    float tol;
  };
  const Case cases[] = {
      {"  right-hand 3 0.4 level on-hip\n", skeleton::Side::right, pr.hand_on_hip, true, 0.005f},
      {"  left-hand 3 0.4 level on-hip\n", skeleton::Side::left, pr.hand_on_hip, true, 0.005f},
      {"  right-hand 4 0.1 front on-shoulder\n", skeleton::Side::right, pr.hand_on_shoulder,
       false, 0.03f}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    const Solved s = one(c.line);
    ASSERT_EQ(s.world.size(), 1u);
    const WorldPose& w = s.world[0];
    const auto a = skeleton::arm(c.side);
    const float sx = c.side == skeleton::Side::left ? 1.0f : -1.0f;
    const glm::vec3 r = rest[I(a.upper)];
    const glm::vec3 want(sx * c.place.out - r.x, (c.hip ? m.stave[3] : r.y) + c.place.up - r.y,
                         c.place.front);
    const glm::vec3 got = glm::conjugate(w.rot[I(J::chest)]) * (P(w, a.hand) - P(w, a.upper));
    EXPECT_NEAR(got.x, want.x, c.tol);
    EXPECT_NEAR(got.y, want.y, c.tol);
    EXPECT_NEAR(got.z, want.z, c.tol);
  }
}

}  // namespace
}  // namespace engine::rules
