// proto/quat.hpp: smallest-three packing of one rotation.
#include "proto/quat.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>

#include <gtest/gtest.h>

#include "proto/tools/examples.hpp"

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

}  // namespace
