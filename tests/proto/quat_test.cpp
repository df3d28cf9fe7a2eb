// proto/quat.hpp: smallest-three packing of one rotation.
#include "proto/quat.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include "proto/frame.hpp"
#include "proto/tools/examples.hpp"
#include "tests/proto/quat_reference.hpp"

namespace {

using proto::Quat;
using Packed = std::array<std::uint8_t, proto::kPackedQuatSize>;

Packed pack(const Quat& q) {
  Packed p{};
  EXPECT_TRUE(proto::pack_quat(q, p));
  return p;
}

Quat unpack(const Packed& p) {
  Quat q{9, 9, 9, 9};
  EXPECT_TRUE(proto::unpack_quat(p, q));
  return q;
}

std::uint64_t bits(const Packed& p) {
  std::uint64_t b = 0;
  for (std::size_t i = 0; i < p.size(); ++i) b |= std::uint64_t{p[i]} << (8 * i);
  return b;
}

double norm(const Quat& q) {
  double s = 0;
  for (float c : q) s += double{c} * c;
  return std::sqrt(s);
}

int largest_index(const Quat& q) {
  int l = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::fabs(q[i]) > std::fabs(q[l])) l = i;
  }
  return l;
}

TEST(Quat, AngleHelperMeasuresRotations) {
  const float h = std::sqrt(0.5f);
  EXPECT_NEAR(proto::rotation_angle_deg({0, 0, 0, 1}, {h, 0, 0, h}), 90.0, 1e-5);
  EXPECT_NEAR(proto::rotation_angle_deg({0, 0, 0, 1}, {1, 0, 0, 0}), 180.0, 1e-9);
  EXPECT_NEAR(proto::rotation_angle_deg({h, 0, 0, h}, {-h, 0, 0, -h}), 0.0, 1e-9);
  EXPECT_NEAR(proto::rotation_angle_deg({0, 0, 0, 2}, {0, 0, 0, 1}), 0.0, 1e-12);
  // Small angles are measured accurately (acos would lose them).
  const double a = 1e-4 * 3.14159265358979 / 180.0;  // 1e-4 degrees
  const Quat small{static_cast<float>(std::sin(a / 2)), 0, 0, static_cast<float>(std::cos(a / 2))};
  EXPECT_NEAR(proto::rotation_angle_deg({0, 0, 0, 1}, small), 1e-4, 1e-6);
}

TEST(Quat, IdentityIsExactAndHasKnownBytes) {
  const Packed p = pack({0, 0, 0, 1});
  // w largest (3), x = y = z = code 16383.
  EXPECT_EQ(bits(p), 3u | (16383ull << 2) | (16383ull << 17) | (16383ull << 32));
  EXPECT_EQ(p, (Packed{0xff, 0xff, 0xfe, 0x7f, 0xff, 0x3f}));
  const Quat q = unpack(p);
  EXPECT_EQ(q, (Quat{0, 0, 0, 1}));
  EXPECT_EQ(unpack(pack({0, 0, 0, -1})), (Quat{0, 0, 0, 1}));
}

TEST(Quat, UnitAxesAndHalfTurnsAreExact) {
  for (int axis = 0; axis < 4; ++axis) {
    for (float sign : {1.0f, -1.0f}) {
      Quat q{0, 0, 0, 0};
      q[axis] = sign;
      const Packed p = pack(q);
      EXPECT_EQ(bits(p) & 3u, static_cast<unsigned>(axis));
      Quat expected{0, 0, 0, 0};
      expected[axis] = 1;
      EXPECT_EQ(unpack(p), expected);
    }
  }
}

TEST(Quat, LargestComponentIndexAndSign) {
  proto::examples::Rng rng{1};
  int seen[4] = {0, 0, 0, 0};
  for (int i = 0; i < 20000; ++i) {
    const Quat q = rng.quat();
    const int l = largest_index(q);
    const Packed p = pack(q);
    ASSERT_EQ(static_cast<int>(bits(p) & 3u), l);
    const Quat u = unpack(p);
    EXPECT_GT(u[l], 0.0f);  // the dropped component is positive
    ++seen[l];
  }
  for (int s : seen) EXPECT_GT(s, 4000);  // all four cases exercised
}

TEST(Quat, TiesGoToTheLowestIndex) {
  EXPECT_EQ(bits(pack({0.5f, 0.5f, 0.5f, 0.5f})) & 3u, 0u);
  EXPECT_EQ(bits(pack({0.5f, -0.5f, 0.5f, -0.5f})) & 3u, 0u);
  EXPECT_EQ(bits(pack({0, 0.5f, 0.5f, 0.5f})) & 3u, 1u);
  const float h = std::sqrt(0.5f);
  EXPECT_EQ(bits(pack({0, 0, -h, h})) & 3u, 2u);
}

