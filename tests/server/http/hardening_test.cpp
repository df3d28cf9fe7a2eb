// What an operator and an attacker try against the real `arabesque serve` (README, "Security
// and limits"): shutdown with work in flight, idle-connection floods, file-descriptor
// exhaustion, unbounded exports, DNS rebinding, request smuggling, token leaks, origins,
// security headers, damaged databases and a lagging tablet's discontinuity bit.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"
#include "server/http/api.hpp"
#include "server/http/session.hpp"
#include "server/http/sha256.hpp"
#include "tests/server/support/harness.hpp"
#include "tests/server/support/sanitizer.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;
using namespace std::chrono_literals;

void expect_problem(const HttpResult& r, unsigned status) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.header("content-type"), "application/problem+json") << r.status;
}

std::string post_score(unsigned short port, const std::string& text = sample_score()) {
  const auto r = http(port, "POST", "/api/scores", text, "text/plain");
  EXPECT_EQ(r.status, 201u) << r.body;
  return json::parse(r.body, nullptr, false).value("id", "");
}

std::string head_of(const std::string& raw) { return raw.substr(0, raw.find("\r\n")); }

// A valid score that lasts `bars` bars of 16 counts at 20 bpm: long in time, short in text.
std::string long_score(int bars) {
  return "bmn 1\ntitle \"Long\"\ntempo 20 bpm\nmeter 16/1\ndancer A\nbar 1\nframe A at 1\n"
         "  feet first\n  arms fifth-en-bas\nbar " +
         std::to_string(bars) + "\nframe A at 1\n  feet first\n  arms second\n";
}

// ---- 1. shutdown with a request still open

TEST(Hardening, SigtermWithARequestBodyHalfSentExitsZero) {
  TempDir data;
  ServerProcess s(data.path());
  const int fd = idle_connection(s.port());
  ASSERT_GE(fd, 0);
  const std::string head =
      "POST /api/scores HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/plain\r\n"
      "Content-Length: 1000\r\n\r\n0123456789";
  ASSERT_EQ(::write(fd, head.data(), head.size()), static_cast<ssize_t>(head.size()));
  std::this_thread::sleep_for(300ms);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(s.stop(SIGTERM, 10s), 0) << s.log();
  EXPECT_LT(std::chrono::steady_clock::now() - start, 7s) << "within the 5 s drain limit";
  EXPECT_EQ(s.log().find("double free"), std::string::npos) << s.log();
  EXPECT_NE(s.log().find("stopped"), std::string::npos) << s.log();
  ::close(fd);
}

TEST(Hardening, SigtermWhileExportsRunExitsZero) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id = post_score(s.port(), long_score(35));  // 27 min: 49k frames to write
  std::vector<std::thread> clients;
  for (int i = 0; i < 2; ++i)
    clients.emplace_back([&] {
      try {
        http(s.port(), "GET", "/api/scores/" + id + "/export.bvh", {}, {}, {}, 10s);
      } catch (const std::exception&) {
      }
    });
  std::this_thread::sleep_for(100ms);
  // An export in flight is finished before the worker pool stops (about 3 s for these 49k frames in
  // the plain build; about 9 s under ThreadSanitizer, ARABESQUE_SANITIZED, so its exit is given
  // longer). What is checked here is the clean exit, not its time.
  const auto limit = std::getenv("ARABESQUE_SANITIZED") ? 40s : 10s;
  EXPECT_EQ(s.stop(SIGTERM, limit), 0) << s.log();
  for (auto& c : clients) c.join();
  EXPECT_EQ(s.log().find("double free"), std::string::npos) << s.log();
}

// ---- 2. idle connections and file descriptors

