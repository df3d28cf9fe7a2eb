// Writes proto/vectors/: the binary frame vectors (*.bin + *.json), control.json, hello.json,
// state.json, error.json and index.json. Deterministic: running it again gives the same bytes,
// and tests/proto/frame_test.cpp checks that re-encoding each *.json gives its *.bin.
//
// Usage: proto_make_vectors OUT_DIR   (from the repository root: proto/vectors)
// Exit 0 on success, 1 when a vector does not behave as this file says it must (then nothing is
// trusted: fix the codec or the expectation), 2 on usage or I/O errors.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"
#include "proto/messages.hpp"
#include "proto/quat.hpp"
#include "proto/tools/examples.hpp"

namespace {

using nlohmann::ordered_json;
using proto::Quat;

struct VDancer {
  std::uint8_t index = 0;
  proto::Vec3 root{};
  std::vector<Quat> rotations;
};

struct VFrame {
  std::string name, description;
  proto::FrameHeader header;
  std::size_t joints = 51;
  std::vector<VDancer> dancers;
};

std::filesystem::path g_out;
std::vector<std::string> g_frames;
int g_failures = 0;

void write_file(const std::string& name, const std::string& bytes) {
  std::ofstream f(g_out / name, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::cerr << "make_vectors: cannot write " << (g_out / name) << "\n";
    std::exit(2);
  }
}

std::string num(double d) { return ordered_json(d).dump(); }

std::string quat_json(const Quat& q) {
  return "[" + num(q[0]) + ", " + num(q[1]) + ", " + num(q[2]) + ", " + num(q[3]) + "]";
}

std::vector<std::uint8_t> encode(const VFrame& v) {
  std::vector<proto::DancerPose> poses;
  for (const VDancer& d : v.dancers) poses.push_back({d.index, d.root, d.rotations});
  std::vector<std::uint8_t> bytes(proto::frame_size(v.dancers.size(), v.joints));
  const auto r = proto::encode_frame(v.header, v.joints, poses, bytes);
  if (!r) {
    std::cerr << "make_vectors: " << v.name << ": encode failed: " << proto::to_string(r.error)
              << "\n";
    std::exit(1);
  }
  return bytes;
}

std::string as_string(const std::vector<std::uint8_t>& b) { return {b.begin(), b.end()}; }

// A valid frame: NAME.bin and NAME.json (the values the encoder was given; a decoder must give
// them back within max_error_deg per rotation, exactly for everything else).
std::vector<std::uint8_t> valid(const VFrame& v) {
  const auto bytes = encode(v);
  const auto d = proto::decode_frame(bytes, v.joints);
  if (!d) {
    std::cerr << "make_vectors: " << v.name << ": does not decode\n";
    ++g_failures;
  }
  std::string j = "{\n";
  j += "  \"description\": " + ordered_json(v.description).dump() + ",\n";
  j += "  \"valid\": true,\n";
  j += "  \"joint_count\": " + std::to_string(v.joints) + ",\n";
  j += "  \"max_error_deg\": " + num(proto::kMaxQuatErrorDeg) + ",\n";
  j += "  \"size\": " + std::to_string(bytes.size()) + ",\n";
  j += "  \"frame\": {\n";
  j += "    \"flags\": " + std::to_string(v.header.flags) + ",\n";
  j += "    \"frame_index\": " + std::to_string(v.header.frame_index) + ",\n";
  j += "    \"score_time\": " + num(v.header.score_time) + ",\n";
  j += "    \"send_time_us\": " + std::to_string(v.header.send_time_us) + ",\n";
  j += "    \"dancers\": [";
  for (std::size_t i = 0; i < v.dancers.size(); ++i) {
    const VDancer& dn = v.dancers[i];
    j += i == 0 ? "\n" : ",\n";
    j += "      {\"index\": " + std::to_string(dn.index) + ", \"root\": [" + num(dn.root[0]) +
         ", " + num(dn.root[1]) + ", " + num(dn.root[2]) + "],\n       \"rotations\": [";
    for (std::size_t k = 0; k < dn.rotations.size(); ++k) {
      j += (k == 0 ? "\n         " : ",\n         ") + quat_json(dn.rotations[k]);
    }
    j += "]}";
  }
  j += v.dancers.empty() ? "]\n" : "\n    ]\n";
  j += "  }\n}\n";
  write_file(v.name + ".bin", as_string(bytes));
  write_file(v.name + ".json", j);
  g_frames.push_back(v.name);
  return bytes;
}

// An invalid frame: the bytes of `base` with one edit; decoding it with `joint_count` expected
// must fail with `error`.
struct Edit {
  std::size_t truncate = std::numeric_limits<std::size_t>::max();
  std::vector<std::uint8_t> append;
  std::vector<std::pair<std::size_t, std::uint8_t>> set;
};

using Sets = std::vector<std::pair<std::size_t, std::uint8_t>>;
Edit edit(std::size_t truncate, Sets set = {}, std::vector<std::uint8_t> append = {}) {
  Edit e;
  e.truncate = truncate;
  e.set = std::move(set);
  e.append = std::move(append);
  return e;
}
constexpr std::size_t kKeep = std::numeric_limits<std::size_t>::max();

void invalid(const std::string& name, const std::string& description, const std::string& base,
             const std::vector<std::uint8_t>& base_bytes, const Edit& e, std::size_t joint_count,
             proto::FrameError expected) {
  std::vector<std::uint8_t> b = base_bytes;
  ordered_json edit_json = ordered_json::object();
  if (e.truncate != std::numeric_limits<std::size_t>::max()) {
    b.resize(e.truncate);
    edit_json["truncate"] = e.truncate;
  }
  if (!e.set.empty()) {
    edit_json["set"] = ordered_json::array();
    for (auto [off, val] : e.set) {
      b.at(off) = val;
      edit_json["set"].push_back({off, val});
    }
  }
  if (!e.append.empty()) {
    b.insert(b.end(), e.append.begin(), e.append.end());
    edit_json["append"] = e.append;
  }
  const auto d = proto::decode_frame(b, joint_count);
  if (d.error != expected) {
    std::cerr << "make_vectors: " << name << ": expected " << proto::to_string(expected)
              << ", decoder says " << proto::to_string(d.error) << "\n";
    ++g_failures;
  }
  ordered_json j = {{"description", description}, {"valid", false},
                    {"joint_count", joint_count}, {"error", proto::to_string(expected)},
                    {"size", b.size()},           {"derived_from", base},
                    {"edit", edit_json}};
  write_file(name + ".bin", as_string(b));
  write_file(name + ".json", j.dump(2) + "\n");
  g_frames.push_back(name);
}

Quat neg(const Quat& q) { return {-q[0], -q[1], -q[2], -q[3]}; }

// A rotation of `deg` degrees about the (normalized) axis.
Quat axis_angle(double x, double y, double z, double deg) {
  const double n = std::sqrt(x * x + y * y + z * z);
  const double h = deg * 3.14159265358979323846 / 360.0;
  const double s = std::sin(h) / n;
  return {static_cast<float>(x * s), static_cast<float>(y * s), static_cast<float>(z * s),
          static_cast<float>(std::cos(h))};
}

// A random rotation whose largest-magnitude component is `axis`, with the sign `sign`.
Quat with_largest(proto::examples::Rng& rng, int axis, float sign) {
  for (;;) {
    Quat q = rng.quat();
    int largest = 0;
    for (int i = 1; i < 4; ++i) {
      if (std::fabs(q[i]) > std::fabs(q[largest])) largest = i;
    }
    if (largest != axis) continue;
    if ((q[axis] < 0) != (sign < 0)) q = neg(q);
    return q;
  }
}

constexpr std::uint64_t kSendTime = 1'718'000'000'123'456ull;  // 2024-06-10, microseconds

VFrame base(const std::string& name, const std::string& description) {
  VFrame v;
  v.name = name;
  v.description = description;
  v.header.flags = proto::kFlagPlaying;
  v.header.frame_index = 1200;
  v.header.score_time = 20.0;
  v.header.send_time_us = kSendTime;
  return v;
}

std::vector<Quat> identities(std::size_t n) { return std::vector<Quat>(n, Quat{0, 0, 0, 1}); }

std::vector<Quat> random_pose(proto::examples::Rng& rng, std::size_t n) {
  std::vector<Quat> out;
  for (std::size_t i = 0; i < n; ++i) out.push_back(rng.quat());
  return out;
}

void frames() {
  proto::examples::Rng rng{20240610};

  VFrame id = base("identity_1x51", "One dancer, 51 joints, every rotation the identity.");
  id.header.flags = proto::kFlagPlaying | proto::kFlagDiscontinuity;
  id.header.frame_index = 0;
  id.header.score_time = 0.0;
  id.dancers.push_back({0, {0.0f, 0.93f, 0.0f}, identities(51)});
  const auto id_bytes = valid(id);

  const char* const axes[] = {"x", "y", "z", "w"};
  for (int axis = 0; axis < 4; ++axis) {
    VFrame v = base(std::string("largest_") + axes[axis],
                    std::string("One dancer; every rotation has ") + axes[axis] +
                        " as its largest component, alternately positive and negative "
                        "(joint 0: exactly 1 or -1; joint 1: a tie of all four at 0.5).");
    VDancer d{0, {0.25f, 0.9f, -1.5f}, {}};
    Quat unit{0, 0, 0, 0};
    unit[axis] = 1.0f;
    d.rotations.push_back(axis % 2 == 0 ? unit : neg(unit));
    Quat tie{0.5f, 0.5f, 0.5f, 0.5f};
    tie[axis] = axis % 2 == 0 ? 0.5f : -0.5f;  // ties go to the lowest index: x
    d.rotations.push_back(tie);
    for (std::size_t j = 2; j < 51; ++j) {
      d.rotations.push_back(with_largest(rng, axis, j % 2 == 0 ? 1.0f : -1.0f));
    }
    v.dancers.push_back(std::move(d));
    valid(v);
  }

  {
    VFrame v = base("q_vs_neg_q",
                    "Two dancers: dancer 1's rotations are dancer 0's negated, the same "
                    "rotations, so their 306 rotation bytes are identical.");
    const auto pose = random_pose(rng, 51);
    std::vector<Quat> negated;
    for (const Quat& q : pose) negated.push_back(neg(q));
    v.dancers.push_back({0, {0.5f, 0.91f, 0.0f}, pose});
    v.dancers.push_back({1, {-0.5f, 0.91f, 0.0f}, negated});
    valid(v);
  }

  {
    VFrame v = base("near_180",
                    "One dancer; rotations of 179.9 to 180 degrees (w near 0, "
                    "either sign) about assorted axes, and exact 180s.");
    VDancer d{0, {0.0f, 0.93f, 0.0f}, {}};
    const double angles[] = {180.0, 179.999, 179.99, 179.9, 180.001, 180.01};
    const double axes3[][3] = {{1, 0, 0}, {0, 1, 0},    {0, 0, 1},          {1, 1, 0},
                               {1, 1, 1}, {-1, 2, 0.5}, {0.3, -0.4, 0.866}, {0, -1, 1}};
    for (std::size_t j = 0; j < 51; ++j) {
      const double* ax = axes3[j % 8];
      d.rotations.push_back(axis_angle(ax[0], ax[1], ax[2], angles[(j / 8) % 6]));
    }
    v.dancers.push_back(std::move(d));
    valid(v);
  }

  {
    VFrame v = base("edges_unnormalized",
                    "One dancer; awkward inputs: two-way ties at 1/sqrt(2) with mixed signs, "
                    "the quantization range's ends, tiny and huge non-unit quaternions (the "
                    "encoder normalizes them; a decoder returns unit quaternions).");
    VDancer d{0, {0.0f, 0.93f, 0.0f}, {}};
    const float h = 0.70710677f;
    const Quat fixed[] = {{h, h, 0, 0},
                          {-h, h, 0, 0},
                          {0, h, -h, 0},
                          {0, 0, h, h},
                          {h, 0, 0, -h},
                          {0, -h, 0, -h},
                          {1e-20f, 0, 0, 2e-20f},
                          {0, 3e30f, 0, 4e30f},
                          {2, 2, 2, 2},
                          {0, 0, 0, -1},
                          {0.5f, -0.5f, 0.5f, -0.5f},
                          {-0.0f, -0.0f, -0.0f, 1}};
    for (const Quat& q : fixed) d.rotations.push_back(q);
    while (d.rotations.size() < 51) {
      Quat q = rng.quat();
      const float s = static_cast<float>(0.01 + 100.0 * rng.uniform());
      d.rotations.push_back({q[0] * s, q[1] * s, q[2] * s, q[3] * s});
    }
    v.dancers.push_back(std::move(d));
    valid(v);
  }

  VFrame eight = base("eight_dancers_51",
                      "Eight dancers (indices 0..7), 51 random rotations "
                      "each, roots spread over the stage.");
  for (std::uint8_t i = 0; i < 8; ++i) {
    eight.dancers.push_back(
        {i,
         {-3.5f + static_cast<float>(i), 0.93f, 1.25f * static_cast<float>(i % 3)},
         random_pose(rng, 51)});
  }
  const auto eight_bytes = valid(eight);

  {
    VFrame v = base("chosen_subset",
                    "Two of the room's dancers chosen (indices 1 and 4); "
                    "paused (flags 0).");
    v.header.flags = 0;
    v.dancers.push_back({1, {1.0f, 0.9f, 0.0f}, random_pose(rng, 51)});
    v.dancers.push_back({4, {-1.0f, 0.9f, 0.0f}, random_pose(rng, 51)});
    valid(v);
  }

  {
    VFrame v = base("extreme_roots",
                    "Three dancers with extreme but finite root translations "
                    "(float max, smallest subnormal, -0, large and small).");
    v.dancers.push_back(
        {0,
         {std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), 0.0f},
         identities(51)});
    v.dancers.push_back({1,
                         {std::numeric_limits<float>::denorm_min(), -0.0f,
                          -std::numeric_limits<float>::denorm_min()},
                         identities(51)});
    v.dancers.push_back({254, {-12345.678f, 1000.5f, 0.001f}, random_pose(rng, 51)});
    valid(v);
  }

