// The full description of one key pose, after "anything a frame does not mention keeps its value
// from the dancer's previous frame" has been applied (engine/score/bmn-text.md, §4 and §9).
//
// Persistence (also in engine/score/bmn-text.md):
// - Extremity signs, named arm and feet positions, head/body/pelvis, facing, location and
//   effort persist until changed.
// - A bend (elbow/knee) belongs to its limb: it persists with that limb's extremity sign and is
//   cleared when a new extremity sign or named position re-places that limb without a bend.
// - plie, releve, elevation, turn and path describe this frame (or the movement into it) only.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/rules/preset.hpp"
#include "engine/score/ast.hpp"

namespace engine::rules {

// Index of an extremity in the arrays below: score::Extremity order.
constexpr std::size_t ext_index(score::Extremity e) { return static_cast<std::size_t>(e); }

struct ExtremityState {
  score::StavePoint point;
  bool support = false;
  score::FootContact foot_contact = score::FootContact::none;
  score::HandContact hand_contact = score::HandContact::none;
  ArmShape shape = ArmShape::rounded;  // arms: straight only from an arabesque position
  float palm_down = 0.0f;
  float palm_back = 0.0f;  // towards the body (ArmTarget::palm_back)
  float elbow_deg = 0.0f;  // a named rounded position's elbow angle (0: Settings::rounded_deg)
  float elbow_lift_deg = 0.0f;  // ArmTarget::elbow_lift_deg
  bool from_named_feet = false;  // placed by the feet position rule, not by H/W/DEPTH
  std::optional<score::StavePoint> bend;  // explicit elbow / knee (Eq. 6)
  score::SourcePos pos;       // the statement that placed it
  score::SourcePos bend_pos;
};

struct CentreState {
  // signed fractions of the joint range: turn + left, tilt + left, bend + forward
  float turn = 0.0f, tilt = 0.0f, bend = 0.0f;
  score::SourcePos pos;
};

struct FeetState {
  score::FeetPosition position = score::FeetPosition::first;
  score::Side front = score::Side::right;
  score::SourcePos pos;
};

// The named arm position in force (until a hand is placed by a sign).
struct NamedArms {
  score::ArmPosition position{};
  score::Side side = score::Side::right;  // the position's side: the arm in fifth, the forward arm
  score::SourcePos pos;
};

struct Effort {
  float weight = 0.0f, time = 0.0f, space = 0.0f;  // each -1..1 (bmn-text.md §5)
};

struct PoseSpec {
  std::array<ExtremityState, 4> ext{};  // right-hand, left-hand, right-foot, left-foot
  std::optional<FeetState> feet;        // the named feet position in force, if any
  std::optional<NamedArms> arms;        // the named arm position in force, if any
  CentreState head, body, pelvis;
  std::optional<score::PlieDepth> plie;
  score::SourcePos plie_pos;
  std::optional<score::ReleveHeight> releve;
  score::SourcePos releve_pos;
  float elevation_m = 0.0f;
  score::SourcePos elevation_pos;
  score::Facing facing = score::Facing::front;
  float location_x = 0.0f, location_z = 0.0f;  // metres
  Effort effort;
  // movement into this pose
  std::uint32_t turns = 0;
  score::Side turn_dir = score::Side::right;
  std::array<std::optional<score::StavePoint>, 4> via{};
  score::SourcePos frame_pos;  // the `frame` line: what a correction with no statement blames
};

// Settings a pose is solved with: the score's header and any override from the command line.
struct Settings {
  score::Style style = score::Style::cecchetti;
  float turnout_deg = 90.0f;
  float rounded_deg = 154.0f;
};
Settings settings_for(const score::Score& s, std::optional<float> turnout_override = {});

// The rest pose a dancer's first frame starts from: feet in first position, arms fifth en bas,
// head, body and pelvis square (bmn-text.md §9).
PoseSpec rest_spec(const Preset& p);

// Applies one frame's statements on top of the previous spec (the first frame: rest_spec).
PoseSpec apply_frame(const PoseSpec& previous, const score::Frame& f, const Preset& p);

struct KeyFrameSpec {
  const score::Frame* frame = nullptr;  // into the Score it was made from
  PoseSpec spec;
};

// Dancers whose score has no `location` at all are not left on one spot: the i-th of the n
// unplaced dancers (header order) stands at x = (i - (n - 1) / 2) x kDefaultSpacingM on the front
// line (one unplaced dancer stays at the centre); placed dancers are not counted.
// Two dancers with their arms in second span about 1.6 m; 2 m leaves a little air between them.
inline constexpr float kDefaultSpacingM = 2.0f;
float default_location_x(std::size_t dancer, std::size_t dancers);

// Every dancer's key poses in time order: result[i] belongs to header.dancers[i].
std::vector<std::vector<KeyFrameSpec>> accumulate(const score::Score& s, const Preset& p);

}  // namespace engine::rules
