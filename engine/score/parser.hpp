// BMN text v1 parser: source text in, a Score or every error out.
//
// Contract:
// - Input is any byte sequence. Invalid UTF-8, NUL or other control bytes, over-long lines,
//   non-finite or out-of-range numbers, more than kMaxFrames frames or more than kMaxBytes bytes
//   are reported as errors, never undefined behaviour.
// - Either `score` is set and `errors` is empty, or `score` is empty and `errors` holds every
//   error found (up to kMaxErrors). A score with errors is never returned partly.
// - Pure function: no I/O, no global state; safe to call from several threads at once.
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

#include "engine/score/ast.hpp"
#include "engine/score/diagnostics.hpp"

namespace engine::score {

inline constexpr std::size_t kMaxBytes = 4u * 1024u * 1024u;  // 4 MiB of score text
inline constexpr std::size_t kMaxFrames = 10000;              // frames per score, all dancers
inline constexpr std::size_t kMaxLineLength = 4096;           // bytes per line

struct ParseResult {
  std::optional<Score> score;
  std::vector<Diagnostic> errors;
  bool ok() const { return score.has_value(); }
};

// `file_name` is used in diagnostics and, without its extension, as the default title.
ParseResult parse(std::string_view text, std::string_view file_name);

}  // namespace engine::score
