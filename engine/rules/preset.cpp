#include "engine/rules/preset.hpp"

namespace engine::rules {
namespace {

using score::ArmPosition;
using score::Depth;
using score::StavePoint;

constexpr std::size_t idx(ArmPosition p) { return static_cast<std::size_t>(p); }

ArmTarget rounded(double h, double w, Depth d, float elbow_deg, float palm_down = 0.0f,
                  float palm_back = 0.0f, float elbow_lift_deg = 0.0f) {
  return {StavePoint{h, w, d}, ArmShape::rounded, palm_down, palm_back, elbow_deg, elbow_lift_deg};
}
ArmTarget straight(double h, double w, Depth d) {
  return {StavePoint{h, w, d}, ArmShape::straight, 1.0f, 0.0f, 0.0f};
}

// The elbow of each rounded position (degrees): one angle cannot serve them all on an arm of
// 30 + 24 cm with an 18 cm hand. En avant needs about 115° or rounder (100-104° here) to hold the hands at the lower ribs
// 18-32 cm in front of the body, en haut about 135° or rounder (120° here, with the elbows lifted, so the forearms lean in 30° and the fingers
// meet) to frame the head, bras bas about 140° so its oval reads from the front, while first and
// second sit well at 150-165° (the project's own measurements on the default dancer, issue 13).
struct Elbows {
  float bas, first, avant, haut, second, demi;
};

// Stave values were chosen on the default dancer (stave 3 = waist 1.05 m, 4 = shoulder 1.38 m,
// 5 = head top 1.68 m; an arm's lateral reach 0.71 m) so the wrists land where The Manual
// (Beaumont & Idzikowski) places them; they scale with any avatar because they are stave values.
// third: the side arm in fifth en avant, the other in demi-seconde; fourth en avant / en haut:
// the side arm in fifth en avant / en haut, the other in second; arabesques: straight arms, palms
// down.
void fill_combined_arms(Preset& p) {
  auto& a = p.arms;
  const ArmTarget second = a[idx(ArmPosition::second)][0];
  const ArmTarget demi = a[idx(ArmPosition::demi_seconde)][0];
  a[idx(ArmPosition::third)] = {a[idx(ArmPosition::fifth_en_avant)][0], demi};
  a[idx(ArmPosition::fourth_en_avant)] = {a[idx(ArmPosition::fifth_en_avant)][0], second};
  a[idx(ArmPosition::fourth_en_haut)] = {a[idx(ArmPosition::fifth_en_haut)][0], second};
  a[idx(ArmPosition::first_arabesque)] = {straight(4.4, 0.14, Depth::front),
                                          straight(3.85, 0.93, Depth::behind)};
  a[idx(ArmPosition::second_arabesque)] = {straight(4.25, 0.07, Depth::front),
                                           straight(3.85, 0.70, Depth::behind)};
  a[idx(ArmPosition::third_arabesque)] = {straight(4.55, 0.17, Depth::front),
                                          straight(4.0, 0.21, Depth::front)};
}

void fill_arms(Preset& p, const Elbows& e) {
  auto& a = p.arms;
  // fifth en bas: an oval low in front of the thighs, the hands a little away from them: the
  // elbows rounder than second's (140°) so the elbows stand out from the body and the arm turns
  // about 40° at the elbow seen from the front, the hands carrying the curve on until the
  // fingertips are a few centimetres apart (seed §5.3 g)
  a[idx(ArmPosition::fifth_en_bas)] = {rounded(2.74, 0.21, Depth::front, e.bas, 0.0f, 0.65f),
                                       rounded(2.74, 0.21, Depth::front, e.bas, 0.0f, 0.65f)};
  // first: hands at the sides, finger-tips near the outside of the thighs
  a[idx(ArmPosition::first)] = {rounded(2.68, 0.38, Depth::front, e.first),
                                rounded(2.68, 0.38, Depth::front, e.first)};
  // fifth en avant: rounded in front at the height of the lower ribs
  a[idx(ArmPosition::fifth_en_avant)] = {rounded(3.42, 0.28, Depth::front, e.avant),
                                         rounded(3.42, 0.28, Depth::front, e.avant)};
  // fifth en haut: above and a little in front of the head, seen without raising the eyes; the
  // elbows held 30° above the horizontal about the shoulder-wrist line, so that on the default
  // dancer the forearms rise about 44° and the hands, continuing the curve, about 20°: the
  // fingers do not point up
  a[idx(ArmPosition::fifth_en_haut)] = {rounded(5.6, 0.26, Depth::front, e.haut, 0.0f, 0.0f, 30.0f),
                                        rounded(5.6, 0.26, Depth::front, e.haut, 0.0f, 0.0f, 30.0f)};
  // second: a little in front of the shoulder line, sloping gently down, hands in the line of
  // sight
  const ArmTarget second = rounded(3.55, 0.92, Depth::front, e.second, 0.4f);
  a[idx(ArmPosition::second)] = {second, second};
  const ArmTarget demi = rounded(2.9, 0.63, Depth::front, e.demi, 0.3f);
  a[idx(ArmPosition::demi_seconde)] = {demi, demi};
  fill_combined_arms(p);
}

Preset make_cecchetti() {
  Preset p;
  p.style = score::Style::cecchetti;
  p.name = "cecchetti";
  p.rounded_deg = 154.0f;  // the seed paper's value (§4.2)
  p.turnout_deg = 90.0f;   // The Manual's positions of the feet: a full 90° per leg
  // The classical hand of The Manual, Plate IV Fig. 17: fingers together and gently curved,
  // the middle finger and thumb drawn towards each other, the index and little finger lifted.
  p.hand.flex = {{{-10, -12, -8}, {-22, -25, -12}, {-24, -25, -12}, {-15, -18, -10}}};
  p.hand.spread = {3, 0, -2, -6};
  p.hand.thumb_opposition = 30;
  p.hand.thumb_proximal = -20;
  p.hand.thumb_distal = -20;
  fill_arms(p, {140.0f, 155.0f, 102.0f, 120.0f, 156.0f, 158.0f});
  return p;
}

Preset make_vaganova() {
  Preset p = make_cecchetti();
  p.style = score::Style::vaganova;
  p.name = "vaganova";
  // Vaganova's "Basic Principles of Classical Ballet": arms rounded with a longer, softer line
  // and the elbow supported; first position (Cecchetti's fifth en avant) lower, at the diaphragm;
  // second a little higher, just below the shoulder.
  p.rounded_deg = 160.0f;
  p.turnout_deg = 90.0f;
  fill_arms(p, {142.0f, 160.0f, 104.0f, 120.0f, 162.0f, 160.0f});
  auto& a = p.arms;
  a[idx(ArmPosition::fifth_en_avant)] = {rounded(3.32, 0.28, Depth::front, 104.0f),
                                         rounded(3.32, 0.28, Depth::front, 104.0f)};
  const ArmTarget second = rounded(3.7, 0.95, Depth::front, 162.0f, 0.4f);
  a[idx(ArmPosition::second)] = {second, second};
  fill_combined_arms(p);
  p.hand.flex = {{{-8, -10, -6}, {-20, -22, -10}, {-22, -22, -10}, {-12, -15, -8}}};
  p.hand.thumb_opposition = 35;
  return p;
}

Preset make_rad() {
  Preset p = make_cecchetti();
  p.style = score::Style::rad;
  p.name = "rad";
  // RAD: arms more curved; the syllabus asks for turnout the dancer controls rather than a
  // forced 90°, so the default is 80°; demi-bras lies between first and second.
  p.rounded_deg = 150.0f;
  p.turnout_deg = 80.0f;
  fill_arms(p, {138.0f, 152.0f, 100.0f, 120.0f, 155.0f, 155.0f});
  auto& a = p.arms;
  const ArmTarget second = rounded(3.6, 0.92, Depth::front, 155.0f, 0.4f);
  a[idx(ArmPosition::second)] = {second, second};
  const ArmTarget demi = rounded(3.1, 0.70, Depth::front, 155.0f, 0.6f);
  a[idx(ArmPosition::demi_seconde)] = {demi, demi};
  fill_combined_arms(p);
  return p;
}

const Preset kCecchetti = make_cecchetti();
const Preset kVaganova = make_vaganova();
const Preset kRad = make_rad();

}  // namespace

const Preset& preset(score::Style s) {
  switch (s) {
    case score::Style::vaganova: return kVaganova;
    case score::Style::rad: return kRad;
    case score::Style::cecchetti: break;
  }
  return kCecchetti;
}

ArmTarget arm_target(const Preset& p, score::ArmPosition pos, score::Side side, score::Side arm) {
  return p.arms[idx(pos)][arm == side ? 0 : 1];
}

}  // namespace engine::rules
