// proto::pack_quats: the bytes and results of pack_quat on every rotation of a span, on each of
// its paths (the baseline-instruction lanes, the AVX2 lanes, one by one), for the frame vectors,
// a large random set with refused rotations mixed in, the edge cases, every span length near the
// block size, and the refused output sizes.
#include <array>
#include <cmath>
#include <cstdint>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "proto/quat.hpp"
#include "proto/tools/examples.hpp"

namespace {

using proto::Quat;
using proto::detail::PackPath;

constexpr std::array<PackPath, 4> kPaths = {PackPath::best, PackPath::one_by_one,
                                            PackPath::portable_lanes, PackPath::avx2_lanes};

const char* name(PackPath p) {
  switch (p) {
    case PackPath::best:
      return "best";
    case PackPath::one_by_one:
      return "one_by_one";
    case PackPath::portable_lanes:
      return "portable_lanes";
    case PackPath::avx2_lanes:
      return "avx2_lanes";
  }
  return "?";
}

// qs through pack_quats along `path` against pack_quat rotation by rotation: the same result and
// the same bytes, every byte written (the output starts filled with a value pack_quat's bytes
// are compared against, not trusted).
void expect_same_as_pack_quat(PackPath path, const std::vector<Quat>& qs) {
  std::vector<std::uint8_t> expected(qs.size() * proto::kPackedQuatSize);
  bool expected_ok = true;
  for (std::size_t i = 0; i < qs.size(); ++i) {
    expected_ok &= proto::pack_quat(
        qs[i], std::span<std::uint8_t, proto::kPackedQuatSize>(
                   expected.data() + i * proto::kPackedQuatSize, proto::kPackedQuatSize));
  }
  for (std::uint8_t fill : {std::uint8_t{0x00}, std::uint8_t{0xFF}}) {
    std::vector<std::uint8_t> got(expected.size(), fill);
    const bool ok = proto::detail::pack_quats_with(path, qs, got);
    ASSERT_EQ(ok, expected_ok) << name(path) << ", " << qs.size() << " rotations";
    for (std::size_t i = 0; i < qs.size(); ++i) {
      for (std::size_t b = 0; b < proto::kPackedQuatSize; ++b) {
        const std::size_t at = i * proto::kPackedQuatSize + b;
        ASSERT_EQ(got[at], expected[at])
            << name(path) << ": rotation " << i << " of " << qs.size() << " (" << std::hexfloat
            << qs[i][0] << " " << qs[i][1] << " " << qs[i][2] << " " << qs[i][3] << "), byte "
            << b;
      }
    }
  }
}

// qs cut into consecutive spans of every length in [1, max_len], cycling, for every path.
void expect_same_in_spans(const std::vector<Quat>& qs, std::size_t max_len) {
  for (PackPath path : kPaths) {
    if (!proto::detail::pack_path_available(path)) {
      std::cout << "[ note ] path " << name(path) << " not available on this processor\n";
      continue;
    }
    std::size_t len = 1;
    for (std::size_t at = 0; at < qs.size(); at += len, len = len % max_len + 1) {
      const std::size_t end = std::min(qs.size(), at + len);
      expect_same_as_pack_quat(path, std::vector<Quat>(qs.begin() + at, qs.begin() + end));
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

TEST(PackQuats, TheLanePathsAreBuiltHere) {
  // the portable lanes exist on x86-64 builds with GCC; the test of identity below is only as
  // strong as the paths it runs (clang builds, the sanitizer and fuzz builds, pack one at a
  // time: proto/pack_quats.cpp)
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  EXPECT_TRUE(proto::detail::pack_path_available(PackPath::portable_lanes));
#endif
  EXPECT_TRUE(proto::detail::pack_path_available(PackPath::one_by_one));
}

TEST(PackQuats, FrameVectorsGivePackQuatsBytes) {
  namespace fs = std::filesystem;
  const fs::path dir = "proto/vectors";
  std::ifstream index_file(dir / "index.json");
  ASSERT_TRUE(index_file) << "tests run from the repository root";
  const auto index = nlohmann::json::parse(index_file);
  std::size_t checked = 0;
  for (const auto& n : index.at("frames")) {
    std::ifstream jf(dir / (n.get<std::string>() + ".json"));
    const auto spec = nlohmann::json::parse(jf);
    if (!spec.at("valid").get<bool>()) continue;
    for (const auto& dancer : spec.at("frame").at("dancers")) {
      std::vector<Quat> qs;
      for (const auto& r : dancer.at("rotations")) {
        qs.push_back({r.at(0).get<float>(), r.at(1).get<float>(), r.at(2).get<float>(),
                      r.at(3).get<float>()});
      }
      for (PackPath path : kPaths) {
        if (proto::detail::pack_path_available(path)) expect_same_as_pack_quat(path, qs);
      }
      checked += qs.size();
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
  EXPECT_GT(checked, 1000u);
}

// A million rotations: uniform unit ones, negated, scaled over 200 binades, rounded to coarse
// steps (exact ties), and about one in 500 refused (NaN, infinite, zero) at a random place.
TEST(PackQuats, MillionRandomRotationsInSpansOfEveryLength) {
  proto::examples::Rng rng{1818};
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Quat> qs;
  qs.reserve(1000000);
  while (qs.size() < 1000000) {
    Quat q = rng.quat();
    switch (rng.next() % 8) {
      case 0:
        q = {-q[0], -q[1], -q[2], -q[3]};
        break;
      case 1: {
        const float s = std::ldexp(1.0f, static_cast<int>(rng.next() % 200) - 100) * 1.37f;
        q = {q[0] * s, q[1] * s, q[2] * s, q[3] * s};
        break;
      }
      case 2:
        for (float& c : q) c = std::round(c * 64.0f) / 64.0f;
        break;
      default:
        break;
    }
    if (rng.next() % 500 == 0) {
      const float bad[] = {nan, inf, -inf};
      if (rng.next() % 4 == 0) {
        q = {0.0f, -0.0f, 0.0f, 0.0f};
      } else {
        q[rng.next() % 4] = bad[rng.next() % 3];
      }
    }
    qs.push_back(q);
  }
  expect_same_in_spans(qs, 67);
}

// Signed zeros, ties for the largest, the quantization range's ends and half-steps, denormals,
// huge magnitudes and the refused values, in every place of a rotation.
TEST(PackQuats, EdgeCases) {
  const float h = std::sqrt(0.5f);
  const float tiny = std::numeric_limits<float>::denorm_min();
  const float big = std::numeric_limits<float>::max();
  std::vector<float> values = {0.0f, -0.0f, 0.5f, -0.5f, h, -h, 1.0f, -1.0f, tiny, -tiny, big,
                               -big, 1e-20f, std::nextafter(h, 1.0f), std::nextafter(h, 0.0f),
                               std::numeric_limits<float>::infinity(),
                               std::numeric_limits<float>::quiet_NaN()};
  for (int code : {0, 1, 16382, 16383, 16384, 32765, 32766}) {
    const double x = (static_cast<double>(code) - 16383.0 + 0.5) /
                     (16383.0 * 1.4142135623730950488);
    float f = std::nextafter(static_cast<float>(x), -1.0f);
    for (int k = 0; k < 3; ++k, f = std::nextafter(f, 1.0f)) values.push_back(f);
  }
  std::vector<Quat> qs;
  for (float a : values)
    for (float b : values)
      for (float c : values)
        for (float d : {0.0f, -0.5f, h, 1.0f, tiny}) {
          qs.push_back({a, b, c, d});
          qs.push_back({d, a, b, c});
        }
  EXPECT_GT(qs.size(), 100000u);
  expect_same_in_spans(qs, 13);
}

TEST(PackQuats, TooSmallAnOutputIsRefusedAndLeftAlone) {
  proto::examples::Rng rng{7};
  std::vector<Quat> qs(9);
  for (auto& q : qs) q = rng.quat();
  for (PackPath path : kPaths) {
    if (!proto::detail::pack_path_available(path)) continue;
    std::vector<std::uint8_t> out(qs.size() * proto::kPackedQuatSize - 1, 0x5A);
    EXPECT_FALSE(proto::detail::pack_quats_with(path, qs, out)) << name(path);
    for (std::uint8_t b : out) ASSERT_EQ(b, 0x5A) << name(path);
  }
  std::vector<std::uint8_t> none;
  EXPECT_TRUE(proto::pack_quats({}, none));  // nothing to pack fits in nothing
}

}  // namespace
