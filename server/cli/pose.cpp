#include <cmath>
#include <iostream>
#include <sstream>

#include "engine/exports/pose_json.hpp"
#include "engine/motion/timing.hpp"
#include "engine/rules/solver.hpp"
#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/load.hpp"

namespace server::cli {

namespace {
constexpr const char* kUsage =
    "usage: arabesque pose FILE [--fps N] [--effort weight=W,time=T,space=S] [--turnout DEG]\n"
    "\n"
    "Prints the dancers' poses as JSON (format arabesque.pose/1) on stdout: the key poses, or\n"
    "the animation sampled at N frames per second.\n"
    "  --turnout DEG   hip turnout 0-90, overriding the score's and the preset's\n"
    "  --effort ...    Laban Effort override, each factor -1..1 (weight light..heavy,\n"
    "                  time sustained..sudden, space indirect..direct)\n"
    "Exit status: 0 success, 1 errors in the score, 2 usage.\n";

bool parse_effort(const std::string& text, std::string& error) {
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    if (eq == std::string::npos || (key != "weight" && key != "time" && key != "space")) {
      error = "--effort takes weight=W,time=T,space=S, not \"" + item + "\"";
      return false;
    }
    if (!number(item.substr(eq + 1), -1, 1, error, "--effort " + key)) return false;
  }
  return true;
}
}  // namespace

int pose(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {"--fps", "--effort", "--turnout"});
  if (a.help) {
    std::cout << kUsage;
    return 0;
  }
  std::string error = a.error;
  if (error.empty() && a.positional.size() != 1) error = "give exactly one score file";
  std::optional<double> turnout;
  if (error.empty() && a.options.count("--turnout"))
    turnout = number(a.options.at("--turnout"), 0, 90, error, "--turnout");
  if (error.empty() && a.options.count("--effort")) parse_effort(a.options.at("--effort"), error);
  if (error.empty() && a.options.count("--fps")) {
    if (number(a.options.at("--fps"), 1, 1000, error, "--fps")) {
      error = "--fps: sampled motion between key poses is not built yet; without --fps the key "
              "poses are printed";
    }
  }
  if (!error.empty()) {
    std::cerr << "arabesque pose: " << error << "\n" << kUsage;
    return 2;
  }

  Loaded l = load_score(a.positional[0]);
  if (!l.score) {
    for (const auto& e : l.errors) std::cerr << e.format() << "\n";
    return 1;
  }
  using namespace engine;
  const score::Score& s = *l.score;
  const rules::Settings settings =
      rules::settings_for(s, turnout ? std::optional<float>(static_cast<float>(*turnout))
                                     : std::nullopt);
  const skeleton::Skeleton skel = skeleton::default_dancer();
  const rules::Solver solver(skel, skeleton::Profile::ballet, settings);
  const auto keys = rules::solve_key_poses(s, solver);
  std::vector<score::Diagnostic> errors;
  for (const auto& dancer : keys)
    for (const auto& k : dancer)
      for (const rules::Warning& w : k.pose.warnings)
        if (solver.is_error(w)) {
          score::Diagnostic d;
          d.file = s.file;
          d.pos = w.pos;
          d.message = rules::describe(w);
          errors.push_back(d);
        }
  if (!errors.empty()) {
    for (const auto& e : errors) std::cerr << e.format() << "\n";
    return 1;
  }

  // one frame per distinct key time; each lists the dancers with a key pose then
  const motion::Timing timing = motion::timing_of(s);
  std::vector<exports::PoseFrame> frames;
  std::vector<std::size_t> next(keys.size(), 0);
  for (;;) {
    double t = INFINITY;
    for (std::size_t d = 0; d < keys.size(); ++d)
      if (next[d] < keys[d].size()) {
        const auto* f = keys[d][next[d]].frame;
        t = std::min(t, timing.time_of(f->bar, f->count));
      }
    if (!std::isfinite(t)) break;
    exports::PoseFrame pf;
    pf.time = t;
    pf.key = true;
    for (std::size_t d = 0; d < keys.size(); ++d) {
      if (next[d] >= keys[d].size()) continue;
      const auto& k = keys[d][next[d]];
      if (std::abs(timing.time_of(k.frame->bar, k.frame->count) - t) > 1e-9) continue;
      pf.bar = k.frame->bar;
      pf.count = k.frame->count;
      pf.dancers.push_back({s.header.dancers[d].id, &k.pose});
      ++next[d];
    }
    frames.push_back(std::move(pf));
  }
  std::cout << exports::pose_json(skel, frames, s.file);
  return 0;
}

}  // namespace server::cli
