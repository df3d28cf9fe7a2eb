// The solved joints judged as a ballet teacher judges the dancer (issue 13, engine/rules/README.md
// "What a teacher checks"): retiré, the arms' roundness and placement per named position, the
// wrists and shoulders, demi-pointe and pointe, closed knees, the arabesque's back and head, the
// check on a contradictory arabesque, duets without locations. Each check states the teacher's
// tolerance beside it, and runs for every style preset where the presets differ.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/rules/solver.hpp"
#include "engine/score/parser.hpp"

namespace engine::rules {
namespace {

using J = skeleton::JointId;
using skeleton::Side;
constexpr std::size_t I(J j) { return skeleton::index(j); }
constexpr float kDeg = 3.14159265f / 180.0f;

const skeleton::Skeleton& SK() {
  static const skeleton::Skeleton s = skeleton::default_dancer();
  return s;
}

struct Solved {
  score::Score score;
  std::vector<std::vector<KeyPoseAt>> keys;  // per dancer
  std::vector<std::vector<WorldPose>> world;
};

Solved solve_text(const std::string& text) {
  auto r = score::parse(text, "ballet.bmn");
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors[0].format());
  Solved s;
  if (!r.ok()) return s;
  s.score = *r.score;
  const Solver solver(SK(), skeleton::Profile::ballet, settings_for(s.score));
  s.keys = solve_key_poses(s.score, solver);
  for (const auto& d : s.keys) {
    s.world.emplace_back();
    for (const auto& k : d) s.world.back().push_back(world_pose(SK(), k.pose));
  }
  return s;
}

const char* style_name(score::Style st) {
  return st == score::Style::vaganova ? "vaganova" : st == score::Style::rad ? "rad" : "cecchetti";
}

// One frame of dancer A in `style`.
WorldPose one(const std::string& lines, score::Style st = score::Style::cecchetti) {
  const Solved s = solve_text(std::string("bmn 1\nstyle ") + style_name(st) +
                              "\nbar 1\nframe at 1\n" + lines);
  if (s.world.empty() || s.world[0].empty()) return {};
  return s.world[0].back();
}

constexpr std::array<score::Style, 3> kStyles{score::Style::cecchetti, score::Style::vaganova,
                                              score::Style::rad};

glm::vec3 P(const WorldPose& w, J j) { return w.pos[I(j)]; }
glm::vec3 tip(const WorldPose& w, J j) { return w.pos[I(j)] + w.rot[I(j)] * SK().tip[I(j)]; }

float angle_deg(glm::vec3 a, glm::vec3 b) {
  return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0f, 1.0f)) / kDeg;
}

struct Arm {
  glm::vec3 shoulder, elbow, wrist, knuckles, fingertip;
};
Arm arm(const WorldPose& w, Side s) {
  const auto a = skeleton::arm(s);
  const J mp = s == Side::left ? J::leftMiddleProximal : J::rightMiddleProximal;
  const J md = s == Side::left ? J::leftMiddleDistal : J::rightMiddleDistal;
  return {P(w, a.upper), P(w, a.lower), P(w, a.hand), P(w, mp), tip(w, md)};
}

float elbow_deg(const Arm& a) { return angle_deg(a.shoulder - a.elbow, a.wrist - a.elbow); }

// The wrist's break: how far the hand (wrist -> knuckles) turns from the forearm's line, signed
// + when it turns the same way the elbow bends (the hand continues the arm's curve), - when it
// bends back against it.
float wrist_break_deg(const Arm& a) {
  const glm::vec3 fore = a.wrist - a.elbow, hand = a.knuckles - a.wrist;
  const glm::vec3 curve = glm::cross(a.elbow - a.shoulder, fore);  // the elbow's bend sense
  const float mag = angle_deg(fore, hand);
  return glm::dot(glm::cross(fore, hand), curve) >= 0.0f ? mag : -mag;
}

// The shoulder joint's height above its rest place in the chest's frame (a rising shoulder).
float shoulder_rise(const WorldPose& w, Side s) {
  static const auto rest = skeleton::rest_positions(SK());
  const J ua = skeleton::arm(s).upper;
  const glm::vec3 now = glm::conjugate(w.rot[I(J::chest)]) * (P(w, ua) - P(w, J::chest));
  const glm::vec3 was = rest[I(ua)] - rest[I(J::chest)];
  return now.y - was.y;
}

