// The example room the test vectors use (proto/vectors/hello.json, the frame vectors' poses):
// the VRM humanoid skeleton in the engine's joint order (engine/skeleton/skeleton.hpp) with
// rounded default-dancer offsets, and a deterministic random generator. Shared by
// tools/make_vectors.cpp and tests/proto/*, header-only. Not part of the codec.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "proto/messages.hpp"
#include "proto/quat.hpp"

namespace proto::examples {

// splitmix64: the same numbers on every platform (unlike <random>'s distributions).
struct Rng {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  // A uniformly distributed unit quaternion (Shoemake), [x, y, z, w].
  Quat quat() {
    const double u1 = uniform(), u2 = uniform() * 6.283185307179586,
                 u3 = uniform() * 6.283185307179586;
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    return {static_cast<float>(a * std::sin(u2)), static_cast<float>(a * std::cos(u2)),
            static_cast<float>(b * std::sin(u3)), static_cast<float>(b * std::cos(u3))};
  }
};

inline std::vector<Joint> skeleton() {
  struct J {
    const char* name;
    int parent;
    std::array<double, 3> offset;
  };
  // Parents precede children; the order is the wire order.
  static const J kJoints[] = {
      {"hips", -1, {0, 0.93, 0}},
      {"spine", 0, {0, 0.1, 0}},
      {"chest", 1, {0, 0.15, 0}},
      {"neck", 2, {0, 0.22, 0}},
      {"head", 3, {0, 0.1, 0}},
      {"leftShoulder", 2, {0.03, 0.18, 0}},
      {"leftUpperArm", 5, {0.14, 0, 0}},
      {"leftLowerArm", 6, {0.28, 0, 0}},
      {"leftHand", 7, {0.25, 0, 0}},
      {"rightShoulder", 2, {-0.03, 0.18, 0}},
      {"rightUpperArm", 9, {-0.14, 0, 0}},
      {"rightLowerArm", 10, {-0.28, 0, 0}},
      {"rightHand", 11, {-0.25, 0, 0}},
      {"leftUpperLeg", 0, {0.09, -0.05, 0}},
      {"leftLowerLeg", 13, {0, -0.42, 0}},
      {"leftFoot", 14, {0, -0.4, 0}},
      {"leftToes", 15, {0, -0.05, 0.14}},
      {"rightUpperLeg", 0, {-0.09, -0.05, 0}},
      {"rightLowerLeg", 17, {0, -0.42, 0}},
      {"rightFoot", 18, {0, -0.4, 0}},
      {"rightToes", 19, {0, -0.05, 0.14}},
  };
  std::vector<Joint> out;
  for (const J& j : kJoints) out.push_back({j.name, j.parent, j.offset});
  // Fingers: thumb (metacarpal, proximal, distal) then index..little (proximal, intermediate,
  // distal), left hand then right.
  static const char* const kFingers[] = {"Thumb", "Index", "Middle", "Ring", "Little"};
  for (int side = 0; side < 2; ++side) {
    const char* prefix = side == 0 ? "left" : "right";
    const int hand = side == 0 ? 8 : 12;
    const double sx = side == 0 ? 1.0 : -1.0;
    for (int f = 0; f < 5; ++f) {
      const char* const segments[3] = {f == 0 ? "Metacarpal" : "Proximal",
                                       f == 0 ? "Proximal" : "Intermediate", "Distal"};
      for (int s = 0; s < 3; ++s) {
        const int parent = s == 0 ? hand : static_cast<int>(out.size()) - 1;
        const std::array<double, 3> offset =
            s == 0 ? std::array<double, 3>{sx * (f == 0 ? 0.02 : 0.08), 0.0, 0.045 - 0.02 * f}
                   : std::array<double, 3>{sx * 0.03, 0.0, 0.0};
        out.push_back({std::string(prefix) + kFingers[f] + segments[s], parent, offset});
      }
    }
  }
  return out;
}

inline Hello hello() {
  Hello h;
  h.room = "r-7f3a";
  h.score = {"s-12", 3, "Pas de deux, Act II"};
  h.role = Role::conductor;
  h.tick_rate = 60.0;
  h.avatar_url = "/avatars/default.glb";
  h.skeleton = skeleton();
  h.dancers = {{"A", "Odette", {0.0, 0.5, 1.0, 2.0, 3.5}}, {"B", "Siegfried", {0.0, 1.0, 2.5}}};
  h.duration = 6.0;
  h.bars = {{1, 0.0, 1.5, 3}, {2, 1.5, 1.5, 3}, {3, 3.0, 1.5, 3}, {4, 4.5, 1.5, 3}};
  h.music = MusicRef{"/api/scores/s-12/music",
                     "\"9f86d081884c7d659a2feaa0c55ad015a3bf4f1b2b0b822cd15d6c15b0f00a08\"",
                     "audio/ogg", 1048576};
  h.music_offset = 12.35;
  h.state.seq = 12;
  h.state.at_us = 1'718'000'000'123'456ull;
  h.state.playing = true;
  h.state.time = 2.25;
  h.state.tempo = 0.75;
  h.state.loop = LoopRange{2, 3};
  h.state.effort.weight = 0.5;
  h.state.effort.space = -1.0;
  h.state.dancers = {"A", "B"};
  return h;
}

}  // namespace proto::examples
