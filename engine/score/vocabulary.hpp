// BMN text v1 vocabulary: the keyword tables of the format and the per-style names of the arm
// positions.
//
// Contract:
// - Every word here is lower case ASCII; lookups are ASCII case-insensitive.
// - Tables are static and immutable (safe to read from several threads at once); the string_views
//   point into static storage.
// - An arm name resolves to the Cecchetti-equivalent shape it means in the given style (Vaganova
//   `first` is Cecchetti fifth en avant, RAD `bras-bas` is fifth en bas...).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/score/ast.hpp"

namespace engine::score {

// A keyword and the value it stands for.
template <class T>
struct Keyword {
  std::string_view word;
  T value;
};

constexpr char ascii_lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

// ASCII case-insensitive equality (keywords are ASCII; any other byte compares exactly).
inline bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (ascii_lower(a[i]) != ascii_lower(b[i])) return false;
  }
  return true;
}

// The value of `word` in `table`, compared case-insensitively; empty when absent. Table words are
// lower case.
template <class T>
std::optional<T> lookup(std::span<const Keyword<T>> table, std::string_view word) {
  if (word.empty()) return std::nullopt;
  const char first = ascii_lower(word[0]);
  for (const auto& k : table) {
    if (k.word.size() == word.size() && k.word[0] == first && iequals(k.word, word)) {
      return k.value;
    }
  }
  return std::nullopt;
}

// The words of a table, in table order (for "expected one of" lists and closest_match).
template <class T>
std::vector<std::string> words_of(std::span<const Keyword<T>> table) {
  std::vector<std::string> out;
  out.reserve(table.size());
  for (const auto& k : table) out.emplace_back(k.word);
  return out;
}

// "a, b, c" (for "expected one of" lists).
std::string join_words(const std::vector<std::string>& words);

// --- keyword tables ------------------------------------------------------------------------------
std::span<const Keyword<Style>> style_words();          // cecchetti vaganova rad
std::span<const Keyword<TempoWord>> tempo_words();      // slow moderate fast grave ... prestissimo
std::span<const Keyword<Side>> side_words();            // right left
std::span<const Keyword<Depth>> depth_words();          // front level behind
std::span<const Keyword<Extremity>> extremity_words();  // right-hand left-hand right-foot left-foot
std::span<const Keyword<BendJoint>> bend_words();     // right-elbow left-elbow right-knee left-knee
std::span<const Keyword<CentrePart>> centre_words();  // head body pelvis
std::span<const Keyword<RotationKind>> rotation_words();  // tilt turn bend
std::span<const Keyword<FeetPosition>> feet_words();      // first second third fourth fifth
std::span<const Keyword<PlieDepth>> plie_words();         // demi grand
std::span<const Keyword<ReleveHeight>> releve_words();    // demi full
std::span<const Keyword<Facing>> facing_words();          // front front-right right ... front-left

// Foot contact words: `support` is not a FootContact value, so it has its own entry.
enum class ContactWord : std::uint8_t {
  support,
  flat,
  demi_pointe,
  pointe,
  touch,
  on_hip,
  on_shoulder
};
std::span<const Keyword<ContactWord>> contact_words();  // all seven, feet first
bool is_foot_contact(ContactWord c);
FootContact to_foot_contact(ContactWord c);  // flat..touch; `support` gives none
HandContact to_hand_contact(ContactWord c);  // on-hip, on-shoulder; others give none

enum class EffortFactor : std::uint8_t { weight, time, space };
std::span<const Keyword<EffortFactor>> effort_words();  // weight time space

// Every statement keyword of the format, header, timeline and pose.
enum class StatementWord : std::uint8_t {
  bmn,
  title,
  style,
  turnout,
  rounded,
  tempo,
  meter,
  dancer,
  music,
  bar,
  frame,
  right_hand,
  left_hand,
  right_foot,
  left_foot,
  right_elbow,
  left_elbow,
  right_knee,
  left_knee,
  head,
  body,
  pelvis,
  square,
  arms,
  feet,
  plie,
  releve,
  elevation,
  path,
  turn,
  facing,
  location,
  effort,
};
std::span<const Keyword<StatementWord>> statement_words();
bool is_header_statement(StatementWord w);    // bmn .. music
bool is_timeline_statement(StatementWord w);  // bar, frame
bool is_pose_statement(StatementWord w);      // right-hand .. effort

// Lower-case name of a style as written in scores (`cecchetti`, `vaganova`, `rad`).
std::string_view style_name(Style s);
// Display name of a style (`Cecchetti`, `Vaganova`, `RAD`).
std::string_view style_display_name(Style s);

// --- arm positions -------------------------------------------------------------------------------

// Whether an arm position takes a side.
enum class ArmSide : std::uint8_t {
  none,      // symmetric: a side is an error
  optional,  // third, fourth: default right
  required,  // arabesques: the forward arm
};
ArmSide arm_side_rule(ArmPosition p);

struct ArmName {
  std::string_view word;  // lower case, as written in a score
  ArmPosition position;   // the Cecchetti-equivalent shape
  bool native;            // the style's own name (false: a descriptive Cecchetti name it accepts)
};

// The arm names a style accepts, its own names first.
std::span<const ArmName> arm_names(Style s);
// The meaning of `word` (case-insensitive) in style `s`; empty when the style has no such name.
std::optional<ArmName> lookup_arm(Style s, std::string_view word);
// A style other than `s` that knows `word` as one of its own (native) names; empty when none.
std::optional<Style> style_using_arm_name(std::string_view word, Style s);
// The name style `s` uses for shape `p` (its native name when it has one); empty when none.
std::optional<std::string_view> arm_name_for(Style s, ArmPosition p);

}  // namespace engine::score