// The height of the lower ribs (the base of the breastbone) on this skeleton: 45% of the way
// from the waist (stave 3) to the shoulders (stave 4), about 15 cm above the waist on the default
// dancer (issue 13 measured the old en avant 6 cm short of it at waist + 9 cm).
float lower_ribs_y() {
  const auto m = skeleton::measure(SK());
  return m.stave[3] + 0.45f * (m.stave[4] - m.stave[3]);
}

// ---- retiré ----

std::string retire_frame(const std::string& depth) {
  return "  left-foot 1 0 level support\n  right-foot 2.2 0 " + depth +
         "\n  right-knee 2.55 0.38 front\n  arms fifth-en-bas\n";
}

TEST(Retire, ThePointedToeTouchesTheSupportingLegAtTheKnee) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    for (const char* depth : {"front", "level", "behind"}) {
      SCOPED_TRACE(depth);
      const WorldPose w = one(retire_frame(depth), st);
      const glm::vec3 toe = tip(w, J::rightToes), knee = P(w, J::leftLowerLeg);
      // teacher: the toe touches the knee (the knee joint's centre is 4 cm inside its surface;
      // touching within 3 cm of the surface)
      EXPECT_LT(glm::length(toe - knee), 0.075f);
      // and on the notated side of it: front in front of the knee, back behind it, side beside
      const glm::vec3 fwd = w.rot[I(J::hips)] * glm::vec3(0, 0, 1);
      const float along = glm::dot(toe - knee, glm::normalize(glm::vec3(fwd.x, 0, fwd.z)));
      const std::string d(depth);
      if (d == "front") {
        EXPECT_GT(along, 0.02f);
      } else if (d == "behind") {
        EXPECT_LT(along, -0.02f);
      } else {
        EXPECT_LT(std::abs(along), 0.04f);
      }
    }
  }
}

// Only a retiré: an arabesque's foot (2.8 behind), a low attitude without a knee sign and the
// bundled scores' arabesques keep their notated places and ask for no joint to be clamped.
TEST(Retire, TheRuleLeavesOtherRaisedLegsAlone) {
  for (const char* lines : {"  left-foot 1 0 level support\n  right-foot 2.8 0.1 behind\n",
                            "  left-foot 1 0 level support\n  right-foot 2.2 0 front\n"}) {
    SCOPED_TRACE(lines);
    const Solved s = solve_text(std::string("bmn 1\nbar 1\nframe at 1\n") + lines);
    const WorldPose& w = s.world.at(0).at(0);
    EXPECT_GT(glm::length(tip(w, J::rightToes) - P(w, J::leftLowerLeg)), 0.15f);
    for (const Warning& wn : s.keys[0][0].pose.warnings) EXPECT_NE(wn.code, WarningCode::joint_limit);
  }
}

TEST(Retire, TheWorkingKneeOpensToTheSideWithTheTurnout) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one(retire_frame("front"), st);
    const glm::vec3 thigh = P(w, J::rightLowerLeg) - P(w, J::rightUpperLeg);
    // the thigh's direction on the floor, from the dancer's side (-X for the right leg):
    // teacher: the knee to the side, at most 30° in front of the hips' line (RAD's 80° turnout
    // a little more forward: 35°)
    const float from_side = angle_deg(glm::vec3(thigh.x, 0, thigh.z), glm::vec3(-1, 0, 0));
    EXPECT_LT(from_side, st == score::Style::rad ? 35.0f : 30.0f);
    // the knee lifted near the hip's height: the thigh 0-35° below horizontal
    const float below = std::atan2(-thigh.y, std::hypot(thigh.x, thigh.z)) / kDeg;
    EXPECT_GT(below, 0.0f);
    EXPECT_LT(below, 35.0f);
  }
}

// ---- arms: roundness follows the position ----

