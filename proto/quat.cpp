#include "proto/quat.hpp"

#include <cmath>

namespace proto {
namespace {

constexpr double kSqrt2 = 1.4142135623730950488;
// code = round(v * kScale) + kQuatCodeZero, v in [-1/sqrt(2), 1/sqrt(2)].
constexpr double kScale = static_cast<double>(kQuatCodeZero) * kSqrt2;

void write_identity(std::span<std::uint8_t, kPackedQuatSize> out) noexcept {
  // Largest = w (index 3); x, y, z = 0.
  const std::uint64_t bits = 3u | (std::uint64_t{kQuatCodeZero} << 2) |
                             (std::uint64_t{kQuatCodeZero} << 17) |
                             (std::uint64_t{kQuatCodeZero} << 32);
  for (std::size_t i = 0; i < kPackedQuatSize; ++i) {
    out[i] = static_cast<std::uint8_t>(bits >> (8 * i));
  }
}

}  // namespace

bool pack_quat(const Quat& q, std::span<std::uint8_t, kPackedQuatSize> out) noexcept {
  double v[4];
  double max_abs = 0.0;
  for (int i = 0; i < 4; ++i) {
    v[i] = static_cast<double>(q[i]);
    if (!std::isfinite(v[i])) {
      write_identity(out);
      return false;
    }
    max_abs = std::fmax(max_abs, std::fabs(v[i]));
  }
  if (max_abs == 0.0) {
    write_identity(out);
    return false;
  }
  // Scale by the largest magnitude first so that squaring cannot overflow or underflow.
  double norm2 = 0.0;
  for (double& c : v) {
    c /= max_abs;
    norm2 += c * c;
  }
  const double inv = 1.0 / std::sqrt(norm2);
  // The largest magnitude; ties go to the lowest index (deterministic bytes).
  int largest = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::fabs(v[i]) > std::fabs(v[largest])) largest = i;
  }
  const double sign = v[largest] < 0.0 ? -inv : inv;  // the dropped component becomes positive
  std::uint64_t bits = static_cast<std::uint64_t>(largest);
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double c = std::nearbyint(v[i] * sign * kScale) + kQuatCodeZero;
    const double clamped = std::fmin(std::fmax(c, 0.0), static_cast<double>(kQuatCodeMax));
    bits |= static_cast<std::uint64_t>(clamped) << shift;
    shift += 15;
  }
  for (std::size_t i = 0; i < kPackedQuatSize; ++i) {
    out[i] = static_cast<std::uint8_t>(bits >> (8 * i));
  }
  return true;
}

bool unpack_quat(std::span<const std::uint8_t, kPackedQuatSize> in, Quat& out) noexcept {
  if ((in[5] & 0x80u) != 0) return false;
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < kPackedQuatSize; ++i) {
    bits |= std::uint64_t{in[i]} << (8 * i);
  }
  const auto largest = static_cast<int>(bits & 3u);
  double v[4];
  double sum = 0.0;
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const auto code = static_cast<std::int32_t>((bits >> shift) & 0x7fffu);
    v[i] = static_cast<double>(code - static_cast<std::int32_t>(kQuatCodeZero)) / kScale;
    sum += v[i] * v[i];
    shift += 15;
  }
  // Valid input has sum <= 1; hostile input may exceed it (then the dropped component is 0).
  v[largest] = std::sqrt(std::fmax(0.0, 1.0 - sum));
  const double norm = std::sqrt(sum + v[largest] * v[largest]);  // > 0: some term is non-zero
  for (int i = 0; i < 4; ++i) out[i] = static_cast<float>(v[i] / norm);
  return true;
}

double rotation_angle_deg(const Quat& a, const Quat& b) noexcept {
  const double ax = a[0], ay = a[1], az = a[2], aw = a[3];
  const double bx = b[0], by = b[1], bz = b[2], bw = b[3];
  // r = conj(a) * b; the angle is 2 * atan2(|r.xyz|, |r.w|) (exact for small angles, unlike acos).
  const double rw = aw * bw + ax * bx + ay * by + az * bz;
  const double rx = aw * bx - ax * bw - ay * bz + az * by;
  const double ry = aw * by + ax * bz - ay * bw - az * bx;
  const double rz = aw * bz - ax * by + ay * bx - az * bw;
  const double s = std::sqrt(rx * rx + ry * ry + rz * rz);
  constexpr double kDeg = 57.295779513082320877;
  return 2.0 * std::atan2(s, std::fabs(rw)) * kDeg;
}

}  // namespace proto