  {
    VFrame v = base("header_extremes",
                    "No dancers (none chosen), largest frame index, send time 2^53 - 1, a "
                    "negative score time, and flag bits unknown to version 1 set (bit 15), "
                    "which decoders ignore.");
    v.header.flags = 0x8003;
    v.header.frame_index = 0xffffffffu;
    v.header.score_time = -0.5;
    v.header.send_time_us = (std::uint64_t{1} << 53) - 1;
    valid(v);
  }

  {
    VFrame v = base("one_joint",
                    "A skeleton of one joint: the codec takes the joint count from "
                    "the hello, not from a constant.");
    v.joints = 1;
    v.dancers.push_back({0, {0.0f, 1.0f, 0.0f}, {axis_angle(0, 1, 0, 90)}});
    v.dancers.push_back({3, {0.0f, 1.0f, 2.0f}, {axis_angle(1, 0, 0, -45)}});
    valid(v);
  }

  // Invalid frames. Offsets: README.md's header table.
  using E = proto::FrameError;
  invalid("invalid_empty", "Zero bytes.", "identity_1x51", id_bytes, edit(0), 51, E::truncated);
  invalid("invalid_truncated_header", "The first 20 bytes of a frame (the header is 28).",
          "identity_1x51", id_bytes, edit(20), 51, E::truncated);
  invalid("invalid_truncated_body", "A frame missing its last byte.", "identity_1x51", id_bytes,
          edit(id_bytes.size() - 1), 51, E::truncated);
  invalid("invalid_trailing_byte", "A frame with one byte too many.", "identity_1x51", id_bytes,
          edit(kKeep, {}, {0}), 51, E::trailing_bytes);
  invalid("invalid_bad_magic", "Byte 0 is '{' (0x7b), not 0xa5.", "identity_1x51", id_bytes,
          edit(kKeep, {{0, 0x7b}}), 51, E::bad_magic);
  invalid("invalid_bad_version", "Byte 1 (version) is 2.", "identity_1x51", id_bytes,
          edit(kKeep, {{1, 2}}), 51, E::bad_version);
  invalid("invalid_zero_joints", "Joint count 0.", "identity_1x51", id_bytes,
          edit(kKeep, {{24, 0}, {25, 0}}), 51, E::bad_joint_count);
  invalid("invalid_joint_count_mismatch",
          "A valid 51-joint frame decoded by a client whose hello said 52 joints.", "identity_1x51",
          id_bytes, edit(kKeep), 52, E::joint_count_mismatch);
  invalid("invalid_dancer_count_too_big", "Dancer count 2 in a one-dancer frame.", "identity_1x51",
          id_bytes, edit(kKeep, {{26, 2}}), 51, E::truncated);
  invalid("invalid_huge_counts", "A bare header claiming 255 dancers of 65535 joints.",
          "identity_1x51", id_bytes, edit(28, {{24, 0xff}, {25, 0xff}, {26, 0xff}}),
          proto::kAnyJointCount, E::truncated);
  invalid("invalid_nan_time", "Score time is a NaN.", "identity_1x51", id_bytes,
          edit(kKeep, {{14, 0xf8}, {15, 0x7f}}), 51, E::non_finite);
  invalid("invalid_inf_root", "Dancer 0's root x is +infinity.", "identity_1x51", id_bytes,
          edit(kKeep, {{29, 0}, {30, 0}, {31, 0x80}, {32, 0x7f}}), 51, E::non_finite);
  invalid("invalid_dancer_order", "Eight dancers where the second has index 0 again.",
          "eight_dancers_51", eight_bytes, edit(kKeep, {{28 + 319, 0}}), 51, E::dancer_order);
  invalid("invalid_reserved_bit", "The last rotation's bit 47 is set.", "identity_1x51", id_bytes,
          edit(kKeep, {{id_bytes.size() - 1, static_cast<std::uint8_t>(id_bytes.back() | 0x80)}}),
          51, E::reserved_bit);
}

