// The key poses' notation the service sends the page (server/scores/notation.hpp): the signs in
// force after persistence, how each limb was placed, the frames' own lines, the plain words.
#include "server/scores/notation.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "engine/rules/preset.hpp"
#include "server/scores/compiled.hpp"

namespace {

using nlohmann::json;

constexpr const char* kScore = R"(bmn 1
title "Notation"
meter 3/4
tempo 72 bpm

bar 1
frame at 1  # preparation
  feet fifth right
  arms fifth-en-bas
frame at 3
  arms fifth-en-haut
  head tilt right 0.3
bar 2
frame at 1
  right-hand 4 1 level
  left-hand 4 1 level
  right-foot 2 0 front
  left-foot 1 0 level support flat
  right-knee 1.5 0.3 front
frame at 2
frame at 3
  right-foot 1 0.4 level
)";

json notation_of(const std::string& text) {
  const auto r = server::scores::compile(text, "n.bmn");
  EXPECT_TRUE(r.compiled) << (r.errors.empty() ? "" : r.errors[0].message);
  return json::parse(r.compiled->notation_json(text));
}

TEST(Notation, OneEntryPerKeyPoseInTheMotionsOrder) {
  const auto r = server::scores::compile(kScore, "n.bmn");
  ASSERT_TRUE(r.compiled);
  const json n = json::parse(r.compiled->notation_json(kScore));
  EXPECT_EQ(n["format"], "arabesque.notation/1");
  ASSERT_EQ(n["dancers"].size(), 1u);
  const auto& keys = n["dancers"][0]["keys"];
  const auto& times = r.compiled->timeline.dancers[0].key_times;
  ASSERT_EQ(keys.size(), 5u);
  ASSERT_EQ(times.size(), keys.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    EXPECT_EQ(keys[k]["index"], k);
    EXPECT_NEAR(keys[k]["time"].get<double>(), times[k], 1e-9);
  }
  // 72 bpm: a count is 5/6 s; bar 2 count 1 is the fourth count
  EXPECT_EQ(keys[2]["bar"], 2);
  EXPECT_NEAR(keys[2]["time"].get<double>(), 3 * 60.0 / 72.0, 1e-9);
}

TEST(Notation, TheFramesOwnLinesAsWrittenWithoutComments) {
  const json keys = notation_of(kScore)["dancers"][0]["keys"];
  EXPECT_EQ(keys[0]["frame"]["line"], 7);
  EXPECT_EQ(keys[0]["frame"]["text"], "frame at 1");
  EXPECT_EQ(keys[0]["frame"]["comment"], "preparation");
  ASSERT_EQ(keys[0]["lines"].size(), 2u);
  EXPECT_EQ(keys[0]["lines"][0]["line"], 8);
  EXPECT_EQ(keys[0]["lines"][0]["text"], "feet fifth right");
  EXPECT_EQ(keys[0]["lines"][1]["text"], "arms fifth-en-bas");
  EXPECT_TRUE(keys[3]["lines"].empty());  // `frame at 2` holds the pose
}

TEST(Notation, ANamedArmPositionIsThePresetsTargetForIt) {
  const json keys = notation_of(kScore)["dancers"][0]["keys"];
  const auto& p = engine::rules::preset(engine::score::Style::cecchetti);
  const auto t = engine::rules::arm_target(p, engine::score::ArmPosition::fifth_en_haut,
                                           engine::score::Side::right, engine::score::Side::right);
  const auto& rh = keys[1]["signs"]["right-hand"];
  EXPECT_EQ(rh["by"], "arms");
  EXPECT_EQ(rh["line"], 11);
  EXPECT_NEAR(rh["height"].get<double>(), t.point.height, 0.006);
  EXPECT_NEAR(rh["width"].get<double>(), t.point.width, 0.006);
  // fifth en haut is higher than fifth en bas
  EXPECT_GT(rh["height"].get<double>(), keys[0]["signs"]["right-hand"]["height"].get<double>() + 2);
}

TEST(Notation, ANamedFeetPositionIsReadBackFromTheSolvedPose) {
  const json keys = notation_of(kScore)["dancers"][0]["keys"];
  const auto& rf = keys[0]["signs"]["right-foot"];
  const auto& lf = keys[0]["signs"]["left-foot"];
  EXPECT_EQ(rf["by"], "feet");
  EXPECT_EQ(rf["line"], 8);
  EXPECT_TRUE(rf["support"].get<bool>());
  // standing: both feet at the floor line, close to the body
  EXPECT_LT(rf["height"].get<double>(), 1.3);
  EXPECT_LT(lf["height"].get<double>(), 1.3);
  EXPECT_LT(std::abs(rf["width"].get<double>()), 0.3);
}

