// proto::pack_quats: pack_quat over a span, four rotations side by side in vector lanes.
#include <bit>
#include <cstring>

#include "proto/quat.hpp"

#if (defined(__x86_64__) || defined(__i386__)) && defined(__GNUC__) && !defined(__clang__)
// The lanes are GCC's vector extensions as GCC defines them, and only GCC's builds run them
// through pack_quats_test. Clang 14 accepts the same code, but its AVX2 lanes at -O0 gave other
// bytes (its portable lanes, and its -O2 build, agreed); the cause was not found, so a clang
// build packs one rotation at a time with pack_quat.
#define PROTO_PACK_QUATS_LANES 1
// The 32-byte vectors below pass only between always-inlined functions of this file, so GCC's
// note that their calling convention differs with AVX concerns no call.
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace proto {
namespace {

#ifdef PROTO_PACK_QUATS_LANES

constexpr double kLaneScale = static_cast<double>(kQuatCodeZero) * 1.4142135623730950488;
constexpr double kLaneRoundMagic = 6755399441055744.0;  // 1.5 * 2^52, as in pack_quat

using F4 = float __attribute__((vector_size(16)));
using I4 = std::int32_t __attribute__((vector_size(16)));
using D4 = double __attribute__((vector_size(32)));
using L4 = std::int64_t __attribute__((vector_size(32)));

// sqrt of each lane: the IEEE-754 square root, as std::sqrt in pack_quat (no errno is read:
// -fno-math-errno, so the lanes may share one vector instruction).
[[gnu::always_inline]] inline D4 lane_sqrt(D4 x) noexcept {
  D4 r;
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k) r[k] = __builtin_sqrt(x[k]);
  return r;
}

// The lanes' codes: round half to even (the default rounding mode) + kQuatCodeZero, clamped to
// 0..kQuatCodeMax; the same steps as pack_quat's code_of.
[[gnu::always_inline]] inline I4 lane_codes(D4 x) noexcept {
  const L4 bits = std::bit_cast<L4>(x + kLaneRoundMagic);
  const I4 rounded = __builtin_convertvector(bits, I4);  // the low 32 bits of each lane
  I4 c = rounded + static_cast<std::int32_t>(kQuatCodeZero);
  c = c < 0 ? I4{} : c;
  const I4 top = I4{} + static_cast<std::int32_t>(kQuatCodeMax);
  return c > top ? top : c;
}

// Four rotations q[0..3] into out[0..24). Returns false, writing nothing, when one of them is
// refused (pack_quat then handles each of the four).
//
// Lane k performs, for q[k], the floating-point operations of pack_quat in its order (and so of
// the defining algorithm): components and the largest magnitude widened to double, each
// component divided by the largest magnitude, the squares summed from 0.0 in index order, 1 over
// the square root with the dropped component's sign, times the component then times the scale,
// rounded by the magic constant. Vector lanes are the same IEEE-754 operations as scalars, and
// this file is built without contraction into multiply-adds (proto/CMakeLists.txt).
[[gnu::always_inline]] inline bool pack_four(const Quat* q, std::uint8_t* out) noexcept {
  F4 c[4];  // c[i][k]: component i of rotation k
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) c[i] = F4{q[0][i], q[1][i], q[2][i], q[3][i]};
  I4 b[4];  // magnitude bits: for finite floats their order is the magnitudes' order
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) b[i] = std::bit_cast<I4>(c[i]) & 0x7fffffff;
  I4 bm = b[0] > b[1] ? b[0] : b[1];
  bm = bm > b[2] ? bm : b[2];
  bm = bm > b[3] ? bm : b[3];
  // NaN and infinities have the largest magnitude bits; zero has none
  const I4 refused = (bm >= 0x7f800000) | (bm == 0);
  if ((refused[0] | refused[1] | refused[2] | refused[3]) != 0) return false;
  // the first index holding the largest magnitude
  const I4 largest = b[0] == bm ? I4{} : b[1] == bm ? I4{} + 1 : b[2] == bm ? I4{} + 2 : I4{} + 3;
  // the sign bit of the largest component
  const I4 bits_largest = b[0] == bm   ? std::bit_cast<I4>(c[0])
                          : b[1] == bm ? std::bit_cast<I4>(c[1])
                          : b[2] == bm ? std::bit_cast<I4>(c[2])
                                       : std::bit_cast<I4>(c[3]);
  const D4 m = __builtin_convertvector(std::bit_cast<F4>(bm), D4);
  D4 v[4];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) v[i] = __builtin_convertvector(c[i], D4) / m;
  const D4 norm2 = 0.0 + v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
  const D4 inv = 1.0 / lane_sqrt(norm2);
  const L4 neg = __builtin_convertvector(bits_largest < 0, L4) << 63;  // -1 << 63: the sign bit
  const D4 sign = std::bit_cast<D4>(std::bit_cast<L4>(inv) | neg);
  I4 code[4];
