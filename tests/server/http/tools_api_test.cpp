// What API tools and operators rely on, against the real `arabesque serve` (server/http/api.hpp,
// server/metrics.hpp): HEAD, OPTIONS and CORS preflights, 400 for malformed ids, a problem type
// per kind of error, RFC 6750's invalid_token, the export routes' query (fps, units, dancer), and
// a /metrics exposition with per-route request series, process_* metrics, build info and the
// store's size that parses as Prometheus text.
#include "server/http/api.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/server/support/harness.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;

std::string problem_type_of(const HttpResult& r) {
  const auto j = json::parse(r.body, nullptr, false);
  return j.is_object() ? j.value("type", std::string()) : std::string();
}

class ToolsApi : public ::testing::Test {
 protected:
  TempDir data;
  std::unique_ptr<ServerProcess> server;
  std::string score_id;
  void start(std::vector<std::string> extra = {}) {
    server = std::make_unique<ServerProcess>(data.path(), std::move(extra));
    const auto r = http(server->port(), "POST", "/api/scores", sample_score(), "text/plain",
                        token_.empty() ? std::map<std::string, std::string>{}
                                       : std::map<std::string, std::string>{
                                             {"Authorization", "Bearer " + token_}});
    ASSERT_EQ(r.status, 201u) << r.body;
    score_id = json::parse(r.body).at("id");
  }
  std::string token_;
};