// Control messages: each with the verdict this file requires of the parser.
struct ControlCase {
  const char* name;
  std::string text;
  int code;  // 0: valid
};

void controls() {
  const std::vector<ControlCase> cases = {
      {"play", R"({"type":"play"})", 0},
      {"pause_with_string_id", R"({"type":"pause","id":"c-1"})", 0},
      {"seek_time", R"({"type":"seek","time":12.5,"id":7})", 0},
      {"seek_time_zero_integer", R"({"type":"seek","time":0})", 0},
      {"seek_bar", R"({"type":"seek","bar":3})", 0},
      {"seek_bar_count", R"({"id":9007199254740991,"count":2.5,"bar":3,"type":"seek"})", 0},
      {"tempo_min", R"({"type":"tempo","factor":0.25})", 0},
      {"tempo_max", R"({"type":"tempo","factor":1.5})", 0},
      {"loop", R"({"type":"loop","from_bar":2,"to_bar":4})", 0},
      {"loop_one_bar", R"({"type":"loop","from_bar":2,"to_bar":2})", 0},
      {"loop_off", R"({"type":"loop","off":true})", 0},
      {"effort_all", R"({"type":"effort","weight":-1,"time":0.25,"space":1})", 0},
      {"effort_partial", R"({"type":"effort","weight":0.5,"space":null})", 0},
      {"effort_clear", R"({"type":"effort"})", 0},
      {"choose", R"({"type":"choose","ids":["A","B"]})", 0},
      {"choose_none", R"({"type":"choose","ids":[]})", 0},
      {"whitespace", " \n{ \"type\" : \"play\" }\t", 0},
      {"music_aloud_all", R"({"type":"music_aloud","tablets":"all","id":3})", 0},
      {"music_aloud_none", R"({"type":"music_aloud","tablets":"none"})", 0},
      // bad_message
      {"not_json", "play", 4000},
      {"empty", "", 4000},
      {"truncated_json", R"({"type":"play")", 4000},
      {"not_object", R"(["play"])", 4000},
      {"string_not_object", R"("play")", 4000},
      {"missing_type", R"({"id":1})", 4000},
      {"duplicate_key", R"({"type":"play","type":"pause"})", 4000},
      {"invalid_utf8", std::string("{\"type\":\"choose\",\"ids\":[\"\xff\"]}"), 4000},
      {"nan_literal", R"({"type":"tempo","factor":NaN})", 4000},
      {"number_overflow", R"({"type":"tempo","factor":1e400})", 4000},
      {"seek_both_forms", R"({"type":"seek","time":1,"bar":2})", 4000},
      {"seek_neither", R"({"type":"seek"})", 4000},
      {"seek_count_only", R"({"type":"seek","count":2})", 4000},
      {"tempo_missing_factor", R"({"type":"tempo"})", 4000},
      {"loop_missing_to", R"({"type":"loop","from_bar":2})", 4000},
      {"loop_off_and_range", R"({"type":"loop","off":true,"from_bar":1,"to_bar":2})", 4000},
      {"music_aloud_missing", R"({"type":"music_aloud"})", 4000},
      {"choose_duplicate", R"({"type":"choose","ids":["A","A"]})", 4000},
      {"too_deep", R"({"type":"choose","ids":[[[[[[[[["A"]]]]]]]]]})", 4000},
      {"too_long", "{\"type\":\"play\",\"id\":\"" + std::string(8200, 'x') + "\"}", 4000},
      // unknown_type
      {"unknown_type", R"({"type":"rewind","id":"r1"})", 4001},
      {"type_case", R"({"type":"Play"})", 4001},
      // unknown_field
      {"play_extra_field", R"({"type":"play","time":1})", 4002},
      {"tempo_extra_field", R"({"type":"tempo","factor":1,"speed":2})", 4002},
      {"music_aloud_extra_field", R"({"type":"music_aloud","tablets":"all","volume":1})", 4002},
      // wrong_type
      {"type_not_string", R"({"type":1})", 4003},
      {"tempo_string", R"({"type":"tempo","factor":"1"})", 4003},
      {"tempo_bool", R"({"type":"tempo","factor":true})", 4003},
      {"seek_time_null", R"({"type":"seek","time":null})", 4003},
      {"seek_bar_float", R"({"type":"seek","bar":2.0})", 4003},
      {"loop_off_string", R"({"type":"loop","off":"yes"})", 4003},
      {"effort_string", R"({"type":"effort","weight":"heavy"})", 4003},
      {"choose_not_array", R"({"type":"choose","ids":"A"})", 4003},
      {"choose_number_id", R"({"type":"choose","ids":[1]})", 4003},
      {"id_float", R"({"type":"play","id":1.5})", 4003},
      {"id_object", R"({"type":"play","id":{}})", 4003},
      {"music_aloud_bool", R"({"type":"music_aloud","tablets":true})", 4003},
      // out_of_range
      {"tempo_low", R"({"type":"tempo","factor":0.2499})", 4004},
      {"tempo_high", R"({"type":"tempo","factor":1.5001})", 4004},
      {"tempo_zero", R"({"type":"tempo","factor":0})", 4004},
      {"seek_negative", R"({"type":"seek","time":-0.001})", 4004},
      {"seek_bar_zero", R"({"type":"seek","bar":0})", 4004},
      {"seek_count_below_1", R"({"type":"seek","bar":1,"count":0.5})", 4004},
      {"seek_bar_huge", R"({"type":"seek","bar":4294967296})", 4004},
      {"loop_reversed", R"({"type":"loop","from_bar":4,"to_bar":2})", 4004},
      {"loop_off_false", R"({"type":"loop","off":false})", 4004},
      {"effort_high", R"({"type":"effort","time":1.01})", 4004},
      {"effort_low", R"({"type":"effort","space":-2})", 4004},
      {"choose_empty_id", R"({"type":"choose","ids":[""]})", 4004},
      {"choose_long_id", "{\"type\":\"choose\",\"ids\":[\"" + std::string(65, 'a') + "\"]}", 4004},
      {"id_negative", R"({"type":"play","id":-1})", 4004},
      {"id_too_big", R"({"type":"play","id":9007199254740992})", 4004},
      {"id_empty_string", R"({"type":"play","id":""})", 4004},
      {"music_aloud_unknown", R"({"type":"music_aloud","tablets":"viewers"})", 4004},
      {"music_aloud_case", R"({"type":"music_aloud","tablets":"All"})", 4004},
  };
  ordered_json out = ordered_json::array();
  for (const ControlCase& c : cases) {
    const auto r = proto::parse_control(c.text);
    const int got = r ? 0 : static_cast<int>(r.error.code);
    if (got != c.code) {
      std::cerr << "make_vectors: control " << c.name << ": expected " << c.code << ", parser says "
                << got << " (" << r.error.message << ")\n";
      ++g_failures;
    }
    ordered_json v = {{"name", c.name}, {"text", c.text}, {"valid", c.code == 0}};
    if (r) {
      v["canonical"] = ordered_json::parse(proto::control_json(*r.control));
    } else {
      v["code"] = c.code;
      v["error"] = proto::error_name(static_cast<proto::ErrorCode>(c.code));
      // The id the error reply echoes (null: none).
      if (const auto* s = std::get_if<std::string>(&r.id)) {
        v["id"] = *s;
      } else if (const auto* i = std::get_if<std::int64_t>(&r.id)) {
        v["id"] = *i;
      } else {
        v["id"] = nullptr;
      }
    }
    out.push_back(std::move(v));
  }
  // The invalid UTF-8 case cannot be stored as a JSON string: store its bytes in hex too.
  for (auto& v : out) {
    const std::string t = v["text"].get<std::string>();
    bool ascii = true;
    for (unsigned char ch : t) ascii = ascii && ch < 0x80;
    if (!ascii) {
      static const char* const kHex = "0123456789abcdef";
      std::string hex;
      for (unsigned char ch : t) {
        hex += kHex[ch >> 4];
        hex += kHex[ch & 15];
      }
      v.erase("text");
      v["text_hex"] = hex;
    }
  }
  write_file("control.json", out.dump(1) + "\n");
}

void messages() {
  const proto::Hello h = proto::examples::hello();
  write_file("hello.json", ordered_json::parse(proto::hello_json(h)).dump(1) + "\n");
  write_file("state.json",
             ordered_json::parse(proto::state_json(h.state, std::string("c-1"))).dump(1) + "\n");
  write_file("error.json", ordered_json::parse(proto::error_json({proto::ErrorCode::not_conductor,
                                                                  "only the conductor can seek"},
                                                                 std::int64_t{7}))
                                   .dump(1) +
                               "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: proto_make_vectors OUT_DIR\n";
    return 2;
  }
  g_out = argv[1];
  std::error_code ec;
  std::filesystem::create_directories(g_out, ec);
  frames();
  controls();
  messages();
  ordered_json index = {{"frames", g_frames},
                        {"control", "control.json"},
                        {"hello", "hello.json"},
                        {"state", "state.json"},
                        {"error", "error.json"}};
  write_file("index.json", index.dump(1) + "\n");
  if (g_failures != 0) {
    std::cerr << "make_vectors: " << g_failures << " vector(s) did not behave as specified\n";
    return 1;
  }
  std::cout << "wrote " << g_frames.size() << " frame vectors to " << g_out << "\n";
  return 0;
}
