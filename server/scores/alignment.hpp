// A score's music alignment (engine/score/bmn-text.md §3.1) as the REST API gives and takes it
// (PUT/GET /api/scores/{id}/music/alignment): the offset and the markers of the score's `music`
// header statements, and the score's text with those statements replaced.
//
// Contract:
//  - alignment_of() reads a parsed score's statements (offset 0 and no markers when it has none).
//  - with_alignment() returns `text` with every `music` statement's line removed and the
//    alignment's statements inserted, one per line, where the first removed one stood, else
//    just before the timeline (the first `bar` or frame line), else at the end. Nothing else of
//    the text changes (its other lines, their endings and comments are kept byte for byte). The
//    result is not checked: compiling it checks the statements by the format's own rules and
//    messages; field_of_line() names the alignment's field a diagnostic's line belongs to.
//  - An alignment with offset 0 and no markers writes no statement (the format's default).
//  - Numbers are written so that the parser reads back the same double (shortest round trip).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/score/ast.hpp"

namespace server::scores {

struct Alignment {
  struct Marker {
    std::int64_t bar = 1;
    double count = 1.0;
    double time = 0.0;  // seconds of the recording
  };
  double offset = 0.0;  // seconds of the recording at bar 1 count 1
  std::vector<Marker> markers;
};

Alignment alignment_of(const engine::score::Score& s);

struct Rewritten {
  std::string text;
  std::uint32_t first_line = 0;  // 1-based line of the first inserted statement
  bool has_offset = false;       // the first inserted statement is `music at`
  std::size_t statements = 0;    // how many were inserted
  // The alignment's field a diagnostic at `line` is about: "/offset", "/markers/2"; nullopt for
  // a line of the score's own.
  std::optional<std::string> field_of_line(std::uint32_t line) const;
};

// `parsed` is `text` parsed (its statements' positions say which lines to remove).
Rewritten with_alignment(std::string_view text, const engine::score::Score& parsed,
                         const Alignment& a);

}  // namespace server::scores