TEST(Hardening, IdleConnectionsDoNotStarveHealthChecksOrJoins) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id = post_score(s.port());
  const auto room = http(s.port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json");
  ASSERT_EQ(room.status, 201u);
  const std::string rid = json::parse(room.body).at("id");
  std::vector<int> idle;
  const std::size_t flood = server::http::kMaxConnections + server::http::kReserveConnections + 40;
  for (std::size_t i = 0; i < flood; ++i) {
    const int fd = idle_connection(s.port());
    ASSERT_GE(fd, 0) << i;
    idle.push_back(fd);
  }
  std::this_thread::sleep_for(300ms);
  // each answer is awaited for less than the head timeout under pressure, after which the idle
  // connections would be closed anyway: a starved request still fails, a machine busy with
  // other tests (the flood's closes and accepts are thousands of system calls) does not
  const auto patience = server::http::kPressureReadTimeout - 1s;
  int answered = 0;
  for (int i = 0; i < 10; ++i) {
    try {
      if (http(s.port(), "GET", "/livez", {}, {}, {}, patience).status == 200) ++answered;
    } catch (const std::exception&) {
    }
  }
  EXPECT_EQ(answered, 10) << "every health check answered while " << flood << " idle connections are open";
  WsClient viewer(s.port(), "/ws/rooms/" + rid);
  EXPECT_TRUE(viewer.open());
  EXPECT_TRUE(viewer.read_type("hello"));
  // the same flood again, as an attacker re-opening what was evicted
  for (int& fd : idle) {
    ::close(fd);
    fd = idle_connection(s.port());
  }
  EXPECT_EQ(http(s.port(), "GET", "/readyz", {}, {}, {}, patience).status, 200u);
  EXPECT_EQ(http(s.port(), "GET", "/api/scores", {}, {}, {}, patience).status, 200u);
  for (int fd : idle)
    if (fd >= 0) ::close(fd);
}

TEST(Hardening, OutOfFileDescriptorsBacksOffAndSaysSo) {
#if ARABESQUE_TEST_ASAN
  // UBSan's vptr check probes memory through a pipe; with no descriptor left it reports every
  // virtual call as an invalid object. The plain and ThreadSanitizer builds run this test.
  GTEST_SKIP() << "the sanitizer runtime itself needs free file descriptors";
#endif
  TempDir data;
  ServerProcess s(data.path(), {"--threads", "1"}, {}, 96);
  EXPECT_NE(s.log().find("open-files limit is 96"), std::string::npos) << s.log();
  std::vector<int> idle;
  for (int i = 0; i < 150; ++i) {
    const int fd = idle_connection(s.port());  // the listen queue takes what accept cannot
    if (fd >= 0) idle.push_back(fd);
  }
  std::this_thread::sleep_for(500ms);
  const double cpu0 = s.cpu_seconds();
  std::this_thread::sleep_for(2s);
  const double cores = (s.cpu_seconds() - cpu0) / 2.0;
  EXPECT_LT(cores, 0.25) << "the accept loop must not spin on EMFILE";
  EXPECT_NE(s.log().find("cannot accept connections"), std::string::npos) << s.log();
  for (int fd : idle) ::close(fd);
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(http(s.port(), "GET", "/livez", {}, {}, {}, 5s).status, 200u);
}

// ---- 3. and 4. exports are bounded; health checks do not wait behind them

TEST(Hardening, AnExportPastTheLimitIs422AndHealthStaysFast) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id = post_score(s.port(), long_score(1000));  // 13 h at 20 bpm
  const auto bvh = http(s.port(), "GET", "/api/scores/" + id + "/export.bvh");
  expect_problem(bvh, 422);
  EXPECT_EQ(json::parse(bvh.body).at("type"), "urn:arabesque:problem:export-too-long");
  expect_problem(http(s.port(), "GET", "/api/scores/" + id + "/export.glb"), 422);
  // a score past the bar limit is refused when it is submitted
  const auto huge = http(s.port(), "POST", "/api/scores", long_score(1000000), "text/plain");
  expect_problem(huge, 422);
  EXPECT_NE(huge.body.find("at most"), std::string::npos) << huge.body;

  // exports within the limit run one at a time; /livez answers meanwhile
  const std::string ok = post_score(s.port(), long_score(30));  // 23 min: 42k frames
  std::vector<unsigned> statuses(3, 0);
  std::vector<std::thread> clients;
  for (std::size_t i = 0; i < statuses.size(); ++i)
    clients.emplace_back([&, i] {
      try {
        statuses[i] = http(s.port(), "GET", "/api/scores/" + ok + "/export.glb", {}, {}, {}, 60s).status;
      } catch (const std::exception&) {
      }
    });
  std::this_thread::sleep_for(50ms);
  for (int i = 0; i < 5; ++i)
    EXPECT_EQ(http(s.port(), "GET", "/livez", {}, {}, {}, 1500ms).status, 200u);
  for (auto& c : clients) c.join();
  for (unsigned st : statuses) EXPECT_TRUE(st == 200u || st == 503u || st == 422u) << st;
}

