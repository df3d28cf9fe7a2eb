// engine/exports/pose_json.hpp: the arabesque.pose/1 document of engine/exports/README.md.
#include "engine/exports/pose_json.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <glm/gtc/quaternion.hpp>

namespace engine::exports {
namespace {

TEST(PoseJson, WritesTheContractsFieldsWithXyzwQuaternionsAndWorldPositions) {
  const skeleton::Skeleton sk = skeleton::default_dancer();
  rules::KeyPose a;
  a.local.fill(glm::quat(1, 0, 0, 0));
  a.root = glm::vec3(0.5f, 0.95f, -1.0f);
  // a 90° turn of the left upper arm about +Z: [x, y, z, w] = [0, 0, 0.7071, 0.7071]
  a.local[skeleton::index(skeleton::JointId::leftUpperArm)] =
      glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 0, 1));
  a.warnings.add({rules::WarningCode::joint_limit, {7, 3}, skeleton::JointId::leftUpperArm, 4.0f, 0});
  const std::vector<PoseFrame> frames = {{1.5, 2, 2.5, true, {{"A", &a}}}};
  const auto doc = nlohmann::json::parse(pose_json(sk, frames, "class.bmn"));

  EXPECT_EQ(doc["format"], "arabesque.pose/1");
  ASSERT_EQ(doc["skeleton"].size(), skeleton::kJointCount);
  for (std::size_t i = 0; i < skeleton::kJointCount; ++i) {
    const auto j = static_cast<skeleton::JointId>(i);
    EXPECT_EQ(doc["skeleton"][i]["name"], std::string(skeleton::name(j)));
  }
  EXPECT_EQ(doc["skeleton"][skeleton::index(skeleton::JointId::leftLowerArm)]["parent"],
            "leftUpperArm");

  const auto& f = doc["frames"][0];
  EXPECT_DOUBLE_EQ(f["time"].get<double>(), 1.5);
  EXPECT_EQ(f["bar"], 2);
  EXPECT_DOUBLE_EQ(f["count"].get<double>(), 2.5);
  EXPECT_TRUE(f["key"].get<bool>());
  const auto& joints = f["dancers"]["A"]["joints"];
  EXPECT_EQ(joints.size(), skeleton::kJointCount);
  const auto& q = joints["leftUpperArm"]["q"];
  EXPECT_NEAR(q[0].get<double>(), 0.0, 1e-6);
  EXPECT_NEAR(q[2].get<double>(), 0.707107, 1e-6);
  EXPECT_NEAR(q[3].get<double>(), 0.707107, 1e-6);  // w last
  // p is the world position: the root, and the elbow raised by the upper arm's turn
  EXPECT_NEAR(joints["hips"]["p"][0].get<double>(), 0.5, 1e-6);
  const auto rest = skeleton::rest_positions(sk);
  const glm::vec3 shoulder = rest[skeleton::index(skeleton::JointId::leftUpperArm)] +
                             (a.root - rest[0]);
  EXPECT_NEAR(joints["leftLowerArm"]["p"][1].get<double>(), shoulder.y + 0.30, 1e-5);
  EXPECT_NEAR(joints["leftLowerArm"]["p"][0].get<double>(), shoulder.x, 1e-5);

  const auto& w = f["dancers"]["A"]["warnings"];
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0]["line"], 7);
  EXPECT_EQ(w[0]["column"], 3);
  EXPECT_EQ(w[0]["code"], "joint_limit");
  EXPECT_EQ(w[0]["joint"], "leftUpperArm");
  EXPECT_EQ(w[0]["message"].get<std::string>().rfind("class.bmn:7:3: ", 0), 0u);
}

TEST(PoseJson, NoFramesIsAnEmptyList) {
  const auto doc = nlohmann::json::parse(pose_json(skeleton::default_dancer(), {}, "x.bmn"));
  EXPECT_TRUE(doc["frames"].is_array());
  EXPECT_TRUE(doc["frames"].empty());
}

}  // namespace
}  // namespace engine::exports