#pragma GCC unroll 4
  for (int i = 0; i < 4; ++i) code[i] = lane_codes(v[i] * sign * kLaneScale);
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k) {
    // the four codes side by side, then the dropped one's 15 bits taken out (as pack_quat)
    const std::uint64_t all = static_cast<std::uint64_t>(code[0][k]) |
                              static_cast<std::uint64_t>(code[1][k]) << 15 |
                              static_cast<std::uint64_t>(code[2][k]) << 30 |
                              static_cast<std::uint64_t>(code[3][k]) << 45;
    const auto l = static_cast<unsigned>(largest[k]);
    const std::uint64_t below = (std::uint64_t{1} << (15 * l)) - 1;
    const std::uint64_t kept = (all & below) | ((all >> 15) & ~below);
    const std::uint64_t bits = l | kept << 2;
    if constexpr (std::endian::native == std::endian::little) {
      std::memcpy(out + kPackedQuatSize * k, &bits, kPackedQuatSize);
    } else {
      for (std::size_t i = 0; i < kPackedQuatSize; ++i) {
        out[kPackedQuatSize * k + i] = static_cast<std::uint8_t>(bits >> (8 * i));
      }
    }
  }
  return true;
}

// pack_quats for qs.size() >= 4: blocks of four, the last one ending at the last rotation (it
// may overlap the one before; the overlapping rotations get the same bytes again). A block with
// a refused rotation goes through pack_quat one rotation at a time.
[[gnu::always_inline]] inline bool pack_blocks(const Quat* q, std::size_t n,
                                               std::uint8_t* out) noexcept {
  bool ok = true;
  for (std::size_t i = 0;; i += 4) {
    if (i + 4 > n) i = n - 4;
    std::uint8_t* p = out + i * kPackedQuatSize;
    if (!pack_four(q + i, p)) {
      for (std::size_t k = 0; k < 4; ++k) {
        ok &= pack_quat(q[i + k], std::span<std::uint8_t, kPackedQuatSize>(
                                      p + k * kPackedQuatSize, kPackedQuatSize));
      }
    }
    if (i + 4 == n) return ok;
  }
}

// The same source compiled twice: for the baseline instruction set (two lanes per vector
// instruction) and for AVX2 (four), chosen once by what the processor supports.
bool pack_blocks_portable(const Quat* q, std::size_t n, std::uint8_t* out) noexcept {
  return pack_blocks(q, n, out);
}
__attribute__((target("avx2"))) bool pack_blocks_avx2(const Quat* q, std::size_t n,
                                                      std::uint8_t* out) noexcept {
  return pack_blocks(q, n, out);
}
bool has_avx2() noexcept {
  static const bool yes = __builtin_cpu_supports("avx2");
  return yes;
}

#endif

bool pack_one_by_one(std::span<const Quat> qs, std::uint8_t* p) noexcept {
  bool ok = true;
  for (const Quat& q : qs) {
    ok &= pack_quat(q, std::span<std::uint8_t, kPackedQuatSize>(p, kPackedQuatSize));
    p += kPackedQuatSize;
  }
  return ok;
}

}  // namespace

bool pack_quats(std::span<const Quat> qs, std::span<std::uint8_t> out) noexcept {
  if (out.size() / kPackedQuatSize < qs.size()) return false;
#ifdef PROTO_PACK_QUATS_LANES
  if (qs.size() >= 4) {
    return has_avx2() ? pack_blocks_avx2(qs.data(), qs.size(), out.data())
                      : pack_blocks_portable(qs.data(), qs.size(), out.data());
  }
#endif
  return pack_one_by_one(qs, out.data());
}

namespace detail {

bool pack_quats_with(PackPath path, std::span<const Quat> qs,
                     std::span<std::uint8_t> out) noexcept {
  if (out.size() / kPackedQuatSize < qs.size()) return false;
  switch (path) {
    case PackPath::best:
      return pack_quats(qs, out);
    case PackPath::one_by_one:
      return pack_one_by_one(qs, out.data());
#ifdef PROTO_PACK_QUATS_LANES
    case PackPath::portable_lanes:
      return qs.size() < 4 ? pack_one_by_one(qs, out.data())
                           : pack_blocks_portable(qs.data(), qs.size(), out.data());
    case PackPath::avx2_lanes:
      if (!has_avx2()) return false;
      return qs.size() < 4 ? pack_one_by_one(qs, out.data())
                           : pack_blocks_avx2(qs.data(), qs.size(), out.data());
#else
    case PackPath::portable_lanes:
    case PackPath::avx2_lanes:
      return false;
#endif
  }
  return false;
}

bool pack_path_available(PackPath path) noexcept {
#ifdef PROTO_PACK_QUATS_LANES
  return path != PackPath::avx2_lanes || has_avx2();
#else
  return path == PackPath::best || path == PackPath::one_by_one;
#endif
}

}  // namespace detail
}  // namespace proto