// ---- 5. DNS rebinding

TEST(Hardening, WithoutATokenOnlyThisServicesHostNamesAreAnswered) {
  TempDir data;
  ServerProcess s(data.path(), {"--allowed-host", "studio.example"});
  const std::string id = post_score(s.port());
  const std::string port = std::to_string(s.port());
  const std::map<std::string, std::string> rebound = {
      {"Host", "rebind.attacker.example:" + port},
      {"Origin", "http://rebind.attacker.example:" + port}};
  expect_problem(http(s.port(), "DELETE", "/api/scores/" + id, {}, {}, rebound), 403);
  expect_problem(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain", rebound), 403);
  expect_problem(http(s.port(), "GET", "/api/scores", {}, {}, rebound), 403);
  EXPECT_EQ(http(s.port(), "GET", "/api/scores/" + id).status, 200u) << "not deleted";
  const auto room = http(s.port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json");
  const std::string rid = json::parse(room.body).at("id");
  WsClient ws(s.port(), "/ws/rooms/" + rid + "?role=conductor", rebound);
  EXPECT_FALSE(ws.open());
  EXPECT_EQ(ws.refused_status(), 403u);
  for (const std::string& host : std::vector<std::string>{"localhost:" + port, "LOCALHOST",
                                                          "127.0.0.1:" + port, "[::1]:" + port,
                                                          "studio.example:" + port, "app.localhost"})
    EXPECT_EQ(http(s.port(), "GET", "/api/scores", {}, {}, {{"Host", host}}).status, 200u) << host;

  // with a token, the token guards writes: any Host is answered
  TempDir data2;
  ServerProcess t(data2.path(), {"--token", "0123456789abcdef0123"});
  EXPECT_EQ(http(t.port(), "GET", "/api/scores", {}, {}, {{"Host", "tablets.example"}}).status, 200u);
}

// ---- 6. request smuggling

TEST(Hardening, UnknownTransferCodingsAreRefusedAndNoBodyRunsAsARequest) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id = post_score(s.port());
  const std::string smuggled =
      "DELETE /api/scores/" + id + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\n\r\n";
  for (const std::string coding :
       {"identity", "gzip", "xchunked", "chunked, identity", "gzip, chunked"}) {
    const std::string raw = raw_exchange(
        s.port(), "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\nTransfer-Encoding: " + coding +
                      "\r\n\r\n" + smuggled);
    EXPECT_EQ(head_of(raw), "HTTP/1.1 501 Not Implemented") << coding << "\n" << raw;
    EXPECT_EQ(raw.find("HTTP/1.1 204"), std::string::npos) << coding << ": the body ran\n" << raw;
  }
  EXPECT_EQ(http(s.port(), "GET", "/api/scores/" + id).status, 200u) << "the score is still there";
  // Transfer-Encoding with Content-Length, and on HTTP/1.0
  EXPECT_EQ(head_of(raw_exchange(s.port(), "POST /api/scores HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                                           "Transfer-Encoding: chunked\r\nContent-Length: 5\r\n\r\n"
                                           "0\r\n\r\n")),
            "HTTP/1.1 400 Bad Request");
  EXPECT_EQ(head_of(raw_exchange(s.port(), "GET /livez HTTP/1.0\r\nTransfer-Encoding: chunked\r\n\r\n"
                                           "0\r\n\r\n")),
            "HTTP/1.0 400 Bad Request");
  // Host: none on HTTP/1.1, or two
  EXPECT_EQ(head_of(raw_exchange(s.port(), "GET /livez HTTP/1.1\r\n\r\n")), "HTTP/1.1 400 Bad Request");
  EXPECT_EQ(head_of(raw_exchange(s.port(), "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\nHost: "
                                           "127.0.0.1\r\n\r\n")),
            "HTTP/1.1 400 Bad Request");
  EXPECT_EQ(head_of(raw_exchange(s.port(), "GET /livez HTTP/1.0\r\n\r\n")), "HTTP/1.0 200 OK");
  // a real chunked body still works
  const std::string text = sample_score();
  std::ostringstream chunked;
  chunked << "POST /api/scores HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/plain\r\n"
          << "Transfer-Encoding: chunked\r\nConnection: close\r\n\r\n"
          << std::hex << text.size() << "\r\n" << text << "\r\n0\r\n\r\n";
  EXPECT_EQ(head_of(raw_exchange(s.port(), chunked.str())), "HTTP/1.1 201 Created");
}

// ---- 7. and 8. the token and the origins

TEST(Hardening, TheTokenIsRedactedInTheLogHoweverItsKeyIsSpelled) {
  TempDir data;
  const std::string token = "T0ken-that-must-never-be-logged";
  ServerProcess s(data.path(), {"--token", token});
  const auto r = http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                      {{"Authorization", "Bearer " + token}});
  const std::string id = json::parse(r.body).at("id");
  const auto room = http(s.port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json", {{"Authorization", "Bearer " + token}});
  const std::string rid = json::parse(room.body).at("id");
  WsClient a(s.port(), "/ws/rooms/" + rid + "?role=conductor&%74oken=" + token);
  EXPECT_TRUE(a.open());
  WsClient b(s.port(), "/ws/rooms/" + rid + "?role=conductor&tok%65n=" + token + "x");
  EXPECT_FALSE(b.open());
  http(s.port(), "GET", "/api/scores?%54OKEN=" + token);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(s.log().find(token), std::string::npos) << s.log();
  EXPECT_EQ(server::http::redact_query("/ws/rooms/r?role=conductor&%74oken=abc&x=1"),
            "/ws/rooms/r?role=conductor&%74oken=-&x=1");
  EXPECT_EQ(server::http::redact_query("/a?%zz=secret"), "/a?%zz=-");
}

TEST(Hardening, TheOwnOriginStaysAllowedBesideTheConfiguredOnes) {
  TempDir data;
  ServerProcess s(data.path(), {"--origin", "http://Tablet.local:8080/"});
  const std::string own = "http://127.0.0.1:" + std::to_string(s.port());
  for (const std::string& origin :
       std::vector<std::string>{own, own + "/", "HTTP://127.0.0.1:" + std::to_string(s.port()),
                                "http://tablet.local:8080"})
    EXPECT_EQ(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                   {{"Origin", origin}})
                  .status,
              201u)
        << origin;
  expect_problem(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain",
                      {{"Origin", "http://tablet.local:8081"}}),
                 403);
  EXPECT_EQ(server::http::normalize_origin("HTTPS://A.Example:443/"), "https://a.example");
  EXPECT_EQ(server::http::normalize_origin("http://a.example:80"), "http://a.example");
}

