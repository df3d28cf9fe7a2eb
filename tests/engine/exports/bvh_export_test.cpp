#include "engine/exports/bvh_export.hpp"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/constants.hpp>

#include "engine/exports/bvh_import.hpp"
#include "tests/engine/exports/export_fixtures.hpp"

namespace engine::exports {
namespace {

using skeleton::JointId;
using skeleton::kJointCount;

// The angle of the rotation between a and b, degrees (atan2 form: accurate near 0).
double angle_deg(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat d = glm::inverse(glm::normalize(a)) * glm::normalize(b);
  const double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return 2.0 * std::atan2(v, std::abs(d.w)) * 180.0 / glm::pi<double>();
}

glm::dquat to_d(const glm::quat& q) { return glm::dquat(q.w, q.x, q.y, q.z); }

BvhFile read_ok(const std::string& text) {
  auto r = read_bvh(text);
  EXPECT_TRUE(r.file) << r.error;
  return r.file ? *r.file : BvhFile{};
}

// Written and read back, every joint of every frame of every dancer of every score reproduces
// Motion::sample within 0.01 degrees, and the root within 0.01 mm.
TEST(BvhExport, RoundTripReproducesThePoses) {
  const auto scores = testing::all_scores();
  ASSERT_GE(scores.size(), 2u);
  double worst = 0.0;
  for (const auto& s : scores) {
    for (std::size_t d = 0; d < s->motion.dancer_count(); ++d) {
      BvhOptions o;
      o.dancer = d;
      o.fps = 30.0;
      const BvhFile b = read_ok(export_bvh(s->motion, o));
      ASSERT_EQ(b.joints.size(), kJointCount);
      ASSERT_GT(b.frames.size(), 1u);
      std::array<glm::quat, kJointCount> local{};
      for (std::size_t f = 0; f < b.frames.size(); ++f) {
        glm::vec3 root;
        s->motion.sample(d, static_cast<double>(f) / 30.0, {}, local, root);
        for (std::size_t i = 0; i < b.joints.size(); ++i) {
          const auto id = skeleton::from_name(b.joints[i].name);
          ASSERT_TRUE(id);
          const double a = angle_deg(local_rotation(b, f, i), to_d(local[skeleton::index(*id)]));
          worst = std::max(worst, a);
          ASSERT_LT(a, 0.01) << s->file << " dancer " << d << " frame " << f << " "
                             << b.joints[i].name;
        }
        const glm::dvec3 p = local_position(b, f, 0);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(p[c], root[c], 1e-5);
      }
    }
  }
  RecordProperty("worst_angle_deg", std::to_string(worst));
}

TEST(BvhExport, ChannelOrderIsTheDocumentedOne) {
  const auto c = testing::compile_file("tests/engine/exports/data/solo.bmn");
  ASSERT_TRUE(c);
  const std::string text = export_bvh(c->motion);
  EXPECT_NE(text.find("ROOT hips\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"), std::string::npos);
  EXPECT_NE(text.find("\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"),
            std::string::npos);
  const BvhFile b = read_ok(text);
  using C = BvhChannel;
  const std::vector<C> root{C::Xposition, C::Yposition, C::Zposition,
                            C::Zrotation, C::Xrotation, C::Yrotation};
  const std::vector<C> joint{C::Zrotation, C::Xrotation, C::Yrotation};
  ASSERT_FALSE(b.joints.empty());
  EXPECT_EQ(b.joints[0].channels, root);
  for (std::size_t i = 1; i < b.joints.size(); ++i) EXPECT_EQ(b.joints[i].channels, joint);
  EXPECT_EQ(b.channel_count, 6 + 3 * (kJointCount - 1));
}

TEST(BvhExport, HierarchyIsTheSkeleton) {
  const auto c = testing::compile_file("tests/engine/exports/data/duet.bmn");
  ASSERT_TRUE(c);
  const skeleton::Skeleton& sk = c->motion.skeleton();
  for (double units : {1.0, 100.0}) {
    BvhOptions o;
    o.units_per_metre = units;
    const BvhFile b = read_ok(export_bvh(c->motion, o));
    ASSERT_EQ(b.joints.size(), kJointCount);
    EXPECT_EQ(b.joints[0].name, "hips");
    EXPECT_EQ(b.joints[0].parent, -1);
    std::array<bool, kJointCount> has_child{};
    for (std::size_t j = 1; j < kJointCount; ++j)
      has_child[static_cast<std::size_t>(skeleton::parent(static_cast<JointId>(j)))] = true;
    for (std::size_t i = 0; i < b.joints.size(); ++i) {
      const BvhJoint& bj = b.joints[i];
      const auto id = skeleton::from_name(bj.name);
      ASSERT_TRUE(id) << bj.name;
      const std::size_t j = skeleton::index(*id);
      const auto p = skeleton::parent(*id);
      if (p == skeleton::kNoParent) {
        EXPECT_EQ(bj.parent, -1);
      } else {
        ASSERT_GE(bj.parent, 0);
        EXPECT_EQ(b.joints[static_cast<std::size_t>(bj.parent)].name,
                  skeleton::name(static_cast<JointId>(p)));
      }
      // the root's OFFSET is zero (bvh_export.hpp: readers then agree on its position channels)
      const glm::vec3 offset = j == 0 ? glm::vec3(0.0f) : sk.offset[j];
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(bj.offset[k], offset[k] * units, 1e-6 * units);
      EXPECT_EQ(bj.end_site.has_value(), !has_child[j]) << bj.name;
      if (bj.end_site) {
        for (int k = 0; k < 3; ++k)
          EXPECT_NEAR((*bj.end_site)[k], sk.tip[j][k] * units, 1e-6 * units);
      }
    }
    // root positions in the same units
    glm::vec3 root;
    std::array<glm::quat, kJointCount> local{};
    c->motion.sample(0, 0.0, {}, local, root);
    EXPECT_NEAR(local_position(b, 0, 0).y, root.y * units, 1e-5 * units);
  }
}

TEST(BvhExport, FramesCoverTheMotion) {
  const auto c = testing::compile_file("tests/engine/exports/data/duet.bmn");
  ASSERT_TRUE(c);
  for (double fps : {24.0, 30.0, 60.0}) {
    BvhOptions o;
    o.fps = fps;
    const BvhFile b = read_ok(export_bvh(c->motion, o));
    EXPECT_NEAR(b.frame_time, 1.0 / fps, 1e-9);
    const double duration = c->motion.duration();
    EXPECT_GE((static_cast<double>(b.frames.size()) - 1) / fps, duration - 1e-9);
    EXPECT_LT((static_cast<double>(b.frames.size()) - 2) / fps, duration);
  }
}

TEST(BvhEuler, ComposesBackExactlyIncludingTheGimbal) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<glm::dquat> qs;
  for (int i = 0; i < 2000; ++i)
    qs.push_back(glm::normalize(glm::dquat(n(rng), n(rng), n(rng), n(rng))));
  const double h = glm::half_pi<double>();
  for (double x : {h, -h, h - 1e-7, -h + 1e-9})
    for (double z : {0.0, 0.7, -2.5})
      for (double y : {0.0, 1.1, 3.0})
        qs.push_back(glm::angleAxis(z, glm::dvec3(0, 0, 1)) *
                     glm::angleAxis(x, glm::dvec3(1, 0, 0)) *
                     glm::angleAxis(y, glm::dvec3(0, 1, 0)));
  for (const auto& q : qs) {
    const glm::dvec3 e = euler_zxy(q);
    EXPECT_LE(std::abs(e.y), h + 1e-6);
    const glm::dquat back = glm::angleAxis(e.x, glm::dvec3(0, 0, 1)) *
                            glm::angleAxis(e.y, glm::dvec3(1, 0, 0)) *
                            glm::angleAxis(e.z, glm::dvec3(0, 1, 0));
    ASSERT_LT(angle_deg(q, back), 1e-9) << q.w << " " << q.x << " " << q.y << " " << q.z << " -> "
                                        << e.x << " " << e.y << " " << e.z;
  }
}

// Two full turns about Y read as Yrotation climbing to 720, never jumping back by 360.
TEST(BvhEuler, AnglesAreContinuousAcrossTurns) {
  const skeleton::Skeleton sk = skeleton::default_dancer();
  std::vector<BvhFrame> frames(145);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    frames[f].local.fill(glm::quat(1, 0, 0, 0));
    const float a = glm::radians(5.0f * static_cast<float>(f));
    frames[f].local[0] = glm::angleAxis(a, glm::vec3(0, 1, 0));
    // a leg swept through the gimbal (X = -90) and back
    const float lift = glm::radians(-100.0f * std::sin(static_cast<float>(f) * 0.05f));
    frames[f].local[skeleton::index(JointId::leftUpperLeg)] =
        glm::angleAxis(lift, glm::vec3(1, 0, 0)) * glm::angleAxis(0.3f, glm::vec3(0, 1, 0));
    frames[f].root = glm::vec3(0, 0.95f, 0);
  }
  const BvhFile b = read_ok(write_bvh(sk, frames, 1.0 / 30.0));
  const int leg = b.find("leftUpperLeg");
  ASSERT_GE(leg, 0);
  for (std::size_t f = 1; f < b.frames.size(); ++f) {
    for (std::size_t c = 3; c < b.channel_count; ++c)
      ASSERT_LT(std::abs(b.frames[f][c] - b.frames[f - 1][c]), 30.0)
          << "frame " << f << " channel " << c;
    EXPECT_GT(b.frames[f][5], b.frames[f - 1][5]);  // hips Yrotation
  }
  EXPECT_NEAR(b.frames.back()[5], 720.0, 1e-4);  // float input
  for (std::size_t f = 0; f < b.frames.size(); ++f)
    EXPECT_LT(angle_deg(local_rotation(b, f, static_cast<std::size_t>(leg)),
                        to_d(frames[f].local[skeleton::index(JointId::leftUpperLeg)])),
              1e-3);
}

