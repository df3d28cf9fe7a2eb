// The REST surface of the real `arabesque serve` (server/http/api.hpp), on an ephemeral port.
#include "server/http/api.hpp"

#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "tests/server/support/harness.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;

void expect_problem(const HttpResult& r, unsigned status) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/problem+json") << r.status;
  const auto j = json::parse(r.body, nullptr, false);
  ASSERT_TRUE(j.is_object()) << r.body;
  EXPECT_EQ(j.value("status", 0u), status);
  EXPECT_TRUE(j.contains("title") && j.contains("type") && j.contains("detail")) << r.body;
}

class Api : public ::testing::Test {
 protected:
  TempDir data;
  std::unique_ptr<ServerProcess> server;
  void SetUp() override { server = std::make_unique<ServerProcess>(data.path()); }
  HttpResult post_score(const std::string& text) {
    return http(server->port(), "POST", "/api/scores", text, "text/plain; charset=utf-8");
  }
};

TEST_F(Api, SubmitAnswers201WithLocationAndSummaryAndListsIt) {
  const auto r = post_score(sample_score());
  ASSERT_EQ(r.status, 201u) << r.body;
  const auto j = json::parse(r.body);
  const std::string id = j.at("id");
  EXPECT_EQ(r.header("location"), "/api/scores/" + id);
  EXPECT_EQ(j.at("revision"), 1);
  EXPECT_EQ(j.at("title"), "Test duet");
  EXPECT_EQ(j.at("dancers").size(), 2u);
  EXPECT_EQ(j.at("dancers")[1].at("name"), "Siegfried");
  EXPECT_EQ(j.at("bars"), 4);
  EXPECT_DOUBLE_EQ(j.at("duration").get<double>(), 5.5);  // bar 4 count 3 at 120 bpm
  EXPECT_TRUE(j.at("warnings").is_number_integer());

  const auto list = json::parse(http(server->port(), "GET", "/api/scores").body);
  ASSERT_EQ(list.at("scores").size(), 1u);
  EXPECT_EQ(list["scores"][0].at("id"), id);
  const auto got = http(server->port(), "GET", "/api/scores/" + id);
  EXPECT_EQ(got.status, 200u);
  EXPECT_EQ(json::parse(got.body).at("text"), sample_score());
}

TEST_F(Api, ExportsTheAnimatedDancersAndServesTheAvatar) {
  const auto r = post_score(sample_score());
  ASSERT_EQ(r.status, 201u) << r.body;
  const std::string id = json::parse(r.body).at("id");
  const auto glb = http(server->port(), "GET", "/api/scores/" + id + "/export.glb");
  ASSERT_EQ(glb.status, 200u) << glb.body;
  EXPECT_EQ(glb.header("content-type"), "model/gltf-binary");
  ASSERT_GT(glb.body.size(), 12u);
  EXPECT_EQ(glb.body.substr(0, 4), "glTF");  // GLB magic
  const auto bvh = http(server->port(), "GET", "/api/scores/" + id + "/export.bvh?dancer=B");
  ASSERT_EQ(bvh.status, 200u) << bvh.body;
  EXPECT_EQ(bvh.body.rfind("HIERARCHY", 0), 0u);
  EXPECT_NE(bvh.body.find("MOTION"), std::string::npos);
  EXPECT_EQ(http(server->port(), "GET", "/api/scores/" + id + "/export.bvh?dancer=Q").status, 404u);
  const auto avatar = http(server->port(), "GET", "/api/avatar.glb");
  ASSERT_EQ(avatar.status, 200u);
  EXPECT_EQ(avatar.body.substr(0, 4), "glTF");
}

TEST_F(Api, ABadScoreIs422WithLinesAndColumnsAndNothingIsStored) {
  const auto r = post_score("bmn 1\nbar 1\nframe at 1\n  arms nonsense\n  feet sixth\n");
  expect_problem(r, 422);
  const auto j = json::parse(r.body);
  ASSERT_GE(j.at("errors").size(), 2u);
  EXPECT_EQ(j["errors"][0].at("line"), 4);
  EXPECT_EQ(j["errors"][0].at("column"), 8);
  EXPECT_NE(j["errors"][0].at("message").get<std::string>().find("nonsense"), std::string::npos);
  EXPECT_EQ(j["errors"][1].at("line"), 5);
  EXPECT_EQ(json::parse(http(server->port(), "GET", "/api/scores").body).at("scores").size(), 0u);
  expect_problem(post_score(""), 422);
  expect_problem(post_score("\xff\xfe"), 422);
  const auto m = http(server->port(), "GET", "/metrics").body;
  EXPECT_NE(m.find("arabesque_score_submissions_total{result=\"rejected\"} 3"), std::string::npos);
}

