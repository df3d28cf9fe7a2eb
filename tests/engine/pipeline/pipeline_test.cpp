// engine/pipeline/pipeline.hpp: one score, parsed, solved, checked and compiled in one place.
#include "engine/pipeline/pipeline.hpp"

#include <gtest/gtest.h>

namespace engine::pipeline {
namespace {

Options steps(bool key_poses, bool motion, std::optional<float> turnout = {}) {
  Options o;
  o.key_poses = key_poses;
  o.motion = motion;
  o.turnout = turnout;
  return o;
}

constexpr const char* kDuet =
    "bmn 1\ntitle \"Duet\"\ndancer A\ndancer B\nbar 1\nframe A at 1\n  feet fifth right\n"
    "  arms fifth-en-bas\nframe B at 1\n  feet first\n  arms second\nbar 2\nframe A at 1\n"
    "  arms fifth-en-haut\nframe B at 2\n  arms first\n";

TEST(Pipeline, AValidScoreGivesKeysMotionAndNoErrors) {
  const Result r = run(kDuet, "duet.bmn");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.keys.size(), 2u);
  EXPECT_EQ(r.keys[0].size(), 2u);
  EXPECT_EQ(r.keys[1].size(), 2u);
  ASSERT_TRUE(r.motion);
  EXPECT_EQ(r.motion->dancer_count(), 2u);
  EXPECT_EQ(r.keys[0][1].frame->bar, 2u) << "keys point into the result's own score";
}

TEST(Pipeline, ParseErrorsComeBackWithTheirPlaceAndNoScore) {
  const Result r = run("bmn 1\nbar 1\nframe at 1\n  arms nonsense\n", "bad.bmn");
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.score);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(r.errors[0].pos.line, 4u);
  EXPECT_EQ(r.errors[0].file, "bad.bmn");
}

TEST(Pipeline, TheRulesErrorsRejectTheScoreWithoutMotion) {
  // a hand far beyond any arm's reach
  const Result r = run("bmn 1\nbar 1\nframe at 1\n  right-hand 5.5 1 front\n", "far.bmn");
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(r.score) << "it parsed";
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(r.errors[0].pos.line, 4u);
  EXPECT_FALSE(r.motion);
  EXPECT_TRUE(r.keys.empty());
  // the same verdict when only the motion is asked for (its keys are checked instead)
  const Result m = run("bmn 1\nbar 1\nframe at 1\n  right-hand 5.5 1 front\n", "far.bmn",
                       steps(false, true));
  EXPECT_FALSE(m.ok());
  EXPECT_EQ(m.errors.size(), r.errors.size());
}

TEST(Pipeline, TheStepsAskedForAreTheStepsRun) {
  const Result keys_only = run(kDuet, "duet.bmn", steps(true, false));
  EXPECT_TRUE(keys_only.ok());
  EXPECT_FALSE(keys_only.motion);
  EXPECT_EQ(keys_only.keys.size(), 2u);
  const Result motion_only = run(kDuet, "duet.bmn", steps(false, true));
  EXPECT_TRUE(motion_only.ok());
  EXPECT_TRUE(motion_only.keys.empty());
  ASSERT_TRUE(motion_only.motion);
  // both ways find the same corrections
  EXPECT_EQ(motion_only.warnings.size(), keys_only.warnings.size());
}

TEST(Pipeline, TheTurnoutOverrideReachesTheSolver) {
  const Result wide = run(kDuet, "duet.bmn", steps(true, false, 90.0f));
  const Result narrow = run(kDuet, "duet.bmn", steps(true, false, 10.0f));
  ASSERT_TRUE(wide.ok() && narrow.ok());
  const auto hip = static_cast<std::size_t>(skeleton::JointId::rightUpperLeg);
  const auto& a = wide.keys[1][0].pose.local[hip];
  const auto& b = narrow.keys[1][0].pose.local[hip];
  EXPECT_GT(std::abs(a.y - b.y) + std::abs(a.x - b.x) + std::abs(a.z - b.z), 0.05f);
}

}  // namespace
}  // namespace engine::pipeline
