// The defining smallest-three packer of proto/README.md ("Rotations"), written the plain way:
// scale by the largest magnitude, normalize in double, drop the largest component (ties to the
// lowest index), round the other three to nearest even. proto::pack_quat must give the same
// bytes on every input; tests/proto/quat_test.cpp checks it and tests/bench/proto_bench.cpp
// measures both. Test and benchmark code only.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>

#include "proto/quat.hpp"

namespace proto::reference {

inline bool pack_quat(const Quat& q, std::span<std::uint8_t, kPackedQuatSize> out) noexcept {
  constexpr double kScale = static_cast<double>(kQuatCodeZero) * 1.4142135623730950488;
  auto put = [&](std::uint64_t bits) {
    for (std::size_t i = 0; i < kPackedQuatSize; ++i) {
      out[i] = static_cast<std::uint8_t>(bits >> (8 * i));
    }
  };
  const std::uint64_t identity = 3u | (std::uint64_t{kQuatCodeZero} << 2) |
                                 (std::uint64_t{kQuatCodeZero} << 17) |
                                 (std::uint64_t{kQuatCodeZero} << 32);
  double v[4];
  double max_abs = 0.0;
  for (int i = 0; i < 4; ++i) {
    v[i] = static_cast<double>(q[i]);
    if (!std::isfinite(v[i])) {
      put(identity);
      return false;
    }
    max_abs = std::fmax(max_abs, std::fabs(v[i]));
  }
  if (max_abs == 0.0) {
    put(identity);
    return false;
  }
  double norm2 = 0.0;
  for (double& c : v) {
    c /= max_abs;
    norm2 += c * c;
  }
  const double inv = 1.0 / std::sqrt(norm2);
  int largest = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::fabs(v[i]) > std::fabs(v[largest])) largest = i;
  }
  const double sign = v[largest] < 0.0 ? -inv : inv;
  std::uint64_t bits = static_cast<std::uint64_t>(largest);
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double c = std::nearbyint(v[i] * sign * kScale) + kQuatCodeZero;
    const double clamped = std::fmin(std::fmax(c, 0.0), static_cast<double>(kQuatCodeMax));
    bits |= static_cast<std::uint64_t>(clamped) << shift;
    shift += 15;
  }
  put(bits);
  return true;
}

}  // namespace proto::reference