TEST(Hardening, AShortTokenOrContradictoryFlagsDoNotStart) {
  TempDir data;
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{"--token", " "}, {"--token", "a"},
        {"--token", "0123456789abcdef", "--no-token"}}) {
    try {
      ServerProcess s(data.path(), flags);
      ADD_FAILURE() << "started with " << flags[1];
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("--token"), std::string::npos) << e.what();
    }
  }
}

// ---- 9. security headers

TEST(Hardening, ThePageAndTheApiCarrySecurityHeaders) {
  TempDir data, web;
  const std::string importmap = "\n  {\"imports\": {\"three\": \"./vendor/three.js\"}}\n  ";
  std::ofstream(web.path() + "/index.html")
      << "<!doctype html><html><head><script type=\"importmap\">" << importmap
      << "</script><script type=\"module\" src=\"app.js\"></script></head><body></body></html>";
  ServerProcess s(data.path(), {"--web", web.path()});
  const auto page = http(s.port(), "GET", "/");
  ASSERT_EQ(page.status, 200u);
  const std::string csp = page.header("content-security-policy");
  EXPECT_NE(csp.find("default-src 'self'"), std::string::npos) << csp;
  EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << csp;
  // sha256 of the import map's text, as a browser computes it (echo -n ... | sha256sum | base64)
  const auto digest = server::http::sha256(importmap);
  EXPECT_NE(csp.find("'sha256-" + server::http::base64(digest.data(), digest.size()) + "'"),
            std::string::npos)
      << csp;
  EXPECT_EQ(page.header("x-frame-options"), "DENY");
  EXPECT_EQ(page.header("referrer-policy"), "no-referrer");
  EXPECT_EQ(page.header("x-content-type-options"), "nosniff");
  const auto api = http(s.port(), "GET", "/api/scores");
  EXPECT_EQ(api.header("x-content-type-options"), "nosniff");
  EXPECT_EQ(api.header("referrer-policy"), "no-referrer");
  EXPECT_EQ(http(s.port(), "GET", "/nope.js").header("x-content-type-options"), "nosniff");
}

