// Control propagation, measured (make bench-scaleout): the time from a conductor's control sent
// to the state message arriving at a viewer, side by side in one run:
//  - sqlite: one instance (the room in one process), conductor and viewer on it;
//  - postgresql: three instances on one throwaway PostgreSQL cluster, conductor on A, viewer on C
//    (the transaction on the room row, NOTIFY, C's LISTEN, C's room, C's socket).
// Then the streaming cost of one instance in each mode (frames per server CPU-second, one
// playing room of 32 viewers for 5 s, two rounds alternating).
// Prints p50, p99 and max in milliseconds over N controls (argv[1], default 200), paced at 9 a
// second (the service rate-limits a conductor to 10 a second after a burst).
#include <nlohmann/json.hpp>

#include <algorithm>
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
  return 0;
}