TEST_F(Api, RevisionsStayReadableAndDeleteRemovesAll) {
  const std::string id = json::parse(post_score(sample_score()).body).at("id");
  std::string v2 = sample_score();
  v2.replace(v2.find("Test duet"), 9, "Second take");
  const auto put = http(server->port(), "PUT", "/api/scores/" + id, v2, "text/plain");
  ASSERT_EQ(put.status, 200u) << put.body;
  EXPECT_EQ(json::parse(put.body).at("revision"), 2);
  EXPECT_EQ(put.header("content-location"), "/api/scores/" + id + "?revision=2");
  expect_problem(http(server->port(), "PUT", "/api/scores/" + id, "bmn 1\nnope\n", "text/plain"),
                 422);
  const auto latest = json::parse(http(server->port(), "GET", "/api/scores/" + id).body);
  EXPECT_EQ(latest.at("revision"), 2);
  EXPECT_EQ(latest.at("title"), "Second take");
  const auto old =
      json::parse(http(server->port(), "GET", "/api/scores/" + id + "?revision=1").body);
  EXPECT_EQ(old.at("revision"), 1);
  EXPECT_EQ(old.at("latest_revision"), 2);
  EXPECT_EQ(old.at("text"), sample_score());
  expect_problem(http(server->port(), "GET", "/api/scores/" + id + "?revision=3"), 404);
  expect_problem(http(server->port(), "GET", "/api/scores/" + id + "?revision=0"), 400);
  expect_problem(http(server->port(), "PUT", "/api/scores/nope", v2, "text/plain"), 404);

  const auto poses = http(server->port(), "GET", "/api/scores/" + id + "/poses?revision=1");
  ASSERT_EQ(poses.status, 200u);
  const auto pj = json::parse(poses.body);
  EXPECT_EQ(pj.at("format"), "arabesque.pose/1");
  EXPECT_EQ(pj.at("skeleton").size(), 51u);
  EXPECT_GE(pj.at("frames").size(), 4u);

  EXPECT_EQ(http(server->port(), "DELETE", "/api/scores/" + id).status, 204u);
  expect_problem(http(server->port(), "GET", "/api/scores/" + id + "?revision=1"), 404);
  expect_problem(http(server->port(), "DELETE", "/api/scores/" + id), 404);
}

// GET /api/scores/{id}/notation: each revision's key poses with that revision's own lines.
TEST_F(Api, TheNotationOfARevisionsKeyPoses) {
  const std::string id = json::parse(post_score(sample_score()).body).at("id");
  std::string v2 = sample_score();
  v2.replace(v2.find("  head turn left 0.3"), 20, "  head tilt right 0.3");
  ASSERT_EQ(http(server->port(), "PUT", "/api/scores/" + id, v2, "text/plain").status, 200u);
  const auto get = [&](int rev) {
    const auto r = http(server->port(), "GET",
                        "/api/scores/" + id + "/notation?revision=" + std::to_string(rev));
    EXPECT_EQ(r.status, 200u) << r.body;
    EXPECT_EQ(r.header("content-type"), "application/json");
    return json::parse(r.body);
  };
  const json n1 = get(1), n2 = get(2);
  EXPECT_EQ(n1.at("format"), "arabesque.notation/1");
  ASSERT_EQ(n1.at("dancers").size(), 2u);
  EXPECT_EQ(n1["dancers"][0]["id"], "A");
  const auto& a1 = n1["dancers"][0]["keys"][1];  // frame A at 3
  EXPECT_EQ(a1["lines"][1]["text"], "head turn left 0.3");
  EXPECT_EQ(a1["words"], "fifth en avant, feet in fifth, right foot front, head turned left");
  EXPECT_EQ(n2["dancers"][0]["keys"][1]["lines"][1]["text"], "head tilt right 0.3");
  EXPECT_EQ(n2["dancers"][0]["keys"][1]["words"],
            "fifth en avant, feet in fifth, right foot front, head inclined right");
  expect_problem(http(server->port(), "GET", "/api/scores/" + id + "/notation?revision=9"), 404);
  expect_problem(http(server->port(), "GET", "/api/scores/nope/notation"), 404);
  expect_problem(http(server->port(), "GET", "/api/scores/" + id + "/notation?fps=3"), 400);
}