TEST(Arms, RoundnessFollowsThePosition) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    struct Want {
      const char* pos;
      float lo, hi;
    };
    // teacher: en avant 115° or rounder, en haut about 135° or rounder, second 150-165°; bras
    // bas 135-150°, since at 155° it read straight-armed from the front (the arm turned 25° at
    // the elbow in the picture)
    for (const Want& x : {Want{"fifth-en-avant", 100.0f, 122.0f}, Want{"fifth-en-haut", 120.0f, 140.0f},
                          Want{"fifth-en-bas", 135.0f, 150.0f}, Want{"second", 148.0f, 166.0f}}) {
      SCOPED_TRACE(x.pos);
      const WorldPose w = one(std::string("  arms ") + x.pos + "\n", st);
      for (Side s : {Side::left, Side::right}) {
        const float e = elbow_deg(arm(w, s));
        EXPECT_GE(e, x.lo);
        EXPECT_LE(e, x.hi);
      }
    }
  }
}

TEST(Arms, TheWristContinuesTheCurveAndTheShouldersStayDown) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    for (const char* pos : {"fifth-en-bas", "first", "fifth-en-avant", "fifth-en-haut", "second",
                            "demi-seconde", "fourth-en-haut right"}) {
      SCOPED_TRACE(pos);
      const WorldPose w = one(std::string("  arms ") + pos + "\n", st);
      for (Side s : {Side::left, Side::right}) {
        // teacher: the wrist neither breaks back nor folds: 0-30° with the curve
        const float b = wrist_break_deg(arm(w, s));
        EXPECT_GE(b, -2.0f);
        EXPECT_LE(b, 30.0f);
        // the shoulders do not rise: within 1 cm of their place on the chest
        EXPECT_LT(shoulder_rise(w, s), 0.01f);
      }
    }
  }
}

TEST(Arms, FifthEnAvantAtTheLowerRibsInFrontOfTheBody) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one("  arms fifth-en-avant\n", st);
    const glm::vec3 chest = P(w, J::chest);
    for (Side s : {Side::left, Side::right}) {
      const Arm a = arm(w, s);
      // teacher: the hands at the height of the lower ribs (the base of the breastbone), within
      // 6 cm below to 4 cm above it (Vaganova's first position a little lower: the diaphragm)
      EXPECT_GT(a.knuckles.y, lower_ribs_y() - 0.06f);
      EXPECT_LT(a.knuckles.y, lower_ribs_y() + 0.04f);
      // 18-32 cm in front of the rib cage (its front is 10 cm before the chest joint)
      const float front = a.knuckles.z - (chest.z + 0.10f);
      EXPECT_GT(front, 0.18f);
      EXPECT_LT(front, 0.32f);
    }
  }
}

TEST(Arms, FifthEnHautFramesTheHeadSlightlyInFront) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one("  arms fifth-en-haut\n", st);
    const glm::vec3 head = P(w, J::head);
    const Arm l = arm(w, Side::left), r = arm(w, Side::right);
    for (const Arm& a : {l, r}) {
      // teacher: the forearms lean in towards each other at least 30° from vertical (an oval,
      // not a goalpost)
      const glm::vec3 fore = a.wrist - a.elbow;
      const float lean = std::atan2(std::abs(fore.x), fore.y) / kDeg;
      EXPECT_GT(lean, 30.0f);
      EXPECT_LT(fore.x * a.elbow.x, 0.0f);  // towards the centre line
      // the fingers continue the oval: they do not point up (at most 25° above horizontal)
      const glm::vec3 hand = a.fingertip - a.wrist;
      EXPECT_LT(std::atan2(hand.y, std::hypot(hand.x, hand.z)) / kDeg, 25.0f);
      // slightly in front of the head: 3-20 cm in front of its axis; above its top
      EXPECT_GT(a.knuckles.z - head.z, 0.03f);
      EXPECT_LT(a.knuckles.z - head.z, 0.20f);
      EXPECT_GT(a.knuckles.y, skeleton::measure(SK()).stave[5]);
    }
    // the fingertips close: 5-12 cm apart
    const float gap = glm::length(l.fingertip - r.fingertip);
    EXPECT_GE(gap, 0.05f);
    EXPECT_LT(gap, 0.12f);
  }
}

