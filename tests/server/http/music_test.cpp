// The music routes of the real `arabesque serve` (GET/HEAD/PUT/DELETE /api/scores/{id}/music,
// server/http/api.hpp), on an ephemeral port: upload, ranges, revalidation, bad audio, the size
// limit, the hello's music, durability across kill -9.
#include <gtest/gtest.h>
#include <signal.h>

#include <nlohmann/json.hpp>

#include "server/http/api.hpp"
#include "tests/server/support/harness.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;

// A mono 16-bit WAV file of `samples` samples (a ramp, so that every byte position differs).
std::string wav(std::size_t samples) {
  auto u32 = [](std::uint32_t v) {
    return std::string{char(v & 0xff), char((v >> 8) & 0xff), char((v >> 16) & 0xff),
                       char((v >> 24) & 0xff)};
  };
  auto u16 = [](std::uint16_t v) { return std::string{char(v & 0xff), char(v >> 8)}; };
  std::string data;
  for (std::size_t i = 0; i < samples; ++i) data += u16(static_cast<std::uint16_t>(i * 7919));
  return "RIFF" + u32(static_cast<std::uint32_t>(36 + data.size())) + "WAVE" + "fmt " + u32(16) +
         u16(1) + u16(1) + u32(8000) + u32(16000) + u16(2) + u16(16) + "data" +
         u32(static_cast<std::uint32_t>(data.size())) + data;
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

class Music : public ::testing::Test {
 protected:
  TempDir data;
  std::unique_ptr<ServerProcess> server;
  std::string id;
  void SetUp() override {
    server = std::make_unique<ServerProcess>(data.path());
    const auto r = http(server->port(), "POST", "/api/scores", sample_score(), "text/plain");
    ASSERT_EQ(r.status, 201u) << r.body;
    id = json::parse(r.body).at("id");
  }
  std::string url() const { return "/api/scores/" + id + "/music"; }
  HttpResult put(const std::string& body, const std::string& type) {
    return http(server->port(), "PUT", url(), body, type);
  }
  HttpResult get(const std::map<std::string, std::string>& headers = {}) {
    return http(server->port(), "GET", url(), "", "", headers);
  }
};

TEST_F(Music, UploadThenGetHeadReplaceDelete) {
  expect_problem(get(), 404, "has no music");
  const std::string audio = wav(4000);
  const auto created = put(audio, "audio/wav");
  ASSERT_EQ(created.status, 201u) << created.body;
  EXPECT_EQ(created.header("location"), url());
  const auto meta = json::parse(created.body);
  EXPECT_EQ(meta.at("bytes"), audio.size());
  EXPECT_EQ(meta.at("content_type"), "audio/wav");
  const std::string etag = meta.at("etag");
  EXPECT_EQ(created.header("etag"), etag);
  ASSERT_EQ(etag.size(), 66u);  // "<64 hex digits>"

  const auto got = get();
  ASSERT_EQ(got.status, 200u);
  EXPECT_EQ(got.body, audio);
  EXPECT_EQ(got.header("content-type"), "audio/wav");
  EXPECT_EQ(got.header("etag"), etag);
  EXPECT_EQ(got.header("accept-ranges"), "bytes");
  EXPECT_EQ(got.header("cache-control"), "no-cache");

  const auto head = http(server->port(), "HEAD", url());
  EXPECT_EQ(head.status, 200u);
  EXPECT_EQ(head.header("content-length"), std::to_string(audio.size()));
  EXPECT_EQ(head.header("etag"), etag);
  EXPECT_TRUE(head.body.empty());

  // a different recording replaces it: 200, a new ETag
  const std::string other = wav(100);
  const auto replaced = put(other, "audio/x-wav");
  ASSERT_EQ(replaced.status, 200u) << replaced.body;
  EXPECT_NE(json::parse(replaced.body).at("etag"), etag);
  EXPECT_EQ(get().body, other);

  EXPECT_EQ(http(server->port(), "DELETE", url()).status, 204u);
  expect_problem(get(), 404, "has no music");
  expect_problem(http(server->port(), "DELETE", url()), 404, "has no music");
}

TEST_F(Music, RangesAre206AndOutsideIs416) {
  const std::string audio = wav(3000);
  ASSERT_EQ(put(audio, "audio/wav").status, 201u);
  const std::string n = std::to_string(audio.size());
  const auto mid = get({{"Range", "bytes=100-1099"}});
  ASSERT_EQ(mid.status, 206u) << mid.body;
  EXPECT_EQ(mid.body, audio.substr(100, 1000));
  EXPECT_EQ(mid.header("content-range"), "bytes 100-1099/" + n);
  EXPECT_EQ(mid.header("content-length"), "1000");
  const auto open = get({{"Range", "bytes=5000-"}});
  ASSERT_EQ(open.status, 206u);
  EXPECT_EQ(open.body, audio.substr(5000));
  const auto suffix = get({{"Range", "bytes=-10"}});
  ASSERT_EQ(suffix.status, 206u);
  EXPECT_EQ(suffix.body, audio.substr(audio.size() - 10));
  const auto past_end = get({{"Range", "bytes=10-999999"}});  // clipped to the end
  ASSERT_EQ(past_end.status, 206u);
  EXPECT_EQ(past_end.body, audio.substr(10));
  const auto outside = get({{"Range", "bytes=" + n + "-"}});
  expect_problem(outside, 416);
  EXPECT_EQ(outside.header("content-range"), "bytes */" + n);
  // several ranges, a malformed one, or an If-Range for another version: the whole body
  EXPECT_EQ(get({{"Range", "bytes=0-1,5-6"}}).status, 200u);
  EXPECT_EQ(get({{"Range", "bytes=9-3"}}).status, 200u);
  const auto stale = get({{"Range", "bytes=0-9"}, {"If-Range", "\"something-else\""}});
  EXPECT_EQ(stale.status, 200u);
  EXPECT_EQ(stale.body, audio);
  const auto fresh = get({{"Range", "bytes=0-9"}, {"If-Range", get().header("etag")}});
  EXPECT_EQ(fresh.status, 206u);
  const auto head = http(server->port(), "HEAD", url(), "", "", {{"Range", "bytes=0-99"}});
  EXPECT_EQ(head.status, 206u);
  EXPECT_EQ(head.header("content-length"), "100");
}

TEST_F(Music, IfNoneMatchRevalidatesWith304) {
  ASSERT_EQ(put(wav(500), "audio/wav").status, 201u);
  const std::string etag = get().header("etag");
  const auto same = get({{"If-None-Match", etag}});
  EXPECT_EQ(same.status, 304u);
  EXPECT_TRUE(same.body.empty());
  EXPECT_EQ(same.header("etag"), etag);
  EXPECT_EQ(get({{"If-None-Match", "\"x\", W/" + etag}}).status, 304u);  // a list, weak form
  EXPECT_EQ(get({{"If-None-Match", "*"}}).status, 304u);
  EXPECT_EQ(get({{"If-None-Match", "\"an-older-one\""}}).status, 200u);
}

TEST_F(Music, BadAudioIs422AndNothingIsStored) {
  // not audio at all
  expect_problem(put("<!doctype html><html></html>", "audio/mpeg"), 422,
                 "3C 21 64 6F 63 74 79 70");
  // audio, but not what the header says
  const auto mismatch = put(wav(10), "audio/ogg");
  expect_problem(mismatch, 422, "Content-Type says audio/ogg but the bytes are audio/wav");
  EXPECT_EQ(json::parse(mismatch.body).at("type"), "urn:arabesque:problem:invalid-audio");
  expect_problem(put("", "audio/wav"), 422, "0 bytes");
  // not an audio type
  expect_problem(put(wav(10), "text/plain"), 415, "audio/mpeg");
  expect_problem(get(), 404, "has no music");
  // every magic the service knows is accepted under its type
  const std::string id3 = std::string("ID3\x04\x00\x00\x00\x00\x00\x00", 10);
  EXPECT_EQ(put(id3, "audio/mpeg").status, 201u);
  EXPECT_EQ(put(std::string("\xFF\xFB\x90\x64", 4) + "mp3 frame", "audio/mpeg").status, 200u);
  EXPECT_EQ(put(std::string("\xFF\xF1\x50\x80", 4) + "adts frame", "audio/aac").status, 200u);
  EXPECT_EQ(put(std::string("\0\0\0\x20", 4) + "ftypM4A ", "audio/mp4").status, 200u);
  EXPECT_EQ(put("OggS\x00\x02", "audio/ogg").status, 200u);
  EXPECT_EQ(put("fLaC\x00\x00\x00\x22", "audio/flac").status, 200u);
  EXPECT_EQ(put(std::string("\x1A\x45\xDF\xA3\x9F\x42\x82\x84webm", 12), "audio/webm").status,
            200u);
  expect_problem(put(std::string("\x1A\x45\xDF\xA3\x9F\x42\x82\x88matroska", 16), "audio/webm"),
                 422);
}

TEST_F(Music, TheLimitIs64MiBForThisRouteOnly) {
  const std::string head = "PUT " + url() +
                           " HTTP/1.1\r\nHost: localhost\r\nContent-Type: audio/wav\r\n"
                           "Connection: close\r\nContent-Length: ";
  const std::string over = raw_exchange(
      server->port(), head + std::to_string(server::http::kMaxMusicBody + 1) + "\r\n\r\n");
  EXPECT_EQ(over.rfind("HTTP/1.1 413", 0), 0u) << over.substr(0, 200);
  EXPECT_NE(over.find(std::to_string(server::http::kMaxMusicBody)), std::string::npos);
  // exactly the limit is stored
  std::string big = wav(1000);
  big.resize(server::http::kMaxMusicBody, '\x55');
  const auto at_limit = put(big, "audio/wav");
  ASSERT_EQ(at_limit.status, 201u) << at_limit.body;
  const auto tail = get({{"Range", "bytes=-4"}});
  EXPECT_EQ(tail.body, "\x55\x55\x55\x55");
  // the other routes keep their limits
  const std::string rooms = raw_exchange(
      server->port(), "POST /api/rooms HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
                      "application/json\r\nConnection: close\r\nContent-Length: " +
                          std::to_string(server::http::kMaxOtherBody + 1) + "\r\n\r\n");
  EXPECT_EQ(rooms.rfind("HTTP/1.1 413", 0), 0u) << rooms.substr(0, 200);
  const std::string score = raw_exchange(
      server->port(), "PUT /api/scores/" + id + " HTTP/1.1\r\nHost: localhost\r\nContent-Type: "
                      "text/plain\r\nConnection: close\r\nContent-Length: " +
                          std::to_string(server::http::kMaxScoreBody + 1) + "\r\n\r\n");
  EXPECT_EQ(score.rfind("HTTP/1.1 413", 0), 0u) << score.substr(0, 200);
}

TEST_F(Music, UnknownScoreIs404AndDeletingTheScoreDeletesItsMusic) {
  expect_problem(http(server->port(), "PUT", "/api/scores/nope/music", wav(10), "audio/wav"), 404,
                 "no score nope");
  expect_problem(http(server->port(), "GET", "/api/scores/nope/music"), 404, "no score nope");
  ASSERT_EQ(put(wav(10), "audio/wav").status, 201u);
  ASSERT_EQ(http(server->port(), "DELETE", "/api/scores/" + id).status, 204u);
  expect_problem(get(), 404, "no score");  // (the store test checks that the row is gone)
}

TEST_F(Music, TheHelloNamesTheMusicAndTheRoomHearsAChange) {
  const auto room = http(server->port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json");
  ASSERT_EQ(room.status, 201u) << room.body;
  const std::string rid = json::parse(room.body).at("id");
  {
    WsClient ws(server->port(), "/ws/rooms/" + rid);
    ASSERT_TRUE(ws.open());
    const auto hello = ws.read_type("hello");
    ASSERT_TRUE(hello);
    EXPECT_TRUE(json::parse(*hello).at("music").is_null());
    ASSERT_EQ(put(wav(200), "audio/wav").status, 201u);
    const auto changed = ws.read_type("music");
    ASSERT_TRUE(changed);
    const auto m = json::parse(*changed).at("music");
    EXPECT_EQ(m.at("url"), url());
    EXPECT_EQ(m.at("etag"), get().header("etag"));
    EXPECT_EQ(m.at("content_type"), "audio/wav");
    EXPECT_EQ(m.at("offset"), 0.0);
  }
  WsClient late(server->port(), "/ws/rooms/" + rid);
  const auto hello = late.read_type("hello");
  ASSERT_TRUE(hello);
  EXPECT_EQ(json::parse(*hello).at("music").at("etag"), get().header("etag"));
}

// The alignment through the API (GET/PUT /api/scores/{id}/music/alignment, server/http/api.cpp):
// a new revision whose `music` statements are the body's, the rest of the text unchanged, and
// the compiled timing (the hello's bars and offset) following it.
TEST_F(Music, AnAlignmentPutIsANewRevisionThatTheRoomsTimingFollows) {
  const std::string aurl = url() + "/alignment";
  const auto first = http(server->port(), "GET", aurl);
  ASSERT_EQ(first.status, 200u) << first.body;
  EXPECT_EQ(json::parse(first.body),
            (json{{"score_id", id}, {"revision", 1}, {"offset", 0.0}, {"markers", json::array()}}));
  // 120 bpm, 3/4: bar 3 count 1 is beat 6; 6 beats in 4 s of the recording is 90 bpm
  const json body = {{"offset", 2.5}, {"markers", {{{"bar", 3}, {"time", 6.5}}}}};
  const auto put = http(server->port(), "PUT", aurl, body.dump(), "application/json");
  ASSERT_EQ(put.status, 200u) << put.body;
  EXPECT_EQ(put.header("content-location"), "/api/scores/" + id + "?revision=2");
  const json want = {{"score_id", id},
                     {"revision", 2},
                     {"offset", 2.5},
                     {"markers", {{{"bar", 3}, {"count", 1.0}, {"time", 6.5}}}}};
  EXPECT_EQ(json::parse(put.body), want);
  EXPECT_EQ(json::parse(http(server->port(), "GET", aurl).body), want);
  EXPECT_EQ(json::parse(http(server->port(), "GET", aurl + "?revision=1").body).at("offset"), 0.0);

  // the text: the statements before the timeline, every other line as it was
  std::string text = json::parse(http(server->port(), "GET", "/api/scores/" + id).body).at("text");
  const std::string statements = "music at 2.5\nmusic bar 3 at 6.5\n";
  const auto at = text.find(statements);
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_EQ(text.substr(at + statements.size(), 6), "bar 1\n");
  EXPECT_EQ(text.erase(at, statements.size()), sample_score());

  // a room made now plays revision 2 with the recording's timing
  ASSERT_EQ(this->put(wav(200), "audio/wav").status, 201u);
  const auto room = http(server->port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json");
  ASSERT_EQ(room.status, 201u) << room.body;
  WsClient ws(server->port(), "/ws/rooms/" + json::parse(room.body).at("id").get<std::string>());
  const auto hello = ws.read_type("hello");
  ASSERT_TRUE(hello);
  const auto h = json::parse(*hello);
  EXPECT_EQ(h.at("score").at("revision"), 2);
  EXPECT_EQ(h.at("music").at("offset"), 2.5);
  const auto& bars = h.at("timeline").at("bars");
  EXPECT_NEAR(bars[1].at("start").get<double>(), 2.0, 1e-9) << "bar 2: 3 of the 6 beats";
  EXPECT_NEAR(bars[2].at("start").get<double>(), 4.0, 1e-9) << "bar 3 at 6.5 - 2.5 s";

  // offset 0 and no markers: the statements go, and the text is the first revision's again
  const auto reset = http(server->port(), "PUT", aurl, R"({"offset":0})", "application/json");
  ASSERT_EQ(reset.status, 200u) << reset.body;
  EXPECT_EQ(json::parse(reset.body).at("revision"), 3);
  EXPECT_EQ(json::parse(http(server->port(), "GET", "/api/scores/" + id).body).at("text"),
            sample_score());
}

TEST_F(Music, AnAlignmentIsValidatedLikeTheStatementsAndABadOneStoresNothing) {
  const std::string aurl = url() + "/alignment";
  const auto put = [&](const std::string& body, const std::string& type = "application/json") {
    return http(server->port(), "PUT", aurl, body, type);
  };
  // the same marker in the BMN text and through the API: the same message
  std::string bmn = sample_score();
  bmn.insert(bmn.find("bar 1\n"), "music at 5\nmusic bar 2 at 4\n");
  const auto as_text = http(server->port(), "POST", "/api/scores", bmn, "text/plain");
  ASSERT_EQ(as_text.status, 422u) << as_text.body;
  const std::string text_message = json::parse(as_text.body).at("errors")[0].at("message");
  EXPECT_NE(text_message.find("the music marker at bar 2 count 1 (4 s) is not later in the "
                              "recording than bar 1 count 1 (the music offset, at 5 s)"),
            std::string::npos)
      << text_message;
  const auto bad = put(R"({"offset":5,"markers":[{"bar":2,"time":4}]})");
  ASSERT_EQ(bad.status, 422u) << bad.body;
  const auto e = json::parse(bad.body).at("errors");
  ASSERT_EQ(e.size(), 1u) << bad.body;
  EXPECT_EQ(e[0].at("field"), "/markers/0");
  EXPECT_EQ(e[0].at("message"), text_message);

  const std::vector<std::pair<std::string, std::string>> refused = {
      {R"({"offset":-1})", "/offset"},                                     // out of 0-86400
      {R"({"offset":86401})", "/offset"},
      {R"({"markers":[{"bar":1,"count":4,"time":3}]})", "/markers/0"},      // 3/4 has 3 counts
      {R"({"markers":[{"bar":0,"time":3}]})", "/markers/0"},
      {R"({"markers":[{"bar":2,"time":3},{"bar":2,"time":4}]})", "/markers/1"},  // not after
      {R"({"markers":[{"bar":2,"time":0.001}]})", "/markers/0"},           // 1800 bpm
  };
  for (const auto& [body, field] : refused) {
    const auto r = put(body);
    ASSERT_EQ(r.status, 422u) << body << ": " << r.body;
    EXPECT_EQ(json::parse(r.body).at("errors")[0].at("field"), field) << body;
  }
  for (const std::string body :
       {"[]", "not json", R"({"offset":"2"})", R"({"tempo":1})", R"({"markers":{}})",
        R"({"markers":[3]})", R"({"markers":[{"bar":2.5,"time":3}]})",
        R"({"markers":[{"bar":2}]})", R"({"markers":[{"bar":2,"time":3,"beat":1}]})",
        R"({"markers":[{"bar":2,"count":"1","time":3}]})"}) {
    const auto r = put(body);
    EXPECT_EQ(r.status, 400u) << body << ": " << r.body;
  }
  EXPECT_EQ(put(R"({"offset":1})", "text/plain").status, 415u);
  EXPECT_EQ(http(server->port(), "PUT", "/api/scores/s-none/music/alignment", R"({"offset":1})",
                 "application/json")
                .status,
            404u);
  const auto now = json::parse(http(server->port(), "GET", aurl).body);
  EXPECT_EQ(now.at("revision"), 1) << "nothing was stored";
  EXPECT_EQ(now.at("offset"), 0.0);
}

TEST(MusicServer, AnAlignmentSurvivesKill9) {
  TempDir data;
  std::string id;
  {
    ServerProcess s(data.path());
    id = json::parse(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain").body)
             .at("id");
    const auto r = http(s.port(), "PUT", "/api/scores/" + id + "/music/alignment",
                        R"({"offset":1.25,"markers":[{"bar":4,"count":2,"time":9.75}]})",
                        "application/json");
    ASSERT_EQ(r.status, 200u) << r.body;
    EXPECT_EQ(s.stop(SIGKILL), 128 + SIGKILL);
  }
  ServerProcess again(data.path());
  const auto r = http(again.port(), "GET", "/api/scores/" + id + "/music/alignment");
  ASSERT_EQ(r.status, 200u) << r.body;
  EXPECT_EQ(json::parse(r.body),
            (json{{"score_id", id},
                  {"revision", 2},
                  {"offset", 1.25},
                  {"markers", {{{"bar", 4}, {"count", 2.0}, {"time", 9.75}}}}}));
}

TEST(MusicServer, StoredMusicSurvivesKill9) {
  TempDir data;
  std::string id, etag;
  const std::string audio = wav(20000);
  {
    ServerProcess s(data.path());
    id = json::parse(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain").body)
             .at("id");
    const auto r = http(s.port(), "PUT", "/api/scores/" + id + "/music", audio, "audio/wav");
    ASSERT_EQ(r.status, 201u) << r.body;
    etag = r.header("etag");
    EXPECT_EQ(s.stop(SIGKILL), 128 + SIGKILL);
  }
  ServerProcess again(data.path());
  const auto r = http(again.port(), "GET", "/api/scores/" + id + "/music");
  ASSERT_EQ(r.status, 200u);
  EXPECT_EQ(r.body, audio);
  EXPECT_EQ(r.header("etag"), etag);
}

}  // namespace