TEST(Quat, NegatedQuaternionGivesTheSameBytes) {
  proto::examples::Rng rng{2};
  for (int i = 0; i < 20000; ++i) {
    const Quat q = rng.quat();
    ASSERT_EQ(pack(q), pack({-q[0], -q[1], -q[2], -q[3]}));
  }
}

// The promise: <= 0.01 degrees; the proven bound: kMaxQuatErrorDeg. Over 1e5 uniform rotations.
TEST(Quat, MaxErrorOverRandomRotations) {
  static_assert(proto::kMaxQuatErrorDeg < 0.01);
  proto::examples::Rng rng{3};
  double max_err = 0.0, max_norm_err = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const Quat q = rng.quat();
    const Quat u = unpack(pack(q));
    max_err = std::fmax(max_err, proto::rotation_angle_deg(q, u));
    max_norm_err = std::fmax(max_norm_err, std::fabs(norm(u) - 1.0));
  }
  std::cout << "max error over 1e5 random rotations: " << max_err << " deg\n";
  RecordProperty("max_error_deg", std::to_string(max_err));
  EXPECT_LE(max_err, proto::kMaxQuatErrorDeg);
  EXPECT_GT(max_err, 0.002);  // the quantization is really there (a test that can fail)
  EXPECT_LT(max_norm_err, 1e-6);
}

// The worst case of the bound is where the dropped component is smallest (all four near 0.5)
// and the three rounding errors add up along the quaternion: sample around there densely.
TEST(Quat, MaxErrorNearTheWorstCase) {
  proto::examples::Rng rng{4};
  double max_err = 0.0;
  for (int i = 0; i < 100000; ++i) {
    Quat q{};
    for (float& c : q) c = static_cast<float>(0.5 + (rng.uniform() - 0.5) * 1e-3);
    q[static_cast<std::size_t>(rng.next() % 4)] *= rng.uniform() < 0.5 ? -1.0f : 1.0f;
    max_err = std::fmax(max_err, proto::rotation_angle_deg(q, unpack(pack(q))));
  }
  std::cout << "max error near (0.5, 0.5, 0.5, 0.5): " << max_err << " deg\n";
  EXPECT_LE(max_err, proto::kMaxQuatErrorDeg);
  EXPECT_GT(max_err, 0.6 * proto::kMaxQuatErrorDeg);  // the bound is close to tight
}

TEST(Quat, NearHalfTurns) {
  // w near 0 of either sign: the rotation (not the sign of w) must survive.
  proto::examples::Rng rng{5};
  for (int i = 0; i < 20000; ++i) {
    Quat q = rng.quat();
    q[3] = static_cast<float>((rng.uniform() - 0.5) * 2e-4);
    const Quat u = unpack(pack(q));
    ASSERT_LE(proto::rotation_angle_deg(q, u), proto::kMaxQuatErrorDeg);
  }
}

TEST(Quat, NormalizesItsInput) {
  proto::examples::Rng rng{6};
  for (int i = 0; i < 5000; ++i) {
    const Quat q = rng.quat();
    const Packed p = pack(q);
    // Powers of two scale exactly: the same bytes.
    for (float s : {0x1p-100f, 0x1p-10f, 4.0f, 0x1p100f}) {
      ASSERT_EQ(pack({q[0] * s, q[1] * s, q[2] * s, q[3] * s}), p);
    }
    // Other scales: the same rotation within the bound.
    const float s = static_cast<float>(1e-3 + rng.uniform() * 1e3);
    const Quat u = unpack(pack({q[0] * s, q[1] * s, q[2] * s, q[3] * s}));
    ASSERT_LE(proto::rotation_angle_deg(q, u), proto::kMaxQuatErrorDeg);
  }
  // Huge components whose squares overflow float and even the sum in float.
  const float big = std::numeric_limits<float>::max();
  EXPECT_EQ(unpack(pack({big, 0, 0, big})), unpack(pack({1, 0, 0, 1})));
  const float tiny = std::numeric_limits<float>::denorm_min();
  EXPECT_EQ(unpack(pack({0, tiny, 0, 0})), (Quat{0, 1, 0, 0}));
}

TEST(Quat, DegenerateInputsAreRefusedAndWriteTheIdentity) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const Packed identity = pack({0, 0, 0, 1});
  for (const Quat& q : {Quat{0, 0, 0, 0}, Quat{-0.0f, 0, 0, 0}, Quat{nan, 0, 0, 1},
                        Quat{0, inf, 0, 1}, Quat{0, 0, -inf, 0}, Quat{nan, nan, nan, nan}}) {
    Packed p{1, 2, 3, 4, 5, 6};
    EXPECT_FALSE(proto::pack_quat(q, p));
    EXPECT_EQ(p, identity);
  }
}

