// engine/rules/pose_identity.hpp: a spec's identity as the solver sees it (the motion solve
// cache's key) and the one reading of which feet bear weight.
#include "engine/rules/pose_identity.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "engine/rules/solver.hpp"

namespace engine::rules {
namespace {

using score::Extremity;

struct Mutation {
  std::string field;
  std::function<void(PoseSpec&)> change;
  bool read_by_solver;
};

// One change to every field of PoseSpec (the size check in pose_identity.cpp makes a new field
// fail the build until it is listed there; add it here too).
std::vector<Mutation> mutations() {
  std::vector<Mutation> m;
  for (std::size_t e = 0; e < 4; ++e) {
    const std::string n = "ext[" + std::to_string(e) + "].";
    m.push_back({n + "point.height", [e](PoseSpec& s) { s.ext[e].point.height += 0.5; }, true});
    m.push_back({n + "point.width", [e](PoseSpec& s) { s.ext[e].point.width += 0.3; }, true});
    m.push_back({n + "point.depth", [e](PoseSpec& s) {
                   s.ext[e].point.depth = s.ext[e].point.depth == score::Depth::front
                                              ? score::Depth::behind
                                              : score::Depth::front;
                 }, true});
    m.push_back({n + "support", [e](PoseSpec& s) { s.ext[e].support = !s.ext[e].support; }, true});
    m.push_back({n + "foot_contact", [e](PoseSpec& s) {
                   s.ext[e].foot_contact = score::FootContact::touch;
                 }, true});
    m.push_back({n + "hand_contact", [e](PoseSpec& s) {
                   s.ext[e].hand_contact = score::HandContact::on_hip;
                 }, true});
    m.push_back({n + "shape", [e](PoseSpec& s) { s.ext[e].shape = ArmShape::straight; }, true});
    m.push_back({n + "palm_down", [e](PoseSpec& s) { s.ext[e].palm_down += 0.5f; }, true});
    m.push_back({n + "elbow_deg", [e](PoseSpec& s) { s.ext[e].elbow_deg = 120.0f; }, true});
    m.push_back({n + "from_named_feet", [e](PoseSpec& s) {
                   s.ext[e].from_named_feet = !s.ext[e].from_named_feet;
                 }, true});
    m.push_back({n + "bend", [e](PoseSpec& s) {
                   s.ext[e].bend = score::StavePoint{3.0, 0.5, score::Depth::front};
                 }, true});
    m.push_back({n + "pos (a line of its own)", [e](PoseSpec& s) { s.ext[e].pos = {900 + static_cast<std::uint32_t>(e), 1}; }, true});
    m.push_back({n + "bend_pos", [e](PoseSpec& s) { s.ext[e].bend_pos = {950 + static_cast<std::uint32_t>(e), 1}; }, true});
  }
  m.push_back({"every line moved, the same pattern", [](PoseSpec& s) {
                 for (auto& x : s.ext) x.pos.line += 100, x.bend_pos.line += 100;
                 s.frame_pos.line += 100;
                 s.feet->pos.line += 100;
               }, false});
  m.push_back({"feet (none)", [](PoseSpec& s) { s.feet.reset(); }, true});
  m.push_back({"feet.position", [](PoseSpec& s) { s.feet->position = score::FeetPosition::fifth; }, true});
  m.push_back({"feet.front", [](PoseSpec& s) { s.feet->front = score::Side::left; }, true});
  m.push_back({"feet.pos", [](PoseSpec& s) { s.feet->pos = s.frame_pos; }, true});
  for (const char* c : {"head", "body", "pelvis"}) {
    auto pick = [c](PoseSpec& s) -> CentreState& {
      return std::string(c) == "head" ? s.head : std::string(c) == "body" ? s.body : s.pelvis;
    };
    m.push_back({std::string(c) + ".turn", [pick](PoseSpec& s) { pick(s).turn += 0.3f; }, true});
    m.push_back({std::string(c) + ".tilt", [pick](PoseSpec& s) { pick(s).tilt += 0.3f; }, true});
    m.push_back({std::string(c) + ".bend", [pick](PoseSpec& s) { pick(s).bend += 0.3f; }, true});
    m.push_back({std::string(c) + ".pos", [pick](PoseSpec& s) { pick(s).pos = {980, 1}; }, true});
  }
  m.push_back({"arms (none)", [](PoseSpec& s) { s.arms.reset(); }, true});
  m.push_back({"arms.position", [](PoseSpec& s) { s.arms->position = score::ArmPosition::second; }, true});
  m.push_back({"arms.side", [](PoseSpec& s) { s.arms->side = score::Side::left; }, true});
  m.push_back({"arms.pos", [](PoseSpec& s) { s.arms->pos = s.frame_pos; }, true});
  m.push_back({"plie", [](PoseSpec& s) { s.plie = score::PlieDepth::demi; }, true});
  m.push_back({"plie_pos", [](PoseSpec& s) { s.plie_pos = {981, 1}; }, true});
  m.push_back({"releve", [](PoseSpec& s) { s.releve = score::ReleveHeight::demi; }, true});
  m.push_back({"releve_pos", [](PoseSpec& s) { s.releve_pos = {982, 1}; }, true});
  m.push_back({"elevation_m", [](PoseSpec& s) { s.elevation_m = 0.2f; }, true});
  m.push_back({"elevation_pos", [](PoseSpec& s) { s.elevation_pos = {983, 1}; }, true});
  m.push_back({"facing", [](PoseSpec& s) { s.facing = score::Facing::left; }, true});
  m.push_back({"location_x", [](PoseSpec& s) { s.location_x = 1.0f; }, true});
  m.push_back({"location_z", [](PoseSpec& s) { s.location_z = 1.0f; }, true});
  m.push_back({"frame_pos", [](PoseSpec& s) { s.frame_pos = s.ext[0].pos; }, true});
  // the movement into the pose: motion reads these, the solver does not
  m.push_back({"effort.weight", [](PoseSpec& s) { s.effort.weight = 1.0f; }, false});
  m.push_back({"effort.time", [](PoseSpec& s) { s.effort.time = 1.0f; }, false});
  m.push_back({"effort.space", [](PoseSpec& s) { s.effort.space = -1.0f; }, false});
  m.push_back({"turns", [](PoseSpec& s) { s.turns = 2; }, false});
  m.push_back({"turn_dir", [](PoseSpec& s) { s.turn_dir = score::Side::left; }, false});
  m.push_back({"via", [](PoseSpec& s) {
                 s.via[0] = score::StavePoint{4.0, 1.0, score::Depth::front};
               }, false});
  return m;
}

// The same pose, and warnings on the same statement (by its place in source_positions).
bool same_pose(const KeyPose& a, const PoseSpec& sa, const KeyPose& b, const PoseSpec& sb) {
  if (a.root != b.root || a.warnings.count != b.warnings.count) return false;
  for (std::size_t i = 0; i < a.local.size(); ++i)
    if (a.local[i] != b.local[i]) return false;
  auto slot = [](const PoseSpec& s, const score::SourcePos& p) {
    const auto all = source_positions(s);
    for (std::size_t i = 0; i < all.size(); ++i)
      if (all[i] == p) return i;
    return all.size();
  };
  for (std::size_t i = 0; i < a.warnings.count; ++i) {
    const Warning& x = a.warnings.items[i];
    const Warning& y = b.warnings.items[i];
    if (x.code != y.code || x.joint != y.joint || x.value != y.value ||
        slot(sa, x.pos) != slot(sb, y.pos))
      return false;
  }
  return true;
}

PoseSpec base_spec() {
  PoseSpec s = rest_spec(preset(score::Style::cecchetti));
  for (std::size_t e = 0; e < 4; ++e) {
    s.ext[e].pos = {10 + static_cast<std::uint32_t>(e), 3};
    s.ext[e].bend_pos = s.ext[e].pos;
  }
  s.frame_pos = {9, 1};
  s.feet->pos = {14, 3};
  return s;
}

TEST(PoseIdentity, EveryFieldOfPoseSpecIsListedAsReadOrNotRead) {
  const PoseSpec a = base_spec();
  EXPECT_TRUE(same_solve(a, a));
  for (const Mutation& mu : mutations()) {
    PoseSpec b = a;
    mu.change(b);
    EXPECT_EQ(same_solve(a, b), !mu.read_by_solver) << mu.field;
    if (same_solve(a, b)) {
      EXPECT_EQ(solve_hash(a), solve_hash(b)) << mu.field;
    }
  }
}

// The property the motion cache relies on: whatever field changes, a spec that solves
// differently is never the same key. (A field the solver starts reading without being listed
// in pose_identity.cpp fails here.)
TEST(PoseIdentity, SpecsThatSolveDifferentlyAreNeverTheSameKey) {
  const Solver solver(skeleton::default_dancer(), skeleton::Profile::ballet, Settings{});
  const PoseSpec a = base_spec();
  KeyPose pa;
  solver.solve(a, pa);
  int differ = 0;
  for (const Mutation& mu : mutations()) {
    PoseSpec b = a;
    mu.change(b);
    KeyPose pb;
    solver.solve(b, pb);
    if (!same_pose(pa, a, pb, b)) {
      ++differ;
      EXPECT_FALSE(same_solve(a, b)) << mu.field << " changes the pose but not the key";
    }
  }
  EXPECT_GT(differ, 30);  // the mutations do reach the solver
}

TEST(PoseIdentity, SupportingFeetIsTheSpecsReading) {
  PoseSpec s = base_spec();
  EXPECT_EQ(supporting_feet(s).feet, (std::array<bool, 2>{true, true}));  // first position
  auto& rf = s.ext[ext_index(Extremity::right_foot)];
  auto& lf = s.ext[ext_index(Extremity::left_foot)];
  rf.from_named_feet = lf.from_named_feet = false;
  rf.point = {1.0, 0.6, score::Depth::front};
  rf.foot_contact = score::FootContact::touch;  // a tendu does not bear weight
  EXPECT_EQ(supporting_feet(s).feet, (std::array<bool, 2>{false, true}));
  lf.point = {2.5, 0.0, score::Depth::behind};  // nothing at the floor line but the tendu
  const Support none = supporting_feet(s);
  EXPECT_TRUE(none.assumed);
  EXPECT_EQ(none.feet, (std::array<bool, 2>{true, false}));  // the lower foot
  s.elevation_m = 0.3f;  // in the air nothing is assumed
  EXPECT_FALSE(supporting_feet(s).assumed);
  EXPECT_EQ(supporting_feet(s).feet, (std::array<bool, 2>{false, false}));
}

}  // namespace
}  // namespace engine::rules
