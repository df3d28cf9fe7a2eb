// Presets of the ballet rules: Cecchetti (the seed paper's method), Vaganova and RAD.
//
// A preset says what the score leaves to the school: the elbow angle of rounded arms, the
// default turnout and how it is shared between hip, shin and foot, the default amounts of head,
// body and pelvis rotations, how deep a plié goes, how high a relevé rises, the classical hand,
// and where each named arm position puts the hands (in stave terms, so a choreologist can read
// them). Named *words* per school are resolved by the parser (engine/score/vocabulary.hpp); here
// every position is the Cecchetti-equivalent shape, drawn the way that school draws it.
#pragma once

#include <array>
#include <string_view>

#include "engine/score/ast.hpp"

namespace engine::rules {

enum class ArmShape : std::uint8_t { rounded, straight };

// Where one hand goes for a named arm position.
struct ArmTarget {
  score::StavePoint point;  // wrist position, as an extremity sign would write it
  ArmShape shape = ArmShape::rounded;
  float palm_down = 0.0f;   // 0: palm faces the inside of the arm's curve; 1: palm faces down
  float palm_back = 0.0f;   // 0: as palm_down says; 1: palm faces the body (a low oval's hands)
  float elbow_deg = 0.0f;   // rounded: the elbow's angle in this position (0: Preset::rounded_deg)
  float elbow_lift_deg = 0.0f;  // rounded: the elbow turned up about the shoulder-wrist line from
                                // the horizontal (a fifth en haut's oval: the elbow above the hands)
};

// Finger flexions of the classical hand, degrees (negative curls towards the palm).
struct HandShape {
  // per finger (index, middle, ring, little): proximal, intermediate, distal flexion
  std::array<std::array<float, 3>, 4> flex{};
  std::array<float, 4> spread{};  // proximal abduction, degrees (+ towards the thumb)
  // thumb: metacarpal opposition (towards the palm), proximal and distal flexion
  float thumb_opposition = 0.0f, thumb_proximal = 0.0f, thumb_distal = 0.0f;
};

// Where a hand in contact puts its wrist (metres, in the body's frame, on the side of the hand):
// outward from the centre line, up from a reference height, forward.
struct HandContactPlace {
  float out = 0.0f, up = 0.0f, front = 0.0f;
};

struct Preset {
  score::Style style{};
  std::string_view name;
  float rounded_deg = 154.0f;     // elbow angle of rounded arms placed by a sign; the named
                                  // positions have their own (ArmTarget::elbow_deg), shifted by a
                                  // score's `rounded` by its difference from this
  float turnout_deg = 90.0f;      // per leg, from parallel (score `turnout` overrides)
  float hip_turnout_share = 0.75f;   // the rest: tibia and foot, below
  float tibia_turnout_share = 0.10f;
  float foot_turnout_share = 0.15f;
  // default fraction of the joint range when a rotation omits its amount
  float default_tilt = 0.4f, default_turn = 0.5f, default_bend = 0.35f;
  float head_neck_share = 0.45f;  // the part of a head rotation the neck carries
  float demi_plie_knee_deg = 60.0f;     // at most; less where the heels would leave the floor
  float grand_plie_knee_deg = 125.0f;  // heels rise (half way) except in second position
  float grand_plie_second_knee_deg = 90.0f;
  // straight supporting legs in first position: the knees pulled up and drawn back by this much
  // past straight, which on turned-out legs closes them (the back of the knee faces the other
  // leg); in third and fifth the crossed legs already bring the knees together
  float first_knee_hyperextension_deg = 8.0f;
  float demi_pointe_foot_deg = 66.0f;   // demi-pointe: the foot (ankle to ball) this steep from
                                        // the floor (a demi-pointe is 50-70°); the toes stay flat.
                                        // Below 66° a sudden pirouette's take-off breaks motion's
                                        // continuity bound (the raised knee's floor-dip re-solve)
  float wrist_curve_share = 0.45f;      // wrist continues the arm's curve by this part of it,
  float wrist_curve_max_deg = 25.0f;    // at most this (a wrist that folds further breaks)
  float arabesque_wrist_lift_deg = 10.0f;  // the slight break of the wrist (seed §5.4 b)
  float pointed_ankle_deg = 70.0f;      // a pointed foot: 70 = in line with the shin (the solver
                                        // measures the line on the avatar's foot); more arches it
  float pointed_toes_deg = 15.0f;
  float min_hand_gap_m = 0.05f;         // fingertips apart in fifth (seed §5.3 g)
  HandShape hand;
  HandContactPlace hand_on_hip{0.13f, -0.03f, 0.0f};       // up from the waist (stave height 3)
  HandContactPlace hand_on_shoulder{0.06f, 0.02f, 0.09f};  // up from the shoulder's rest height
  float hand_contact_elbow_back = 0.3f;  // the elbow of a hand in contact: out, this much back
  // ArmPosition -> (the side arm, the other arm) when `side` is right; mirrored for left.
  // Symmetric positions use the same target for both.
  std::array<std::array<ArmTarget, 2>, 12> arms{};
};

const Preset& preset(score::Style s);

// The hand target of one arm for a named position. `side` is the position's side (the arm in
// fifth, or the forward arm), `arm` the arm asked for.
ArmTarget arm_target(const Preset& p, score::ArmPosition pos, score::Side side, score::Side arm);

}  // namespace engine::rules