// The page's room-protocol decoder is the one this program was built with (proto/js).
TEST_F(Api, TheProtocolDecoderIsServedAsBuilt) {
  const auto r = http(server->port(), "GET", "/proto/arabesque-proto.mjs");
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.header("content-type"), "text/javascript; charset=utf-8");
  std::ifstream in(std::string(ARABESQUE_SOURCE_DIR) + "/proto/js/arabesque-proto.mjs", std::ios::binary);
  const std::string disk((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(disk.empty());
  EXPECT_EQ(r.body, disk);
  expect_problem(http(server->port(), "GET", "/proto/other.mjs"), 404);
}

TEST_F(Api, EveryErrorIsProblemJson) {
  const unsigned short p = server->port();
  expect_problem(http(p, "GET", "/api/nothing"), 404);
  const auto m405 = http(p, "PATCH", "/api/scores");
  expect_problem(m405, 405);
  EXPECT_EQ(m405.header("allow"), "GET, HEAD, POST, OPTIONS");
  expect_problem(http(p, "POST", "/api/scores", sample_score(), "application/json"), 415);
  expect_problem(
      http(p, "POST", "/api/scores", std::string(4 * 1024 * 1024 + 1, 'x'), "text/plain"), 413);
  expect_problem(http(p, "GET", "/api/scores", "", "", {{"X-Big", std::string(20000, 'a')}}), 431);
  expect_problem(http(p, "GET", "/ws/rooms/r-nope"), 426);
  expect_problem(http(p, "GET", "/api/scores/x/export.glb"), 404);
  expect_problem(http(p, "POST", "/api/rooms", R"({"score_id":"nope"})", "application/json"), 422);
  expect_problem(http(p, "POST", "/api/rooms", R"({"score_id":"x","extra":1})", "application/json"),
                 400);
  expect_problem(http(p, "POST", "/api/rooms", "[", "application/json"), 400);
  expect_problem(http(p, "GET", "/api/rooms/r-nope"), 404);
  expect_problem(http(p, "GET", "/missing.js"), 404);
  // a raw target that tries to leave the viewer folder
  const std::string raw =
      raw_exchange(p, "GET /../../etc/passwd HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n");
  EXPECT_EQ(raw.rfind("HTTP/1.1 404", 0), 0u) << raw;
  EXPECT_EQ(raw.find("root:"), std::string::npos);
  const std::string garbage = raw_exchange(p, "\x01\x02 nonsense\r\n\r\n");
  EXPECT_EQ(garbage.rfind("HTTP/1.1 400", 0), 0u) << garbage;
  EXPECT_NE(garbage.find("application/problem+json"), std::string::npos);
}

TEST_F(Api, ExactlyFourMebibytesIsAccepted) {
  std::string text = sample_score();
  text += "#";
  text.append(4 * 1024 * 1024 - text.size() - 1, 'x');
  text += "\n";
  ASSERT_EQ(text.size(), 4u * 1024 * 1024);
  // one line of 4 MiB is over the parser's line limit: a 422, but not a 413
  expect_problem(post_score(text), 422);
}

TEST_F(Api, RoomsCreateListGetDelete) {
  const std::string id = json::parse(post_score(sample_score()).body).at("id");
  const auto r = http(server->port(), "POST", "/api/rooms",
                      json{{"score_id", id}, {"tick_rate", 30}}.dump(), "application/json");
  ASSERT_EQ(r.status, 201u) << r.body;
  const auto room = json::parse(r.body);
  const std::string rid = room.at("id");
  EXPECT_EQ(r.header("location"), "/api/rooms/" + rid);
  EXPECT_EQ(room.at("ws"), "/ws/rooms/" + rid);
  EXPECT_EQ(room.at("tick_rate"), 30.0);
  EXPECT_EQ(room.at("score").at("revision"), 1);
  EXPECT_EQ(json::parse(http(server->port(), "GET", "/api/rooms").body).at("rooms").size(), 1u);
  EXPECT_EQ(http(server->port(), "GET", "/api/rooms/" + rid).status, 200u);
  EXPECT_EQ(http(server->port(), "DELETE", "/api/rooms/" + rid).status, 204u);
  expect_problem(http(server->port(), "GET", "/api/rooms/" + rid), 404);
  expect_problem(http(server->port(), "POST", "/api/rooms",
                      json{{"score_id", id}, {"revision", 2}}.dump(), "application/json"),
                 422);
  expect_problem(http(server->port(), "POST", "/api/rooms",
                      json{{"score_id", id}, {"tick_rate", 500}}.dump(), "application/json"),
                 400);
}

TEST_F(Api, HealthMetricsAndOpenApi) {
  EXPECT_EQ(http(server->port(), "GET", "/livez").status, 200u);
  EXPECT_EQ(http(server->port(), "GET", "/readyz").status, 200u);
  const auto m = http(server->port(), "GET", "/metrics");
  EXPECT_EQ(m.status, 200u);
  EXPECT_EQ(m.header("content-type").rfind("text/plain; version=0.0.4", 0), 0u);
  for (const char* name :
       {"arabesque_websockets ", "arabesque_rooms ", "arabesque_frames_sent_total ",
        "arabesque_frames_dropped_total ", "arabesque_ws_bytes_sent_total ",
        "arabesque_tick_duration_seconds_bucket{le=\"+Inf\"} ",
        "arabesque_score_submissions_total{result=\"accepted\"} "})
    EXPECT_NE(m.body.find(name), std::string::npos) << name;
  const auto o = http(server->port(), "GET", "/api/openapi.json");
  EXPECT_EQ(o.status, 200u);
  std::ifstream in("server/http/openapi.json");
  const std::string file((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(o.body, file);
}

TEST_F(Api, ThePlaceholderPageWithoutAViewer) {
  const auto r = http(server->port(), "GET", "/");
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.header("content-type"), "text/html; charset=utf-8");
  EXPECT_NE(r.body.find("Arabesque"), std::string::npos);
}

TEST(ApiServer, ServesTheViewerFilesWithTheirTypes) {
  TempDir data, web;
  std::filesystem::create_directories(web.path() + "/js");
  std::ofstream(web.path() + "/index.html") << "<!doctype html><title>viewer</title>";
  std::ofstream(web.path() + "/js/app.mjs") << "export const x = 1;\n";
  std::ofstream(web.path() + "/.secret") << "no";
  ServerProcess s(data.path(), {"--web", web.path()});
  auto r = http(s.port(), "GET", "/");
  EXPECT_EQ(r.body, "<!doctype html><title>viewer</title>");
  r = http(s.port(), "GET", "/js/app.mjs");
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.header("content-type"), "text/javascript; charset=utf-8");
  r = http(s.port(), "HEAD", "/js/app.mjs");
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.header("content-length"), "20");
  expect_problem(http(s.port(), "GET", "/.secret"), 404);
  expect_problem(http(s.port(), "GET", "/js/%2e%2e/%2e%2e/etc/passwd"), 404);
}

