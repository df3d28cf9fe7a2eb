// One joint rotation on the wire: "smallest three" in 6 bytes (proto/README.md, "Rotations").
//
// Contract:
//  - A quaternion is [x, y, z, w] (glTF, three.js order), float.
//  - pack_quat accepts any finite, non-zero quaternion (it normalizes it first, in double) and
//    treats q and -q alike: both give the same 6 bytes.
//  - unpack_quat always yields a unit quaternion (|q| = 1 to float rounding), even from hostile
//    bytes, and its largest component is positive.
//  - The rotation the unpacked quaternion describes differs from the packed one by at most
//    kMaxQuatErrorDeg degrees (proved in README.md, checked by tests/proto/quat_test.cpp).
//  - The identity, and every rotation whose three small components are 0 or ±1/√2, round-trips
//    exactly (code 16383 means exactly 0).
// Nothing here allocates or throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace proto {

using Quat = std::array<float, 4>;  // [x, y, z, w]

inline constexpr std::size_t kPackedQuatSize = 6;
// Quantization of each of the three stored components: code c in [0, 32766] stands for
// (c - 16383) / (16383 * sqrt(2)), i.e. [-1/sqrt(2), 1/sqrt(2)] in steps of 4.3e-5.
inline constexpr std::uint32_t kQuatCodeZero = 16383;
inline constexpr std::uint32_t kQuatCodeMax = 2 * kQuatCodeZero;  // 32766; 32767 is never sent
// Worst-case rotation error of a pack/unpack round trip, degrees: 4 * sqrt(3) * half-step
// radians (0.008566 deg), half-step = 1 / (2 * 16383 * sqrt(2)), plus a margin for the float
// output. See README.md for the derivation. Below the 0.01 deg the protocol promises.
inline constexpr double kMaxQuatErrorDeg = 0.00858;

// Writes q into out. Returns false, and writes the identity, when q has a NaN or infinite
// component or is zero.
bool pack_quat(const Quat& q, std::span<std::uint8_t, kPackedQuatSize> out) noexcept;

// pack_quat of every qs[i] into out[6 i, 6 i + 6), the same bytes, several rotations at a time
// (proto/pack_quats.cpp). Returns false when some rotation is refused (each refused one gets the
// identity, the others their bytes), or, writing nothing, when out holds fewer than
// 6 * qs.size() bytes.
bool pack_quats(std::span<const Quat> qs, std::span<std::uint8_t> out) noexcept;

namespace detail {
// pack_quats along one chosen path, for the tests and benchmarks that compare the paths: the
// lanes built for the baseline instruction set, those built for AVX2, or pack_quat one rotation
// at a time. Returns false also when the path is not available (pack_path_available).
enum class PackPath : std::uint8_t { best, one_by_one, portable_lanes, avx2_lanes };
bool pack_quats_with(PackPath path, std::span<const Quat> qs,
                     std::span<std::uint8_t> out) noexcept;
bool pack_path_available(PackPath path) noexcept;
}  // namespace detail

// Reads 6 bytes written by pack_quat. Returns false when the reserved bit (bit 47, the top bit of
// byte 5) is set; `out` is then left unchanged. Every other bit pattern decodes to a unit
// quaternion (code 32767 is read by the same formula as the others).
bool unpack_quat(std::span<const std::uint8_t, kPackedQuatSize> in, Quat& out) noexcept;

// Angle, in degrees in [0, 180], of the rotation that takes a to b; q and -q are the same
// rotation (angle 0). Inputs need not be normalized; computed in double.
double rotation_angle_deg(const Quat& a, const Quat& b) noexcept;

}  // namespace proto
