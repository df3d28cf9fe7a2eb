// Diagnostics shared by the parser and the rules: one message per problem, tied to a source place.
//
// Contract: `format()` gives `file:line:column: error: message` (GCC style, what editors and the
// `arabesque check` command print). `message` already contains the offending token, what was
// expected and, where useful, a hint such as `did you mean "demi-pointe"?`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/score/ast.hpp"

namespace engine::score {

enum class Severity : std::uint8_t { error, warning };

struct Diagnostic {
  Severity severity = Severity::error;
  std::string file;
  SourcePos pos;
  std::string token;     // the offending token as written (may be empty, e.g. at end of file)
  std::string expected;  // what the grammar wanted there (may be empty)
  std::string hint;      // e.g. `did you mean "demi-pointe"?` (may be empty)
  std::string message;   // full human sentence, without the file:line:col prefix

  std::string format() const;  // "file:line:col: error: message"
};

// At most this many errors are collected from one score; the last one then says so.
inline constexpr std::size_t kMaxErrors = 100;

// Closest candidate by edit distance, for "did you mean" hints; empty when nothing is close.
std::string closest_match(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace engine::score
