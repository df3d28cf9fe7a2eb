// Process-wide counters of the service, rendered in the Prometheus text format (0.0.4) at
// /metrics. Every member is safe to update from any thread (relaxed atomics).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

namespace server {

struct Metrics {
  std::atomic<std::int64_t> http_requests{0};    // requests answered (any status)
  std::atomic<std::int64_t> http_errors{0};      // answered with 4xx/5xx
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

  void observe_tick(double seconds);
  std::string render() const;
};

}  // namespace server
