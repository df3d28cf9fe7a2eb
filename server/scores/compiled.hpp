// A score revision compiled for the service: parsed, checked by the rules, solved and compiled
// into motion once, then shared read-only (shared_ptr<const Compiled>) by rooms and requests.
//
// Contract:
//  - compile() is pure CPU work (no I/O) and may run on any thread; it either returns a Compiled
//    or every error (parse errors, or the rules' errors: positions no dancer can take), each
//    with a 1-based line and column.
//  - A Compiled is immutable after compile(): safe to read from many threads at once.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/motion/motion.hpp"
#include "engine/rules/solver.hpp"
#include "engine/score/ast.hpp"
#include "engine/score/diagnostics.hpp"
#include "proto/messages.hpp"
#include "server/rooms/clock.hpp"
#include "server/scores/volume.hpp"

namespace server::scores {

struct Compiled {
  engine::score::Score score;
  std::vector<std::vector<engine::rules::KeyPoseAt>> keys;  // per dancer; frames point into score
  engine::motion::Motion motion;
  rooms::Timeline timeline;          // bars and dancers as the hello lists them
  std::vector<proto::Joint> joints;  // the hello's skeleton
  std::size_t warnings = 0;          // the rules' corrections (not errors)
  std::string title;
  // Each dancer's volume over the whole score (volume.hpp), computed once at compile time so
  // that a notation request costs no sampling.
  std::vector<Volume> volumes;
  // The memory this compiled revision holds, estimated from its parts (within a factor of two
  // of the heap it takes: tests/server/scores/compiled_test.cpp); the service's cache is
  // bounded by it.
  std::size_t bytes = 0;

  // {"title", "dancers": [{"id", "name"}], "bars", "duration", "warnings"}: stored with each
  // revision and merged into the REST answers.
  std::string summary_json() const;
  // The key poses as pose JSON (arabesque.pose/1), like `arabesque pose FILE`.
  std::string poses_json() const;
  // The key poses' notation (arabesque.notation/1, server/scores/notation.hpp); `text` is the
  // source this revision was compiled from (for its lines).
  std::string notation_json(std::string_view text) const;
};

struct CompileResult {
  std::shared_ptr<const Compiled> compiled;       // set on success
  std::vector<engine::score::Diagnostic> errors;  // set on failure
};

// Heap bytes per key pose of one dancer (the solved pose, its motion key, transition and
// segment) and per distinct pair of consecutive poses (its per-joint arcs and modulations),
// measured (tests/server/scores/compiled_test.cpp); see Compiled::bytes.
inline constexpr std::size_t kBytesPerKey = 900;
inline constexpr std::size_t kBytesPerPair = 4600;
// A score with more bars is refused: the service holds a timeline entry per bar.
inline constexpr std::uint32_t kMaxBars = 10000;

// `file_name` names the score in diagnostics and is its default title (without extension).
// `body`: the skeleton the rules solve on (serve --avatar's); null: the default dancer.
CompileResult compile(std::string_view text, std::string_view file_name,
                      const engine::skeleton::Skeleton* body = nullptr);

}  // namespace server::scores
