// Process-wide counters of the service, rendered in the Prometheus text format (0.0.4) at
// /metrics. Every member is safe to update from any thread (relaxed atomics; the per-route
// request series under a mutex).
//
// Families (besides the members below): arabesque_http_requests_total{route,method,status} and
// the histogram arabesque_http_request_duration_seconds{route,method,status} (from the request
// head to the answer handed to the socket), `route` being the OpenAPI path template
// ("/api/scores/{id}"), "static" (the viewer's files), "options" or "none" (no route: not
// found, malformed); `method` one of GET HEAD POST PUT DELETE OPTIONS, else "other".
// render() also writes the process_* families (process_metrics.hpp), arabesque_build_info and
// whatever `extra` holds (the store's size, added by the HTTP layer).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <tuple>

namespace server {

struct Metrics {
  std::atomic<std::int64_t> sockets{0};          // open room WebSockets (gauge)
  std::atomic<std::int64_t> rooms{0};            // live rooms (gauge)
  std::atomic<std::int64_t> frames_sent{0};      // binary frames written to sockets
  std::atomic<std::int64_t> frames_dropped{0};   // frames replaced in a send queue (latest wins)
  std::atomic<std::int64_t> bytes_sent{0};       // WebSocket payload bytes written
  std::atomic<std::int64_t> queued_bytes{0};     // bytes waiting in send queues (gauge)
  std::atomic<std::int64_t> too_slow_closes{0};  // sockets closed with 4103
  std::atomic<std::int64_t> control_messages{0};
  std::atomic<std::int64_t> submissions_accepted{0};  // POST/PUT of a score: stored
  std::atomic<std::int64_t> submissions_rejected{0};  // 422
  std::atomic<std::int64_t> storage_errors{0};        // 503/507 from the database

  // Tick duration histogram, seconds; upper bounds below, last bucket +Inf.
  static constexpr std::array<double, 10> kTickBuckets = {0.00005, 0.0001, 0.00025, 0.0005, 0.001,
                                                          0.0025,  0.005,  0.01,    0.025,  0.05};
  std::array<std::atomic<std::int64_t>, kTickBuckets.size() + 1> tick_buckets{};
  std::atomic<std::int64_t> tick_count{0};
  std::atomic<std::int64_t> tick_sum_ns{0};

  // HTTP request latency buckets, seconds; last bucket +Inf.
  static constexpr std::array<double, 14> kRequestBuckets = {
      0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1.0, 2.5, 5.0, 10.0};

  void observe_tick(double seconds);
  void observe_request(std::string_view route, std::string_view method, unsigned status,
                       double seconds);
  std::string render(std::string_view extra = {}) const;

 private:
  struct RequestSeries {
    std::array<std::int64_t, kRequestBuckets.size() + 1> buckets{};
    std::int64_t count = 0;
    double sum = 0.0;
  };
  mutable std::mutex requests_mu_;
  std::map<std::tuple<std::string, std::string, unsigned>, RequestSeries> requests_;
};

}  // namespace server
