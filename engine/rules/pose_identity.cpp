#include "engine/rules/pose_identity.hpp"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string_view>
#include <type_traits>

namespace engine::rules {
namespace {

// The number of fields of an aggregate: the most initializers T{...} accepts (each `Any`
// converts to any member type, so a member is never split by brace elision).
struct Any {
  template <class U>
  operator U() const;
};
template <class T, class... A>
consteval std::size_t field_count() {
  if constexpr (requires { T{A{}..., Any{}}; }) {
    return field_count<T, A..., Any>();
  } else {
    return sizeof...(A);
  }
}

// Every field of PoseSpec, once. A field the solver reads goes through `f`; a field it does not
// read is named in the comment at the end. Adding a field to PoseSpec (or to the structs it is
// made of) changes a count below and stops the build here until the field is listed.
static_assert(field_count<score::StavePoint>() == 3, "StavePoint changed: update visit_solve_fields");
static_assert(field_count<ExtremityState>() == 13, "ExtremityState changed: update visit_solve_fields");
static_assert(field_count<CentreState>() == 4, "CentreState changed: update visit_solve_fields");
static_assert(field_count<FeetState>() == 3, "FeetState changed: update visit_solve_fields");
static_assert(field_count<Effort>() == 3, "Effort changed: update visit_solve_fields");
static_assert(field_count<NamedArms>() == 3, "NamedArms changed: update visit_solve_fields");
static_assert(field_count<PoseSpec>() == 20, "PoseSpec changed: update visit_solve_fields");

template <class F>
void visit_point(const score::StavePoint& p, F& f) {
  f(p.height);
  f(p.width);
  f(p.depth);
}

template <class F>
void visit_solve_fields(const PoseSpec& s, F& f) {
  for (const ExtremityState& e : s.ext) {
    visit_point(e.point, f);
    f(e.support);
    f(e.foot_contact);
    f(e.hand_contact);
    f(e.shape);
    f(e.palm_down);
    f(e.palm_back);
    f(e.elbow_lift_deg);
    f(e.elbow_deg);
    f(e.from_named_feet);
    f(e.bend.has_value());
    if (e.bend) visit_point(*e.bend, f);
    // e.pos, e.bend_pos: by their pattern (source_positions)
  }
  f(s.feet.has_value());
  if (s.feet) {
    f(s.feet->position);
    f(s.feet->front);
  }
  f(s.arms.has_value());
  if (s.arms) {
    f(s.arms->position);
    f(s.arms->side);
  }
  for (const CentreState* c : {&s.head, &s.body, &s.pelvis}) {
    f(c->turn);
    f(c->tilt);
    f(c->bend);
  }
  f(s.plie.has_value());
  if (s.plie) f(*s.plie);
  f(s.releve.has_value());
  if (s.releve) f(*s.releve);
  f(s.elevation_m);
  f(s.facing);
  f(s.location_x);
  f(s.location_z);
  // the pattern of the statement positions: which of them coincide
  const auto p = source_positions(s);
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::uint8_t first = static_cast<std::uint8_t>(i);
    for (std::size_t j = 0; j < i; ++j) {
      if (p[j] == p[i]) {
        first = static_cast<std::uint8_t>(j);
        break;
      }
    }
    f(first);
  }
  // not read by the solver (the movement into the pose, for motion): effort, turns, turn_dir,
  // via
}

// Appends the fields as bytes to a key.
struct Append {
  SolveKey& k;
  template <class T>
  void operator()(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    // the field list fits (PoseSpec's size is fixed above; checked by the tests)
    if (k.size + sizeof(T) > k.bytes.size()) std::abort();
    std::memcpy(k.bytes.data() + k.size, &v, sizeof(T));
    k.size = static_cast<std::uint16_t>(k.size + sizeof(T));
  }
};

}  // namespace

std::array<score::SourcePos, kSpecPositions> source_positions(const PoseSpec& s) {
  std::array<score::SourcePos, kSpecPositions> p{};
  for (std::size_t e = 0; e < 4; ++e) {
    p[e] = s.ext[e].pos;
    p[4 + e] = s.ext[e].bend_pos;
  }
  p[8] = s.head.pos;
  p[9] = s.body.pos;
  p[10] = s.pelvis.pos;
  p[11] = s.plie_pos;
  p[12] = s.releve_pos;
  p[13] = s.elevation_pos;
  p[14] = s.feet ? s.feet->pos : score::SourcePos{};
  p[15] = s.frame_pos;
  p[16] = s.arms ? s.arms->pos : score::SourcePos{};
  p[17] = score::SourcePos{};  // no statement: a correction of the preset's own rule
  return p;
}

SolveKey solve_key(const PoseSpec& s) {
  SolveKey k;
  Append f{k};
  visit_solve_fields(s, f);
  k.hash = std::hash<std::string_view>{}(
      std::string_view(reinterpret_cast<const char*>(k.bytes.data()), k.size));
  return k;
}

bool operator==(const SolveKey& a, const SolveKey& b) {
  return a.size == b.size && std::memcmp(a.bytes.data(), b.bytes.data(), a.size) == 0;
}

bool same_solve(const PoseSpec& a, const PoseSpec& b) { return solve_key(a) == solve_key(b); }

std::size_t solve_hash(const PoseSpec& s) { return solve_key(s).hash; }

Support supporting_feet(const PoseSpec& s) {
  Support out;
  constexpr std::array<score::Extremity, 2> feet{score::Extremity::right_foot,
                                                 score::Extremity::left_foot};
  bool any = false;
  for (std::size_t k = 0; k < 2; ++k) {
    const ExtremityState& e = s.ext[ext_index(feet[k])];
    const bool floor = at_floor_line(e.point);
    const bool named = e.from_named_feet && s.feet.has_value();
    out.feet[k] = named || (floor && e.foot_contact != score::FootContact::touch);
    any |= out.feet[k];
  }
  if (!any && s.elevation_m <= 0.0f) {
    const std::size_t k =
        s.ext[ext_index(feet[0])].point.height <= s.ext[ext_index(feet[1])].point.height ? 0 : 1;
    out.feet[k] = true;
    out.assumed = true;
  }
  return out;
}

}  // namespace engine::rules