TEST(Arms, SecondALittleInFrontOfTheShouldersSlopingDownTheElbowSupported) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one("  arms second\n", st);
    for (Side s : {Side::left, Side::right}) {
      const Arm a = arm(w, s);
      const glm::vec3 sw = a.wrist - a.shoulder;
      // teacher: 8-22° in front of the shoulder line
      const float forward = std::atan2(sw.z, std::abs(sw.x)) / kDeg;
      EXPECT_GT(forward, 8.0f);
      EXPECT_LT(forward, 22.0f);
      // sloping gently down: the wrist 3-20° below the shoulder
      const float slope = std::atan2(-sw.y, std::hypot(sw.x, sw.z)) / kDeg;
      EXPECT_GT(slope, 3.0f);
      EXPECT_LT(slope, 20.0f);
      // the elbow supported: never the arm's lowest point, and not below the shoulder-wrist line
      EXPECT_GT(a.elbow.y, a.wrist.y);
      const glm::vec3 u = glm::normalize(sw);
      const glm::vec3 on_line = a.shoulder + u * glm::dot(a.elbow - a.shoulder, u);
      EXPECT_GT(a.elbow.y - on_line.y, -0.01f);
      // the hand does not hang: the fingertips at most 4 cm below the forearm's line carried on
      // by the hand's length (the arm slopes, so the hand may too)
      const glm::vec3 fore = glm::normalize(a.wrist - a.elbow);
      const glm::vec3 carried = a.wrist + fore * glm::length(a.fingertip - a.wrist);
      EXPECT_GT(a.fingertip.y - carried.y, -0.04f);
    }
  }
}

// distance from a point to the thigh's surface (capsule hip -> knee, 7 cm to 4 cm)
float to_thigh_surface(const WorldPose& w, Side s, const glm::vec3& p) {
  const auto lj = skeleton::leg(s);
  const glm::vec3 a = P(w, lj.upper), b = P(w, lj.lower);
  const float t = std::clamp(glm::dot(p - a, b - a) / glm::dot(b - a, b - a), 0.0f, 1.0f);
  return glm::length(p - (a + t * (b - a))) - (0.07f + (0.04f - 0.07f) * t);
}

TEST(Arms, BrasBasIsAnOvalALittleAwayFromTheThighs) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one("  arms fifth-en-bas\n", st);
    for (Side s : {Side::left, Side::right}) {
      const Arm a = arm(w, s);
      // teacher: the hands do not rest on the thighs (3-15 cm from the thigh's surface)
      const float d = std::min(to_thigh_surface(w, Side::left, a.knuckles),
                               to_thigh_surface(w, Side::right, a.knuckles));
      EXPECT_GT(d, 0.03f);
      EXPECT_LT(d, 0.15f);
      // in front of the thighs, not beside them: the wrist within the thigh's outer side (7 cm
      // outside the hip joint) and at least 10 cm in front of the hip joint
      const glm::vec3 hip = P(w, skeleton::leg(s).upper);
      EXPECT_LT(std::abs(a.wrist.x), std::abs(hip.x) + 0.07f);
      EXPECT_GT(a.wrist.z - hip.z, 0.10f);
    }
    // the fingertips close but not touching, as in every fifth: 5-10 cm apart (the solver's
    // rule opens hands closer than 5 cm)
    const float gap = glm::length(arm(w, Side::left).fingertip - arm(w, Side::right).fingertip);
    EXPECT_GE(gap, 0.05f);
    EXPECT_LT(gap, 0.10f);
  }
}

// The angle (degrees) a chain turns at `mid` seen from the audience (the X-Y plane), and a
// segment's angle from the vertical there.
float frontal_turn_deg(const glm::vec3& a, const glm::vec3& mid, const glm::vec3& b) {
  const glm::vec2 u(mid.x - a.x, mid.y - a.y), v(b.x - mid.x, b.y - mid.y);
  return std::acos(std::clamp(glm::dot(u, v) / (glm::length(u) * glm::length(v)), -1.0f, 1.0f)) / kDeg;
}
float frontal_from_vertical_deg(const glm::vec3& a, const glm::vec3& b) {
  return std::atan2(std::abs(b.x - a.x), std::abs(b.y - a.y)) / kDeg;
}