TEST(Hardening, Sha256MatchesTheStandardVectors) {
  auto hex = [](const std::array<std::uint8_t, 32>& d) {
    std::string s;
    for (auto b : d) {
      static constexpr char k[] = "0123456789abcdef";
      s += k[b >> 4];
      s += k[b & 15];
    }
    return s;
  };
  EXPECT_EQ(hex(server::http::sha256("")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(hex(server::http::sha256("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hex(server::http::sha256("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq")),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(hex(server::http::sha256(std::string(1000, 'a'))),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
  const std::uint8_t man[] = {'M', 'a', 'n'};
  EXPECT_EQ(server::http::base64(man, 3), "TWFu");
  EXPECT_EQ(server::http::base64(man, 2), "TWE=");
  EXPECT_EQ(server::http::base64(man, 1), "TQ==");
}

// ---- 10. a damaged database does not start as healthy

// Writes `bytes` of garbage at `offset` of `path`.
void scribble(const std::string& path, std::uint64_t offset, std::size_t bytes) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  ASSERT_TRUE(f) << path;
  f.seekp(static_cast<std::streamoff>(offset));
  const std::string junk(bytes, '\x5a');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

std::string start_failure(const std::string& dir) {
  try {
    ServerProcess s(dir);
    return {};
  } catch (const std::runtime_error& e) {
    return e.what();
  }
}

TEST(Hardening, ACorruptDatabaseRefusesToStartNamingTheFile) {
  TempDir data;
  {
    ServerProcess s(data.path());
    for (int i = 0; i < 60; ++i) post_score(s.port());
    EXPECT_EQ(s.stop(SIGTERM), 0);
  }
  {
    ServerProcess s(data.path());
    EXPECT_NE(s.log().find("60 scores"), std::string::npos) << "the start-up line counts them";
    EXPECT_EQ(s.stop(SIGTERM), 0);
  }
  const std::string db = data.path() + "/arabesque.db";
  ASSERT_GE(std::filesystem::file_size(db), 10u * 4096u);
  scribble(db, 2 * 4096, 8 * 4096);  // 8 pages after the schema
  const std::string why = start_failure(data.path());
  EXPECT_NE(why.find("arabesque.db"), std::string::npos) << why;
  EXPECT_NE(why.find("integrity"), std::string::npos) << why;
}

TEST(Hardening, AnEmptyDatabaseFileRefusesToStart) {
  TempDir data;
  std::ofstream(data.path() + "/arabesque.db");  // 0 bytes
  const std::string why = start_failure(data.path());
  EXPECT_NE(why.find("is empty (0 bytes)"), std::string::npos) << why;
}

TEST(Hardening, ADamagedWalAfterKill9RefusesToStart) {
  TempDir data;
  {
    ServerProcess s(data.path());
    post_score(s.port());
    EXPECT_EQ(s.stop(SIGKILL), 128 + SIGKILL);
  }
  const std::string wal = data.path() + "/arabesque.db-wal";
  ASSERT_GT(std::filesystem::exists(wal) ? std::filesystem::file_size(wal) : 0u, 32u);
  {
    // an intact WAL after kill -9 is recovered: the acknowledged score is there
    ServerProcess s(data.path());
    EXPECT_NE(s.log().find("1 score"), std::string::npos) << s.log();
    EXPECT_EQ(s.stop(SIGKILL), 128 + SIGKILL);
  }
  ASSERT_TRUE(std::filesystem::exists(wal));
  scribble(wal, 8, 8);  // page size and checkpoint sequence: the header checksum fails
  const std::string why = start_failure(data.path());
  EXPECT_NE(why.find("write-ahead log"), std::string::npos) << why;
}

TEST(Hardening, TheQuotaCountsTheWal) {
  TempDir data;
  ServerProcess s(data.path(), {"--max-db-mib", "1"});
  std::string padded = sample_score();
  for (int i = 0; i < 300; ++i) padded += "# padding padding padding padding padding padding\n";
  int stored = 0;
  for (int i = 0; i < 200; ++i) {
    const auto r = http(s.port(), "POST", "/api/scores", padded, "text/plain");
    if (r.status == 201u) ++stored;
    else {
      expect_problem(r, 507);
      break;
    }
  }
  EXPECT_GT(stored, 5);
  std::uintmax_t total = 0;
  for (const auto& f : std::filesystem::directory_iterator(data.path()))
    if (f.path().filename().string().rfind("arabesque.db", 0) == 0) total += f.file_size();
  EXPECT_LE(total, 1024u * 1024u + 64u * 1024u) << "database + WAL + shm within the quota";
}

// ---- 11. a lagging tablet keeps the discontinuity bit

TEST(Hardening, EveryClientsFirstFrameIsADiscontinuity) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id = post_score(s.port());
  const auto room = http(s.port(), "POST", "/api/rooms", json{{"score_id", id}}.dump(),
                         "application/json");
  const std::string rid = json::parse(room.body).at("id");
  WsClient first(s.port(), "/ws/rooms/" + rid);
  ASSERT_TRUE(first.read_type("hello"));
  std::this_thread::sleep_for(200ms);  // the room's own first frame is long gone
  WsClient later(s.port(), "/ws/rooms/" + rid);
  ASSERT_TRUE(later.read_type("hello"));
  for (int i = 0; i < 3; ++i) {
    auto m = later.read(3s);
    ASSERT_TRUE(m);
    if (m->text) continue;
    const auto f = proto::decode_frame(
        {reinterpret_cast<const std::uint8_t*>(m->data.data()), m->data.size()}, 51);
    ASSERT_TRUE(f);
    EXPECT_TRUE(f.frame.header().flags & proto::kFlagDiscontinuity) << "its first frame";
    break;
  }
}

TEST(Hardening, AReplacedFrameHandsItsDiscontinuityOn) {
  TempDir data;
  ServerProcess s(data.path());
  const std::string id = post_score(s.port());
  const auto room = http(s.port(), "POST", "/api/rooms",
                         json{{"score_id", id}, {"tick_rate", 120}}.dump(), "application/json");
  const std::string rid = json::parse(room.body).at("id");
  WsClient conductor(s.port(), "/ws/rooms/" + rid + "?role=conductor");
  ASSERT_TRUE(conductor.read_type("hello"));
  WsClient slow(s.port(), "/ws/rooms/" + rid, {}, 4096);
  ASSERT_TRUE(slow.read_type("hello"));
  const auto start = std::chrono::steady_clock::now();
  std::thread drain([&] {  // the conductor reads everything
    while (std::chrono::steady_clock::now() - start < 4400ms && conductor.read(1s)) {
    }
  });
  // paused at 0 s, 120 frames a second: within 4 s the slow tablet's socket buffers (~140 kB)
  // are full, a write waits, and each new frame replaces the waiting one
  std::this_thread::sleep_for(4000ms);
  conductor.send_text(R"({"type":"seek","time":4.0})");
  std::this_thread::sleep_for(300ms);
  drain.join();
  // now read: the first frame at or after the seek must carry the bit
  bool seen_seek = false;
  double last_time = -1;
  for (int i = 0; i < 2000 && !seen_seek; ++i) {
    auto m = slow.read(3s);
    ASSERT_TRUE(m) << "stream ended";
    if (m->text) continue;
    const auto f = proto::decode_frame(
        {reinterpret_cast<const std::uint8_t*>(m->data.data()), m->data.size()}, 51);
    ASSERT_TRUE(f);
    const double t = f.frame.header().score_time;
    if (last_time >= 0 && t >= 3.99 && last_time < 3.0) {
      seen_seek = true;
      EXPECT_TRUE(f.frame.header().flags & proto::kFlagDiscontinuity)
          << "the first frame after the seek, from " << last_time << " to " << t;
    }
    last_time = t;
  }
  EXPECT_TRUE(seen_seek);
}

}  // namespace
