// Scores for the export tests: the ones in tests/engine/exports/data and any bundled example in
// scores/ that parses and that the rules accept. Tests run from the repository root.
#pragma once

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "engine/motion/motion.hpp"
#include "engine/rules/solver.hpp"
#include "engine/score/parser.hpp"

namespace engine::exports::testing {

struct Compiled {
  std::string file;
  std::unique_ptr<rules::Solver> solver;  // Motion copies what it needs; kept for is_error
  motion::Motion motion;
};

// Parses and compiles `path`; nullptr when it does not parse or the rules reject it.
inline std::unique_ptr<Compiled> compile_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return nullptr;
  std::stringstream ss;
  ss << in.rdbuf();
  auto r = score::parse(ss.str(), path);
  if (!r.score) return nullptr;
  auto c = std::make_unique<Compiled>();
  c->file = path;
  c->solver = std::make_unique<rules::Solver>(skeleton::default_dancer(), skeleton::Profile::ballet,
                                              rules::settings_for(*r.score));
  c->motion = motion::Motion::compile(*r.score, *c->solver);
  for (std::size_t d = 0; d < c->motion.dancer_count(); ++d)
    for (const auto& k : c->motion.dancer(d).keys)
      for (const auto& w : k.pose.warnings)
        if (c->solver->is_error(w)) return nullptr;
  return c;
}

inline std::vector<std::string> score_files() {
  std::vector<std::string> out;
  for (const char* dir : {"tests/engine/exports/data", "scores"}) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".bmn") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every usable score (at least the two in data/).
inline std::vector<std::unique_ptr<Compiled>> all_scores() {
  std::vector<std::unique_ptr<Compiled>> out;
  for (const auto& f : score_files())
    if (auto c = compile_file(f)) out.push_back(std::move(c));
  return out;
}

}  // namespace engine::exports::testing
