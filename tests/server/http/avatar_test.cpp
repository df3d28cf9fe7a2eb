// The avatar routes of the real `arabesque serve` (GET/POST /api/avatars, GET/HEAD/DELETE
// /api/avatars/{id}, server/http/api.hpp) on an ephemeral port: upload, revalidation, a rig
// that is not a humanoid, the size limit, a room solved on a chosen avatar and its hello,
// durability across kill -9. The rigs are the project's own avatar re-rigged by
// tests/engine/avatar/odd_rig.hpp (other bone names, rest rotations, another size).
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <span>

#include <nlohmann/json.hpp>

#include "engine/avatar/rig.hpp"
#include "server/http/api.hpp"
#include "server/http/sha256.hpp"
#include "tests/engine/avatar/odd_rig.hpp"
#include "tests/server/support/harness.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;

std::string glb_of(const tinygltf::Model& m) {
  const auto bytes = engine::avatar::write_rig_glb(m);
  return std::string(bytes.begin(), bytes.end());
}

// An Unreal-named rig of the project's avatar, `scale` times its size.
std::string unreal_rig(float scale) {
  return glb_of(test_support::make_odd_rig(test_support::Naming::unreal, scale));
}

engine::avatar::RigLoad load(const std::string& glb) {
  return engine::avatar::load_rig_memory(
      std::span(reinterpret_cast<const std::uint8_t*>(glb.data()), glb.size()), "test");
}

void expect_problem(const HttpResult& r, unsigned status, const std::string& detail_part = {}) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/problem+json") << r.status;
  const auto j = json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.body;
  EXPECT_EQ(j.value("status", 0u), status);
  if (!detail_part.empty()) {
    EXPECT_NE(j.value("detail", "").find(detail_part), std::string::npos) << r.body;
  }
}

// The hello of a viewer joining room `rid`.
json hello_of(unsigned short port, const std::string& rid) {
  WsClient ws(port, "/ws/rooms/" + rid);
  EXPECT_TRUE(ws.open());
  const auto h = ws.read_type("hello");
  EXPECT_TRUE(h);
  return h ? json::parse(*h) : json::object();
}

double offset_length(const json& hello, const std::string& joint) {
  for (const auto& j : hello.at("skeleton").at("joints"))
    if (j.at("name") == joint) {
      const auto& o = j.at("offset");
      return std::hypot(o[0].get<double>(), o[1].get<double>(), o[2].get<double>());
    }
  ADD_FAILURE() << "no joint " << joint;
  return 0.0;
}

class Avatars : public ::testing::Test {
 protected:
  TempDir data;
  std::unique_ptr<ServerProcess> server;
  void SetUp() override { server = std::make_unique<ServerProcess>(data.path()); }
  HttpResult upload(const std::string& glb, const std::string& query = {},
                    const std::string& type = "model/gltf-binary") {
    return http(server->port(), "POST", "/api/avatars" + query, glb, type);
  }
  HttpResult get(const std::string& id, const std::map<std::string, std::string>& headers = {}) {
    return http(server->port(), "GET", "/api/avatars/" + id, "", "", headers);
  }
  json list() {
    const auto r = http(server->port(), "GET", "/api/avatars");
    EXPECT_EQ(r.status, 200u) << r.body;
    return json::parse(r.body).at("avatars");
  }
};