TEST(ApiServer, ServesTheServiceWorkerForTheWholeSiteAndAlwaysRevalidated) {
  TempDir data, web;
  std::filesystem::create_directories(web.path() + "/js");
  std::ofstream(web.path() + "/sw.js") << "self.addEventListener('fetch', () => {});\n";
  std::ofstream(web.path() + "/js/sw.js") << "export {};\n";
  ServerProcess s(data.path(), {"--web", web.path()});
  const auto r = http(s.port(), "GET", "/sw.js");
  EXPECT_EQ(r.status, 200u);
  EXPECT_EQ(r.header("content-type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(r.header("service-worker-allowed"), "/");
  EXPECT_EQ(r.header("cache-control"), "no-cache");
  // other scripts are ordinary files: no scope, no cache rule
  const auto other = http(s.port(), "GET", "/js/sw.js");
  EXPECT_EQ(other.status, 200u);
  EXPECT_EQ(other.header("service-worker-allowed"), "");
  EXPECT_EQ(other.header("cache-control"), "");
  // HEAD says the same
  EXPECT_EQ(http(s.port(), "HEAD", "/sw.js").header("service-worker-allowed"), "/");
}

TEST(ApiServer, ASubmittedScoreSurvivesKill9) {
  TempDir data;
  std::string id;
  {
    ServerProcess s(data.path());
    const auto r = http(s.port(), "POST", "/api/scores", sample_score(), "text/plain");
    ASSERT_EQ(r.status, 201u);
    id = json::parse(r.body).at("id");
    EXPECT_EQ(s.stop(SIGKILL), 128 + SIGKILL);
  }
  ServerProcess again(data.path());
  const auto r = http(again.port(), "GET", "/api/scores/" + id);
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(json::parse(r.body).at("text"), sample_score());
}

TEST(ApiServer, SigtermDrainsAndExitsZero) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id =
      json::parse(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain").body)
          .at("id");
  const std::string rid = json::parse(http(s.port(), "POST", "/api/rooms",
                                           json{{"score_id", id}}.dump(), "application/json")
                                          .body)
                              .at("id");
  WsClient ws(s.port(), "/ws/rooms/" + rid);
  ASSERT_TRUE(ws.open());
  ASSERT_TRUE(ws.read_type("hello"));
  kill(s.pid(), SIGTERM);
  EXPECT_EQ(ws.wait_close(std::chrono::seconds(5)), 1001);
  EXPECT_EQ(s.stop(0, std::chrono::seconds(8)), 0);
  EXPECT_NE(s.log().find("draining"), std::string::npos);
}

TEST(ApiServer, TheTokenGuardsWritesAndConducting) {
  TempDir data;
  ServerProcess s(data.path(), {"--token", "s3cret-0123456789abcdef"});
  const auto denied = http(s.port(), "POST", "/api/scores", sample_score(), "text/plain");
  expect_problem(denied, 401);
  EXPECT_EQ(denied.header("www-authenticate").rfind("Bearer", 0), 0u);
  expect_problem(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                      {{"Authorization", "Bearer wrong"}}),
                 401);
  const auto ok = http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                       {{"Authorization", "Bearer s3cret-0123456789abcdef"}});
  ASSERT_EQ(ok.status, 201u);
  EXPECT_EQ(http(s.port(), "GET", "/api/scores").status, 200u) << "reads need no token";
  const std::string id = json::parse(ok.body).at("id");
  const auto room = http(s.port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json", {{"Authorization", "Bearer s3cret-0123456789abcdef"}});
  ASSERT_EQ(room.status, 201u);
  const std::string rid = json::parse(room.body).at("id");
  WsClient viewer(s.port(), "/ws/rooms/" + rid);
  EXPECT_TRUE(viewer.open());
  WsClient conductor(s.port(), "/ws/rooms/" + rid + "?role=conductor");
  EXPECT_FALSE(conductor.open());
  EXPECT_EQ(conductor.refused_status(), 401u);
  WsClient with_token(s.port(), "/ws/rooms/" + rid + "?role=conductor&token=s3cret-0123456789abcdef");
  EXPECT_TRUE(with_token.open());
  EXPECT_EQ(s.log().find("s3cret-0123456789abcdef"), std::string::npos) << "the token is not logged";
}

TEST(ApiServer, TheOriginAllowlist) {
  TempDir data;
  ServerProcess s(data.path(), {"--origin", "http://tablet.local:8080"});
  expect_problem(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                      {{"Origin", "http://evil.example"}}),
                 403);
  EXPECT_EQ(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                 {{"Origin", "http://tablet.local:8080"}})
                .status,
            201u);
  EXPECT_EQ(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain").status, 201u)
      << "non-browser clients send no Origin";
}

