// BMN text v1 syntax tree: what a score says, exactly as written, before any ballet rule.
//
// Contract:
// - Every node carries the SourcePos of its first token (1-based line, 1-based column counted in
//   Unicode code points), so the rules can tie each warning to its score line.
// - Values are as notated: stave heights 1..6 (fractional allowed), widths as fractions of reach,
//   rotation amounts 0..1 of the joint's range, counts 1-based within the bar. No unit conversion
//   happens here; the parser only checks ranges that the format itself fixes.
// - A Score owns all its data (no views into the source text).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/common/side.hpp"

namespace engine::score {

struct SourcePos {
  std::uint32_t line = 0;    // 1-based; 0 means "not from the source" (defaults, presets)
  std::uint32_t column = 0;  // 1-based, in code points
  friend bool operator==(const SourcePos&, const SourcePos&) = default;
};

enum class Style : std::uint8_t { cecchetti, vaganova, rad };
using engine::Side;  // always the dancer's own side (engine/common/side.hpp)
enum class Depth : std::uint8_t { front, level, behind };

enum class Extremity : std::uint8_t { right_hand, left_hand, right_foot, left_foot };
enum class BendJoint : std::uint8_t { right_elbow, left_elbow, right_knee, left_knee };

enum class FootContact : std::uint8_t { none, flat, demi_pointe, pointe, touch };
enum class HandContact : std::uint8_t { none, on_hip, on_shoulder };

// A point on the stave: height (1 floor .. 6 full reach above the head), width (fraction of the
// limb's greatest lateral reach; negative = crossed), depth sign.
struct StavePoint {
  double height = 1.0;
  double width = 0.0;
  Depth depth = Depth::level;
};

// `right-hand 4 1 level`, `left-foot 1 0 level support flat`
struct ExtremitySign {
  Extremity which{};
  StavePoint point;
  bool support = false;                       // feet only: bears weight
  FootContact foot_contact = FootContact::none;  // feet only
  HandContact hand_contact = HandContact::none;  // hands only
  SourcePos pos;
};

// `right-elbow 3.5 0.8 front`: places the bend explicitly (Eq. 6).
struct BendSign {
  BendJoint which{};
  StavePoint point;
  SourcePos pos;
};

enum class CentrePart : std::uint8_t { head, body, pelvis };
enum class RotationKind : std::uint8_t { tilt, turn, bend };
// tilt and turn take left/right; bend takes forward/back.
enum class RotationDir : std::uint8_t { left, right, forward, back };

struct Rotation {
  RotationKind kind{};
  RotationDir dir{};
  std::optional<double> amount;  // 0..1 of the joint's range; empty = the preset's default
  SourcePos pos;
};

// `head turn left 0.4, tilt left 0.3`, `body bend back`, `head square`.
// square == true resets tilt, turn and bend of that part (rotations is then empty).
// The bare statement `square` resets head, body and pelvis: it is parsed as three CentreSigns.
// A CentreSign replaces all three rotations of its part: kinds it does not name become zero.
struct CentreSign {
  CentrePart part{};
  bool square = false;
  std::vector<Rotation> rotations;  // at most one per RotationKind
  SourcePos pos;
};

enum class ArmPosition : std::uint8_t {
  first,
  second,
  demi_seconde,
  third,
  fourth_en_avant,
  fourth_en_haut,
  fifth_en_bas,
  fifth_en_avant,
  fifth_en_haut,
  first_arabesque,
  second_arabesque,
  third_arabesque,
};

// `arms third right`. `position` is the Cecchetti-equivalent shape the name means in the score's
// style (the parser resolves names with the style's vocabulary: Vaganova `first` is Cecchetti
// fifth en avant, RAD `bras-bas` is fifth en bas...). `name` is the word as written (lower case).
// side: for third and fourth the arm in fifth (RAD third: the arm in front); for arabesques the
// forward arm (required for arabesques); empty for symmetric positions.
struct ArmsSign {
  ArmPosition position{};
  std::string name;
  std::optional<Side> side;
  SourcePos pos;
};

enum class FeetPosition : std::uint8_t { first, second, third, fourth, fifth };

// `feet fifth right`: for third..fifth the side is the front foot (default right).
struct FeetSign {
  FeetPosition position{};
  std::optional<Side> side;
  SourcePos pos;
};

enum class PlieDepth : std::uint8_t { demi, grand };
struct PlieSign {
  PlieDepth depth{};
  SourcePos pos;
};

enum class ReleveHeight : std::uint8_t { demi, full };
struct ReleveSign {
  ReleveHeight height{};
  SourcePos pos;
};

// `elevation 30`: airborne, the feet this many centimetres above their standing place.
struct ElevationSign {
  double cm = 0.0;
  SourcePos pos;
};

// `path right-hand via 4 1 front`
struct PathSign {
  Extremity which{};
  StavePoint via;
  SourcePos pos;
};

// `turn 2 right`: whole turns about the supporting leg on the way into this frame.
struct TurnSign {
  std::uint32_t turns = 1;
  Side dir{};
  SourcePos pos;
};

enum class Facing : std::uint8_t {
  front,
  front_right,
  right,
  back_right,
  back,
  back_left,
  left,
  front_left,
};
struct FacingSign {
  Facing facing{};
  SourcePos pos;
};

// `location 1.5 -2`: stage position in metres (x to the audience's left is +X, z towards the
// audience is +Z; the same axes as engine/skeleton/README.md).
struct LocationSign {
  double x = 0.0;
  double z = 0.0;
  SourcePos pos;
};

// `effort weight 0.5 time -1`: each in -1..1; empty = unchanged from before.
struct EffortSign {
  std::optional<double> weight;  // -1 light .. +1 heavy
  std::optional<double> time;    // -1 sustained .. +1 sudden
  std::optional<double> space;   // -1 indirect .. +1 direct
  SourcePos pos;
};

using Statement = std::variant<ExtremitySign, BendSign, CentreSign, ArmsSign, FeetSign, PlieSign,
                               ReleveSign, ElevationSign, PathSign, TurnSign, FacingSign,
                               LocationSign, EffortSign>;

// One key pose of one dancer. Statements keep their source order; a later statement about the
// same thing overrides an earlier one in the same frame.
struct Frame {
  std::string dancer;  // a declared dancer id (resolved: never empty)
  std::uint32_t bar = 1;
  double count = 1.0;  // 1-based, fractional allowed, < meter.counts + 1
  std::vector<Statement> statements;
  SourcePos pos;
};

enum class TempoWord : std::uint8_t {
  // set instructions
  slow,
  moderate,
  fast,
  // Latin terms, slowest to fastest
  grave,
  largo,
  lento,
  larghetto,
  adagio,
  andante,
  andantino,
  moderato,
  allegretto,
  allegro,
  vivace,
  presto,
  prestissimo,
};

struct Tempo {
  std::optional<double> bpm;       // `tempo 66 bpm`
  std::optional<TempoWord> word;   // `tempo adagio`; exactly one of bpm / word is set
  SourcePos pos;
};

// Where the score meets its recording (`music` statements, bmn-text.md §3.1).
struct MusicMarker {
  std::uint32_t bar = 1;
  double count = 1.0;
  double time = 0.0;  // seconds of the recording
  SourcePos pos, count_pos, time_pos;
};
struct MusicAlignment {
  double offset = 0.0;  // seconds of the recording at bar 1 count 1 (`music at T`)
  SourcePos offset_pos;  // 0:0 when not given
  std::vector<MusicMarker> markers;  // in source order; checked strictly increasing
};

struct Meter {
  std::uint32_t counts = 4;  // counts per bar (N in N/M)
  std::uint32_t unit = 4;    // note value of a count (M in N/M)
  SourcePos pos;
};

struct DancerDecl {
  std::string id;    // [A-Za-z][A-Za-z0-9_-]*
  std::string name;  // display name; defaults to the id
  SourcePos pos;
};

struct Header {
  std::uint32_t version = 1;
  std::string title;  // defaults to the file name without extension
  Style style = Style::cecchetti;
  std::optional<double> turnout;  // degrees 0..90; empty = the preset's
  std::optional<double> rounded;  // degrees 120..180; empty = the preset's
  Tempo tempo;                    // default: word = moderate
  Meter meter;
  std::vector<DancerDecl> dancers;  // never empty after parsing: default one dancer "A"
  MusicAlignment music;             // default: offset 0, no markers
  SourcePos style_pos, turnout_pos, rounded_pos, title_pos;
};

struct Bar {
  std::uint32_t number = 1;
  SourcePos pos;
};

struct Score {
  std::string file;  // the name used in diagnostics
  Header header;
  std::vector<Bar> bars;      // in source order, numbers strictly increasing
  std::vector<Frame> frames;  // in source order; per dancer strictly increasing in time
};

}  // namespace engine::score