TEST(Notation, SignsPersistUntilReplacedAndBendsGoWithTheirLimb) {
  const json keys = notation_of(kScore)["dancers"][0]["keys"];
  // bar 2 count 1: explicit signs, as written
  const auto& s2 = keys[2]["signs"];
  EXPECT_EQ(s2["right-hand"]["by"], "sign");
  EXPECT_EQ(s2["right-hand"]["height"], 4.0);
  EXPECT_EQ(s2["right-hand"]["width"], 1.0);
  EXPECT_EQ(s2["right-foot"]["depth"], "front");
  EXPECT_EQ(s2["right-foot"]["line"], 17);
  EXPECT_EQ(s2["left-foot"]["contact"], "flat");
  ASSERT_TRUE(keys[2]["bends"].contains("right-knee"));
  EXPECT_EQ(keys[2]["bends"]["right-knee"]["line"], 19);
  // count 2 says nothing: everything is still in force
  EXPECT_EQ(keys[3]["signs"], keys[2]["signs"]);
  EXPECT_EQ(keys[3]["bends"], keys[2]["bends"]);
  // count 3 re-places the right foot without a bend: the knee's bend is gone, the hands stay
  EXPECT_EQ(keys[4]["signs"]["right-foot"]["line"], 22);
  EXPECT_EQ(keys[4]["signs"]["right-foot"]["depth"], "level");
  EXPECT_FALSE(keys[4]["bends"].contains("right-knee"));
  EXPECT_EQ(keys[4]["signs"]["right-hand"], keys[2]["signs"]["right-hand"]);
}

TEST(Notation, PlainBalletWords) {
  const json keys = notation_of(kScore)["dancers"][0]["keys"];
  EXPECT_EQ(keys[0]["words"], "fifth en bas, feet in fifth, right foot front");
  EXPECT_EQ(keys[1]["words"], "fifth en haut, feet in fifth, right foot front, head inclined right");
  const std::string w2 = keys[2]["words"];
  EXPECT_EQ(w2,
            "both hands at the shoulder, to the side, right foot at the knee, in front, standing on "
            "the left foot, head inclined right");
}

TEST(Notation, WordsNameArmsInTheScoresStyle) {
  const std::string vaganova = R"(bmn 1
style vaganova
bar 1
frame at 1
  arms third
  feet first
  plie demi
)";
  const json keys = notation_of(vaganova)["dancers"][0]["keys"];
  EXPECT_EQ(keys[0]["words"], "third, feet in first, demi-plié");  // Vaganova third: arms up
}

TEST(Notation, HandsPlacedDifferentlyAreNamedOneByOne) {
  const std::string text = R"(bmn 1
bar 1
frame at 1
  right-hand 6 0 front
  left-hand 3 1 behind on-hip
)";
  const json keys = notation_of(text)["dancers"][0]["keys"];
  EXPECT_EQ(keys[0]["words"],
            "right hand above the head, in front, left hand at the waist, behind, on the hip, feet in "
            "first");
  EXPECT_EQ(keys[0]["signs"]["left-hand"]["contact"], "on-hip");
}

TEST(Notation, TurnsInWords) {
  const std::string text = R"(bmn 1
bar 1
frame at 1
  feet fourth right
frame at 3
  turn 2 right
  right-foot 2.4 0.1 front
  left-foot 1 0 level support demi-pointe
  releve demi
)";
  const json keys = notation_of(text)["dancers"][0]["keys"];
  EXPECT_EQ(keys[1]["words"],
            "fifth en bas, right foot at the knee, in front, standing on the left foot, relevé on "
            "demi-pointe, a double turn to the right");
}

TEST(Notation, EveryDancerOfADuetHasItsOwnKeys) {
  const std::string duet = R"(bmn 1
dancer A "Anna"
dancer B "Boris"
bar 1
frame A at 1
  arms second
frame B at 1
  arms first
frame B at 3
  arms fifth-en-haut
)";
  const json n = notation_of(duet);
  ASSERT_EQ(n["dancers"].size(), 2u);
  EXPECT_EQ(n["dancers"][0]["name"], "Anna");
  EXPECT_EQ(n["dancers"][0]["keys"].size(), 1u);
  EXPECT_EQ(n["dancers"][1]["keys"].size(), 2u);
  EXPECT_EQ(n["dancers"][1]["keys"][1]["words"], "fifth en haut, feet in first");
}

}  // namespace

