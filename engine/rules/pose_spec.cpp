#include "engine/rules/pose_spec.hpp"

#include <algorithm>
#include <type_traits>
#include <variant>

namespace engine::rules {
namespace {

using score::Extremity;

template <class... Ts>
struct overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
overloaded(Ts...) -> overloaded<Ts...>;

Extremity hand_of(score::Side s) {
  return s == score::Side::right ? Extremity::right_hand : Extremity::left_hand;
}

void set_arms(PoseSpec& spec, const score::ArmsSign& a, const Preset& p) {
  const score::Side side = a.side.value_or(score::Side::right);
  for (score::Side arm : {score::Side::right, score::Side::left}) {
    const ArmTarget t = arm_target(p, a.position, side, arm);
    ExtremityState& e = spec.ext[ext_index(hand_of(arm))];
    e = ExtremityState{};
    e.point = t.point;
    e.shape = t.shape;
    e.palm_down = t.palm_down;
    e.palm_back = t.palm_back;
    e.elbow_lift_deg = t.elbow_lift_deg;
    e.elbow_deg = t.elbow_deg;
    e.pos = a.pos;
  }
  spec.arms = NamedArms{a.position, side, a.pos};
}

void set_feet(PoseSpec& spec, const score::FeetSign& f) {
  spec.feet = FeetState{f.position, f.side.value_or(score::Side::right), f.pos};
  for (Extremity e : {Extremity::right_foot, Extremity::left_foot}) {
    ExtremityState& s = spec.ext[ext_index(e)];
    s = ExtremityState{};
    s.point = score::StavePoint{1.0, 0.0, score::Depth::level};
    s.support = true;
    s.foot_contact = score::FootContact::flat;
    s.from_named_feet = true;
    s.pos = f.pos;
  }
}

float signed_amount(const score::Rotation& r, const Preset& p) {
  float def = p.default_bend;
  if (r.kind == score::RotationKind::tilt) def = p.default_tilt;
  if (r.kind == score::RotationKind::turn) def = p.default_turn;
  const float a = static_cast<float>(r.amount.value_or(def));
  const bool negative = r.dir == score::RotationDir::right || r.dir == score::RotationDir::back;
  return negative ? -a : a;
}

}  // namespace

Settings settings_for(const score::Score& s, std::optional<float> turnout_override) {
  const Preset& p = preset(s.header.style);
  Settings out;
  out.style = s.header.style;
  out.turnout_deg = static_cast<float>(s.header.turnout.value_or(p.turnout_deg));
  if (turnout_override) out.turnout_deg = *turnout_override;
  out.turnout_deg = std::clamp(out.turnout_deg, 0.0f, 90.0f);
  out.rounded_deg = static_cast<float>(s.header.rounded.value_or(p.rounded_deg));
  return out;
}

PoseSpec rest_spec(const Preset& p) {
  PoseSpec spec;
  set_feet(spec, score::FeetSign{score::FeetPosition::first, std::nullopt, {}});
  set_arms(spec, score::ArmsSign{score::ArmPosition::fifth_en_bas, "fifth-en-bas", std::nullopt, {}},
           p);
  return spec;
}

PoseSpec apply_frame(const PoseSpec& previous, const score::Frame& f, const Preset& p) {
  PoseSpec spec = previous;
  // per-frame statements start empty
  spec.plie.reset();
  spec.releve.reset();
  spec.elevation_m = 0.0f;
  spec.turns = 0;
  spec.via = {};
  spec.frame_pos = f.pos;

  // a bend written in this frame survives an extremity sign of its limb later in the frame
  std::array<bool, 4> bent_here{};
  for (const score::Statement& st : f.statements) {
    std::visit(
        overloaded{
            [&](const score::ExtremitySign& e) {
              ExtremityState& s = spec.ext[ext_index(e.which)];
              const auto keep_bend = s.bend;
              const auto keep_bend_pos = s.bend_pos;
              s = ExtremityState{};
              if (bent_here[ext_index(e.which)]) {
                s.bend = keep_bend;
                s.bend_pos = keep_bend_pos;
              }
              s.point = e.point;
              s.support = e.support;
              s.foot_contact = e.foot_contact;
              s.hand_contact = e.hand_contact;
              s.pos = e.pos;  // an explicit foot sign ends the named position for that foot
              // and a hand sign the named arm position
              if (e.which == Extremity::right_hand || e.which == Extremity::left_hand)
                spec.arms.reset();
            },
            [&](const score::BendSign& b) {
              const Extremity e = static_cast<Extremity>(static_cast<std::uint8_t>(b.which));
              ExtremityState& s = spec.ext[ext_index(e)];
              s.bend = b.point;
              s.bend_pos = b.pos;
              bent_here[ext_index(e)] = true;
            },
            [&](const score::CentreSign& c) {
              CentreState& cs = c.part == score::CentrePart::head   ? spec.head
                                : c.part == score::CentrePart::body ? spec.body
                                                                    : spec.pelvis;
              cs = CentreState{};
              cs.pos = c.pos;
              for (const score::Rotation& r : c.rotations) {
                const float a = signed_amount(r, p);
                switch (r.kind) {
                  case score::RotationKind::tilt: cs.tilt = a; break;
                  case score::RotationKind::turn: cs.turn = a; break;
                  case score::RotationKind::bend: cs.bend = a; break;
                }
              }
            },
            [&](const score::ArmsSign& a) { set_arms(spec, a, p); },
            [&](const score::FeetSign& fs) { set_feet(spec, fs); },
            [&](const score::PlieSign& s) {
              spec.plie = s.depth;
              spec.plie_pos = s.pos;
            },
            [&](const score::ReleveSign& s) {
              spec.releve = s.height;
              spec.releve_pos = s.pos;
            },
            [&](const score::ElevationSign& s) {
              spec.elevation_m = static_cast<float>(s.cm) / 100.0f;
              spec.elevation_pos = s.pos;
            },
            [&](const score::PathSign& s) { spec.via[ext_index(s.which)] = s.via; },
            [&](const score::TurnSign& s) {
              spec.turns = s.turns;
              spec.turn_dir = s.dir;
            },
            [&](const score::FacingSign& s) { spec.facing = s.facing; },
            [&](const score::LocationSign& s) {
              spec.location_x = static_cast<float>(s.x);
              spec.location_z = static_cast<float>(s.z);
            },
            [&](const score::EffortSign& s) {
              if (s.weight) spec.effort.weight = static_cast<float>(*s.weight);
              if (s.time) spec.effort.time = static_cast<float>(*s.time);
              if (s.space) spec.effort.space = static_cast<float>(*s.space);
            },
        },
        st);
  }
  // a named feet position whose feet were both re-placed explicitly is no longer in force
  if (spec.feet && !spec.ext[ext_index(Extremity::right_foot)].from_named_feet &&
      !spec.ext[ext_index(Extremity::left_foot)].from_named_feet) {
    spec.feet.reset();
  }
  return spec;
}

float default_location_x(std::size_t dancer, std::size_t dancers) {
  return (static_cast<float>(dancer) - 0.5f * static_cast<float>(dancers - 1)) * kDefaultSpacingM;
}

std::vector<std::vector<KeyFrameSpec>> accumulate(const score::Score& s, const Preset& p) {
  std::vector<std::vector<KeyFrameSpec>> out(s.header.dancers.size());
  std::vector<PoseSpec> current(s.header.dancers.size(), rest_spec(p));
  // dancers whose score never places them stand apart along the front line, in the order the
  // header declares them (from the dancer's right, stage left, to her left)
  std::vector<bool> placed(s.header.dancers.size(), false);
  for (const score::Frame& f : s.frames)
    for (const score::Statement& st : f.statements)
      if (std::holds_alternative<score::LocationSign>(st))
        for (std::size_t d = 0; d < s.header.dancers.size(); ++d)
          if (s.header.dancers[d].id == f.dancer) placed[d] = true;
  const auto unplaced = static_cast<std::size_t>(std::count(placed.begin(), placed.end(), false));
  for (std::size_t d = 0, i = 0; d < current.size(); ++d)
    if (!placed[d]) current[d].location_x = default_location_x(i++, unplaced);
  for (const score::Frame& f : s.frames) {
    std::size_t d = 0;
    while (d < s.header.dancers.size() && s.header.dancers[d].id != f.dancer) ++d;
    if (d == s.header.dancers.size()) continue;  // the parser guarantees this cannot happen
    current[d] = apply_frame(current[d], f, p);
    out[d].push_back(KeyFrameSpec{&f, current[d]});
  }
  return out;
}

}  // namespace engine::rules
