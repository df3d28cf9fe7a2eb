// engine/rules/warning.hpp: bounded warning lists and their sentences.
#include "engine/rules/warning.hpp"

#include <gtest/gtest.h>

namespace engine::rules {
namespace {

TEST(Warnings, TheListIsBoundedAndCountsWhatItDrops) {
  Warnings w;
  for (std::size_t i = 0; i < kMaxWarnings + 5; ++i) w.add({WarningCode::joint_limit, {1, 1}});
  EXPECT_EQ(w.count, kMaxWarnings);
  EXPECT_EQ(w.dropped, 5);
  EXPECT_EQ(static_cast<std::size_t>(w.end() - w.begin()), kMaxWarnings);
}

TEST(Warnings, EveryCodeReadsAsASentenceWithItsNumbers) {
  const Warning clamp{WarningCode::joint_limit, {3, 1}, skeleton::JointId::leftUpperLeg, 12.5f, 0};
  EXPECT_NE(describe(clamp).find("leftUpperLeg"), std::string::npos);
  EXPECT_NE(describe(clamp).find("12.5"), std::string::npos);
  const Warning far{WarningCode::unreachable, {3, 1}, skeleton::JointId::rightHand, 0.04f, 0.52f};
  EXPECT_NE(describe(far).find("40 mm"), std::string::npos);
  EXPECT_NE(describe(far).find("520 mm"), std::string::npos);
  for (int c = 0; c <= static_cast<int>(WarningCode::support_unreachable); ++c) {
    const Warning w{static_cast<WarningCode>(c), {1, 1}, skeleton::JointId::rightFoot, 0.01f, 0.02f};
    EXPECT_GT(describe(w).size(), 20u) << c;
  }
}

}  // namespace
}  // namespace engine::rules