TEST(BvhImport, ReadsOtherChannelLayouts) {
  const std::string text =
      "HIERARCHY\n"
      "ROOT Hips {\n"
      "  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"
      "  JOINT Left Up Leg\n"
      "  {\n"
      "    OFFSET 10 -5 0\n"
      "    CHANNELS 3 Yrotation Zrotation Xrotation\n"
      "    End Site\n"
      "    {\n"
      "      OFFSET 0 -40 0\n"
      "    }\n"
      "  }\n"
      "}\n"
      "MOTION\n"
      "Frames: 2\n"
      "Frame Time: 0.04\n"
      "1 2 3 90 0 0 0 0 0\n"
      "+1.5 2 3e0 10 20 30 40 50 60\r\n";
  const BvhFile b = read_ok(text);
  ASSERT_EQ(b.joints.size(), 2u);
  EXPECT_EQ(b.joints[1].name, "Left Up Leg");
  EXPECT_EQ(b.joints[1].parent, 0);
  EXPECT_EQ(b.find("Left Up Leg"), 1);
  EXPECT_DOUBLE_EQ(b.frame_time, 0.04);
  EXPECT_EQ(local_position(b, 1, 0), glm::dvec3(1.5, 2, 3));
  auto r = [](double deg, glm::dvec3 axis) { return glm::angleAxis(glm::radians(deg), axis); };
  const glm::dvec3 X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  EXPECT_LT(angle_deg(local_rotation(b, 0, 0), r(90, X)), 1e-9);
  EXPECT_LT(angle_deg(local_rotation(b, 1, 0), r(10, X) * r(20, Y) * r(30, Z)), 1e-9);
  EXPECT_LT(angle_deg(local_rotation(b, 1, 1), r(40, Y) * r(50, Z) * r(60, X)), 1e-9);
}

TEST(BvhImport, ReportsMalformedFilesWithTheLine) {
  struct Case {
    const char* text;
    const char* want;
  };
  const Case cases[] = {
      {"", "line 1: unexpected end of file"},
      {"HIERARCHY\nMOTION\n", "no ROOT"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0\n}\n", "line 5: expected a number"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\n", "line 5: unknown channel"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\n"
       "Frame Time: 0.1\n1\n",
       "unexpected end of file; expected a motion value"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n"
       "Frame Time: 0.1\n1 2\n",
       "line 10: more motion values"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\n}\nMOTION\nFrames: 1\nFrame Time: 0\n",
       "line 8: the frame time must be positive"},
      {"HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\n"
       "Frame Time: 0.1\nnan\n",
       "line 10: expected a motion value"},
  };
  for (const Case& c : cases) {
    const auto r = read_bvh(c.text);
    EXPECT_FALSE(r.file) << c.text;
    EXPECT_NE(r.error.find(c.want), std::string::npos) << r.error << " | want " << c.want;
  }
}

}  // namespace
}  // namespace engine::exports
