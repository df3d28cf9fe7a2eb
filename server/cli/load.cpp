#include "server/cli/load.hpp"

#include "engine/score/parser.hpp"

#include <fstream>
#include <iostream>

namespace server::cli {

engine::pipeline::Result load(const std::string& path, const engine::pipeline::Options& o) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    engine::pipeline::Result r;
    engine::score::Diagnostic d;
    d.file = path;
    d.pos = {1, 1};
    d.message = "cannot read the file";
    r.errors.push_back(d);
    return r;
  }
  std::string text;
  text.resize(engine::score::kMaxBytes + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return engine::pipeline::run(text, path, o);
}

bool report(const engine::pipeline::Result& r, bool quiet) {
  for (const auto& e : r.errors) std::cerr << e.format() << "\n";
  if (!quiet)
    for (const auto& w : r.warnings) std::cerr << w.format() << "\n";
  return !r.errors.empty();
}

std::optional<engine::avatar::Rig> load_avatar(const std::string& path, const char* command) {
  engine::avatar::RigLoad r = engine::avatar::load_rig(path);
  if (!r.rig) {
    std::cerr << "arabesque " << command << ": " << r.error << "\n";
    return std::nullopt;
  }
  for (const auto& w : r.rig->warnings) std::cerr << path << ": note: " << w << "\n";
  return std::move(r.rig);
}

}  // namespace server::cli
