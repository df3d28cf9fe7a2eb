// `arabesque export` and `arabesque avatar`: the animated dancers as GLB or BVH, and the bare
// default avatar as GLB. Files are written atomically (a temporary file in the target's folder,
// flushed to disk, then renamed over the target), so a failed export never leaves a partial file.
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "engine/avatar/avatar.hpp"
#include "engine/exports/avatar_export.hpp"
#include "engine/exports/bvh_export.hpp"
#include "engine/exports/gltf_export.hpp"
#include "engine/motion/motion.hpp"
#include "engine/rules/solver.hpp"
#include "server/cli/args.hpp"
#include "server/cli/commands.hpp"
#include "server/cli/load.hpp"

namespace server::cli {

namespace {

constexpr const char* kExportUsage =
    "usage: arabesque export FILE --format glb|bvh -o OUT [--fps N]\n"
    "                        [--effort weight=W,time=T,space=S] [--turnout DEG]\n"
    "                        [--dancer ID] [--units m|cm] [--avatar AVATAR]\n"
    "\n"
    "Writes the animated dancers of a score:\n"
    "  glb   glTF 2.0 binary: one skinned avatar per dancer under its own root node; the first\n"
    "        animation moves every dancer, then one per dancer named with its id (joint\n"
    "        rotations and the hips' position, linear keys on the frame grid); the key poses'\n"
    "        exact times as markers in extras\n"
    "  bvh   BioVision Hierarchy of one dancer (the first, or --dancer ID): metres (or\n"
    "        --units cm), +Y up, facing +Z; hips Xposition Yposition Zposition Zrotation\n"
    "        Xrotation Yrotation, other joints Zrotation Xrotation Yrotation, degrees\n"
    "  --format      glb or bvh; may be left out when OUT ends in .glb or .bvh\n"
    "  -o OUT        the file to write (replaced atomically), or - for stdout\n"
    "  --fps N       frames per second, 1-1000 (default 30): frame i is at i/N s in both\n"
    "                formats; set the same frame rate in Blender before importing\n"
    "  --effort ...  Laban Effort override, each factor -1..1 (weight light..heavy,\n"
    "                time sustained..sudden, space indirect..direct)\n"
    "  --turnout DEG hip turnout 0-90, overriding the score's and the preset's\n"
    "  --dancer ID   export only this dancer\n"
    "  --units m|cm  BVH lengths (default m)\n"
    "  --avatar FILE your own avatar (glTF, GLB or VRM humanoid: VRM 0/1, Mixamo, Unity or\n"
    "                Unreal bone names): the poses are solved on its proportions; a GLB is\n"
    "                that avatar (its meshes, names and rest rotations) animated: with\n"
    "                --dancer ID (or a solo) that avatar's own file, else one copy of it per\n"
    "                dancer under a root node \"dancer ID\", node names ending in \"_ID\";\n"
    "                a BVH has its proportions and its bone\n"
    "                names (spaces made '_'; a bone it lacks keeps its VRM name)\n"
    "Exit status: 0 written, 1 errors in the score or the avatar, or the file cannot be\n"
    "written, 2 usage.\n";

constexpr const char* kAvatarUsage =
    "usage: arabesque avatar -o OUT\n"
    "\n"
    "Writes the default dancer (a skinned glTF 2.0 avatar in its bind pose, VRM bone names) as\n"
    "GLB to OUT (replaced atomically), or to stdout with -o -.\n"
    "Exit status: 0 written, 1 the file cannot be written, 2 usage.\n";

std::string errno_text(int e) {
  if (e == ENOSPC) return "no space left on the device";
  if (e == EDQUOT) return "disk quota exceeded";
  return std::strerror(e);
}

bool write_all(int fd, std::span<const std::uint8_t> bytes, int& err) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// Writes `bytes` to `path` atomically, or to stdout for "-". On failure returns false with a
// sentence for stderr in `error`, and leaves no temporary file behind.
bool write_file(const std::string& path, std::span<const std::uint8_t> bytes, std::string& error) {
  if (path == "-") {
    std::cout.write(reinterpret_cast<const char*>(bytes.data()),
                    static_cast<std::streamsize>(bytes.size()));
    std::cout.flush();
    if (!std::cout) {
      error = "cannot write to stdout";
      return false;
    }
    return true;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target(path);
  if (fs::is_directory(target, ec)) {
    error = "cannot write " + path + ": it is a folder";
    return false;
  }
  fs::path dir = target.parent_path();
  if (dir.empty()) dir = ".";
  if (!fs::is_directory(dir, ec)) {
    error = "cannot write " + path + ": the folder " + dir.string() + " does not exist";
    return false;
  }
  std::string tmp = (dir / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) {
    error = "cannot write " + path + ": " + errno_text(errno);
    return false;
  }
  const mode_t mask = ::umask(0);
  ::umask(mask);
  (void)::fchmod(fd, 0666 & ~mask);  // mkstemp makes 0600; best effort like a plain create
  int err = 0;
  bool ok = write_all(fd, bytes, err);
  if (ok && ::fsync(fd) != 0 && errno != EINVAL && errno != EROFS) {
    err = errno;
    ok = false;
  }
  if (::close(fd) != 0 && ok) {
    err = errno;
    ok = false;
  }
  if (ok && ::rename(tmp.c_str(), path.c_str()) != 0) {
    err = errno;
    ok = false;
  }
  if (!ok) {
    ::unlink(tmp.c_str());
    error = "cannot write " + path + ": " + errno_text(err);
  }
  return ok;
}

std::optional<std::string> format_from_extension(const std::string& out) {
  const std::string ext = std::filesystem::path(out).extension().string();
  if (ext == ".glb" || ext == ".GLB") return "glb";
  if (ext == ".bvh" || ext == ".BVH") return "bvh";
  return std::nullopt;
}

}  // namespace

int export_motion(int argc, char** argv) {
  const Args a =
      parse(argc, argv, 2,
            {"--format", "--fps", "--effort", "--turnout", "--dancer", "--units", "--avatar"});
  if (a.help) {
    std::cout << kExportUsage;
    return 0;
  }
  std::string error = a.error;
  if (error.empty() && a.positional.size() != 1) error = "give exactly one score file";
  std::string out, format;
  if (error.empty()) {
    if (!a.options.count("-o") || a.options.at("-o").empty())
      error = "give the output file with -o OUT";
    else
      out = a.options.at("-o");
  }
  if (error.empty()) {
    if (a.options.count("--format")) {
      format = a.options.at("--format");
      if (format != "glb" && format != "bvh")
        error = "--format is glb or bvh, not \"" + format + "\"";
    } else if (auto f = format_from_extension(out)) {
      format = *f;
    } else {
      error = "give --format glb or --format bvh";
    }
  }
  double fps = 30.0;
  if (error.empty() && a.options.count("--fps")) {
    if (auto v = number(a.options.at("--fps"), 1, 1000, error, "--fps")) fps = *v;
  }
  std::optional<double> turnout;
  if (error.empty() && a.options.count("--turnout"))
    turnout = number(a.options.at("--turnout"), 0, 90, error, "--turnout");
  engine::motion::EffortOverride effort;
  if (error.empty() && a.options.count("--effort"))
    parse_effort(a.options.at("--effort"), effort, error);
  double units = 1.0;
  if (error.empty() && a.options.count("--units")) {
    const std::string& u = a.options.at("--units");
    if (format != "bvh")
      error = "--units applies to --format bvh only (glTF is always in metres)";
    else if (u == "m")
      units = 1.0;
    else if (u == "cm")
      units = 100.0;
    else
      error = "--units is m or cm, not \"" + u + "\"";
  }
  if (!error.empty()) {
    std::cerr << "arabesque export: " << error << "\n" << kExportUsage;
    return 2;
  }

  using namespace engine;
  std::optional<avatar::Rig> rig;
  if (a.options.count("--avatar")) {
    rig = load_avatar(a.options.at("--avatar"), "export");
    if (!rig) return 1;
  }
  pipeline::Options po;
  if (turnout) po.turnout = static_cast<float>(*turnout);
  if (rig) po.skeleton = &rig->skeleton;
  po.key_poses = false;  // the motion's own keys carry the rules' corrections
  // the rules' errors (positions no dancer can take) reject the score, as in check and pose
  const pipeline::Result r = load(a.positional[0], po);
  if (report(r, true)) return 1;
  const motion::Motion& m = *r.motion;

  std::vector<std::size_t> dancers;
  if (a.options.count("--dancer")) {
    const std::string& id = a.options.at("--dancer");
    std::string known;
    for (std::size_t d = 0; d < m.dancer_count(); ++d) {
      if (m.dancer(d).id == id) dancers.push_back(d);
      known += (d ? ", " : "") + m.dancer(d).id;
    }
    if (dancers.empty()) {
      std::cerr << "arabesque export: the score has no dancer \"" << id << "\"; its dancers are "
                << known << "\n";
      return 2;
    }
  }

  std::vector<std::uint8_t> bytes;
  if (format == "glb" && rig) {
    exports::AvatarExportOptions o;
    o.fps = fps;
    o.effort = effort;
    o.dancer = dancers.empty() ? 0 : dancers.front();
    // one dancer: the avatar's file as it is; several: a copy of it per dancer
    bytes = dancers.empty() && m.dancer_count() > 1 ? exports::export_avatar_dancers_glb(m, *rig, o)
                                                    : exports::export_avatar_glb(m, *rig, o);
    if (bytes.empty()) {
      std::cerr << "arabesque export: the glTF writer failed\n";
      return 1;
    }
  } else if (format == "glb") {
    exports::GltfExportOptions o;
    o.fps = fps;
    o.effort = effort;
    o.dancers = dancers;
    bytes = exports::export_glb(m, o);
    if (bytes.empty()) {
      std::cerr << "arabesque export: the glTF writer failed\n";
      return 1;
    }
  } else {
    exports::BvhOptions o;
    o.fps = fps;
    o.effort = effort;
    o.units_per_metre = units;
    o.dancer = dancers.empty() ? 0 : dancers.front();
    if (rig) o.joint_names = exports::bvh_joint_names(*rig);  // the avatar's own bone names
    if (dancers.empty() && m.dancer_count() > 1) {
      std::cerr << "arabesque export: a BVH file holds one dancer; writing \"" << m.dancer(0).id
                << "\" (choose another with --dancer ID)\n";
    }
    const std::string text = exports::export_bvh(m, o);
    bytes.assign(text.begin(), text.end());
  }
  if (!write_file(out, bytes, error)) {
    std::cerr << "arabesque export: " << error << "\n";
    return 1;
  }
  return 0;
}

int avatar(int argc, char** argv) {
  const Args a = parse(argc, argv, 2, {});
  if (a.help) {
    std::cout << kAvatarUsage;
    return 0;
  }
  std::string error = a.error;
  if (error.empty() && !a.positional.empty())
    error = "unexpected argument \"" + a.positional[0] + "\"";
  if (error.empty() && (!a.options.count("-o") || a.options.at("-o").empty()))
    error = "give the output file with -o OUT";
  if (!error.empty()) {
    std::cerr << "arabesque avatar: " << error << "\n" << kAvatarUsage;
    return 2;
  }
  const auto bytes = engine::avatar::build_glb(engine::skeleton::default_dancer());
  if (bytes.empty()) {
    std::cerr << "arabesque avatar: the glTF writer failed\n";
    return 1;
  }
  if (!write_file(a.options.at("-o"), bytes, error)) {
    std::cerr << "arabesque avatar: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace server::cli
