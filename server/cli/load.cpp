#include "server/cli/load.hpp"

#include <fstream>
#include <iterator>

#include "engine/rules/solver.hpp"

namespace server::cli {

Loaded load_score(const std::string& path) {
  Loaded out;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    engine::score::Diagnostic d;
    d.file = path;
    d.pos = {1, 1};
    d.message = "cannot read the file";
    out.errors.push_back(d);
    return out;
  }
  // read at most one byte past the limit, so that an over-long file is reported, not loaded
  std::string text;
  text.resize(engine::score::kMaxBytes + 1);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  auto r = engine::score::parse(text, path);
  out.score = std::move(r.score);
  out.errors = std::move(r.errors);
  return out;
}

std::vector<std::string> rule_diagnostics(const engine::score::Score& s,
                                          std::vector<engine::score::Diagnostic>& errors) {
  using namespace engine;
  const rules::Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet,
                             rules::settings_for(s));
  std::vector<score::Diagnostic> found;
  for (const auto& dancer : rules::solve_key_poses(s, solver))
    for (const auto& k : dancer) rules::append_rule_diagnostics(s, solver, k.pose.warnings, errors, found);
  std::vector<std::string> warnings;
  for (const auto& d : found) warnings.push_back(d.format());
  return warnings;
}

}  // namespace server::cli
