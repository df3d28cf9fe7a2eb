// The offline half of compiled motion, internal to engine/motion: what Motion::compile uses to
// build the runtime data of compiled.hpp. Everything here may allocate; nothing here is used by
// the sampler. One algorithm a file:
//   compile.cpp      the whole score: keys, transitions, pairs shared between transitions
//   solve_cache.cpp  each distinct pose spec solved once
//   jump.cpp         a take-off's or a landing's ballistic timing
//   feet_paths.cpp   which feet bear weight, the pivot, the planted feet's floor paths
//   pair.cpp         one pair of key poses: via points, clamped joints, the pair's modulations
//   effort_mods.cpp  the Effort modulations of space and light weight
//   fit_mods.cpp     the modulations fitted into the joint limits
//   heavy_dip.cpp    the deepest heavy dip the planted legs take
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

#include "engine/motion/compiled.hpp"
#include "engine/rules/pose_identity.hpp"
#include "engine/rules/solver.hpp"

namespace engine::motion::detail {

// Solves each distinct spec once; a repeated pose gets the first solve with its warnings moved
// to the repeating frame's lines.
class SolveCache {
 public:
  explicit SolveCache(const rules::Solver& s) : solver_(s) {}
  // The world transforms of pose `id` (the same spec always gives the same world pose). The
  // reference stays valid for the cache's lifetime.
  const rules::WorldPose& world(std::uint32_t id);
  // Returns the pose id (stable) and writes the pose for this spec.
  std::uint32_t solve(const rules::PoseSpec& spec, rules::KeyPose& out);

 private:
  struct Entry {
    rules::KeyPose pose;
    std::array<score::SourcePos, rules::kSpecPositions> pos{};
    std::optional<rules::WorldPose> world;  // computed on first use
  };
  const rules::Solver& solver_;
  // keyed on the spec's identity as the solver reads it (rules/pose_identity.hpp)
  std::unordered_map<rules::SolveKey, std::uint32_t, rules::SolveKey::Hash> index_;
  std::deque<Entry> entries_;  // a deque: references to entries stay valid as it grows
};

// What compile knows of one solved key.
struct KeyInfo {
  std::uint32_t pose_id = 0;
  const rules::PoseSpec* spec = nullptr;
  float yaw = 0.0f;
  glm::quat hips_r{1, 0, 0, 0};             // hips without the yaw
  const rules::WorldPose* world = nullptr;  // into the solve cache (stable)
  std::array<bool, 2> support{};            // Side order
  bool airborne = false;
};

// Which feet bear weight in a solved key (Side order): the rules' reading of the spec (none in
// the air), confirmed by the solved foot touching the floor.
std::array<bool, 2> supporting_feet(const rules::PoseSpec& sp, const rules::WorldPose& w,
                                    const skeleton::Skeleton& sk);

// Times the jump of g (g.jump is take_off or landing; g.t0, g.t1 set): the root's ballistic
// height profile and the flight window, into g and ti. A rise too small for a jump sets g.jump
// back to none. Returns the gravity used when the notated time was too short for 9.81 m/s^2.
std::optional<float> plan_jump(Segment& g, TransitionInfo& ti, const Key& ka, const Key& kb,
                               const rules::PoseSpec& floor_spec, SolveCache& cache);

// The pivot of g (the supporting foot's ball in a turn, else the notated places), the root
// relative to it, and each planted foot's floor path (g.jump final).
void plan_feet(Segment& g, TransitionInfo& ti, const KeyInfo& A, const KeyInfo& B, const Key& ka,
               const Key& kb);

// The spec of the via point of extremity e (score::Extremity order) of the movement into sb.
rules::PoseSpec via_spec(const rules::PoseSpec& sb, int e);

// The data of pair g.pair, whose arcs are already in c: modulations, clamped joints, heavy dip.
// via[e] is the via pose of extremity e, if the movement has one.
void compile_pair(const Rig& rig, const DancerTrack& t, Track& c, const Segment& g,
                  const std::array<const rules::KeyPose*, 4>& via, const rules::PoseSpec& sa,
                  const rules::PoseSpec& sb);

// The plain path (no modulations) of a transition in the world: mid-way and either side of it.
struct PlainPath {
  rules::WorldPose mid, before, after;  // u = 0.5, 0.45, 0.55
};

// Appends the Effort modulations of space and light weight for transition g (their amounts at
// full effort, unfitted). wa, wb: the keys' world poses.
void effort_mods(const skeleton::Skeleton& sk, const Segment& g, const rules::WorldPose& wa,
                 const rules::WorldPose& wb, const PlainPath& path, const rules::PoseSpec& sa,
                 const rules::PoseSpec& sb, std::vector<Mod>& mods);

// Scales each joint's non-via modulations (sorted by joint) down until the joint stays within
// its limits at full amplitude; qa, qb and arcs give each joint's plain slerp.
void fit_mods(const skeleton::Limits& limits, std::span<const curves::SlerpArc> arcs,
              const rules::KeyPose& qa, const rules::KeyPose& qb, std::vector<Mod>& mods);

// The deepest root dip (metres at weight +1, at most Amounts::heavy_dip_m) at which the planted
// legs of g stay within their limits; 0 without a planted foot or in a jump.
float heavy_dip(const Rig& rig, const TrackView& t, const Segment& g);

}  // namespace engine::motion::detail
