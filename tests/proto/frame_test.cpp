// proto/frame.hpp: the binary room frame, against proto/vectors/ and hostile bytes.
#include "proto/frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "proto/tools/examples.hpp"

namespace {

using nlohmann::json;
using proto::FrameError;
using proto::Quat;
using Bytes = std::vector<std::uint8_t>;

const std::filesystem::path kVectors = "proto/vectors";

Bytes read_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  EXPECT_TRUE(f) << "cannot open " << p << " (tests run from the repository root)";
  return Bytes(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

json read_json(const std::filesystem::path& p) {
  std::ifstream f(p);
  EXPECT_TRUE(f) << "cannot open " << p;
  return json::parse(f);
}

struct Owned {
  std::vector<std::vector<Quat>> rotations;
  std::vector<proto::DancerPose> poses;
};

Owned random_poses(proto::examples::Rng& rng, std::size_t dancers, std::size_t joints) {
  Owned o;
  o.rotations.resize(dancers);
  for (std::size_t d = 0; d < dancers; ++d) {
    for (std::size_t j = 0; j < joints; ++j) o.rotations[d].push_back(rng.quat());
  }
  for (std::size_t d = 0; d < dancers; ++d) {
    o.poses.push_back({static_cast<std::uint8_t>(2 * d),
                       {static_cast<float>(rng.uniform() * 10 - 5), 0.93f,
                        static_cast<float>(rng.uniform() * 10 - 5)},
                       o.rotations[d]});
  }
  return o;
}

Bytes encode(const proto::FrameHeader& h, std::size_t joints,
             std::span<const proto::DancerPose> poses) {
  Bytes b(proto::frame_size(poses.size(), joints));
  const auto r = proto::encode_frame(h, joints, poses, b);
  EXPECT_TRUE(r) << proto::to_string(r.error);
  EXPECT_EQ(r.size, b.size());
  return b;
}

TEST(Frame, SizesMatchTheReadme) {
  EXPECT_EQ(proto::kFrameHeaderSize, 28u);
  EXPECT_EQ(proto::frame_size(0, 51), 28u);
  EXPECT_EQ(proto::frame_size(1, 51), 347u);  // 28 + 13 + 51 * 6
  EXPECT_EQ(proto::frame_size(8, 51), 2580u);
  EXPECT_EQ(proto::frame_size(2, 1), 28u + 2 * 19);
}

TEST(Frame, RoundTrip) {
  proto::examples::Rng rng{11};
  for (std::size_t joints : {1u, 2u, 51u, 300u}) {
    for (std::size_t dancers : {0u, 1u, 8u}) {
      const Owned o = random_poses(rng, dancers, joints);
      const proto::FrameHeader h{proto::kFlagPlaying, 123456789u, 61.25, 1718000000123456ull};
      const Bytes b = encode(h, joints, o.poses);
      const auto d = proto::decode_frame(b, joints);
      ASSERT_TRUE(d) << proto::to_string(d.error);
      const proto::FrameView& v = d.frame;
      EXPECT_EQ(v.header().flags, h.flags);
      EXPECT_EQ(v.header().frame_index, h.frame_index);
      EXPECT_EQ(v.header().score_time, h.score_time);
      EXPECT_EQ(v.header().send_time_us, h.send_time_us);
      ASSERT_EQ(v.joint_count(), joints);
      ASSERT_EQ(v.dancer_count(), dancers);
      std::vector<Quat> all(joints);
      for (std::size_t i = 0; i < dancers; ++i) {
        EXPECT_EQ(v.dancer_index(i), o.poses[i].dancer);
        EXPECT_EQ(v.root(i), o.poses[i].root);
        v.rotations(i, all);
        for (std::size_t j = 0; j < joints; ++j) {
          ASSERT_LE(proto::rotation_angle_deg(all[j], o.rotations[i][j]), proto::kMaxQuatErrorDeg);
          ASSERT_EQ(v.rotation(i, j), all[j]);
        }
      }
      // The same bytes decode with "any joint count" too, and not with another count.
      EXPECT_TRUE(proto::decode_frame(b, proto::kAnyJointCount));
      EXPECT_EQ(proto::decode_frame(b, joints + 1).error, FrameError::joint_count_mismatch);
    }
  }
}

TEST(Frame, HeaderIsLittleEndianAtTheDocumentedOffsets) {
  const std::vector<Quat> rot(3, Quat{0, 0, 0, 1});
  const proto::DancerPose pose{9, {1.0f, -2.0f, 0.5f}, rot};
  const proto::FrameHeader h{0x0102, 0x03040506u, 1.0, 0x1112131415161718ull};
  const Bytes b = encode(h, 3, std::span(&pose, 1));
  const Bytes expected_header = {0xa5, 0x01, 0x02, 0x01, 0x06, 0x05, 0x04, 0x03,  //
                                 0,    0,    0,    0,    0,    0,    0xf0, 0x3f,  // 1.0
                                 0x18, 0x17, 0x16, 0x15, 0x14, 0x13, 0x12, 0x11,  //
                                 0x03, 0x00, 0x01, 0x00};
  EXPECT_EQ(Bytes(b.begin(), b.begin() + 28), expected_header);
  const Bytes expected_dancer = {9, 0, 0, 0x80, 0x3f, 0, 0, 0, 0xc0, 0, 0, 0, 0x3f};
  EXPECT_EQ(Bytes(b.begin() + 28, b.begin() + 41), expected_dancer);
  EXPECT_EQ(Bytes(b.begin() + 41, b.begin() + 47), (Bytes{0xff, 0xff, 0xfe, 0x7f, 0xff, 0x3f}));
}

TEST(Frame, FlagsAreReadAndSetInPlace) {
  const std::vector<Quat> rot(3, Quat{0, 0, 0, 1});
  const proto::DancerPose pose{0, {0.0f, 1.0f, 0.0f}, rot};
  Bytes b = encode({proto::kFlagPlaying, 7, 0.5, 1}, 3, std::span(&pose, 1));
  EXPECT_EQ(proto::frame_flags(b), proto::kFlagPlaying);
  proto::set_frame_flags(b, proto::kFlagPlaying | proto::kFlagDiscontinuity);
  const auto d = proto::decode_frame(b, 3);
  ASSERT_TRUE(d);
  EXPECT_EQ(d.frame.header().flags, proto::kFlagPlaying | proto::kFlagDiscontinuity);
  EXPECT_EQ(d.frame.header().frame_index, 7u) << "nothing else changed";
  Bytes shorter(b.begin(), b.begin() + 27);
  EXPECT_EQ(proto::frame_flags(shorter), 0u);
  proto::set_frame_flags(shorter, 0xffff);
  EXPECT_EQ(shorter, Bytes(b.begin(), b.begin() + 27));
}

TEST(Frame, EncodeWritesExactlyItsSizeAndNoMore) {
  proto::examples::Rng rng{12};
  const Owned o = random_poses(rng, 3, 51);
  const std::size_t size = proto::frame_size(3, 51);
  Bytes b(size + 64, 0xcd);
  const auto r = proto::encode_frame({}, 51, o.poses, b);
  ASSERT_TRUE(r);
  EXPECT_EQ(r.size, size);
  for (std::size_t i = size; i < b.size(); ++i) ASSERT_EQ(b[i], 0xcd) << i;
}

TEST(Frame, EncodeErrors) {
  proto::examples::Rng rng{13};
  Owned o = random_poses(rng, 2, 51);
  Bytes b(proto::frame_size(2, 51));
  const proto::FrameHeader h{};
  auto err = [&](const proto::FrameHeader& hh, std::size_t joints,
                 std::span<const proto::DancerPose> poses, std::span<std::uint8_t> out) {
    return proto::encode_frame(hh, joints, poses, out).error;
  };
  EXPECT_EQ(err(h, 51, o.poses, std::span(b).first(b.size() - 1)), FrameError::buffer_too_small);
  EXPECT_EQ(err(h, 51, o.poses, {}), FrameError::buffer_too_small);
  EXPECT_EQ(err(h, 0, o.poses, b), FrameError::bad_joint_count);
  EXPECT_EQ(err(h, 65536, o.poses, b), FrameError::bad_joint_count);
  EXPECT_EQ(err(h, 50, o.poses, b), FrameError::bad_rotation_count);
  proto::FrameHeader nan_time;
  nan_time.score_time = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(err(nan_time, 51, o.poses, b), FrameError::non_finite);
  proto::FrameHeader inf_time;
  inf_time.score_time = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(err(inf_time, 51, o.poses, b), FrameError::non_finite);

  auto poses = o.poses;
  poses[1].dancer = poses[0].dancer;
  EXPECT_EQ(err(h, 51, poses, b), FrameError::dancer_order);
  poses = o.poses;
  std::swap(poses[0], poses[1]);
  EXPECT_EQ(err(h, 51, poses, b), FrameError::dancer_order);
  poses = o.poses;
  poses[1].root[2] = std::numeric_limits<float>::infinity();
  EXPECT_EQ(err(h, 51, poses, b), FrameError::non_finite);
  poses = o.poses;
  o.rotations[1][50] = {0, 0, 0, 0};
  EXPECT_EQ(err(h, 51, poses, b), FrameError::bad_rotation);
  o.rotations[1][50] = {std::numeric_limits<float>::quiet_NaN(), 0, 0, 1};
  EXPECT_EQ(err(h, 51, poses, b), FrameError::bad_rotation);

  std::vector<proto::DancerPose> many(256, o.poses[0]);
  EXPECT_EQ(err(h, 51, many, b), FrameError::too_many_dancers);
}

TEST(Frame, ErrorNamesAreDistinct) {
  std::set<std::string> names;
  for (int e = 0; e <= static_cast<int>(FrameError::bad_rotation); ++e) {
    names.insert(std::string(proto::to_string(static_cast<FrameError>(e))));
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(FrameError::bad_rotation) + 1);
  EXPECT_FALSE(names.count("unknown"));
}

TEST(Frame, EveryTruncationIsRejected) {
  proto::examples::Rng rng{14};
  const Owned o = random_poses(rng, 2, 51);
  const Bytes b = encode({}, 51, o.poses);
  for (std::size_t n = 0; n < b.size(); ++n) {
    ASSERT_EQ(proto::decode_frame(std::span(b).first(n), 51).error, FrameError::truncated) << n;
    ASSERT_EQ(proto::decode_frame(std::span(b).first(n), proto::kAnyJointCount).error,
              FrameError::truncated)
        << n;
  }
  Bytes longer = b;
  longer.push_back(0);
  EXPECT_EQ(proto::decode_frame(longer, 51).error, FrameError::trailing_bytes);
}

// Every single-byte corruption of a valid frame either decodes (to sane values) or gives an
// error; none crashes. With ARABESQUE_SANITIZE this also proves no out-of-bounds read.
TEST(Frame, SingleByteCorruptions) {
  proto::examples::Rng rng{15};
  const Owned o = random_poses(rng, 3, 51);
  const Bytes good = encode({}, 51, o.poses);
  std::vector<Quat> rot(51);
  int rejected = 0;
  for (std::size_t i = 0; i < good.size(); ++i) {
    for (std::uint8_t delta : {std::uint8_t{1}, std::uint8_t{0x80}, std::uint8_t{0xff}}) {
      Bytes b = good;
      b[i] = static_cast<std::uint8_t>(b[i] ^ delta);
      const auto d = proto::decode_frame(b, 51);
      if (!d) {
        ++rejected;
        continue;
      }
      for (std::size_t k = 0; k < d.frame.dancer_count(); ++k) {
        for (float c : d.frame.root(k)) ASSERT_TRUE(std::isfinite(c));
        d.frame.rotations(k, rot);
        for (const Quat& q : rot) {
          const double n = std::sqrt(double{q[0]} * q[0] + double{q[1]} * q[1] +
                                     double{q[2]} * q[2] + double{q[3]} * q[3]);
          ASSERT_NEAR(n, 1.0, 1e-6);
        }
      }
    }
  }
  EXPECT_GT(rejected, 30);  // the header checks do reject
}

TEST(Frame, RandomBytesNeverCrash) {
  proto::examples::Rng rng{16};
  Bytes b;
  int ok = 0;
  for (int i = 0; i < 100000; ++i) {
    b.resize(rng.next() % 700);
    for (auto& c : b) c = static_cast<std::uint8_t>(rng.next());
    // Make most of them get past the first checks.
    if (b.size() > 1 && rng.uniform() < 0.8) {
      b[0] = proto::kFrameType;
      b[1] = proto::kProtocolVersion;
    }
    if (b.size() >= 28 && rng.uniform() < 0.5) {
      b[24] = static_cast<std::uint8_t>(1 + rng.next() % 4);
      b[25] = 0;
      b[26] = static_cast<std::uint8_t>(rng.next() % 4);
      b.resize(proto::frame_size(b[26], b[24]));
    }
    const auto d = proto::decode_frame(b, proto::kAnyJointCount);
    if (d) {
      ++ok;
      ASSERT_EQ(b.size(), proto::frame_size(d.frame.dancer_count(), d.frame.joint_count()));
      ASSERT_TRUE(std::isfinite(d.frame.header().score_time));
    }
  }
  EXPECT_GT(ok, 100);  // the generator does reach the success path
}

// ---- proto/vectors/ ----

struct Vector {
  std::string name;
  json spec;
  Bytes bin;
};

std::vector<Vector> load_vectors() {
  const json index = read_json(kVectors / "index.json");
  std::vector<Vector> out;
  for (const auto& n : index.at("frames")) {
    const std::string name = n.get<std::string>();
    out.push_back(
        {name, read_json(kVectors / (name + ".json")), read_bytes(kVectors / (name + ".bin"))});
  }
  return out;
}

Quat quat_of(const json& j) {
  return {j.at(0).get<float>(), j.at(1).get<float>(), j.at(2).get<float>(), j.at(3).get<float>()};
}

// Encodes a valid vector's JSON with this codec.
Bytes encode_spec(const json& spec) {
  const json& f = spec.at("frame");
  const std::size_t joints = spec.at("joint_count").get<std::size_t>();
  proto::FrameHeader h;
  h.flags = f.at("flags").get<std::uint16_t>();
  h.frame_index = f.at("frame_index").get<std::uint32_t>();
  h.score_time = f.at("score_time").get<double>();
  h.send_time_us = f.at("send_time_us").get<std::uint64_t>();
  std::vector<std::vector<Quat>> rotations;
  for (const auto& d : f.at("dancers")) {
    rotations.emplace_back();
    for (const auto& q : d.at("rotations")) rotations.back().push_back(quat_of(q));
  }
  std::vector<proto::DancerPose> poses;
  std::size_t i = 0;
  for (const auto& d : f.at("dancers")) {
    const auto& r = d.at("root");
    poses.push_back({d.at("index").get<std::uint8_t>(),
                     {r.at(0).get<float>(), r.at(1).get<float>(), r.at(2).get<float>()},
                     rotations[i++]});
  }
  return encode(h, joints, poses);
}

TEST(FrameVectors, IndexListsEveryFileAndCoversTheCases) {
  const auto vectors = load_vectors();
  std::set<std::string> listed;
  int valid = 0, invalid = 0;
  for (const auto& v : vectors) {
    listed.insert(v.name);
    if (v.spec.at("valid").get<bool>()) {
      ++valid;
    } else {
      ++invalid;
    }
  }
  for (const auto& e : std::filesystem::directory_iterator(kVectors)) {
    const auto p = e.path();
    if (p.extension() == ".bin") {
      EXPECT_TRUE(listed.count(p.stem().string())) << p;
    }
  }
  EXPECT_GE(valid, 10);
  EXPECT_GE(invalid, 10);
  for (const char* required : {"identity_1x51", "largest_x", "largest_y", "largest_z", "largest_w",
                               "q_vs_neg_q", "near_180", "eight_dancers_51", "extreme_roots",
                               "invalid_bad_magic", "invalid_truncated_body"}) {
    EXPECT_TRUE(listed.count(required)) << required;
  }
}

TEST(FrameVectors, ValidVectorsDecodeToTheirJson) {
  for (const auto& v : load_vectors()) {
    if (!v.spec.at("valid").get<bool>()) continue;
    SCOPED_TRACE(v.name);
    const json& f = v.spec.at("frame");
    const std::size_t joints = v.spec.at("joint_count").get<std::size_t>();
    const double tolerance = v.spec.at("max_error_deg").get<double>();
    EXPECT_LE(tolerance, 0.01);
    EXPECT_EQ(v.bin.size(), v.spec.at("size").get<std::size_t>());
    const auto d = proto::decode_frame(v.bin, joints);
    ASSERT_TRUE(d) << proto::to_string(d.error);
    const auto& view = d.frame;
    EXPECT_EQ(view.header().flags, f.at("flags").get<std::uint16_t>());
    EXPECT_EQ(view.header().frame_index, f.at("frame_index").get<std::uint32_t>());
    EXPECT_EQ(view.header().score_time, f.at("score_time").get<double>());
    EXPECT_EQ(view.header().send_time_us, f.at("send_time_us").get<std::uint64_t>());
    ASSERT_EQ(view.dancer_count(), f.at("dancers").size());
    for (std::size_t i = 0; i < view.dancer_count(); ++i) {
      const json& dj = f.at("dancers").at(i);
      EXPECT_EQ(view.dancer_index(i), dj.at("index").get<int>());
      const proto::Vec3 root = view.root(i);
      for (std::size_t k = 0; k < 3; ++k) {
        const float expected = dj.at("root").at(k).get<float>();
        EXPECT_EQ(std::memcmp(&root[k], &expected, sizeof(float)), 0);  // bit-exact, -0 too
      }
      ASSERT_EQ(dj.at("rotations").size(), joints);
      for (std::size_t j = 0; j < joints; ++j) {
        const Quat expected = quat_of(dj.at("rotations").at(j));
        ASSERT_LE(proto::rotation_angle_deg(view.rotation(i, j), expected), tolerance)
            << "dancer " << i << " joint " << j;
      }
    }
  }
}

TEST(FrameVectors, ReencodingTheJsonGivesTheSameBytes) {
  for (const auto& v : load_vectors()) {
    if (!v.spec.at("valid").get<bool>()) continue;
    SCOPED_TRACE(v.name);
    EXPECT_EQ(encode_spec(v.spec), v.bin);
  }
}

TEST(FrameVectors, InvalidVectorsAreRejectedWithTheirError) {
  std::map<std::string, Bytes> bins;
  const auto vectors = load_vectors();
  for (const auto& v : vectors) bins[v.name] = v.bin;
  for (const auto& v : vectors) {
    if (v.spec.at("valid").get<bool>()) continue;
    SCOPED_TRACE(v.name);
    const auto d = proto::decode_frame(v.bin, v.spec.at("joint_count").get<std::size_t>());
    EXPECT_EQ(proto::to_string(d.error), v.spec.at("error").get<std::string>());
    // Re-derive the bytes from the base vector and the edit.
    Bytes b = bins.at(v.spec.at("derived_from").get<std::string>());
    const json& e = v.spec.at("edit");
    if (e.contains("truncate")) b.resize(e.at("truncate").get<std::size_t>());
    if (e.contains("set")) {
      for (const auto& s : e.at("set"))
        b.at(s.at(0).get<std::size_t>()) = s.at(1).get<std::uint8_t>();
    }
    if (e.contains("append")) {
      for (const auto& a : e.at("append")) b.push_back(a.get<std::uint8_t>());
    }
    EXPECT_EQ(b, v.bin);
    EXPECT_EQ(v.bin.size(), v.spec.at("size").get<std::size_t>());
  }
}

TEST(FrameVectors, NegatedRotationsHaveIdenticalBytes) {
  const Bytes b = read_bytes(kVectors / "q_vs_neg_q.bin");
  ASSERT_EQ(b.size(), proto::frame_size(2, 51));
  const std::size_t record = 13 + 51 * 6;
  const auto first = b.begin() + 28 + 13;
  EXPECT_TRUE(std::equal(first, first + 51 * 6, first + record));
}

}  // namespace
