// Control propagation, measured (make bench-scaleout): the time from a conductor's control sent
// to the state message arriving at a viewer, side by side in one run:
//  - sqlite: one instance (the room in one process), conductor and viewer on it;
//  - postgresql: three instances on one throwaway PostgreSQL cluster, conductor on A, viewer on C
//    (the transaction on the room row, NOTIFY, C's LISTEN, C's room, C's socket).
// Then the streaming cost of one instance in each mode (frames per server CPU-second, one
// playing room of 32 viewers for 5 s, two rounds alternating), and one room of 600 sockets over
// three instances (`--room-capacity 600`), measured by arabesque-load (tests/load/README.md):
// its report's lines for frame rate, drops, latency and each instance's CPU.
// Prints p50, p99 and max in milliseconds over N controls (argv[1], default 200), paced at 9 a
// second (the service rate-limits a conductor to 10 a second after a burst).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "tests/server/support/harness.hpp"
#include "tests/server/support/pg_cluster.hpp"

using json = nlohmann::json;
using namespace test_server;

namespace {

std::vector<double> measure(unsigned short conductor_port, unsigned short viewer_port, int n) {
  const auto s = http(conductor_port, "POST", "/api/scores", sample_score(), "text/plain");
  const std::string sid = json::parse(s.body).at("id");
  const std::string room = json::parse(http(conductor_port, "POST", "/api/rooms",
                                            json{{"score_id", sid}}.dump(), "application/json")
                                           .body)
                               .at("id");
  WsClient conductor(conductor_port, "/ws/rooms/" + room + "?role=conductor");
  WsClient viewer(viewer_port, "/ws/rooms/" + room);
  conductor.read_type("hello");
  viewer.read_type("hello");
  std::vector<double> ms;
  for (int i = 0; i < n; ++i) {
    // the service allows a conductor 10 controls a second after a burst of 20
    std::this_thread::sleep_for(std::chrono::milliseconds(110));
    const auto t0 = std::chrono::steady_clock::now();
    conductor.send_text(std::string(R"({"type":"tempo","factor":)") + (i % 2 ? "0.75" : "1.25") +
                        "}");
    if (!viewer.read_type("state")) {
      std::fprintf(stderr, "no state at the viewer for control %d\n", i);
      break;
    }
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    conductor.read_type("state");  // the conductor's reply
  }
  return ms;
}

// Streaming cost: one playing room with `viewers` sockets on `server` for `seconds`; frames
// received per server CPU-second (the client reads every socket in turn).
void streaming(const char* name, ServerProcess& server, int viewers, double seconds) {
  const unsigned short port = server.port();
  const auto s = http(port, "POST", "/api/scores", sample_score(), "text/plain");
  const std::string sid = json::parse(s.body).at("id");
  const std::string room =
      json::parse(
          http(port, "POST", "/api/rooms", json{{"score_id", sid}}.dump(), "application/json").body)
          .at("id");
  WsClient conductor(port, "/ws/rooms/" + room + "?role=conductor");
  conductor.read_type("hello");
  conductor.send_text(R"({"type":"loop","from_bar":1,"to_bar":2})");
  conductor.send_text(R"({"type":"play"})");
  std::vector<std::unique_ptr<WsClient>> v;
  for (int i = 0; i < viewers; ++i) {
    v.push_back(std::make_unique<WsClient>(port, "/ws/rooms/" + room));
    v.back()->read_type("hello");
  }
  const double cpu0 = server.cpu_seconds();
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  long frames = 0;
  while (std::chrono::steady_clock::now() < until) {
    for (auto& c : v)
      if (auto m = c->read(std::chrono::milliseconds(200)); m && !m->text) ++frames;
    if (auto m = conductor.read(std::chrono::milliseconds(0)); m && !m->text) ++frames;
  }
  const double cpu = server.cpu_seconds() - cpu0;
  std::printf("%-44s %d viewers, %.0f s: %ld frames, server %.2f CPU-s, %.0f frames per CPU-s\n",
              name, viewers, seconds, frames, cpu,
              cpu > 0 ? static_cast<double>(frames) / cpu : 0.0);
}

void report(const char* name, std::vector<double> ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) {
    return ms[std::min(ms.size() - 1,
                       static_cast<std::size_t>(q * static_cast<double>(ms.size())))];
  };
  std::printf("%-44s n=%zu  p50 %.2f ms  p99 %.2f ms  max %.2f ms\n", name, ms.size(), at(0.5),
              at(0.99), ms.back());
}

