// A score file through the engine's pipeline (engine/pipeline/pipeline.hpp) for the command
// line: a bounded read, then parse, solve, diagnostics and, when asked, motion.
#pragma once

#include <optional>
#include <string>

#include "engine/avatar/rig.hpp"
#include "engine/pipeline/pipeline.hpp"

namespace server::cli {

// An unreadable file is one error ("cannot read the file") at 1:1 of `path`; a file over
// engine::score::kMaxBytes is read one byte past the limit so that the parser reports it.
engine::pipeline::Result load(const std::string& path, const engine::pipeline::Options& o);

// Prints every error and (unless `quiet`) every warning on stderr, one `file:line:col: ...`
// line each; true when there were errors.
bool report(const engine::pipeline::Result& r, bool quiet = false);

// `--avatar FILE` of pose and export: the rig (avatar/rig.hpp), or nullopt after printing
// "arabesque COMMAND: " and the loader's one-line error (which names the missing bones of a
// rig that is not a humanoid) on stderr. The loader's warnings are printed as notes.
std::optional<engine::avatar::Rig> load_avatar(const std::string& path, const char* command);

}  // namespace server::cli
