// server/cli/commands.hpp: `arabesque check` and `arabesque pose` as server/README.md says,
// run as the real program.
#include "server/cli/commands.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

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
  const fs::path p =
      fs::temp_directory_path() / ("arabesque-cli-" + std::to_string(::getpid())) / name;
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
  const std::string bad =
      write("bad.bmn", "bmn 1\nbar 1\nframe at 1\n  right-foot 1 0 level demi-point\n");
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
  const Result r =
      run("check " + write("far.bmn", "bmn 1\nbar 1\nframe at 1\n  right-hand 5.5 1 front\n"));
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
  const double n =
      q[0].get<double>() * q[0].get<double>() + q[1].get<double>() * q[1].get<double>() +
      q[2].get<double>() * q[2].get<double>() + q[3].get<double>() * q[3].get<double>();
  EXPECT_NEAR(n, 1.0, 1e-5);
  EXPECT_GT(hips["p"][1].get<double>(), 0.8);
  EXPECT_TRUE(doc["frames"][0]["dancers"]["A"]["warnings"].is_array());
}

TEST(Pose, TurnoutOverrideAndBadOptions) {
  EXPECT_EQ(run("pose " + write("fps.bmn", kGood) + " --fps 0").code, 2);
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

namespace {

// Largest rotation between two frames of one joint, in degrees.
double step_deg(const nlohmann::json& a, const nlohmann::json& b) {
  // the JSON's 6 decimals leave |q| a little off 1: normalise, or identical rotations would
  // measure up to a few hundredths of a degree apart
  double dot = 0, na = 0, nb = 0;
  for (int i = 0; i < 4; ++i) {
    dot += a[i].get<double>() * b[i].get<double>();
    na += a[i].get<double>() * a[i].get<double>();
    nb += b[i].get<double>() * b[i].get<double>();
  }
  dot = std::min(1.0, std::abs(dot) / std::sqrt(na * nb));
  return 2.0 * std::acos(dot) * 180.0 / 3.141592653589793;
}

TEST(Pose, SampledAtAFrameRateEveryBundledScoreMovesContinuouslyWithNoWarnings) {
  std::vector<fs::path> scores;
  for (const auto& e : fs::directory_iterator("scores"))
    if (e.path().extension() == ".bmn") scores.push_back(e.path());
  ASSERT_GE(scores.size(), 8u);
  for (const auto& p : scores) {
    SCOPED_TRACE(p.string());
    const Result r = run("pose " + p.string() + " --fps 30");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;  // no warnings or notes left on stderr
    const auto doc = nlohmann::json::parse(r.out);
    const auto& frames = doc["frames"];
    ASSERT_GT(frames.size(), 30u);
    // continuous: bounded turn per thirtieth of a second — 25° for any joint (750°/s); 35° for
    // a knee and 45° for an ankle or toe pushing off into a jump or landing from one (1050 and
    // 1350°/s, what take-offs measure); 60° for the root, which turns a whole pirouette in about
    // a third of a second
    auto bound = [](const std::string& joint) {
      if (joint == "hips") return 60.0;
      if (joint.find("Foot") != std::string::npos || joint.find("Toes") != std::string::npos)
        return 45.0;
      if (joint.find("LowerLeg") != std::string::npos) return 35.0;
      return 25.0;
    };
    double worst = 0;  // as a fraction of the joint's bound
    std::string worst_joint;
    for (std::size_t i = 1; i < frames.size(); ++i) {
      EXPECT_NEAR(frames[i]["time"].get<double>() - frames[i - 1]["time"].get<double>(),
                  1.0 / 30.0, 2e-6);
      for (const auto& [id, dancer] : frames[i]["dancers"].items()) {
        EXPECT_TRUE(dancer["warnings"].empty()) << id << " at " << frames[i]["time"];
        for (const auto& [name, j] : dancer["joints"].items()) {
          const double d =
              step_deg(frames[i - 1]["dancers"][id]["joints"][name]["q"], j["q"]) / bound(name);
          if (d > worst) {
            worst = d;
            worst_joint = name;
          }
        }
      }
    }
    EXPECT_LT(worst, 1.0) << worst_joint;
  }
}

TEST(Pose, AnEffortOverrideChangesTheMotionButNotTheKeyPoses) {
  const std::string f = write("eff.bmn", kGood);
  const Result a = run("pose " + f + " --fps 10");
  const Result b = run("pose " + f + " --fps 10 --effort time=1,space=-1,weight=1");
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(a.out, b.out);
  const auto ja = nlohmann::json::parse(a.out), jb = nlohmann::json::parse(b.out);
  // t = 0 and t = 2 s (count 3 of bar 1 at 60 bpm) are key poses in both
  for (std::size_t i : {0u, 20u}) {
    ASSERT_TRUE(ja["frames"][i]["key"].get<bool>()) << i;
    const auto& qa = ja["frames"][i]["dancers"]["A"]["joints"]["leftLowerArm"]["q"];
    const auto& qb = jb["frames"][i]["dancers"]["A"]["joints"]["leftLowerArm"]["q"];
    EXPECT_LT(step_deg(qa, qb), 0.01);
  }
}

}  // namespace