TEST(Quat, ReservedBitIsRejectedAndLeavesTheOutputAlone) {
  Packed p = pack({0, 0, 0, 1});
  p[5] |= 0x80;
  Quat q{7, 7, 7, 7};
  EXPECT_FALSE(proto::unpack_quat(p, q));
  EXPECT_EQ(q, (Quat{7, 7, 7, 7}));
}

TEST(Quat, AnyBitPatternDecodesToAUnitQuaternion) {
  // Boundary codes in every slot, every largest index...
  const std::uint64_t codes[] = {0, 1, 16382, 16383, 16384, 32765, 32766, 32767};
  for (std::uint64_t l = 0; l < 4; ++l) {
    for (std::uint64_t a : codes) {
      for (std::uint64_t b : codes) {
        for (std::uint64_t c : codes) {
          const std::uint64_t v = l | (a << 2) | (b << 17) | (c << 32);
          Packed p{};
          for (std::size_t i = 0; i < 6; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
          const Quat q = unpack(p);
          ASSERT_NEAR(norm(q), 1.0, 1e-6) << v;
          ASSERT_GE(q[l], 0.0f);
        }
      }
    }
  }
  // ...and random patterns.
  proto::examples::Rng rng{7};
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t v = rng.next() & ((std::uint64_t{1} << 47) - 1);
    Packed p{};
    for (std::size_t k = 0; k < 6; ++k) p[k] = static_cast<std::uint8_t>(v >> (8 * k));
    const Quat q = unpack(p);
    for (float c : q) ASSERT_TRUE(std::isfinite(c));
    ASSERT_NEAR(norm(q), 1.0, 1e-6);
  }
}

TEST(Quat, RepackingADecodedQuaternionIsStable) {
  // Decode -> encode gives the same bytes unless two components tie for the largest: the server
  // may re-send what it received without drift.
  proto::examples::Rng rng{8};
  int checked = 0;
  for (int i = 0; i < 20000; ++i) {
    const Packed p = pack(rng.quat());
    const Quat u = unpack(p);
    std::array<float, 4> mags{};
    for (int k = 0; k < 4; ++k) mags[k] = std::fabs(u[k]);
    std::sort(mags.begin(), mags.end());
    if (mags[3] - mags[2] < 1e-4f) continue;
    ASSERT_EQ(pack(u), p);
    ++checked;
  }
  EXPECT_GT(checked, 19000);
}

// ---- pack_quat gives the bytes of the defining algorithm (tests/proto/quat_reference.hpp) ----

// Both packers' bytes and results for q; the packer must write all six bytes.
void expect_same_bytes(const Quat& q) {
  Packed fast{0xAA, 0xAA, 0xAA, 0xAA, 0xAA, 0xAA}, ref{0x55, 0x55, 0x55, 0x55, 0x55, 0x55};
  const bool ok_fast = proto::pack_quat(q, fast);
  const bool ok_ref = proto::reference::pack_quat(q, ref);
  ASSERT_EQ(ok_fast, ok_ref) << q[0] << " " << q[1] << " " << q[2] << " " << q[3];
  ASSERT_EQ(fast, ref) << std::hexfloat << q[0] << " " << q[1] << " " << q[2] << " " << q[3];
}

// Every rotation of every frame vector (their JSON inputs, as the vectors were made from them),
// and the rotation's six bytes in the vector's .bin.
TEST(QuatIdentity, FrameVectorsGiveTheirBytes) {
  namespace fs = std::filesystem;
  const fs::path dir = "proto/vectors";
  std::ifstream index_file(dir / "index.json");
  ASSERT_TRUE(index_file) << "tests run from the repository root";
  const auto index = nlohmann::json::parse(index_file);
  std::size_t checked = 0;
  for (const auto& n : index.at("frames")) {
    const std::string name = n.get<std::string>();
    std::ifstream jf(dir / (name + ".json"));
    const auto spec = nlohmann::json::parse(jf);
    if (!spec.at("valid").get<bool>()) continue;
    std::ifstream bf(dir / (name + ".bin"), std::ios::binary);
    const std::vector<std::uint8_t> bin((std::istreambuf_iterator<char>(bf)),
                                        std::istreambuf_iterator<char>());
    const std::size_t joints = spec.at("joint_count").get<std::size_t>();
    std::size_t d = 0;
    for (const auto& dancer : spec.at("frame").at("dancers")) {
      std::size_t j = 0;
      for (const auto& r : dancer.at("rotations")) {
        const Quat q{r.at(0).get<float>(), r.at(1).get<float>(), r.at(2).get<float>(),
                     r.at(3).get<float>()};
        expect_same_bytes(q);
        const std::size_t at = proto::kFrameHeaderSize +
                               d * (proto::kDancerHeaderSize + joints * proto::kPackedQuatSize) +
                               proto::kDancerHeaderSize + j * proto::kPackedQuatSize;
        ASSERT_LE(at + proto::kPackedQuatSize, bin.size()) << name;
        const Packed expected{bin[at], bin[at + 1], bin[at + 2], bin[at + 3], bin[at + 4],
                              bin[at + 5]};
        EXPECT_EQ(pack(q), expected) << name << " dancer " << d << " joint " << j;
        ++j;
        ++checked;
      }
      ++d;
    }
  }
  EXPECT_GT(checked, 1000u);
}

