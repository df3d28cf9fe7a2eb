#include "engine/score/vocabulary.hpp"

#include <array>

namespace engine::score {

namespace {

constexpr std::array<Keyword<Style>, 3> kStyles{{
    {"cecchetti", Style::cecchetti},
    {"vaganova", Style::vaganova},
    {"rad", Style::rad},
}};

constexpr std::array<Keyword<TempoWord>, 16> kTempos{{
    {"slow", TempoWord::slow},
    {"moderate", TempoWord::moderate},
    {"fast", TempoWord::fast},
    {"grave", TempoWord::grave},
    {"largo", TempoWord::largo},
    {"lento", TempoWord::lento},
    {"larghetto", TempoWord::larghetto},
    {"adagio", TempoWord::adagio},
    {"andante", TempoWord::andante},
    {"andantino", TempoWord::andantino},
    {"moderato", TempoWord::moderato},
    {"allegretto", TempoWord::allegretto},
    {"allegro", TempoWord::allegro},
    {"vivace", TempoWord::vivace},
    {"presto", TempoWord::presto},
    {"prestissimo", TempoWord::prestissimo},
}};

constexpr std::array<Keyword<Side>, 2> kSides{{{"right", Side::right}, {"left", Side::left}}};

constexpr std::array<Keyword<Depth>, 3> kDepths{{
    {"front", Depth::front},
    {"level", Depth::level},
    {"behind", Depth::behind},
}};

constexpr std::array<Keyword<Extremity>, 4> kExtremities{{
    {"right-hand", Extremity::right_hand},
    {"left-hand", Extremity::left_hand},
    {"right-foot", Extremity::right_foot},
    {"left-foot", Extremity::left_foot},
}};

constexpr std::array<Keyword<BendJoint>, 4> kBends{{
    {"right-elbow", BendJoint::right_elbow},
    {"left-elbow", BendJoint::left_elbow},
    {"right-knee", BendJoint::right_knee},
    {"left-knee", BendJoint::left_knee},
}};

constexpr std::array<Keyword<CentrePart>, 3> kCentres{{
    {"head", CentrePart::head},
    {"body", CentrePart::body},
    {"pelvis", CentrePart::pelvis},
}};

constexpr std::array<Keyword<RotationKind>, 3> kRotations{{
    {"tilt", RotationKind::tilt},
    {"turn", RotationKind::turn},
    {"bend", RotationKind::bend},
}};

constexpr std::array<Keyword<FeetPosition>, 5> kFeet{{
    {"first", FeetPosition::first},
    {"second", FeetPosition::second},
    {"third", FeetPosition::third},
    {"fourth", FeetPosition::fourth},
    {"fifth", FeetPosition::fifth},
}};

constexpr std::array<Keyword<PlieDepth>, 2> kPlies{
    {{"demi", PlieDepth::demi}, {"grand", PlieDepth::grand}}};
constexpr std::array<Keyword<ReleveHeight>, 2> kReleves{
    {{"demi", ReleveHeight::demi}, {"full", ReleveHeight::full}}};

constexpr std::array<Keyword<Facing>, 8> kFacings{{
    {"front", Facing::front},
    {"front-right", Facing::front_right},
    {"right", Facing::right},
    {"back-right", Facing::back_right},
    {"back", Facing::back},
    {"back-left", Facing::back_left},
    {"left", Facing::left},
    {"front-left", Facing::front_left},
}};

constexpr std::array<Keyword<ContactWord>, 7> kContacts{{
    {"support", ContactWord::support},
    {"flat", ContactWord::flat},
    {"demi-pointe", ContactWord::demi_pointe},
    {"pointe", ContactWord::pointe},
    {"touch", ContactWord::touch},
    {"on-hip", ContactWord::on_hip},
    {"on-shoulder", ContactWord::on_shoulder},
}};

constexpr std::array<Keyword<EffortFactor>, 3> kEfforts{{
    {"weight", EffortFactor::weight},
    {"time", EffortFactor::time},
    {"space", EffortFactor::space},
}};

constexpr std::array<Keyword<StatementWord>, 33> kStatements{{
    {"bmn", StatementWord::bmn},
    {"title", StatementWord::title},
    {"style", StatementWord::style},
    {"turnout", StatementWord::turnout},
    {"rounded", StatementWord::rounded},
    {"tempo", StatementWord::tempo},
    {"meter", StatementWord::meter},
    {"dancer", StatementWord::dancer},
    {"music", StatementWord::music},
    {"bar", StatementWord::bar},
    {"frame", StatementWord::frame},
    {"right-hand", StatementWord::right_hand},
    {"left-hand", StatementWord::left_hand},
    {"right-foot", StatementWord::right_foot},
    {"left-foot", StatementWord::left_foot},
    {"right-elbow", StatementWord::right_elbow},
    {"left-elbow", StatementWord::left_elbow},
    {"right-knee", StatementWord::right_knee},
    {"left-knee", StatementWord::left_knee},
    {"head", StatementWord::head},
    {"body", StatementWord::body},
    {"pelvis", StatementWord::pelvis},
    {"square", StatementWord::square},
    {"arms", StatementWord::arms},
    {"feet", StatementWord::feet},
    {"plie", StatementWord::plie},
    {"releve", StatementWord::releve},
    {"elevation", StatementWord::elevation},
    {"path", StatementWord::path},
    {"turn", StatementWord::turn},
    {"facing", StatementWord::facing},
    {"location", StatementWord::location},
    {"effort", StatementWord::effort},
}};

using P = ArmPosition;

// Cecchetti: the reference vocabulary (the paper's §2.2 names).
constexpr std::array<ArmName, 12> kCecchettiArms{{
    {"first", P::first, true},
    {"second", P::second, true},
    {"demi-seconde", P::demi_seconde, true},
    {"third", P::third, true},
    {"fourth-en-avant", P::fourth_en_avant, true},
    {"fourth-en-haut", P::fourth_en_haut, true},
    {"fifth-en-bas", P::fifth_en_bas, true},
    {"fifth-en-avant", P::fifth_en_avant, true},
    {"fifth-en-haut", P::fifth_en_haut, true},
    {"first-arabesque", P::first_arabesque, true},
    {"second-arabesque", P::second_arabesque, true},
    {"third-arabesque", P::third_arabesque, true},
}};

// Vaganova: preparatory, first, second, third are its own; the unambiguous descriptive Cecchetti
// names are accepted with their Cecchetti meaning (`first` and `third` are not: they differ).
constexpr std::array<ArmName, 13> kVaganovaArms{{
    {"preparatory", P::fifth_en_bas, true},
    {"first", P::fifth_en_avant, true},
    {"second", P::second, true},
    {"third", P::fifth_en_haut, true},
    {"first-arabesque", P::first_arabesque, true},
    {"second-arabesque", P::second_arabesque, true},
    {"third-arabesque", P::third_arabesque, true},
    {"demi-seconde", P::demi_seconde, false},
    {"fourth-en-avant", P::fourth_en_avant, false},
    {"fourth-en-haut", P::fourth_en_haut, false},
    {"fifth-en-bas", P::fifth_en_bas, false},
    {"fifth-en-avant", P::fifth_en_avant, false},
    {"fifth-en-haut", P::fifth_en_haut, false},
}};

// RAD: bras bas, first, second, demi-bras, third (one arm in front, one in second), fourth, fifth.
constexpr std::array<ArmName, 16> kRadArms{{
    {"bras-bas", P::fifth_en_bas, true},
    {"first", P::fifth_en_avant, true},
    {"second", P::second, true},
    {"demi-bras", P::demi_seconde, true},
    {"third", P::fourth_en_avant, true},
    {"fourth", P::fourth_en_haut, true},
    {"fifth", P::fifth_en_haut, true},
    {"first-arabesque", P::first_arabesque, true},
    {"second-arabesque", P::second_arabesque, true},
    {"third-arabesque", P::third_arabesque, true},
    {"demi-seconde", P::demi_seconde, false},
    {"fourth-en-avant", P::fourth_en_avant, false},
    {"fourth-en-haut", P::fourth_en_haut, false},
    {"fifth-en-bas", P::fifth_en_bas, false},
    {"fifth-en-avant", P::fifth_en_avant, false},
    {"fifth-en-haut", P::fifth_en_haut, false},
}};

constexpr std::array<Style, 3> kAllStyles{Style::cecchetti, Style::vaganova, Style::rad};

}  // namespace

std::string join_words(const std::vector<std::string>& words) {
  std::string out;
  for (std::size_t i = 0; i < words.size(); ++i) {
    if (i) out += ", ";
    out += words[i];
  }
  return out;
}

std::span<const Keyword<Style>> style_words() { return kStyles; }
std::span<const Keyword<TempoWord>> tempo_words() { return kTempos; }
std::span<const Keyword<Side>> side_words() { return kSides; }
std::span<const Keyword<Depth>> depth_words() { return kDepths; }
std::span<const Keyword<Extremity>> extremity_words() { return kExtremities; }
std::span<const Keyword<BendJoint>> bend_words() { return kBends; }
std::span<const Keyword<CentrePart>> centre_words() { return kCentres; }
std::span<const Keyword<RotationKind>> rotation_words() { return kRotations; }
std::span<const Keyword<FeetPosition>> feet_words() { return kFeet; }
std::span<const Keyword<PlieDepth>> plie_words() { return kPlies; }
std::span<const Keyword<ReleveHeight>> releve_words() { return kReleves; }
std::span<const Keyword<Facing>> facing_words() { return kFacings; }
std::span<const Keyword<ContactWord>> contact_words() { return kContacts; }
std::span<const Keyword<EffortFactor>> effort_words() { return kEfforts; }
std::span<const Keyword<StatementWord>> statement_words() { return kStatements; }

bool is_foot_contact(ContactWord c) {
  return c == ContactWord::support || c == ContactWord::flat || c == ContactWord::demi_pointe ||
         c == ContactWord::pointe || c == ContactWord::touch;
}

FootContact to_foot_contact(ContactWord c) {
  switch (c) {
    case ContactWord::flat:
      return FootContact::flat;
    case ContactWord::demi_pointe:
      return FootContact::demi_pointe;
    case ContactWord::pointe:
      return FootContact::pointe;
    case ContactWord::touch:
      return FootContact::touch;
    default:
      return FootContact::none;
  }
}

HandContact to_hand_contact(ContactWord c) {
  switch (c) {
    case ContactWord::on_hip:
      return HandContact::on_hip;
    case ContactWord::on_shoulder:
      return HandContact::on_shoulder;
    default:
      return HandContact::none;
  }
}

bool is_header_statement(StatementWord w) {
  return static_cast<int>(w) <= static_cast<int>(StatementWord::music);
}
bool is_timeline_statement(StatementWord w) {
  return w == StatementWord::bar || w == StatementWord::frame;
}
bool is_pose_statement(StatementWord w) {
  return static_cast<int>(w) >= static_cast<int>(StatementWord::right_hand);
}

std::string_view style_name(Style s) {
  switch (s) {
    case Style::cecchetti:
      return "cecchetti";
    case Style::vaganova:
      return "vaganova";
    case Style::rad:
      return "rad";
  }
  return "cecchetti";
}

std::string_view style_display_name(Style s) {
  switch (s) {
    case Style::cecchetti:
      return "Cecchetti";
    case Style::vaganova:
      return "Vaganova";
    case Style::rad:
      return "RAD";
  }
  return "Cecchetti";
}

ArmSide arm_side_rule(ArmPosition p) {
  switch (p) {
    case P::third:
    case P::fourth_en_avant:
    case P::fourth_en_haut:
      return ArmSide::optional;
    case P::first_arabesque:
    case P::second_arabesque:
    case P::third_arabesque:
      return ArmSide::required;
    default:
      return ArmSide::none;
  }
}

std::span<const ArmName> arm_names(Style s) {
  switch (s) {
    case Style::cecchetti:
      return kCecchettiArms;
    case Style::vaganova:
      return kVaganovaArms;
    case Style::rad:
      return kRadArms;
  }
  return kCecchettiArms;
}

std::optional<ArmName> lookup_arm(Style s, std::string_view word) {
  for (const auto& a : arm_names(s)) {
    if (iequals(a.word, word)) return a;
  }
  return std::nullopt;
}

std::optional<Style> style_using_arm_name(std::string_view word, Style s) {
  for (Style other : kAllStyles) {
    if (other == s) continue;
    for (const auto& a : arm_names(other)) {
      if (a.native && iequals(a.word, word)) return other;
    }
  }
  return std::nullopt;
}

std::optional<std::string_view> arm_name_for(Style s, ArmPosition p) {
  for (const auto& a : arm_names(s)) {
    if (a.position == p) return a.word;  // native names come first in every table
  }
  return std::nullopt;
}

}  // namespace engine::score
