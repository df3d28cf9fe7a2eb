#include "engine/score/vocabulary.hpp"

#include <gtest/gtest.h>

#include <set>

namespace engine::score {
namespace {

using P = ArmPosition;

P arm(Style s, std::string_view word) {
  const auto a = lookup_arm(s, word);
  EXPECT_TRUE(a.has_value()) << word;
  return a ? a->position : P::first;
}

TEST(Vocabulary, CecchettiNamesAreTheReference) {
  EXPECT_EQ(arm(Style::cecchetti, "first"), P::first);
  EXPECT_EQ(arm(Style::cecchetti, "second"), P::second);
  EXPECT_EQ(arm(Style::cecchetti, "demi-seconde"), P::demi_seconde);
  EXPECT_EQ(arm(Style::cecchetti, "third"), P::third);
  EXPECT_EQ(arm(Style::cecchetti, "fourth-en-avant"), P::fourth_en_avant);
  EXPECT_EQ(arm(Style::cecchetti, "fourth-en-haut"), P::fourth_en_haut);
  EXPECT_EQ(arm(Style::cecchetti, "fifth-en-bas"), P::fifth_en_bas);
  EXPECT_EQ(arm(Style::cecchetti, "fifth-en-avant"), P::fifth_en_avant);
  EXPECT_EQ(arm(Style::cecchetti, "fifth-en-haut"), P::fifth_en_haut);
  EXPECT_FALSE(lookup_arm(Style::cecchetti, "preparatory"));
  EXPECT_FALSE(lookup_arm(Style::cecchetti, "bras-bas"));
  EXPECT_FALSE(lookup_arm(Style::cecchetti, "fourth"));
}

TEST(Vocabulary, VaganovaNumbersMeanOtherShapes) {
  EXPECT_EQ(arm(Style::vaganova, "preparatory"), P::fifth_en_bas);
  EXPECT_EQ(arm(Style::vaganova, "first"), P::fifth_en_avant);
  EXPECT_EQ(arm(Style::vaganova, "second"), P::second);
  EXPECT_EQ(arm(Style::vaganova, "third"), P::fifth_en_haut);
  EXPECT_EQ(arm(Style::vaganova, "fourth-en-haut"), P::fourth_en_haut);  // descriptive name
  EXPECT_EQ(arm(Style::vaganova, "fifth-en-bas"), P::fifth_en_bas);
  EXPECT_FALSE(lookup_arm(Style::vaganova, "bras-bas"));
  EXPECT_FALSE(lookup_arm(Style::vaganova, "fourth"));
}

TEST(Vocabulary, RadNames) {
  EXPECT_EQ(arm(Style::rad, "bras-bas"), P::fifth_en_bas);
  EXPECT_EQ(arm(Style::rad, "first"), P::fifth_en_avant);
  EXPECT_EQ(arm(Style::rad, "second"), P::second);
  EXPECT_EQ(arm(Style::rad, "demi-bras"), P::demi_seconde);
  EXPECT_EQ(arm(Style::rad, "third"), P::fourth_en_avant);
  EXPECT_EQ(arm(Style::rad, "fourth"), P::fourth_en_haut);
  EXPECT_EQ(arm(Style::rad, "fifth"), P::fifth_en_haut);
  EXPECT_EQ(arm(Style::rad, "demi-seconde"), P::demi_seconde);
  EXPECT_FALSE(lookup_arm(Style::rad, "preparatory"));
}

TEST(Vocabulary, ArabesquesInEveryStyleNeedASide) {
  for (Style s : {Style::cecchetti, Style::vaganova, Style::rad}) {
    EXPECT_EQ(arm(s, "first-arabesque"), P::first_arabesque);
    EXPECT_EQ(arm(s, "second-arabesque"), P::second_arabesque);
    EXPECT_EQ(arm(s, "third-arabesque"), P::third_arabesque);
  }
  EXPECT_EQ(arm_side_rule(P::first_arabesque), ArmSide::required);
  EXPECT_EQ(arm_side_rule(P::third), ArmSide::optional);
  EXPECT_EQ(arm_side_rule(P::fourth_en_avant), ArmSide::optional);
  EXPECT_EQ(arm_side_rule(P::fourth_en_haut), ArmSide::optional);
  EXPECT_EQ(arm_side_rule(P::second), ArmSide::none);
  EXPECT_EQ(arm_side_rule(P::fifth_en_haut), ArmSide::none);
}

TEST(Vocabulary, LookupIgnoresCase) {
  EXPECT_EQ(arm(Style::rad, "Bras-Bas"), P::fifth_en_bas);
  EXPECT_EQ(lookup(style_words(), "VAGANOVA"), Style::vaganova);
  EXPECT_EQ(lookup(contact_words(), "Demi-Pointe"), ContactWord::demi_pointe);
  EXPECT_FALSE(lookup(style_words(), "vaganov"));
  EXPECT_FALSE(lookup(style_words(), ""));
  EXPECT_TRUE(iequals("Right-Hand", "right-hand"));
  EXPECT_FALSE(iequals("right-hand", "right-han"));
}

TEST(Vocabulary, CrossStyleNames) {
  EXPECT_EQ(style_using_arm_name("preparatory", Style::cecchetti), Style::vaganova);
  EXPECT_EQ(style_using_arm_name("bras-bas", Style::vaganova), Style::rad);
  EXPECT_EQ(style_using_arm_name("fourth", Style::cecchetti), Style::rad);
  EXPECT_FALSE(style_using_arm_name("banana", Style::cecchetti));
  // The style's own name for a shape, its native word first.
  EXPECT_EQ(arm_name_for(Style::cecchetti, P::fifth_en_bas), "fifth-en-bas");
  EXPECT_EQ(arm_name_for(Style::vaganova, P::fifth_en_bas), "preparatory");
  EXPECT_EQ(arm_name_for(Style::rad, P::fifth_en_haut), "fifth");
  EXPECT_FALSE(arm_name_for(Style::vaganova, P::first));  // Cecchetti first has no Vaganova name
}

TEST(Vocabulary, TablesAreCompleteAndLowerCase) {
  EXPECT_EQ(tempo_words().size(), 16u);
  EXPECT_EQ(lookup(tempo_words(), "prestissimo"), TempoWord::prestissimo);
  EXPECT_EQ(lookup(tempo_words(), "moderate"), TempoWord::moderate);
  EXPECT_EQ(facing_words().size(), 8u);
  EXPECT_EQ(statement_words().size(), 33u);  // with `music` (alignment, bmn-text.md §3.1)
  for (const auto& k : statement_words()) {
    for (char c : k.word) EXPECT_FALSE(c >= 'A' && c <= 'Z') << k.word;
    const int kinds =
        is_header_statement(k.value) + is_timeline_statement(k.value) + is_pose_statement(k.value);
    EXPECT_EQ(kinds, 1) << k.word;
  }
  for (Style s : {Style::cecchetti, Style::vaganova, Style::rad}) {
    std::set<std::string_view> seen;
    for (const auto& a : arm_names(s)) EXPECT_TRUE(seen.insert(a.word).second) << a.word;
  }
}

TEST(Vocabulary, Contacts) {
  EXPECT_TRUE(is_foot_contact(ContactWord::support));
  EXPECT_TRUE(is_foot_contact(ContactWord::touch));
  EXPECT_FALSE(is_foot_contact(ContactWord::on_hip));
  EXPECT_EQ(to_foot_contact(ContactWord::demi_pointe), FootContact::demi_pointe);
  EXPECT_EQ(to_foot_contact(ContactWord::support), FootContact::none);
  EXPECT_EQ(to_hand_contact(ContactWord::on_shoulder), HandContact::on_shoulder);
  EXPECT_EQ(join_words({"a", "b", "c"}), "a, b, c");
}

TEST(Vocabulary, StyleNames) {
  EXPECT_EQ(style_name(Style::rad), "rad");
  EXPECT_EQ(style_display_name(Style::rad), "RAD");
  EXPECT_EQ(style_display_name(Style::vaganova), "Vaganova");
}

}  // namespace
}  // namespace engine::score
