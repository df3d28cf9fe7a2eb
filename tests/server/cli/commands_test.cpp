// server/cli/commands.hpp: `arabesque check` and `arabesque pose` as interfaces.md says,
// run as the real program.
#include "server/cli/commands.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <sys/wait.h>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out, err;
};

Result run(const std::string& args) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() / ("arabesque-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / ("out" + std::to_string(n) + ".txt");
  const fs::path err = dir / ("err" + std::to_string(n++) + ".txt");
  const std::string cmd = std::string(ARABESQUE_BIN) + " " + args + " >" + out.string() + " 2>" +
                          err.string() + " </dev/null";
  const int status = std::system(cmd.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string write(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("arabesque-cli-" + std::to_string(::getpid())) / name;
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

const char* kGood =
    "bmn 1\ntitle \"t\"\nmeter 3/4\ntempo 60 bpm\nbar 1\nframe at 1\n  feet fifth right\n"
    "  arms fifth-en-bas\nframe at 3\n  arms fifth-en-avant\nbar 2\nframe at 1\n"
    "  arms fifth-en-haut\n  head turn left 0.4, tilt left 0.3\n";

TEST(Check, AValidScoreExitsZero) {
  const Result r = run("check --quiet " + write("good.bmn", kGood));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(r.out.empty());  // stdout carries only output; check has none
}

TEST(Check, ErrorsAreFileLineColOnStderrAndExitOne) {
  const std::string bad = write("bad.bmn", "bmn 1\nbar 1\nframe at 1\n  right-foot 1 0 level demi-point\n");
  const Result r = run("check " + bad);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(bad + ":4:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(": error: "), std::string::npos);
  EXPECT_NE(r.err.find("demi-pointe"), std::string::npos);  // the hint
}

TEST(Check, SeveralFilesAndAMissingOne) {
  const Result r = run("check --quiet " + write("good2.bmn", kGood) + " /nonexistent/x.bmn");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("/nonexistent/x.bmn:1:1: error: cannot read"), std::string::npos) << r.err;
}

TEST(Check, AnUnreachablePositionIsAnError) {
  // a hand far beyond any arm's reach: W 1 at the top of the head, in front
  const Result r = run("check " + write("far.bmn", "bmn 1\nbar 1\nframe at 1\n  right-hand 5.5 1 front\n"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find(":4:3: error: rightHand cannot reach"), std::string::npos) << r.err;
}

TEST(Check, UsageIsExitTwo) {
  EXPECT_EQ(run("check").code, 2);
  EXPECT_EQ(run("check --bogus x").code, 2);
  EXPECT_EQ(run("frobnicate").code, 2);
  const Result h = run("check --help");
  EXPECT_EQ(h.code, 0);
  EXPECT_NE(h.out.find("usage: arabesque check"), std::string::npos);
}

TEST(Pose, PrintsTheKeyPosesInTheContractsFormat) {
  const Result r = run("pose " + write("good3.bmn", kGood));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto doc = nlohmann::json::parse(r.out);
  EXPECT_EQ(doc["format"], "arabesque.pose/1");
  ASSERT_EQ(doc["skeleton"].size(), 51u);
  EXPECT_EQ(doc["skeleton"][0]["name"], "hips");
  EXPECT_TRUE(doc["skeleton"][0]["parent"].is_null());
  EXPECT_EQ(doc["skeleton"][1]["parent"], "hips");
  ASSERT_EQ(doc["frames"].size(), 3u);
  // 60 bpm in 3/4: count 3 of bar 1 is at 2 s, count 1 of bar 2 at 3 s
  EXPECT_DOUBLE_EQ(doc["frames"][1]["time"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(doc["frames"][2]["time"].get<double>(), 3.0);
  EXPECT_EQ(doc["frames"][2]["bar"], 2);
  EXPECT_EQ(doc["frames"][0]["key"], true);
  const auto& hips = doc["frames"][0]["dancers"]["A"]["joints"]["hips"];
  ASSERT_EQ(hips["p"].size(), 3u);
  ASSERT_EQ(hips["q"].size(), 4u);
  // [x, y, z, w], normalized
  const auto& q = doc["frames"][2]["dancers"]["A"]["joints"]["head"]["q"];
  const double n = q[0].get<double>() * q[0].get<double>() + q[1].get<double>() * q[1].get<double>() +
                   q[2].get<double>() * q[2].get<double>() + q[3].get<double>() * q[3].get<double>();
  EXPECT_NEAR(n, 1.0, 1e-5);
  EXPECT_GT(hips["p"][1].get<double>(), 0.8);
  EXPECT_TRUE(doc["frames"][0]["dancers"]["A"]["warnings"].is_array());
}

TEST(Pose, TurnoutOverrideAndBadOptions) {
  const std::string f = write("good4.bmn", kGood);
  const Result a = run("pose " + f + " --turnout 45");
  ASSERT_EQ(a.code, 0) << a.err;
  const Result b = run("pose " + f);
  EXPECT_NE(a.out, b.out);
  EXPECT_EQ(run("pose " + f + " --turnout 95").code, 2);
  EXPECT_EQ(run("pose " + f + " --effort weight=2").code, 2);
  EXPECT_EQ(run("pose " + f + " --effort mass=1").code, 2);
  EXPECT_EQ(run("pose").code, 2);
  EXPECT_EQ(run("pose " + write("bad2.bmn", "bmn 2\n")).code, 1);
}

}  // namespace
