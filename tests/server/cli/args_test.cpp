// server/cli/args.hpp: flags, values and usage errors.
#include "server/cli/args.hpp"

#include <gtest/gtest.h>

namespace server::cli {
namespace {

Args run(std::vector<std::string> words, const std::vector<std::string>& with_value,
         const std::vector<std::string>& bare = {}) {
  std::vector<char*> argv;
  static std::string prog = "arabesque";
  argv.push_back(prog.data());
  for (auto& w : words) argv.push_back(w.data());
  return parse(static_cast<int>(argv.size()), argv.data(), 1, with_value, bare);
}

TEST(Args, FlagsWithSpaceOrEqualsAndPositionals) {
  const Args a =
      run({"score.bmn", "--fps", "30", "--turnout=70", "-o", "out.glb"}, {"--fps", "--turnout"});
  EXPECT_TRUE(a.error.empty());
  ASSERT_EQ(a.positional.size(), 1u);
  EXPECT_EQ(a.positional[0], "score.bmn");
  EXPECT_EQ(a.options.at("--fps"), "30");
  EXPECT_EQ(a.options.at("--turnout"), "70");
  EXPECT_EQ(a.options.at("-o"), "out.glb");
}

TEST(Args, UsageErrorsAreReported) {
  EXPECT_EQ(run({"--nope"}, {}).error, "unknown option --nope");
  EXPECT_EQ(run({"--fps"}, {"--fps"}).error, "--fps needs a value");
  EXPECT_EQ(run({"--quiet=1"}, {}, {"--quiet"}).error, "--quiet takes no value");
  EXPECT_TRUE(run({"--help"}, {}).help);
}

TEST(Args, NumbersAreFiniteAndInRange) {
  std::string err;
  EXPECT_EQ(number("30", 1, 1000, err, "--fps").value_or(-1), 30.0);
  EXPECT_FALSE(number("1e309", 1, 1000, err, "--fps").has_value());
  EXPECT_FALSE(number("nan", 1, 1000, err, "--fps").has_value());
  EXPECT_FALSE(number("12abc", 1, 1000, err, "--fps").has_value());
  EXPECT_FALSE(number("0", 1, 1000, err, "--fps").has_value());
  EXPECT_NE(err.find("1000"), std::string::npos);
}

}  // namespace
}  // namespace server::cli
