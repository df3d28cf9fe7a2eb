#include "engine/rules/stave.hpp"

#include <gtest/gtest.h>

namespace engine::rules {
namespace {

const skeleton::Measures& M() {
  static const skeleton::Measures m = skeleton::measure(skeleton::default_dancer());
  return m;
}

TEST(Stave, WholeHeightsAreTheSkeletonsLevels) {
  for (int h = 1; h <= 6; ++h) EXPECT_FLOAT_EQ(stave_y(M(), h), M().stave[h]) << h;
}

TEST(Stave, HeightAndStaveHeightAreInverses) {
  for (double h = 1.0; h <= 6.0; h += 0.05) EXPECT_NEAR(stave_height(M(), stave_y(M(), h)), h, 1e-5) << h;
}

TEST(Stave, OutsideTheStaveClamps) {
  EXPECT_FLOAT_EQ(stave_y(M(), 0.2), M().stave[1]);
  EXPECT_FLOAT_EQ(stave_y(M(), 7.0), M().stave[6]);
  EXPECT_EQ(stave_height(M(), M().stave[1] - 0.1), 1.0);
  EXPECT_EQ(stave_height(M(), M().stave[6] + 0.5), 6.0);
}

}  // namespace
}  // namespace engine::rules
