// The dancer's skeleton under the VRM 1.0 humanoid bone names, and the measures the rules need.
//
// Conventions (engine/skeleton/README.md): right-handed, metres, +Y up, floor at y = 0, the dancer faces +Z,
// so the dancer's left is +X. The skeleton is *normalized*: in the bind pose every joint's local
// rotation is the identity and `offset` is expressed in axes parallel to the world's. The bind
// pose is a T-pose (arms along ±X, palms down, legs straight down, feet along +Z) for the default
// dancer; a loaded avatar keeps its own bind directions (an A-pose stays an A-pose) and the rules
// read rest directions from the offsets, never assume them.
// A posed joint's rotation `q` is relative to the bind pose: world_rot(j) = world_rot(parent) * q(j)
// and world_pos(j) = world_pos(parent) + world_rot(parent) * offset(j).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "engine/common/side.hpp"

namespace engine::skeleton {

// Parents precede children. The order is part of the wire format (proto/): append only.
enum class JointId : std::uint8_t {
  hips,
  spine,
  chest,
  neck,
  head,
  leftShoulder,
  leftUpperArm,
  leftLowerArm,
  leftHand,
  rightShoulder,
  rightUpperArm,
  rightLowerArm,
  rightHand,
  leftUpperLeg,
  leftLowerLeg,
  leftFoot,
  leftToes,
  rightUpperLeg,
  rightLowerLeg,
  rightFoot,
  rightToes,
  leftThumbMetacarpal,
  leftThumbProximal,
  leftThumbDistal,
  leftIndexProximal,
  leftIndexIntermediate,
  leftIndexDistal,
  leftMiddleProximal,
  leftMiddleIntermediate,
  leftMiddleDistal,
  leftRingProximal,
  leftRingIntermediate,
  leftRingDistal,
  leftLittleProximal,
  leftLittleIntermediate,
  leftLittleDistal,
  rightThumbMetacarpal,
  rightThumbProximal,
  rightThumbDistal,
  rightIndexProximal,
  rightIndexIntermediate,
  rightIndexDistal,
  rightMiddleProximal,
  rightMiddleIntermediate,
  rightMiddleDistal,
  rightRingProximal,
  rightRingIntermediate,
  rightRingDistal,
  rightLittleProximal,
  rightLittleIntermediate,
  rightLittleDistal,
};

inline constexpr std::size_t kJointCount = 51;
inline constexpr std::int8_t kNoParent = -1;

constexpr std::size_t index(JointId j) { return static_cast<std::size_t>(j); }

// VRM humanoid name ("leftUpperArm").
std::string_view name(JointId j);
std::optional<JointId> from_name(std::string_view vrm_name);
// Parent index, kNoParent for hips.
std::int8_t parent(JointId j);
// The joint on the other side (leftHand <-> rightHand); centre joints map to themselves.
JointId mirror(JointId j);
bool is_finger(JointId j);

using engine::Side;  // engine/common/side.hpp

// One hand's digits from the wrist outwards: thumb (metacarpal, proximal, distal), then index,
// middle, ring and little (proximal, intermediate, distal).
using FingerChains = std::array<std::array<JointId, 3>, 5>;
FingerChains finger_chains(Side s);

// Named joints of one limb, for the rules.
struct ArmJoints {
  JointId shoulder, upper, lower, hand;
};
struct LegJoints {
  JointId upper, lower, foot, toes;
};
ArmJoints arm(Side s);
LegJoints leg(Side s);

struct Skeleton {
  // Rest translation of each joint from its parent (world-aligned axes, metres). offset[hips] is
  // the root's rest position in the world, with the feet standing flat on the floor.
  std::array<glm::vec3, kJointCount> offset{};
  // End of a leaf bone from its joint (head top, toe tips, finger tips), zero for other joints.
  std::array<glm::vec3, kJointCount> tip{};
  // Heel (back of the foot on the floor) from each foot joint.
  glm::vec3 left_heel{0.0f}, right_heel{0.0f};
  // Half the width of the foot at the ball, metres (for floor contact and the fifth's overlap).
  float foot_half_width = 0.045f;
  // Local bind rotation of each joint in the source avatar (identity for the default dancer).
  // Only exporters that write back into the source avatar use it.
  std::array<glm::quat, kJointCount> bind_rotation{};
  // False for joints the avatar does not have (their offset is zero and they stay unrotated).
  std::array<bool, kJointCount> present{};
  std::string source;  // "default" or the avatar's file name
};

// The project's default dancer; see skeleton.cpp for where each proportion comes from.
Skeleton default_dancer();

// World positions of every joint in the bind pose.
std::array<glm::vec3, kJointCount> rest_positions(const Skeleton& s);

// Forward kinematics: world rotations and positions from local rotations and the root.
// `local` and the outputs have kJointCount entries. No allocation.
void forward(const Skeleton& s, std::span<const glm::quat> local, glm::vec3 root_position,
             std::span<glm::quat> world_rot, std::span<glm::vec3> world_pos);

struct LimbMeasures {
  glm::vec3 origin{0.0f};  // shoulder (upper arm) or hip (upper leg) joint in the rest pose
  float upper = 0.0f;      // shoulder→elbow or hip→knee, metres
  float lower = 0.0f;      // elbow→wrist or knee→ankle
  float reach() const { return upper + lower; }
  float lateral_reach = 0.0f;  // |origin.x| + reach: what width 1 means (bmn-text.md §9)
};

struct FootMeasures {
  float ankle_height = 0.0f;  // ankle joint above the floor standing flat
  float heel = 0.0f;          // heel behind the ankle (horizontal, along the foot)
  float ball = 0.0f;          // ankle to the toe joint (metatarsal heads), horizontal
  float toes = 0.0f;          // toe joint to the toe tips
  float length() const { return heel + ball + toes; }
  float half_width = 0.0f;
};

// Derived from the bones as §4.1 says: stave heights are joint heights of the rest pose.
struct Measures {
  // stave[1] floor (0), [2] knee, [3] waist, [4] shoulder, [5] top of head,
  // [6] highest the wrist reaches with a straight arm above the shoulder. stave[0] is unused.
  std::array<float, 7> stave{};
  LimbMeasures left_arm, right_arm, left_leg, right_leg;
  FootMeasures foot;
  float hand_length = 0.0f;  // wrist to middle finger tip
  float height = 0.0f;       // top of the head, standing
  const LimbMeasures& arm(Side s) const { return s == Side::left ? left_arm : right_arm; }
  const LimbMeasures& leg(Side s) const { return s == Side::left ? left_leg : right_leg; }
};

Measures measure(const Skeleton& s);

}  // namespace engine::skeleton