TEST_F(Avatars, UploadListGetRevalidateDelete) {
  EXPECT_EQ(list(), json::array());
  const std::string rig = unreal_rig(1.1f);
  const auto created = upload(rig, "?name=Tall%20Unreal");
  ASSERT_EQ(created.status, 201u) << created.body;
  const auto a = json::parse(created.body);
  const std::string id = a.at("id");
  EXPECT_EQ(id.rfind("a-", 0), 0u) << id;
  EXPECT_EQ(created.header("location"), "/api/avatars/" + id);
  EXPECT_EQ(a.at("url"), "/api/avatars/" + id);
  EXPECT_EQ(a.at("name"), "Tall Unreal");
  EXPECT_EQ(a.at("bones"), "unreal");
  // the height the loader measures on the uploaded rig
  const auto sent = load(rig);
  ASSERT_TRUE(sent.rig) << sent.error;
  const auto rest = engine::skeleton::rest_positions(sent.rig->skeleton);
  const auto head = static_cast<std::size_t>(engine::skeleton::JointId::head);
  EXPECT_NEAR(a.at("height").get<double>(), rest[head].y + sent.rig->skeleton.tip[head].y, 1e-4);

  // the GLB served is one the loader takes, with the same proportions, and its ETag its SHA-256
  const auto got = get(id);
  ASSERT_EQ(got.status, 200u) << got.body;
  EXPECT_EQ(got.header("content-type"), "model/gltf-binary");
  EXPECT_EQ(got.header("cache-control"), "no-cache");
  const std::string etag = got.header("etag");
  EXPECT_EQ(etag, "\"" + server::http::hex_digest(server::http::sha256(got.body)) + "\"");
  EXPECT_EQ(etag, a.at("etag"));
  EXPECT_EQ(a.at("bytes"), got.body.size());
  const auto back = load(got.body);
  ASSERT_TRUE(back.rig) << back.error;
  for (std::size_t j = 0; j < engine::skeleton::kJointCount; ++j)
    EXPECT_LT(glm::length(back.rig->skeleton.offset[j] - sent.rig->skeleton.offset[j]), 1e-4) << j;

  const auto same = get(id, {{"If-None-Match", etag}});
  EXPECT_EQ(same.status, 304u);
  EXPECT_TRUE(same.body.empty());
  EXPECT_EQ(same.header("etag"), etag);
  EXPECT_EQ(get(id, {{"If-None-Match", "\"x\", W/" + etag}}).status, 304u);
  EXPECT_EQ(get(id, {{"If-None-Match", "\"an-older-one\""}}).status, 200u);
  const auto headr = http(server->port(), "HEAD", "/api/avatars/" + id);
  EXPECT_EQ(headr.status, 200u);
  EXPECT_EQ(headr.header("content-length"), std::to_string(got.body.size()));
  EXPECT_TRUE(headr.body.empty());

  // a second one (a Mixamo rig, named by default by its id), listed oldest first
  const auto second = upload(glb_of(test_support::make_odd_rig(test_support::Naming::mixamo)));
  ASSERT_EQ(second.status, 201u) << second.body;
  const std::string id2 = json::parse(second.body).at("id");
  EXPECT_EQ(json::parse(second.body).at("name"), id2);
  EXPECT_EQ(json::parse(second.body).at("bones"), "mixamo");
  const auto all = list();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].at("id"), id);
  EXPECT_EQ(all[1].at("id"), id2);
  EXPECT_EQ(all[0].at("etag"), etag);

  EXPECT_EQ(http(server->port(), "DELETE", "/api/avatars/" + id).status, 204u);
  expect_problem(get(id), 404, "no avatar " + id);
  expect_problem(http(server->port(), "DELETE", "/api/avatars/" + id), 404, "no avatar");
  ASSERT_EQ(list().size(), 1u);
  EXPECT_EQ(list()[0].at("id"), id2);
}

TEST_F(Avatars, ARigThatIsNotAHumanoidIs422NamingTheMissingBones) {
  const auto octopus = upload(glb_of(test_support::make_octopus_rig()));
  expect_problem(octopus, 422, "not a humanoid: no bone for hips, spine, head, leftUpperArm");
  EXPECT_EQ(json::parse(octopus.body).at("type"), "urn:arabesque:problem:invalid-avatar");
  EXPECT_NE(json::parse(octopus.body).at("detail").get<std::string>().find("nothing was stored"),
            std::string::npos);
  // a humanoid without its left hand: the bone named
  auto handless = test_support::make_odd_rig(test_support::Naming::unreal);
  for (auto& n : handless.nodes)
    if (n.name == "hand_l") n.name = "paw";
  expect_problem(upload(glb_of(handless)), 422, "leftHand");
  expect_problem(upload("not a model at all"), 422);
  expect_problem(upload(""), 422);
  // not a model's media type; a bad name
  expect_problem(upload(unreal_rig(1.0f), "", "text/plain"), 415, "model/gltf-binary");
  expect_problem(upload(unreal_rig(1.0f), "?name="), 400, "name");
  // (an unknown query key leaves the route unknown, whose body limit is 64 KiB: a small body)
  expect_problem(upload("glTF", "?colour=red"), 400, "colour");
  EXPECT_EQ(list(), json::array()) << "nothing was stored";
}

TEST_F(Avatars, TheLimitIs32MiBForThisRoute) {
  const std::string head =
      "POST /api/avatars HTTP/1.1\r\nHost: localhost\r\nContent-Type: model/gltf-binary\r\n"
      "Connection: close\r\nContent-Length: ";
  const std::string over = raw_exchange(
      server->port(), head + std::to_string(server::http::kMaxAvatarBody + 1) + "\r\n\r\n");
  EXPECT_EQ(over.rfind("HTTP/1.1 413", 0), 0u) << over.substr(0, 200);
  // exactly the limit is read (and judged: not a model)
  std::string big(server::http::kMaxAvatarBody, 'x');
  expect_problem(upload(big), 422, "nothing was stored");
  EXPECT_EQ(list(), json::array());
}

