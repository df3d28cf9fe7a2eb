// The dancer's own side, one enum for the score (what is notated: "right", "left") and the
// skeleton (which limb). score::Side and skeleton::Side name this type. Header-only.
#pragma once

#include <cstdint>

namespace engine {

enum class Side : std::uint8_t { right, left };  // always the dancer's own side

}  // namespace engine
