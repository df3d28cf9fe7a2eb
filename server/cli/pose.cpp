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
constexpr const char* kPoseUsage =
    "usage: arabesque pose FILE [--fps N] [--effort weight=W,time=T,space=S] [--turnout DEG]\n"
    "                      [--avatar AVATAR]\n"
    "\n"
    "Prints the dancers' poses as JSON (format arabesque.pose/1) on stdout: the key poses, or\n"
    "the animation sampled at N frames per second.\n"
    "  --avatar FILE   solve on this avatar's proportions (a glTF, GLB or VRM humanoid: VRM 0/1,\n"
    "                  Mixamo, Unity or Unreal bone names); positions are that avatar's joints\n"
    "  --turnout DEG   hip turnout 0-90, overriding the score's and the preset's\n"
    "  --effort ...    Laban Effort override, each factor -1..1 (weight light..heavy,\n"
    "                  time sustained..sudden, space indirect..direct)\n"
    "Exit status: 0 success, 1 errors in the score or the avatar, 2 usage.\n";

// The animation sampled at `fps` from 0 to the last key, every dancer in every frame. A frame
// that falls on a key pose of any dancer (within 1 µs) is `key: true` and carries that key's
// warnings; the motion's own notes (a refitted jump) are printed on stderr.
int print_sampled(const engine::score::Score& s, const engine::motion::Motion& m, double fps,
                  const engine::motion::EffortOverride& effort) {
  using namespace engine;
  for (const auto& n : m.notes()) {
    std::cerr << s.file << ":" << n.pos.line << ":" << n.pos.column << ": note: "
              << (n.code == motion::MotionNote::Code::jump_refit
                      ? "the jump's notated time is too short for a real flight; gravity "
                        "refitted to " + std::to_string(n.value) + " m/s²"
                      : std::string("two airborne keys in a row: the root is interpolated"))
              << "\n";
  }
  const auto count = static_cast<std::size_t>(std::floor(m.duration() * fps + 1e-9)) + 1;
  std::vector<std::vector<rules::KeyPose>> poses(count, std::vector<rules::KeyPose>(m.dancer_count()));
  std::vector<exports::PoseFrame> frames(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) / fps;
    exports::PoseFrame& f = frames[i];
    f.time = t;
    m.timing().bar_count_at(t, f.bar, f.count);
    for (std::size_t d = 0; d < m.dancer_count(); ++d) {
      rules::KeyPose& p = poses[i][d];
      m.sample(d, t, effort, p.local, p.root);
      for (const motion::Key& k : m.dancer(d).keys) {
        if (std::abs(k.time - t) < 1e-6) {
          f.key = true;
          p.warnings = k.pose.warnings;
        }
      }
      f.dancers.push_back({s.header.dancers[d].id, &p});
    }
  }
  std::cout << exports::pose_json(m.skeleton(), frames, s.file);
  return 0;
}

}  // namespace

int pose(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {"--fps", "--effort", "--turnout", "--avatar"});
  if (a.help) {
    std::cout << kPoseUsage;
    return 0;
  }
  std::string error = a.error;
  if (error.empty() && a.positional.size() != 1) error = "give exactly one score file";
  std::optional<double> turnout;
  if (error.empty() && a.options.count("--turnout"))
    turnout = number(a.options.at("--turnout"), 0, 90, error, "--turnout");
  engine::motion::EffortOverride effort;
  if (error.empty() && a.options.count("--effort"))
    parse_effort(a.options.at("--effort"), effort, error);
  std::optional<double> fps;
  if (error.empty() && a.options.count("--fps"))
    fps = number(a.options.at("--fps"), 1, 1000, error, "--fps");
  if (!error.empty()) {
    std::cerr << "arabesque pose: " << error << "\n" << kPoseUsage;
    return 2;
  }

  using namespace engine;
  std::optional<avatar::Rig> rig;
  if (a.options.count("--avatar")) {
    rig = load_avatar(a.options.at("--avatar"), "pose");
    if (!rig) return 1;
  }
  pipeline::Options o;
  if (turnout) o.turnout = static_cast<float>(*turnout);
  if (rig) o.skeleton = &rig->skeleton;
  // sampled: the motion solves every key itself and its keys carry the rules' corrections
  o.key_poses = !fps;
  o.motion = static_cast<bool>(fps);
  const pipeline::Result r = load(a.positional[0], o);
  if (report(r, true)) return 1;
  if (fps) return print_sampled(*r.score, *r.motion, *fps, effort);
  const auto frames = exports::key_frames(*r.score, motion::timing_of(*r.score), r.keys);
  std::cout << exports::pose_json(rig ? rig->skeleton : skeleton::default_dancer(), frames,
                                  r.score->file);
  return 0;
}

}  // namespace server::cli
