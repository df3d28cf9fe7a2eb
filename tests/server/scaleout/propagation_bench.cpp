// Control propagation, measured (make bench-scaleout): the time from a conductor's control sent
// to the state message arriving at a viewer, side by side in one run:
//  - sqlite: one instance (the room in one process), conductor and viewer on it;
//  - postgresql: three instances on one throwaway PostgreSQL cluster, conductor on A, viewer on C
//    (the transaction on the room row, NOTIFY, C's LISTEN, C's room, C's socket).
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
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
    conductor.read_type("state");  // the conductor's reply
  }
  return ms;
}

void report(const char* name, std::vector<double> ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * static_cast<double>(ms.size())))]; };
  std::printf("%-44s n=%zu  p50 %.2f ms  p99 %.2f ms  max %.2f ms\n", name, ms.size(), at(0.5),
              at(0.99), ms.back());
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  {
    TempDir d;
    ServerProcess one(d.path());
    report("sqlite: one instance, conductor -> viewer", measure(one.port(), one.port(), n));
  }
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
  return 0;
}