// One million uniform unit rotations, each also negated, scaled and rounded to few bits.
TEST(QuatIdentity, MillionRandomRotations) {
  proto::examples::Rng rng{18};
  for (int i = 0; i < 1000000; ++i) {
    const Quat q = rng.quat();
    expect_same_bytes(q);
    expect_same_bytes({-q[0], -q[1], -q[2], -q[3]});
    if (i % 8 == 0) {
      // non-unit inputs (the packer normalizes) and coarse components (exact ties, exact codes)
      const float s = std::ldexp(1.0f, static_cast<int>(rng.next() % 200) - 100) * 1.37f;
      expect_same_bytes({q[0] * s, q[1] * s, q[2] * s, q[3] * s});
      Quat c{};
      for (int k = 0; k < 4; ++k) c[k] = std::round(q[k] * 64.0f) / 64.0f;
      expect_same_bytes(c);
    }
    if (::testing::Test::HasFatalFailure()) return;
  }
}

// The edges: signed zeros, exact ties for the largest (two, three, four ways), near-equal
// largest components one float step apart, the quantization range's ends and its half-steps,
// denormals and huge magnitudes, and the refused inputs.
TEST(QuatIdentity, EdgeCases) {
  const float h = std::sqrt(0.5f);
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float tiny = std::numeric_limits<float>::denorm_min();
  const float big = std::numeric_limits<float>::max();
  std::vector<float> values = {0.0f, -0.0f, 0.5f, -0.5f, h, -h, 1.0f, -1.0f, tiny, -tiny,
                               big, -big, 1e-20f, 0.25f, 0.75f, std::nextafter(h, 1.0f),
                               std::nextafter(h, 0.0f), std::nextafter(0.5f, 1.0f),
                               std::nextafter(0.5f, 0.0f), inf, -inf, nan};
  // components whose scaled value lands next to a half code step (the rounding's ties)
  for (int code : {0, 1, 2, 16382, 16383, 16384, 32765, 32766}) {
    const double x = (static_cast<double>(code) - 16383.0 + 0.5) /
                     (16383.0 * 1.4142135623730950488);
    float f = std::nextafter(static_cast<float>(x), -1.0f);
    for (int k = 0; k < 3; ++k, f = std::nextafter(f, 1.0f)) values.push_back(f);
  }
  std::size_t n = 0;
  for (float a : values)
    for (float b : values)
      for (float c : values)
        for (float d : {0.0f, -0.0f, 0.5f, h, -h, 1.0f, std::nextafter(h, 1.0f), tiny, nan}) {
          // every placement of the fourth value
          expect_same_bytes({a, b, c, d});
          expect_same_bytes({d, a, b, c});
          expect_same_bytes({a, d, b, c});
          expect_same_bytes({a, b, d, c});
          n += 4;
          if (::testing::Test::HasFatalFailure()) return;
        }
  EXPECT_GT(n, 100000u);
  // near-equal largest components: one to four float steps apart, every pair of places
  proto::examples::Rng rng{19};
  for (int i = 0; i < 100000; ++i) {
    Quat q = rng.quat();
    const int x = static_cast<int>(rng.next() % 4);
    const int y = (x + 1 + static_cast<int>(rng.next() % 3)) % 4;
    float m = std::max(std::fabs(q[x]), std::fabs(q[y]));
    for (int s = static_cast<int>(rng.next() % 5); s > 0; --s) m = std::nextafter(m, 0.0f);
    q[x] = std::copysign(std::max(std::fabs(q[x]), std::fabs(q[y])), q[x]);
    q[y] = std::copysign(m, (rng.next() & 1) ? 1.0f : -1.0f);
    expect_same_bytes(q);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

}  // namespace

