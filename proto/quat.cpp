#include "proto/quat.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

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

// The magnitude bits of a float: for finite floats their order is the order of the magnitudes.
std::uint32_t magnitude_bits(float f) noexcept {
  return std::bit_cast<std::uint32_t>(f) & 0x7fffffffu;
}

// round(x) (to nearest, ties to even, in the default rounding mode) + kQuatCodeZero, clamped to
// 0..kQuatCodeMax. Adding 1.5 * 2^52 leaves the rounded value of |x| < 2^51 in the sum's low bits.
std::uint64_t code_of(double x) noexcept {
  constexpr double kRoundMagic = 6755399441055744.0;  // 1.5 * 2^52
  const auto rounded = static_cast<std::int32_t>(
      static_cast<std::uint32_t>(std::bit_cast<std::uint64_t>(x + kRoundMagic)));
  std::int32_t c = rounded + static_cast<std::int32_t>(kQuatCodeZero);
  c = c < 0 ? 0 : c;
  c = c > static_cast<std::int32_t>(kQuatCodeMax) ? static_cast<std::int32_t>(kQuatCodeMax) : c;
  return static_cast<std::uint64_t>(c);
}

}  // namespace

// Branchless: no data-dependent branch and no library call. Every floating-point step is the
// IEEE-754 operation of the defining algorithm (proto/README.md, "Rotations"), in the same order,
// so the bytes are the same for every input: each component divided by the largest magnitude,
// the squares summed in index order, times 1/sqrt(sum) with the dropped component's sign, times
// the scale, rounded half to even; ties for the largest go to the lowest index.
bool pack_quat(const Quat& q, std::span<std::uint8_t, kPackedQuatSize> out) noexcept {
  const std::uint32_t b0 = magnitude_bits(q[0]), b1 = magnitude_bits(q[1]),
                      b2 = magnitude_bits(q[2]), b3 = magnitude_bits(q[3]);
  const std::uint32_t bm = std::max(std::max(b0, b1), std::max(b2, b3));
  // NaN and infinities have the largest magnitude bits; zero has none
  if (bm >= 0x7f800000u || bm == 0) {  // rare: a refused input
    write_identity(out);
    return false;
  }
  // the first index holding the largest magnitude (dividing by it keeps the order of floats,
  // so this is also the first maximum of the scaled components); equal(a, b) is 1 or 0 for
  // a, b < 2^31, without a comparison the compiler could turn into a branch
  auto equal = [](std::uint32_t a, std::uint32_t b) { return ((a ^ b) - 1u) >> 31; };
  const unsigned ties =
      equal(b0, bm) | equal(b1, bm) << 1 | equal(b2, bm) << 2 | equal(b3, bm) << 3;
  const unsigned largest = static_cast<unsigned>(std::countr_zero(ties | 16u));  // ties != 0
  // two lanes at a time: each lane is the same IEEE-754 operation as its scalar
  using Pair = double __attribute__((vector_size(16)));
  const double m = static_cast<double>(std::bit_cast<float>(bm));
  const Pair mm = {m, m};
  const Pair v01 = Pair{static_cast<double>(q[0]), static_cast<double>(q[1])} / mm;
  const Pair v23 = Pair{static_cast<double>(q[2]), static_cast<double>(q[3])} / mm;
  const double norm2 =
      0.0 + v01[0] * v01[0] + v01[1] * v01[1] + v23[0] * v23[0] + v23[1] * v23[1];
  // the dropped component becomes positive: 1/|v| with the sign of q[largest]
  const std::uint64_t neg = std::uint64_t{std::bit_cast<std::uint32_t>(q[largest]) >> 31} << 63;
  const double inv = 1.0 / std::sqrt(norm2);
  const double sign = std::bit_cast<double>(std::bit_cast<std::uint64_t>(inv) | neg);
  const Pair ss = {sign, sign}, scale = {kScale, kScale};
  const Pair x01 = v01 * ss * scale, x23 = v23 * ss * scale;
  const std::uint64_t c0 = code_of(x01[0]), c1 = code_of(x01[1]), c2 = code_of(x23[0]),
                      c3 = code_of(x23[1]);
  // the four codes side by side, then the dropped one's 15 bits taken out: the three kept codes
  // in index order at bits 2, 17 and 32
  const std::uint64_t all = c0 | c1 << 15 | c2 << 30 | c3 << 45;
  const std::uint64_t below = (std::uint64_t{1} << (15 * largest)) - 1;
  const std::uint64_t kept = (all & below) | ((all >> 15) & ~below);
  const std::uint64_t bits = largest | kept << 2;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(out.data(), &bits, kPackedQuatSize);
  } else {
    for (std::size_t i = 0; i < kPackedQuatSize; ++i) {
      out[i] = static_cast<std::uint8_t>(bits >> (8 * i));
    }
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