TEST(ApiServer, BundledScoresAreLoadedAndInvalidOnesSkipped) {
  TempDir data, bundled;
  std::ofstream(bundled.path() + "/good.bmn") << sample_score();
  std::ofstream(bundled.path() + "/bad.bmn") << "bmn 1\nbar 1\nframe at 1\n  arms nonsense\n";
  ServerProcess s(data.path(), {}, bundled.path());
  const auto list = json::parse(http(s.port(), "GET", "/api/scores").body).at("scores");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].at("id"), "ex-good");
  EXPECT_NE(s.log().find("skipping bundled score"), std::string::npos);
  EXPECT_NE(s.log().find("bad.bmn:4:8"), std::string::npos) << s.log();
}

TEST(ApiServer, AFullStorageAnswers507AndStoresNothing) {
  if (pg_store_mode()) GTEST_SKIP() << "--max-db-mib is the SQLite store's quota";
  TempDir data;
  ServerProcess s(data.path(), {"--max-db-mib", "1"});
  std::string big = sample_score();
  for (int i = 0; i < 60000; ++i) big += "# padding padding padding padding padding padding\n";
  expect_problem(http(s.port(), "POST", "/api/scores", big, "text/plain"), 507);
  EXPECT_EQ(json::parse(http(s.port(), "GET", "/api/scores").body).at("scores").size(), 0u);
  EXPECT_EQ(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain").status, 201u);
}

}  // namespace
