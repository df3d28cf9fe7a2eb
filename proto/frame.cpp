#include "proto/frame.hpp"

#include <bit>
#include <cassert>
#include <cmath>

namespace proto {
namespace {

// Little-endian stores and loads, byte by byte: independent of the host's byte order and of
// alignment.
template <typename U>
void put(std::uint8_t* p, U v) noexcept {
  for (std::size_t i = 0; i < sizeof(U); ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
template <typename U>
U get(const std::uint8_t* p) noexcept {
  U v = 0;
  for (std::size_t i = 0; i < sizeof(U); ++i) v = static_cast<U>(v | (U{p[i]} << (8 * i)));
  return v;
}
void put_f32(std::uint8_t* p, float f) noexcept { put(p, std::bit_cast<std::uint32_t>(f)); }
void put_f64(std::uint8_t* p, double d) noexcept { put(p, std::bit_cast<std::uint64_t>(d)); }
float get_f32(const std::uint8_t* p) noexcept {
  return std::bit_cast<float>(get<std::uint32_t>(p));
}
double get_f64(const std::uint8_t* p) noexcept {
  return std::bit_cast<double>(get<std::uint64_t>(p));
}

// Header offsets (README.md).
constexpr std::size_t kOffType = 0, kOffVersion = 1, kOffFlags = 2, kOffFrameIndex = 4,
                      kOffScoreTime = 8, kOffSendTime = 16, kOffJointCount = 24,
                      kOffDancerCount = 26, kOffReserved = 27;
static_assert(kOffReserved + 1 == kFrameHeaderSize);

}  // namespace

std::string_view to_string(FrameError e) noexcept {
  switch (e) {
    case FrameError::ok:
      return "ok";
    case FrameError::truncated:
      return "truncated";
    case FrameError::trailing_bytes:
      return "trailing_bytes";
    case FrameError::bad_magic:
      return "bad_magic";
    case FrameError::bad_version:
      return "bad_version";
    case FrameError::bad_joint_count:
      return "bad_joint_count";
    case FrameError::joint_count_mismatch:
      return "joint_count_mismatch";
    case FrameError::non_finite:
      return "non_finite";
    case FrameError::dancer_order:
      return "dancer_order";
    case FrameError::reserved_bit:
      return "reserved_bit";
    case FrameError::buffer_too_small:
      return "buffer_too_small";
    case FrameError::too_many_dancers:
      return "too_many_dancers";
    case FrameError::bad_rotation_count:
      return "bad_rotation_count";
    case FrameError::bad_rotation:
      return "bad_rotation";
  }
  return "unknown";
}

EncodeResult encode_frame(const FrameHeader& header, std::size_t joint_count,
                          std::span<const DancerPose> dancers,
                          std::span<std::uint8_t> out) noexcept {
  if (joint_count == 0 || joint_count > kMaxFrameJoints) return {FrameError::bad_joint_count, 0};
  if (dancers.size() > kMaxFrameDancers) return {FrameError::too_many_dancers, 0};
  if (!std::isfinite(header.score_time)) return {FrameError::non_finite, 0};
  const std::size_t size = frame_size(dancers.size(), joint_count);
  if (out.size() < size) return {FrameError::buffer_too_small, 0};

  std::uint8_t* p = out.data();
  p[kOffType] = kFrameType;
  p[kOffVersion] = kProtocolVersion;
  put(p + kOffFlags, header.flags);
  put(p + kOffFrameIndex, header.frame_index);
  put_f64(p + kOffScoreTime, header.score_time);
  put(p + kOffSendTime, header.send_time_us);
  put(p + kOffJointCount, static_cast<std::uint16_t>(joint_count));
  p[kOffDancerCount] = static_cast<std::uint8_t>(dancers.size());
  p[kOffReserved] = 0;
  p += kFrameHeaderSize;

  int previous = -1;
  for (const DancerPose& d : dancers) {
    if (static_cast<int>(d.dancer) <= previous) return {FrameError::dancer_order, 0};
    previous = d.dancer;
    if (d.rotations.size() != joint_count) return {FrameError::bad_rotation_count, 0};
    p[0] = d.dancer;
    for (std::size_t k = 0; k < 3; ++k) {
      if (!std::isfinite(d.root[k])) return {FrameError::non_finite, 0};
      put_f32(p + 1 + 4 * k, d.root[k]);
    }
    p += kDancerHeaderSize;
    if (!pack_quats(d.rotations, std::span(p, joint_count * kPackedQuatSize))) {
      return {FrameError::bad_rotation, 0};
    }
    p += joint_count * kPackedQuatSize;
  }
  assert(static_cast<std::size_t>(p - out.data()) == size);
  return {FrameError::ok, size};
}

// Friend of FrameView: fills it once the bytes are validated.
struct FrameDecoder {
  static DecodeResult decode(std::span<const std::uint8_t> bytes,
                             std::size_t expected_joint_count) noexcept {
    // Cheap checks first, in the order README.md lists them (the vectors rely on it).
    if (bytes.empty()) return {FrameError::truncated, {}};
    const std::uint8_t* p = bytes.data();
    if (p[kOffType] != kFrameType) return {FrameError::bad_magic, {}};
    if (bytes.size() < 2) return {FrameError::truncated, {}};
    if (p[kOffVersion] != kProtocolVersion) return {FrameError::bad_version, {}};
    if (bytes.size() < kFrameHeaderSize) return {FrameError::truncated, {}};
    const std::size_t joints = get<std::uint16_t>(p + kOffJointCount);
    const std::size_t dancers = p[kOffDancerCount];
    if (joints == 0) return {FrameError::bad_joint_count, {}};
    if (expected_joint_count != kAnyJointCount && joints != expected_joint_count) {
      return {FrameError::joint_count_mismatch, {}};
    }
    // At most 28 + 255 * (13 + 6 * 65535) bytes: no overflow in size_t.
    const std::size_t size = frame_size(dancers, joints);
    if (bytes.size() < size) return {FrameError::truncated, {}};
    if (bytes.size() > size) return {FrameError::trailing_bytes, {}};

    FrameView v;
    v.header_.flags = get<std::uint16_t>(p + kOffFlags);
    v.header_.frame_index = get<std::uint32_t>(p + kOffFrameIndex);
    v.header_.score_time = get_f64(p + kOffScoreTime);
    v.header_.send_time_us = get<std::uint64_t>(p + kOffSendTime);
    if (!std::isfinite(v.header_.score_time)) return {FrameError::non_finite, {}};
    v.joint_count_ = joints;
    v.dancer_count_ = dancers;
    v.dancers_ = p + kFrameHeaderSize;

    int previous = -1;
    for (std::size_t i = 0; i < dancers; ++i) {
      const std::uint8_t* r = v.record(i);
      if (static_cast<int>(r[0]) <= previous) return {FrameError::dancer_order, {}};
      previous = r[0];
      for (std::size_t k = 0; k < 3; ++k) {
        if (!std::isfinite(get_f32(r + 1 + 4 * k))) return {FrameError::non_finite, {}};
      }
      const std::uint8_t* q = r + kDancerHeaderSize;
      std::uint8_t reserved = 0;
      for (std::size_t j = 0; j < joints; ++j) reserved |= q[j * kPackedQuatSize + 5];
      if ((reserved & 0x80u) != 0) return {FrameError::reserved_bit, {}};
    }
    return {FrameError::ok, v};
  }
};

DecodeResult decode_frame(std::span<const std::uint8_t> bytes,
                          std::size_t expected_joint_count) noexcept {
  return FrameDecoder::decode(bytes, expected_joint_count);
}

const std::uint8_t* FrameView::record(std::size_t dancer) const noexcept {
  assert(dancer < dancer_count_);
  return dancers_ + dancer * (kDancerHeaderSize + joint_count_ * kPackedQuatSize);
}

std::uint8_t FrameView::dancer_index(std::size_t dancer) const noexcept {
  return record(dancer)[0];
}

Vec3 FrameView::root(std::size_t dancer) const noexcept {
  const std::uint8_t* r = record(dancer);
  return {get_f32(r + 1), get_f32(r + 5), get_f32(r + 9)};
}

Quat FrameView::rotation(std::size_t dancer, std::size_t joint) const noexcept {
  assert(joint < joint_count_);
  Quat q{0.0f, 0.0f, 0.0f, 1.0f};
  const std::uint8_t* b = record(dancer) + kDancerHeaderSize + joint * kPackedQuatSize;
  // Cannot fail: decode_frame checked the reserved bits.
  unpack_quat(std::span<const std::uint8_t, kPackedQuatSize>(b, kPackedQuatSize), q);
  return q;
}

void FrameView::rotations(std::size_t dancer, std::span<Quat> out) const noexcept {
  assert(out.size() >= joint_count_);
  const std::uint8_t* b = record(dancer) + kDancerHeaderSize;
  for (std::size_t j = 0; j < joint_count_; ++j, b += kPackedQuatSize) {
    unpack_quat(std::span<const std::uint8_t, kPackedQuatSize>(b, kPackedQuatSize), out[j]);
  }
}

std::uint16_t frame_flags(std::span<const std::uint8_t> bytes) noexcept {
  return bytes.size() < kFrameHeaderSize ? 0 : get<std::uint16_t>(bytes.data() + kOffFlags);
}

void set_frame_flags(std::span<std::uint8_t> bytes, std::uint16_t flags) noexcept {
  if (bytes.size() >= kFrameHeaderSize) put(bytes.data() + kOffFlags, flags);
}

}  // namespace proto
