// What the rules had to change in a key pose, tied to the score line that caused it.
//
// Warnings are plain values (no strings) so that solving a pose never allocates; `describe()`
// turns one into the sentence shown to a choreologist.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/score/ast.hpp"
#include "engine/skeleton/skeleton.hpp"

namespace engine::rules {

enum class WarningCode : std::uint8_t {
  joint_limit,         // a joint was clamped into its range: value = excess (degrees)
  unreachable,         // a notated point lay beyond the limb's reach: value = shortfall (m)
  width_mismatch,      // `level` with a W that disagrees with the reach: value = W, limit = reach W
  below_floor,         // part of the body went below the floor and was lifted: value = depth (m)
  legs_intersect,      // legs would pass through each other: value = overlap corrected (m)
  hands_too_close,     // hands closer than a classical fifth allows: value = distance (m)
  no_support,          // nothing on the floor and no elevation: the lowest foot was grounded
  support_unreachable, // a supporting foot could not reach the floor straight: value = gap (m)
  arabesque_arms,      // a named arabesque's forward arm is on the wrong side of the supporting
                       // leg (the other arabesque's arms): value = the arabesque (1, 2)
};

struct Warning {
  WarningCode code{};
  score::SourcePos pos;  // the statement responsible (line 0: the preset's own rule)
  skeleton::JointId joint = skeleton::JointId::hips;
  float value = 0.0f;
  float limit = 0.0f;
};

// A bounded list: a pose keeps at most kMaxWarnings; `dropped` counts the rest.
inline constexpr std::size_t kMaxWarnings = 24;
struct Warnings {
  std::array<Warning, kMaxWarnings> items{};
  std::uint8_t count = 0;
  std::uint16_t dropped = 0;
  void add(const Warning& w) {
    if (count < kMaxWarnings) {
      items[count++] = w;
    } else {
      ++dropped;
    }
  }
  const Warning* begin() const { return items.data(); }
  const Warning* end() const { return items.data() + count; }
};

std::string describe(const Warning& w);

}  // namespace engine::rules