TEST(Arms, BrasBasReadsAsAnOvalFromTheFront) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one("  arms fifth-en-bas\n", st);
    for (Side s : {Side::left, Side::right}) {
      const Arm a = arm(w, s);
      // teacher: the elbows a little out from the body (the upper arm leaves the side of the
      // ribs: the elbow at least 3 cm outside the shoulder joint)
      EXPECT_GT(std::abs(a.elbow.x) - std::abs(a.shoulder.x), 0.03f);
      // the curve seen from the front: the arm turns at least 35° at the elbow, where a
      // straight-looking arm turns 25° or less
      EXPECT_GT(frontal_turn_deg(a.shoulder, a.elbow, a.wrist), 35.0f);
      // and the hands carry it on towards each other: at least 40° from the vertical
      EXPECT_GT(frontal_from_vertical_deg(a.wrist, a.fingertip), 40.0f);
      EXPECT_LT(std::abs(a.fingertip.x), std::abs(a.wrist.x));
    }
  }
}

// ---- the feet ----

TEST(Feet, DemiPointeLiftsTheFootFiftyToSeventyDegreesPointeNearlyVertical) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose demi = one("  feet first\n  releve demi\n", st);
    const WorldPose full = one("  feet first\n  releve full\n", st);
    for (Side s : {Side::left, Side::right}) {
      const auto lj = skeleton::leg(s);
      const glm::vec3 seg = P(demi, lj.toes) - P(demi, lj.foot);  // ankle -> ball
      const float demi_deg = std::atan2(seg.y, std::hypot(seg.x, seg.z)) / kDeg;
      // the ankle above the ball: the foot segment rises from the ball to the ankle
      EXPECT_GT(-demi_deg, 50.0f);
      EXPECT_LT(-demi_deg, 70.0f);
      const glm::vec3 ft = tip(full, lj.toes) - P(full, lj.foot);  // ankle -> toe tips
      EXPECT_GT(-std::atan2(ft.y, std::hypot(ft.x, ft.z)) / kDeg, 82.0f);
    }
  }
}

TEST(Feet, TheKneesCloseInFirstAndFifth) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    for (const char* pos : {"first", "fifth right"}) {
      SCOPED_TRACE(pos);
      const WorldPose w = one(std::string("  feet ") + pos + "\n", st);
      // teacher: the knees touch (surfaces within 1.5 cm; the knee's radius is 4 cm)
      const float gap = glm::length(P(w, J::leftLowerLeg) - P(w, J::rightLowerLeg)) - 2 * 0.04f;
      EXPECT_LT(gap, 0.015f);
    }
  }
}

// ---- arabesques ----

std::string arabesque(const char* arms) {
  return std::string("  facing left\n  left-foot 1 0 level support\n  right-foot 2.8 0.1 behind\n"
                     "  arms ") +
         arms + "\n";
}

TEST(Arabesque, TheChestLiftsAndTheUpperBackArches) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    const WorldPose w = one(arabesque("first-arabesque left"), st);
    // in the dancer's sagittal plane (facing left: forward is +X)
    auto pitch_fwd = [](glm::vec3 up_seg) {  // forward lean of a segment from vertical, degrees
      return std::atan2(up_seg.x, up_seg.y) / kDeg;
    };
    const float lower = pitch_fwd(P(w, J::chest) - P(w, J::hips));
    const float upper = pitch_fwd(P(w, J::neck) - P(w, J::chest));
    // teacher: the chest lifted: the upper back at most 12° forward of vertical...
    EXPECT_LT(upper, 12.0f);
    // ...and arched: at least 8° more upright than the lower back (not a plank)
    EXPECT_GT(lower - upper, 8.0f);
  }
}

// The back arm of the first and second arabesques: stretched to the side and a little behind
// the shoulder, held about shoulder height so that it reads as a line in profile, not dropped.
TEST(Arabesque, TheBackArmIsHeldAboutShoulderHeight) {
  for (auto st : kStyles) {
    SCOPED_TRACE(style_name(st));
    for (const char* arms : {"first-arabesque left", "second-arabesque right"}) {
      SCOPED_TRACE(arms);
      const WorldPose w = one(arabesque(arms), st);
      // the supporting leg is the left: in the first arabesque the right arm is behind, in the
      // second the left
      const Side back = std::string(arms).rfind("first", 0) == 0 ? Side::right : Side::left;
      const Arm a = arm(w, back);
      const glm::vec3 d = a.wrist - a.shoulder;
      const float slope = std::atan2(d.y, std::hypot(d.x, d.z)) / kDeg;
      // teacher: from level to 10° below the shoulder (14° below read as a dropped arm)
      EXPECT_LT(slope, 2.0f);
      EXPECT_GT(slope, -10.0f);
      // behind the shoulder line: facing left, forward is +X
      EXPECT_LT(d.x, 0.0f);
    }
  }
}

