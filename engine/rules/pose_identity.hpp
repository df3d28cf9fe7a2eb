// The identity of a PoseSpec as the solver sees it, and which feet it stands on.
//
// Contract:
// - same_solve(a, b) is true exactly when Solver::solve gives a and b the same pose: every field
//   the solver reads is bitwise equal, and the statements that placed them coincide in the same
//   pattern (so the warnings of one map onto the other's lines, see source_positions). Fields
//   the solver does not read (effort, turns, turn_dir, via: the movement into the pose) and the
//   lines themselves are not part of it.
// - same_solve(a, b) == (solve_key(a) == solve_key(b)), and solve_hash(a) == solve_hash(b)
//   whenever same_solve(a, b). All come from one field list (pose_identity.cpp), checked against
//   the field counts of PoseSpec at compile time: a new field in PoseSpec does not build until it is
//   listed as read by the solver or as not read.
// - supporting_feet(spec) is the one reading of which feet bear weight, used by the rules'
//   plan_feet and by motion.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "engine/rules/pose_spec.hpp"

namespace engine::rules {

// The identity itself: the fields the solver reads, as bytes, with their hash. A key is a
// plain value (no allocation); the motion solve cache is keyed on it.
struct SolveKey {
  std::array<unsigned char, 448> bytes;  // the first `size` are meaningful
  std::uint16_t size = 0;
  std::size_t hash = 0;
  friend bool operator==(const SolveKey& a, const SolveKey& b);
  struct Hash {
    std::size_t operator()(const SolveKey& k) const { return k.hash; }
  };
};
SolveKey solve_key(const PoseSpec& s);

bool same_solve(const PoseSpec& a, const PoseSpec& b);
std::size_t solve_hash(const PoseSpec& s);

// Every statement position a spec carries, in a fixed order: a warning of one spec names one of
// these, and the same index of a same_solve spec names the line it maps to.
inline constexpr std::size_t kSpecPositions = 18;
std::array<score::SourcePos, kSpecPositions> source_positions(const PoseSpec& s);

// A stave point at the floor line (H = 1, within float noise of the parser's doubles).
inline constexpr double kFloorLineTol = 1e-9;
inline bool at_floor_line(const score::StavePoint& p) { return p.height <= 1.0 + kFloorLineTol; }

// Which feet bear weight (Side order: right, left). A foot placed by a named feet position, or
// at the floor line (H = 1) with any contact but `touch`, stands. When none does and the pose
// has no elevation, the lower foot is taken (`assumed`, the solver warns `no_support`).
struct Support {
  std::array<bool, 2> feet{};
  bool assumed = false;
};
Support supporting_feet(const PoseSpec& s);

}  // namespace engine::rules