TEST_F(ToolsApi, HeadHasTheGetsHeadersAndNoBody) {
  start();
  for (const std::string& t : std::vector<std::string>{"/api/scores", "/api/scores/" + score_id, "/livez", "/metrics",
                              "/api/openapi.json", "/api/scores/" + score_id + "/export.bvh"}) {
    const auto get = http(server->port(), "GET", t);
    const auto head = http(server->port(), "HEAD", t);
    EXPECT_EQ(head.status, get.status) << t;
    EXPECT_EQ(head.header("content-type"), get.header("content-type")) << t;
    if (t != "/metrics") {  // the metrics grow with every request
      EXPECT_EQ(head.header("content-length"), std::to_string(get.body.size())) << t;
    }
    EXPECT_TRUE(head.body.empty()) << t;
  }
  // on the wire: the head and nothing after it
  const std::string raw = raw_exchange(
      server->port(), "HEAD /api/scores HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  const std::size_t end = raw.find("\r\n\r\n");
  ASSERT_NE(end, std::string::npos) << raw;
  EXPECT_EQ(raw.size(), end + 4) << "a body after the head: " << raw.substr(end + 4, 80);
  EXPECT_EQ(http(server->port(), "HEAD", "/api/scores/nope").status, 404u);
}

TEST_F(ToolsApi, CorsForTheConfiguredOriginsWithPreflight) {
  start({"--origin", "http://tablet.local:8080"});
  const std::map<std::string, std::string> preflight = {
      {"Origin", "http://tablet.local:8080"},
      {"Access-Control-Request-Method", "PUT"},
      {"Access-Control-Request-Headers", "content-type, authorization"}};
  const auto ok = http(server->port(), "OPTIONS", "/api/scores/" + score_id, "", "", preflight);
  EXPECT_EQ(ok.status, 204u) << ok.body;
  EXPECT_EQ(ok.header("access-control-allow-origin"), "http://tablet.local:8080");
  EXPECT_NE(ok.header("access-control-allow-methods").find("PUT"), std::string::npos);
  EXPECT_NE(ok.header("access-control-allow-methods").find("DELETE"), std::string::npos);
  const std::string headers = ok.header("access-control-allow-headers");
  EXPECT_NE(headers.find("Authorization"), std::string::npos) << headers;
  EXPECT_NE(headers.find("Content-Type"), std::string::npos) << headers;
  EXPECT_FALSE(ok.header("access-control-max-age").empty());
  EXPECT_NE(ok.header("vary").find("Origin"), std::string::npos);

  auto other = preflight;
  other["Origin"] = "http://evil.example";
  const auto bad = http(server->port(), "OPTIONS", "/api/scores/" + score_id, "", "", other);
  EXPECT_EQ(bad.status, 403u);
  EXPECT_TRUE(bad.header("access-control-allow-origin").empty());
  EXPECT_EQ(problem_type_of(bad), "urn:arabesque:problem:forbidden-origin");

  // the actual request from the allowed origin can be read by its page
  const auto get = http(server->port(), "GET", "/api/scores", "", "",
                        {{"Origin", "http://tablet.local:8080"}});
  EXPECT_EQ(get.status, 200u);
  EXPECT_EQ(get.header("access-control-allow-origin"), "http://tablet.local:8080");
  EXPECT_NE(get.header("access-control-expose-headers").find("Location"), std::string::npos);
  // without an Origin: no CORS headers; a plain OPTIONS lists the methods
  EXPECT_TRUE(http(server->port(), "GET", "/api/scores").header("access-control-allow-origin").empty());
  const auto plain = http(server->port(), "OPTIONS", "/api/rooms");
  EXPECT_EQ(plain.status, 204u);
  EXPECT_EQ(plain.header("allow"), "GET, HEAD, POST, OPTIONS");
  EXPECT_EQ(http(server->port(), "OPTIONS", "/api/nothing").status, 404u);
}

TEST_F(ToolsApi, IdsThatBreakThePatternAre400) {
  start();
  for (const std::string& t : std::vector<std::string>{"/api/scores/.x", "/api/scores/" + std::string(65, 'a'),
                              "/api/rooms/a%20b", "/api/scores/a%21/poses"}) {
    const auto r = http(server->port(), "GET", t);
    EXPECT_EQ(r.status, 400u) << t;
    EXPECT_EQ(problem_type_of(r), "urn:arabesque:problem:bad-request") << t;
  }
  EXPECT_EQ(http(server->port(), "GET", "/api/scores/well-formed-but-absent").status, 404u);
}

TEST_F(ToolsApi, EachKindOfErrorHasItsProblemType) {
  start();
  const std::string base = "/api/scores/" + score_id;
  const std::map<std::string, HttpResult> got = {
      {"urn:arabesque:problem:not-found", http(server->port(), "GET", "/api/scores/absent")},
      {"urn:arabesque:problem:method-not-allowed", http(server->port(), "PATCH", base)},
      {"urn:arabesque:problem:bad-request", http(server->port(), "GET", base + "?nope=1")},
      {"urn:arabesque:problem:unsupported-media-type",
       http(server->port(), "POST", "/api/scores", "x", "application/json")},
      {"urn:arabesque:problem:invalid-score",
       http(server->port(), "POST", "/api/scores", "nonsense", "text/plain")},
      {"urn:arabesque:problem:upgrade-required",
       http(server->port(), "GET", "/ws/rooms/absent")},
      {"urn:arabesque:problem:no-such-dancer",
       http(server->port(), "GET", base + "/export.bvh?dancer=Q")},
      {"urn:arabesque:problem:forbidden-origin",
       http(server->port(), "GET", "/api/scores", "", "", {{"Origin", "http://evil.example"}})},
      {"urn:arabesque:problem:forbidden-host",
       http(server->port(), "GET", "/api/scores", "", "", {{"Host", "evil.example"}})},
  };
  for (const auto& [type, r] : got) {
    EXPECT_GE(r.status, 400u) << type;
    EXPECT_EQ(r.header("content-type"), "application/problem+json") << type;
    EXPECT_EQ(problem_type_of(r), type) << r.status << " " << r.body;
  }
}

TEST_F(ToolsApi, AWrongTokenIsInvalidTokenAMissingOneIsNot) {
  token_ = "0123456789abcdef0123";
  start({"--token", token_});
  const auto missing = http(server->port(), "DELETE", "/api/scores/" + score_id);
  EXPECT_EQ(missing.status, 401u);
  EXPECT_EQ(missing.header("www-authenticate"), "Bearer realm=\"arabesque\"");
  EXPECT_EQ(problem_type_of(missing), "urn:arabesque:problem:token-required");
  const auto wrong = http(server->port(), "DELETE", "/api/scores/" + score_id, "", "",
                          {{"Authorization", "Bearer not-the-token-at-all"}});
  EXPECT_EQ(wrong.status, 401u);
  EXPECT_EQ(wrong.header("www-authenticate").rfind("Bearer realm=\"arabesque\", error=\"invalid_token\"", 0),
            0u)
      << wrong.header("www-authenticate");
  EXPECT_EQ(problem_type_of(wrong), "urn:arabesque:problem:invalid-token");
  EXPECT_EQ(http(server->port(), "DELETE", "/api/scores/" + score_id, "", "",
                 {{"Authorization", "Bearer " + token_}})
                .status,
            204u);
}

// The BVH's frame count and frame time.
std::pair<int, double> bvh_frames(const std::string& text) {
  std::smatch m;
  int frames = -1;
  double frame_time = 0.0;
  if (std::regex_search(text, m, std::regex("Frames: (\\d+)"))) frames = std::stoi(m[1]);
  if (std::regex_search(text, m, std::regex("Frame Time: ([0-9.]+)"))) frame_time = std::stod(m[1]);
  return {frames, frame_time};
}

TEST_F(ToolsApi, ExportsTakeFpsUnitsAndDancer) {
  start();
  const std::string base = "/api/scores/" + score_id;
  const auto at30 = http(server->port(), "GET", base + "/export.bvh");
  const auto at12 = http(server->port(), "GET", base + "/export.bvh?fps=12&dancer=B&units=cm");
  ASSERT_EQ(at30.status, 200u) << at30.body;
  ASSERT_EQ(at12.status, 200u) << at12.body;
  const auto [f30, t30] = bvh_frames(at30.body);
  const auto [f12, t12] = bvh_frames(at12.body);
  EXPECT_NEAR(t30, 1.0 / 30.0, 1e-9);
  EXPECT_NEAR(t12, 1.0 / 12.0, 1e-9);
  // the same duration on both grids: last frame = ceil(duration * fps)
  EXPECT_NEAR((f30 - 1) / 30.0, (f12 - 1) / 12.0, 1.0 / 12.0 + 1e-9);
  EXPECT_NE(at12.body.find("ROOT hips\n{\n\tOFFSET 0.000000 0.000000 0.000000\n"), std::string::npos);
  EXPECT_NE(at12.body.find("OFFSET 0.000000 10.000000 -1.000000"), std::string::npos)
      << "centimetres";
  for (const std::string& bad : std::vector<std::string>{"?fps=0", "?fps=1001", "?fps=abc", "?fps=", "?units=inch"}) {
    const auto r = http(server->port(), "GET", base + "/export.bvh" + bad);
    EXPECT_EQ(r.status, 400u) << bad << " " << r.body;
  }
  EXPECT_EQ(http(server->port(), "GET", base + "/export.glb?units=cm").status, 400u);
  const auto solo = http(server->port(), "GET", base + "/export.glb?dancer=B&fps=10");
  ASSERT_EQ(solo.status, 200u);
  const auto all = http(server->port(), "GET", base + "/export.glb?fps=10");
  ASSERT_EQ(all.status, 200u);
  EXPECT_LT(solo.body.size(), all.body.size());
  EXPECT_NE(solo.body.find("\"dancers\":[\"B\"]"), std::string::npos) << "one dancer's animation";
}

// Prometheus text format 0.0.4, as promtool and the scrapers read it: every sample belongs to
// the family of the last # TYPE, families are contiguous and declared once, label values are
// quoted, histograms have cumulative buckets ending at +Inf == _count.
struct Sample {
  std::string name;
  std::map<std::string, std::string> labels;
  double value;
};
std::vector<Sample> parse_exposition(const std::string& text) {
  std::vector<Sample> out;
  std::set<std::string> declared;
  std::string family, type;
  std::istringstream in(text);
  const std::regex sample(R"(^([a-zA-Z_:][a-zA-Z0-9_:]*)(\{(.*)\})? (\S+)$)");
  const std::regex label(R"re(([a-zA-Z_][a-zA-Z0-9_]*)="((?:[^"\\]|\\.)*)")re");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# HELP ", 0) == 0) continue;
    if (line.rfind("# TYPE ", 0) == 0) {
      std::istringstream t(line.substr(7));
      t >> family >> type;
      EXPECT_TRUE(declared.insert(family).second) << family << " declared twice";
      EXPECT_TRUE(type == "counter" || type == "gauge" || type == "histogram") << line;
      continue;
    }
    std::smatch m;
    if (!std::regex_match(line, m, sample)) {
      ADD_FAILURE() << "not a sample line: " << line;
      continue;
    }
    Sample s{m[1], {}, 0.0};
    const std::string v = m[4];
    s.value = v == "+Inf" ? INFINITY : std::stod(v);
    const std::string labels = m[3];
    for (auto it = std::sregex_iterator(labels.begin(), labels.end(), label);
         it != std::sregex_iterator(); ++it)
      s.labels[(*it)[1]] = (*it)[2];
    const bool in_family = s.name == family ||
                           (type == "histogram" && (s.name == family + "_bucket" ||
                                                    s.name == family + "_sum" ||
                                                    s.name == family + "_count"));
    EXPECT_TRUE(in_family) << s.name << " after # TYPE " << family;
    if (type == "counter") {
      EXPECT_GE(s.value, 0.0) << line;
    }
    out.push_back(std::move(s));
  }
  return out;
}

TEST_F(ToolsApi, MetricsByRouteAndStatusProcessBuildAndStore) {
  start();
  for (int i = 0; i < 3; ++i) http(server->port(), "GET", "/api/scores/" + score_id);
  http(server->port(), "GET", "/api/scores/absent");
  // enough work for the kernel's CPU clock (10 ms ticks) to count some
  const auto busy_until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (server->cpu_seconds() < 0.02 && std::chrono::steady_clock::now() < busy_until)
    http(server->port(), "GET", "/api/openapi.json");
  // the server's CPU time before the scrape: the scraped value lies between it and after
  const double cpu_before = server->cpu_seconds();
  const auto res = http(server->port(), "GET", "/metrics");
  ASSERT_EQ(res.status, 200u);
  const std::vector<Sample> samples = parse_exposition(res.body);
  auto find = [&](const std::string& name, const std::map<std::string, std::string>& want) {
    for (const auto& s : samples) {
      if (s.name != name) continue;
      bool all = true;
      for (const auto& [k, v] : want) all = all && s.labels.count(k) && s.labels.at(k) == v;
      if (all) return &s;
    }
    return static_cast<const Sample*>(nullptr);
  };
  const auto* ok = find("arabesque_http_requests_total",
                        {{"route", "/api/scores/{id}"}, {"method", "GET"}, {"status", "200"}});
  ASSERT_TRUE(ok) << res.body;
  EXPECT_EQ(ok->value, 3.0);
  const auto* missing = find("arabesque_http_requests_total",
                             {{"route", "/api/scores/{id}"}, {"method", "GET"}, {"status", "404"}});
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->value, 1.0);
  EXPECT_TRUE(find("arabesque_http_requests_total",
                   {{"route", "/api/scores"}, {"method", "POST"}, {"status", "201"}}));
  // the histogram of the same series: cumulative, +Inf == count == 3
  double prev = 0.0;
  int buckets = 0;
  for (const auto& s : samples)
    if (s.name == "arabesque_http_request_duration_seconds_bucket" &&
        s.labels.at("route") == "/api/scores/{id}" && s.labels.at("status") == "200") {
      EXPECT_GE(s.value, prev);
      prev = s.value;
      ++buckets;
      if (s.labels.at("le") == "+Inf") {
        EXPECT_EQ(s.value, 3.0);
      }
    }
  EXPECT_GE(buckets, 10);
  const auto* count = find("arabesque_http_request_duration_seconds_count",
                           {{"route", "/api/scores/{id}"}, {"status", "200"}});
  ASSERT_TRUE(count);
  EXPECT_EQ(count->value, 3.0);
  const auto* sum = find("arabesque_http_request_duration_seconds_sum",
                         {{"route", "/api/scores/{id}"}, {"status", "200"}});
  ASSERT_TRUE(sum);
  EXPECT_GT(sum->value, 0.0);
  EXPECT_LT(sum->value, 60.0);

  // process_*: against what /proc says of the server
  const auto* cpu = find("process_cpu_seconds_total", {});
  ASSERT_TRUE(cpu);
  // between the server's CPU time before the scrape (made to be at least 0.02 s above) and after
  EXPECT_GE(cpu->value, cpu_before - 1e-9);
  EXPECT_LE(cpu->value, server->cpu_seconds() + 0.5);
  const auto* rss = find("process_resident_memory_bytes", {});
  ASSERT_TRUE(rss);
  EXPECT_NEAR(rss->value / 1024.0, static_cast<double>(server->rss_kib()),
              0.5 * static_cast<double>(server->rss_kib()));
  const auto* fds = find("process_open_fds", {});
  ASSERT_TRUE(fds);
  EXPECT_GE(fds->value, 4.0);  // stdio, the listener, the database
  ASSERT_TRUE(find("process_max_fds", {}));
  EXPECT_GE(find("process_max_fds", {})->value, fds->value);
  const auto* start_time = find("process_start_time_seconds", {});
  ASSERT_TRUE(start_time);
  const double now = static_cast<double>(std::time(nullptr));
  EXPECT_LE(start_time->value, now + 1.0);
  EXPECT_GT(start_time->value, now - 120.0);
  ASSERT_TRUE(find("process_virtual_memory_bytes", {}));

  const auto* build = find("arabesque_build_info", {{"version", "0.1.0"}});
  ASSERT_TRUE(build) << res.body;
  EXPECT_EQ(build->value, 1.0);
  EXPECT_FALSE(build->labels.at("compiler").empty());

  if (pg_store_mode()) {  // PostgreSQL's files are not this machine's
    EXPECT_FALSE(find("arabesque_store_bytes", {{"file", "database"}}));
    return;
  }
  const auto* db = find("arabesque_store_bytes", {{"file", "database"}});
  ASSERT_TRUE(db);
  EXPECT_GT(db->value, 0.0);
  EXPECT_TRUE(find("arabesque_store_bytes", {{"file", "wal"}}));
}

// Prometheus's own checker, where it is installed (Debian: apt install prometheus).
TEST_F(ToolsApi, PromtoolFindsNothingToSay) {
  if (std::system("command -v promtool >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "promtool is not installed";
  start();
  http(server->port(), "GET", "/api/scores/.bad");
  http(server->port(), "HEAD", "/livez");
  const auto res = http(server->port(), "GET", "/metrics");
  const std::string file = data.path() + "/metrics.txt";
  {
    std::ofstream out(file);
    out << res.body;
  }
  const std::string report = data.path() + "/promtool.txt";
  const int rc = std::system(("promtool check metrics < '" + file + "' > '" + report + "' 2>&1").c_str());
  std::ifstream in(report);
  const std::string said((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(rc, 0) << said;
  EXPECT_EQ(said, "") << "promtool's lint findings";
}

}  // namespace