// The bundled score's second arabesque (scores/04-arabesques.bmn, bars 4-5), in profile facing
// the dancer's left wall.
TEST(Arabesque, InTheSecondArabesqueTheHeadTurnsToTheAudience) {
  std::ifstream in("scores/04-arabesques.bmn");
  ASSERT_TRUE(in) << "tests run from the repository root";
  std::stringstream text;
  text << in.rdbuf();
  const Solved s = solve_text(text.str());
  int seen = 0;
  for (std::size_t k = 0; k < s.keys.at(0).size(); ++k) {
    const score::Frame& f = *s.keys[0][k].frame;
    if (!((f.bar == 4 && f.count == 3.0) || (f.bar == 5 && f.count == 1.0))) continue;
    ++seen;
    const WorldPose& w = s.world[0][k];
    const glm::vec3 face = w.rot[I(J::head)] * glm::vec3(0, 0, 1);
    // teacher: the face visibly to the audience (+Z): within 45° of it, not in profile (90°)
    EXPECT_LT(angle_deg(glm::vec3(face.x, 0, face.z), glm::vec3(0, 0, 1)), 45.0f) << f.bar;
  }
  EXPECT_EQ(seen, 2);
}

TEST(Arabesque, CheckWarnsWhenTheForwardArmContradictsTheNamedArabesque) {
  // standing on the left leg: a first arabesque has the left arm forward, a second the right
  auto warned = [](const std::string& arms) {
    const Solved s = solve_text("bmn 1\nbar 1\nframe at 1\n" + arabesque(arms.c_str()));
    for (const Warning& w : s.keys.at(0).at(0).pose.warnings)
      if (w.code == WarningCode::arabesque_arms) return true;
    return false;
  };
  EXPECT_FALSE(warned("first-arabesque left"));
  EXPECT_FALSE(warned("second-arabesque right"));
  EXPECT_TRUE(warned("first-arabesque right"));
  EXPECT_TRUE(warned("second-arabesque left"));
}

// ---- duets ----

TEST(Duet, DancersWithoutALocationArePlacedApart) {
  const Solved s = solve_text(
      "bmn 1\ndancer A \"One\"\ndancer B \"Two\"\nbar 1\nframe A at 1\n  arms second\n"
      "frame B at 1\n  arms second\n");
  ASSERT_EQ(s.world.size(), 2u);
  const glm::vec3 a = P(s.world[0][0], J::hips), b = P(s.world[1][0], J::hips);
  // two dancers with arms in second need about 1.6 m: more than their two arm spans touching
  EXPECT_GT(glm::length(a - b), 1.6f);
  // a score that places its dancers is obeyed, and a single dancer stays at the centre
  const Solved placed = solve_text(
      "bmn 1\ndancer A \"One\"\ndancer B \"Two\"\nbar 1\nframe A at 1\n  location 0.3 0\n"
      "frame B at 1\n  location -0.3 0\n");
  EXPECT_NEAR(P(placed.world[0][0], J::hips).x, 0.3f, 1e-4f);
  const Solved solo = solve_text("bmn 1\nbar 1\nframe at 1\n  arms second\n");
  EXPECT_NEAR(P(solo.world[0][0], J::hips).x, 0.0f, 1e-4f);
  // only the unplaced dancers are spread: one unplaced beside a placed one stays at the centre,
  // not on the spot the spread would give her as the first of two (x = -1 m, beside B's -0.9 m)
  const Solved mixed = solve_text(
      "bmn 1\ndancer A \"One\"\ndancer B \"Two\"\nbar 1\nframe A at 1\n  arms second\n"
      "frame B at 1\n  location -0.9 0\n");
  EXPECT_NEAR(P(mixed.world[0][0], J::hips).x, 0.0f, 1e-4f);
  EXPECT_NEAR(P(mixed.world[1][0], J::hips).x, -0.9f, 1e-4f);
}

}  // namespace
}  // namespace engine::rules
