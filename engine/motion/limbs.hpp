// The motion's joint tables, internal to engine/motion: a joint's index and the legs' joints by
// side (index 0 the right side, 1 the left, as in the rules' FootPlans).
#pragma once

#include <array>
#include <cstddef>

#include "engine/skeleton/skeleton.hpp"

namespace engine::motion::detail {

constexpr std::size_t I(skeleton::JointId j) { return skeleton::index(j); }

inline constexpr std::array<skeleton::JointId, 2> kUpperLeg{skeleton::JointId::rightUpperLeg,
                                                             skeleton::JointId::leftUpperLeg};
inline constexpr std::array<skeleton::JointId, 2> kLowerLeg{skeleton::JointId::rightLowerLeg,
                                                             skeleton::JointId::leftLowerLeg};
inline constexpr std::array<skeleton::JointId, 2> kFoot{skeleton::JointId::rightFoot,
                                                         skeleton::JointId::leftFoot};
inline constexpr std::array<skeleton::JointId, 2> kToes{skeleton::JointId::rightToes,
                                                         skeleton::JointId::leftToes};

}  // namespace engine::motion::detail