TEST(Notation, HeadAndBodyInForceWithTheirLines) {
  const std::string text = R"(bmn 1
bar 1
frame at 1
  arms first
frame at 2
  head tilt right 0.3, turn left 0.5
  body bend forward 0.2
frame at 3
  head square
)";
  const json keys = notation_of(text)["dancers"][0]["keys"];
  ASSERT_EQ(keys.size(), 3u);
  // the start: square, from no statement
  EXPECT_EQ(keys[0]["head"], (json{{"tilt", 0.0}, {"turn", 0.0}, {"bend", 0.0}, {"line", 0}}));
  EXPECT_EQ(keys[0]["body"]["line"], 0);
  // tilt right is negative, turn left positive, bend forward positive
  EXPECT_NEAR(keys[1]["head"]["tilt"].get<double>(), -0.3, 1e-9);
  EXPECT_NEAR(keys[1]["head"]["turn"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(keys[1]["head"]["line"], 6);
  EXPECT_NEAR(keys[1]["body"]["bend"].get<double>(), 0.2, 1e-9);
  EXPECT_EQ(keys[1]["body"]["line"], 7);
  // the head squared again, the body's bend still in force
  EXPECT_EQ(keys[2]["head"]["tilt"], 0.0);
  EXPECT_EQ(keys[2]["head"]["line"], 9);
  EXPECT_EQ(keys[2]["body"], keys[1]["body"]);
}

TEST(Notation, LocationAndFacingInForce) {
  const std::string text = R"(bmn 1
bar 1
frame at 1
  location 1 -0.5
frame at 2
  facing back-left
frame at 3
  location -2 1.5
)";
  const json keys = notation_of(text)["dancers"][0]["keys"];
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0]["location"], (json{{"x", 1.0}, {"z", -0.5}, {"facing", "front"}}));
  EXPECT_EQ(keys[1]["location"], (json{{"x", 1.0}, {"z", -0.5}, {"facing", "back-left"}}));
  EXPECT_EQ(keys[2]["location"], (json{{"x", -2.0}, {"z", 1.5}, {"facing", "back-left"}}));
}

TEST(Notation, EachDancersVolumeHoldsItsTravelAndRaisedArms) {
  const std::string text = R"(bmn 1
dancer A "Anna"
dancer B "Boris"
bar 1
frame A at 1
  location -1 0
  arms fifth-en-bas
frame B at 1
  location 1 0
bar 2
frame A at 1
  location -3 1
  arms fifth-en-haut
frame B at 1
)";
  const json n = notation_of(text);
  ASSERT_EQ(n["dancers"].size(), 2u);
  const auto& a = n["dancers"][0]["volume"];
  const auto& b = n["dancers"][1]["volume"];
  // A travels from x = -1 to -3 and forward to z = 1: the box holds both places
  EXPECT_LT(a["min"][0].get<double>(), -3.0);
  EXPECT_GT(a["max"][0].get<double>(), -1.0);
  EXPECT_GT(a["max"][2].get<double>(), 1.0);
  EXPECT_LT(a["min"][2].get<double>(), 0.0 + 0.2);
  // the ankles near the floor, the raised hands above the head (a standing dancer's wrists are
  // below 1.1 m, fifth en haut's above 1.8 m)
  EXPECT_LT(a["min"][1].get<double>(), 0.15);
  EXPECT_GT(a["max"][1].get<double>(), 1.8);
  // B stands at x = 1 with its arms down all along
  EXPECT_GT(b["min"][0].get<double>(), 0.4);
  EXPECT_LT(b["max"][0].get<double>(), 1.6);
  EXPECT_LT(b["max"][1].get<double>(), 1.8);
  for (const auto& v : {a, b})
    for (int i = 0; i < 3; ++i) EXPECT_LT(v["min"][i].get<double>(), v["max"][i].get<double>());
}

TEST(Notation, TheVolumesHeadIsItsHighestPoint) {
  const std::string text = R"(bmn 1
bar 1
frame at 1
  arms fifth-en-bas
frame at 3
  releve demi
)";
  const json v = notation_of(text)["dancers"][0]["volume"];
  // the head joint is inside the box, above the hips, and higher on demi-pointe than flat
  EXPECT_LE(v["head_y"].get<double>(), v["max"][1].get<double>());
  EXPECT_GT(v["head_y"].get<double>(), 1.2);
  const json flat = notation_of(R"(bmn 1
bar 1
frame at 1
  arms fifth-en-bas
)")["dancers"][0]["volume"];
  EXPECT_GT(v["head_y"].get<double>(), flat["head_y"].get<double>() + 0.03);
}
