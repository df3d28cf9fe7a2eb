#include "server/metrics.hpp"

#include <cstdio>

namespace server {

void Metrics::observe_tick(double seconds) {
  std::size_t i = 0;
  while (i < kTickBuckets.size() && seconds > kTickBuckets[i]) ++i;
  tick_buckets[i].fetch_add(1, std::memory_order_relaxed);
  tick_count.fetch_add(1, std::memory_order_relaxed);
  tick_sum_ns.fetch_add(static_cast<std::int64_t>(seconds * 1e9), std::memory_order_relaxed);
}

std::string Metrics::render() const {
  std::string out;
  auto metric = [&](const char* name, const char* type, const char* help,
                    const std::atomic<std::int64_t>& v) {
    out += "# HELP ";
    out += name;
    out += ' ';
    out += help;
    out += "\n# TYPE ";
    out += name;
    out += ' ';
    out += type;
    out += '\n';
    out += name;
    out += ' ';
    out += std::to_string(v.load(std::memory_order_relaxed));
    out += '\n';
  };
  metric("arabesque_http_requests_total", "counter", "HTTP requests answered.", http_requests);
  metric("arabesque_http_errors_total", "counter", "HTTP requests answered with 4xx or 5xx.",
         http_errors);
  metric("arabesque_websockets", "gauge", "Open room WebSockets.", sockets);
  metric("arabesque_rooms", "gauge", "Live rooms.", rooms);
  metric("arabesque_frames_sent_total", "counter", "Binary room frames written to sockets.",
         frames_sent);
  metric("arabesque_frames_dropped_total", "counter",
         "Room frames replaced in a slow socket's send queue.", frames_dropped);
  metric("arabesque_ws_bytes_sent_total", "counter", "WebSocket payload bytes written.",
         bytes_sent);
  metric("arabesque_ws_queued_bytes", "gauge", "Bytes waiting in WebSocket send queues.",
         queued_bytes);
  metric("arabesque_ws_too_slow_total", "counter", "Sockets closed with 4103 too_slow.",
         too_slow_closes);
  metric("arabesque_control_messages_total", "counter", "Control messages received.",
         control_messages);
  out +=
      "# HELP arabesque_score_submissions_total Score submissions (POST/PUT) by result.\n"
      "# TYPE arabesque_score_submissions_total counter\n";
  out += "arabesque_score_submissions_total{result=\"accepted\"} " +
         std::to_string(submissions_accepted.load()) + "\n";
  out += "arabesque_score_submissions_total{result=\"rejected\"} " +
         std::to_string(submissions_rejected.load()) + "\n";
  metric("arabesque_storage_errors_total", "counter", "Database failures answered 503/507.",
         storage_errors);
  out +=
      "# HELP arabesque_tick_duration_seconds Time to sample, encode and fan out one room tick.\n"
      "# TYPE arabesque_tick_duration_seconds histogram\n";
  std::int64_t cumulative = 0;
  char line[128];
  for (std::size_t i = 0; i <= kTickBuckets.size(); ++i) {
    cumulative += tick_buckets[i].load(std::memory_order_relaxed);
    if (i < kTickBuckets.size())
      std::snprintf(line, sizeof line, "arabesque_tick_duration_seconds_bucket{le=\"%g\"} %lld\n",
                    kTickBuckets[i], static_cast<long long>(cumulative));
    else
      std::snprintf(line, sizeof line, "arabesque_tick_duration_seconds_bucket{le=\"+Inf\"} %lld\n",
                    static_cast<long long>(cumulative));
    out += line;
  }
  std::snprintf(line, sizeof line, "arabesque_tick_duration_seconds_sum %.9f\n",
                static_cast<double>(tick_sum_ns.load()) / 1e9);
  out += line;
  out += "arabesque_tick_duration_seconds_count " + std::to_string(tick_count.load()) + "\n";
  return out;
}

}  // namespace server