TEST_F(Avatars, ARoomChoosesItsAvatarTheHelloNamesItAndTheKeyPosesAreSolvedOnIt) {
  const auto score = http(server->port(), "POST", "/api/scores", sample_score(), "text/plain");
  ASSERT_EQ(score.status, 201u) << score.body;
  const std::string sid = json::parse(score.body).at("id");
  const auto up = upload(unreal_rig(1.1f));
  ASSERT_EQ(up.status, 201u) << up.body;
  const std::string aid = json::parse(up.body).at("id");
  const auto room = [&](const json& body) {
    return http(server->port(), "POST", "/api/rooms", body.dump(), "application/json");
  };

  const auto plain = room({{"score_id", sid}});
  ASSERT_EQ(plain.status, 201u) << plain.body;
  EXPECT_TRUE(json::parse(plain.body).at("avatar").is_null());
  EXPECT_EQ(json::parse(plain.body).at("avatar_url"), "/api/avatar.glb");
  const auto chosen = room({{"score_id", sid}, {"avatar", aid}});
  ASSERT_EQ(chosen.status, 201u) << chosen.body;
  const auto rj = json::parse(chosen.body);
  EXPECT_EQ(rj.at("avatar"), aid);
  EXPECT_EQ(rj.at("avatar_url"), "/api/avatars/" + aid);
  const std::string rid = rj.at("id");
  const auto listed = json::parse(http(server->port(), "GET", "/api/rooms/" + rid).body);
  EXPECT_EQ(listed.at("avatar"), aid);

  const json h = hello_of(server->port(), rid);
  const json h0 = hello_of(server->port(), json::parse(plain.body).at("id"));
  EXPECT_EQ(h.at("avatar_url"), "/api/avatars/" + aid);
  EXPECT_EQ(h0.at("avatar_url"), "/api/avatar.glb");
  // the room's skeleton is the avatar's as the loader measures it: 10% taller than the default
  const auto loaded = load(get(aid).body);
  ASSERT_TRUE(loaded.rig) << loaded.error;
  const auto& joints = h.at("skeleton").at("joints");
  ASSERT_EQ(joints.size(), engine::skeleton::kJointCount);
  for (std::size_t j = 0; j < engine::skeleton::kJointCount; ++j)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(joints[j].at("offset")[k].get<double>(), loaded.rig->skeleton.offset[j][k], 1e-5)
          << joints[j].at("name") << " " << k;
  for (const char* joint : {"hips", "leftLowerLeg", "leftLowerArm"})
    EXPECT_NEAR(offset_length(h, joint) / offset_length(h0, joint), 1.1, 0.01) << joint;

  // a bad or unknown avatar makes no room
  expect_problem(room({{"score_id", sid}, {"avatar", "a-none"}}), 422, "no avatar a-none");
  expect_problem(room({{"score_id", sid}, {"avatar", 7}}), 400, "avatar");
  expect_problem(room({{"score_id", sid}, {"avatar", "../x"}}), 400, "avatar");
  // an avatar in use is not deleted; once its room has gone it is
  const auto in_use = http(server->port(), "DELETE", "/api/avatars/" + aid);
  expect_problem(in_use, 409, rid);
  EXPECT_EQ(json::parse(in_use.body).at("type"), "urn:arabesque:problem:avatar-in-use");
  EXPECT_EQ(get(aid).status, 200u);
  ASSERT_EQ(http(server->port(), "DELETE", "/api/rooms/" + rid).status, 204u);
  EXPECT_EQ(http(server->port(), "DELETE", "/api/avatars/" + aid).status, 204u);
}

TEST(AvatarServer, StoredAvatarsSurviveKill9) {
  TempDir data;
  std::string id, etag, bytes;
  {
    ServerProcess s(data.path());
    const auto r = http(s.port(), "POST", "/api/avatars?name=kept", unreal_rig(0.9f),
                        "model/gltf-binary");
    ASSERT_EQ(r.status, 201u) << r.body;
    id = json::parse(r.body).at("id");
    etag = r.header("etag");
    bytes = http(s.port(), "GET", "/api/avatars/" + id).body;
    EXPECT_EQ(s.stop(SIGKILL), 128 + SIGKILL);
  }
  ServerProcess again(data.path());
  const auto r = http(again.port(), "GET", "/api/avatars/" + id);
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(r.body, bytes);
  EXPECT_EQ(r.header("etag"), etag);
  const auto all = json::parse(http(again.port(), "GET", "/api/avatars").body).at("avatars");
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].at("name"), "kept");
  // and a room is still solved on it after the restart
  const auto score = http(again.port(), "POST", "/api/scores", sample_score(), "text/plain");
  const auto room = http(again.port(), "POST", "/api/rooms",
                         json{{"score_id", json::parse(score.body).at("id")}, {"avatar", id}}.dump(),
                         "application/json");
  ASSERT_EQ(room.status, 201u) << room.body;
  EXPECT_EQ(hello_of(again.port(), json::parse(room.body).at("id")).at("avatar_url"),
            "/api/avatars/" + id);
}

}  // namespace
