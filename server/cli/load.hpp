// Reading a score file for the command line: bounded read, then the parser.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/score/parser.hpp"

namespace server::cli {

struct Loaded {
  std::optional<engine::score::Score> score;
  std::vector<engine::score::Diagnostic> errors;  // parse errors, or one "cannot read"
};

Loaded load_score(const std::string& path);

// The score's errors as the rules see them too: unreachable positions beyond tolerance.
// Appends to `errors`; returns the rules' warnings formatted as `file:line:col: warning: ...`.
std::vector<std::string> rule_diagnostics(const engine::score::Score& s,
                                          std::vector<engine::score::Diagnostic>& errors);

}  // namespace server::cli
