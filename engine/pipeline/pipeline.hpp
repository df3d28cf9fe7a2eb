// The one way a score becomes key poses and motion: parse -> settings -> solve -> diagnostics ->
// motion. `arabesque check`, `pose`, `export` and the service all go through it, so that they
// agree on what a score means and on which of its errors reject it.
//
// Contract:
//  - run() never throws for bad input: parse errors, or the rules' errors (a position no dancer
//    can take), come back in `errors` with their file, line and column; the rules' corrections
//    come back in `warnings`. A result with errors has no keys and no motion.
//  - `keys` point into `score` (rules::KeyPoseAt::frame): move the Result as a whole (a moved
//    std::vector keeps its elements' addresses), never copy the score out of it alone.
//  - The diagnostics come from the poses that were solved: the key poses when asked for
//    (Steps::key_poses), else the motion's own keys (no second solve).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "engine/motion/motion.hpp"
#include "engine/rules/pose_spec.hpp"
#include "engine/rules/solver.hpp"
#include "engine/score/ast.hpp"
#include "engine/score/diagnostics.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::pipeline {

struct Options {
  std::optional<float> turnout;  // degrees 0..90, overriding the score's and the preset's
  bool key_poses = true;         // solve the key poses (pose JSON, the service's poses)
  bool motion = true;            // compile the motion (sampling, exports, rooms)
  // The body the rules solve on (a loaded avatar's, avatar/rig.hpp); null: the default dancer.
  // Must outlive run().
  const skeleton::Skeleton* skeleton = nullptr;
};

struct Result {
  std::optional<score::Score> score;  // set once the text parsed, even when the rules refuse it
  std::vector<score::Diagnostic> errors;
  std::vector<score::Diagnostic> warnings;
  std::vector<std::vector<rules::KeyPoseAt>> keys;  // per dancer, when Options::key_poses
  std::optional<motion::Motion> motion;             // when Options::motion
  bool ok() const { return score && errors.empty(); }
};

// The solver every caller uses: the default dancer (or `body`), the ballet joint profile, the
// score's settings (with `turnout` overriding).
rules::Solver make_solver(const score::Score& s, std::optional<float> turnout = {},
                          const skeleton::Skeleton* body = nullptr);

Result run(std::string_view text, std::string_view file_name, const Options& o = {});

// The same, from a score already parsed (moved in).
Result run(score::Score s, const Options& o = {});

}  // namespace engine::pipeline