// One room of `sockets` WebSockets spread round robin over three instances, streaming for
// `seconds` (the conductor on the first); prints arabesque-load's figures.
void big_room(const std::string& uri, int sockets, double seconds) {
  TempDir d[3];
  std::vector<std::unique_ptr<ServerProcess>> s;
  for (auto& x : d)
    s.push_back(std::make_unique<ServerProcess>(
        x.path(), std::vector<std::string>{"--store", uri, "--room-capacity", std::to_string(sockets)}));
  const std::string score =
      json::parse(http(s[0]->port(), "POST", "/api/scores", sample_score(), "text/plain").body)
          .at("id");
  std::string cmd = std::string(ARABESQUE_LOAD_BIN) + " --url http://127.0.0.1:" +
                    std::to_string(s[0]->port()) + " --score " + score +
                    " --viewers-per-room " + std::to_string(sockets) + " --seconds " +
                    std::to_string(seconds) + " --threads 2 --server-pid " +
                    std::to_string(s[0]->pid());
  for (int k = 1; k < 3; ++k)
    cmd += " --also-url http://127.0.0.1:" + std::to_string(s[static_cast<std::size_t>(k)]->port()) +
           " --also-pid " + std::to_string(s[static_cast<std::size_t>(k)]->pid());
  std::string out;
  if (FILE* p = popen(cmd.c_str(), "r")) {
    std::array<char, 4096> buf{};
    while (std::size_t n = fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
    pclose(p);
  }
  const json r = json::parse(out, nullptr, false);
  if (r.is_discarded() || !r.contains("frames")) {
    std::printf("one room over three instances: arabesque-load gave no report\n%s\n", out.c_str());
    return;
  }
  std::printf("one room of %d over three instances, %.0f s: %d connected, fps per socket %.1f "
              "(min %.1f), dropped %.4f %%, latency p50 %.2f ms p99 %.2f ms, closed early %d\n",
              sockets, seconds, r["connected"].get<int>(), r["fps_per_socket"]["mean"].get<double>(),
              r["fps_per_socket"]["min"].get<double>(),
              100.0 * r["frames"]["dropped_fraction"].get<double>(),
              r["latency_ms"]["p50"].get<double>(), r["latency_ms"]["p99"].get<double>(),
              r["closed_early"].get<int>());
  for (const auto& i : r["instances"])
    std::printf("  instance %s: %zu sockets, %.2f cores\n", i["target"].get<std::string>().c_str(),
                i["sockets"].get<std::size_t>(), i.value("cpu_cores", 0.0));
  if (r.contains("load_generator"))
    std::printf("  load generator: %.2f cores\n", r["load_generator"]["cpu_cores"].get<double>());
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  TempDir d;
  ServerProcess one(d.path());
  report("sqlite: one instance, conductor -> viewer", measure(one.port(), one.port(), n));
  if (const std::string m = PgCluster::missing(); !m.empty()) {
    std::printf("postgresql: %s\n", m.c_str());
    return 0;
  }
  PgCluster cluster;
  const std::string uri = cluster.create_database("bench");
  TempDir da, db, dc;
  ServerProcess a(da.path(), {"--store", uri}), b(db.path(), {"--store", uri}),
      c(dc.path(), {"--store", uri});
  report("postgresql: conductor on A -> viewer on C", measure(a.port(), c.port(), n));
  report("postgresql: conductor on A -> viewer on A", measure(a.port(), a.port(), n));
  // the streaming cost of one instance, SQLite mode and PostgreSQL mode, alternately
  for (int round = 0; round < 2; ++round) {
    streaming("stream, sqlite instance:", one, 32, 5);
    streaming("stream, postgresql instance A:", a, 32, 5);
  }
  big_room(cluster.create_database("bench_big_room"), 600, 10);
  return 0;
}
