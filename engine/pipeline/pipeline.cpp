#include "engine/pipeline/pipeline.hpp"

#include "engine/score/parser.hpp"

namespace engine::pipeline {

rules::Solver make_solver(const score::Score& s, std::optional<float> turnout,
                          const skeleton::Skeleton* body) {
  return rules::Solver(body ? *body : skeleton::default_dancer(), skeleton::Profile::ballet,
                       rules::settings_for(s, turnout));
}

Result run(std::string_view text, std::string_view file_name, const Options& o) {
  auto parsed = score::parse(text, file_name);
  if (!parsed.score) {
    Result r;
    r.errors = std::move(parsed.errors);
    return r;
  }
  return run(std::move(*parsed.score), o);
}

Result run(score::Score s, const Options& o) {
  Result r;
  r.score = std::move(s);
  const score::Score& score = *r.score;
  const rules::Solver solver = make_solver(score, o.turnout, o.skeleton);
  if (o.key_poses) {
    r.keys = rules::solve_key_poses(score, solver);
    for (const auto& dancer : r.keys)
      for (const auto& k : dancer)
        rules::append_rule_diagnostics(score, solver, k.pose.warnings, r.errors, r.warnings);
  }
  if (!r.errors.empty()) {
    r.keys.clear();
    return r;
  }
  if (o.motion) {
    motion::Motion m = motion::Motion::compile(score, solver);
    if (!o.key_poses)  // the motion solved every key itself: its keys carry the corrections
      for (std::size_t d = 0; d < m.dancer_count(); ++d)
        for (const motion::Key& k : m.dancer(d).keys)
          rules::append_rule_diagnostics(score, solver, k.pose.warnings, r.errors, r.warnings);
    if (r.errors.empty()) r.motion = std::move(m);
  }
  return r;
}

}  // namespace engine::pipeline
