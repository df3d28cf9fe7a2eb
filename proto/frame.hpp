// The binary room frame: one WebSocket binary message per room per tick, holding every streamed
// dancer's root translation and joint rotations. Byte layout: proto/README.md, "Binary frames".
//
// Contract:
//  - encode_frame writes into a caller-provided buffer and never allocates; frame_size tells the
//    exact size it needs.
//  - decode_frame validates the whole message before it reports success (type byte, version,
//    exact length for the counts, finite numbers, dancer order, reserved bits), so the
//    FrameView accessors cannot fail. Any byte string is safe to pass: a bad one gives an error
//    value, never undefined behaviour, an exception or an allocation.
//  - A FrameView does not own its bytes: it is valid while the decoded buffer is.
// Units: score time in seconds of score time (tempo factor 1), send time in microseconds of
// CLOCK_REALTIME since the Unix epoch, root translation in metres (world axes, +Y up).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "proto/quat.hpp"

namespace proto {

using Vec3 = std::array<float, 3>;

inline constexpr std::uint8_t kFrameType = 0xA5;  // byte 0; can never start a UTF-8 text
inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::size_t kFrameHeaderSize = 28;
inline constexpr std::size_t kDancerHeaderSize = 13;  // u8 index + 3 x f32 root
inline constexpr std::size_t kMaxFrameDancers = 255;
inline constexpr std::size_t kMaxFrameJoints = 65535;

// Frame flags (u16 at offset 2). Receivers ignore bits they do not know.
inline constexpr std::uint16_t kFlagPlaying = 1u << 0;  // the room is playing (else paused)
// This frame does not continue the previous one (seek, loop wrap-around, new dancer choice,
// first frame): do not interpolate or smooth across it.
inline constexpr std::uint16_t kFlagDiscontinuity = 1u << 1;

enum class FrameError : std::uint8_t {
  ok,
  // decoding
  truncated,             // shorter than the header, or than its counts require
  trailing_bytes,        // longer than its counts require
  bad_magic,             // byte 0 is not kFrameType
  bad_version,           // byte 1 is not kProtocolVersion
  bad_joint_count,       // joint count 0
  joint_count_mismatch,  // joint count differs from the one the caller expects (the hello's)
  non_finite,            // score time or a root coordinate is NaN or infinite
  dancer_order,          // dancer indices not strictly increasing
  reserved_bit,          // a rotation has bit 47 set
  // encoding
  buffer_too_small,    // the output span is smaller than frame_size()
  too_many_dancers,    // more than kMaxFrameDancers
  bad_rotation_count,  // a dancer's rotations span does not hold joint_count entries
  bad_rotation,        // a rotation is NaN, infinite or zero
};

// Stable snake_case name ("truncated"), as used in proto/vectors/*.json and by the JS decoder.
std::string_view to_string(FrameError e) noexcept;

struct FrameHeader {
  std::uint16_t flags = 0;
  std::uint32_t frame_index = 0;   // increases by 1 per tick of the room, wraps at 2^32
  double score_time = 0.0;         // seconds, finite
  std::uint64_t send_time_us = 0;  // CLOCK_REALTIME when the server sent it, microseconds
};

// One dancer's pose to encode. `rotations` (borrowed) holds one local rotation per joint, in the
// hello's skeleton order; they need not be normalized.
struct DancerPose {
  std::uint8_t dancer = 0;  // index into the hello's `dancers` array
  Vec3 root{};              // metres, finite
  std::span<const Quat> rotations;
};

// Exact encoded size of a frame of `dancers` dancers with `joints` joints each.
constexpr std::size_t frame_size(std::size_t dancers, std::size_t joints) noexcept {
  return kFrameHeaderSize + dancers * (kDancerHeaderSize + joints * kPackedQuatSize);
}

struct EncodeResult {
  FrameError error = FrameError::ok;
  std::size_t size = 0;  // bytes written on success
  explicit operator bool() const noexcept { return error == FrameError::ok; }
};

// Encodes a frame. Dancers must be in strictly increasing `dancer` order; joint_count must be
// 1..kMaxFrameJoints. On error nothing useful is in `out` (it may be partly written).
EncodeResult encode_frame(const FrameHeader& header, std::size_t joint_count,
                          std::span<const DancerPose> dancers,
                          std::span<std::uint8_t> out) noexcept;

// A validated frame (see decode_frame). Indices must be in range: dancer < dancer_count(),
// joint < joint_count() (checked only by assertions in debug builds).
class FrameView {
 public:
  FrameView() = default;
  const FrameHeader& header() const noexcept { return header_; }
  std::size_t joint_count() const noexcept { return joint_count_; }
  std::size_t dancer_count() const noexcept { return dancer_count_; }
  std::uint8_t dancer_index(std::size_t dancer) const noexcept;
  Vec3 root(std::size_t dancer) const noexcept;
  Quat rotation(std::size_t dancer, std::size_t joint) const noexcept;
  // Unpacks every rotation of one dancer into out (out.size() >= joint_count()).
  void rotations(std::size_t dancer, std::span<Quat> out) const noexcept;

 private:
  friend struct FrameDecoder;
  const std::uint8_t* record(std::size_t dancer) const noexcept;
  FrameHeader header_{};
  std::size_t joint_count_ = 0;
  std::size_t dancer_count_ = 0;
  const std::uint8_t* dancers_ = nullptr;  // first dancer record, inside the decoded buffer
};

struct DecodeResult {
  FrameError error = FrameError::ok;
  FrameView frame;  // meaningful only on success
  explicit operator bool() const noexcept { return error == FrameError::ok; }
};

inline constexpr std::size_t kAnyJointCount = 0;

// Validates and decodes a frame. expected_joint_count is the hello's joint count, or
// kAnyJointCount to accept any non-zero count.
DecodeResult decode_frame(std::span<const std::uint8_t> bytes,
                          std::size_t expected_joint_count) noexcept;

// The flags of an encoded frame, read or changed in place without decoding the rest (a server
// that writes one shared frame to many clients sets a bit for one of them on a copy). A span
// shorter than kFrameHeaderSize reads as 0 and is left unchanged.
std::uint16_t frame_flags(std::span<const std::uint8_t> bytes) noexcept;
void set_frame_flags(std::span<std::uint8_t> bytes, std::uint16_t flags) noexcept;

}  // namespace proto
