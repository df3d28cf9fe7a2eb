#include "server/metrics.hpp"

#include <cstdio>

#include "server/process_metrics.hpp"

#ifndef ARABESQUE_VERSION
#define ARABESQUE_VERSION "unknown"
#endif
#ifndef ARABESQUE_BUILD_TYPE
#define ARABESQUE_BUILD_TYPE "unknown"
#endif
#if defined(__clang__)
#define ARABESQUE_COMPILER "clang " __clang_version__
#elif defined(__GNUC__)
#define ARABESQUE_COMPILER "gcc " __VERSION__
#else
#define ARABESQUE_COMPILER "unknown"
#endif

namespace server {

void Metrics::observe_tick(double seconds) {
  std::size_t i = 0;
  while (i < kTickBuckets.size() && seconds > kTickBuckets[i]) ++i;
  tick_buckets[i].fetch_add(1, std::memory_order_relaxed);
  tick_count.fetch_add(1, std::memory_order_relaxed);
  tick_sum_ns.fetch_add(static_cast<std::int64_t>(seconds * 1e9), std::memory_order_relaxed);
}

namespace {

std::string_view method_label(std::string_view m) {
  for (std::string_view known : {"GET", "HEAD", "POST", "PUT", "DELETE", "OPTIONS"})
    if (m == known) return known;
  return "other";
}

// A label value in the exposition's escaping (backslash, double quote, newline).
std::string label_value(std::string_view v) {
  std::string out;
  for (char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

}  // namespace

void Metrics::observe_request(std::string_view route, std::string_view method, unsigned status,
                              double seconds) {
  std::size_t i = 0;
  while (i < kRequestBuckets.size() && seconds > kRequestBuckets[i]) ++i;
  std::lock_guard lock(requests_mu_);
  RequestSeries& r =
      requests_[{std::string(route), std::string(method_label(method)), status}];
  r.buckets[i]++;
  r.count++;
  r.sum += seconds;
}

std::string Metrics::render(std::string_view extra) const {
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
  {
    std::lock_guard lock(requests_mu_);
    out +=
        "# HELP arabesque_http_requests_total HTTP requests answered, by route, method and "
        "status.\n# TYPE arabesque_http_requests_total counter\n";
    auto labels = [](const std::tuple<std::string, std::string, unsigned>& k) {
      return "route=\"" + label_value(std::get<0>(k)) + "\",method=\"" + std::get<1>(k) +
             "\",status=\"" + std::to_string(std::get<2>(k)) + "\"";
    };
    for (const auto& [k, r] : requests_)
      out += "arabesque_http_requests_total{" + labels(k) + "} " + std::to_string(r.count) + "\n";
    out +=
        "# HELP arabesque_http_request_duration_seconds Time from a request's head to its "
        "answer, by route, method and status.\n"
        "# TYPE arabesque_http_request_duration_seconds histogram\n";
    char num[64];
    for (const auto& [k, r] : requests_) {
      const std::string l = labels(k);
      std::int64_t cumulative = 0;
      for (std::size_t i = 0; i <= kRequestBuckets.size(); ++i) {
        cumulative += r.buckets[i];
        if (i < kRequestBuckets.size())
          std::snprintf(num, sizeof num, "%g", kRequestBuckets[i]);
        out += "arabesque_http_request_duration_seconds_bucket{" + l + ",le=\"" +
               (i < kRequestBuckets.size() ? std::string(num) : std::string("+Inf")) + "\"} " +
               std::to_string(cumulative) + "\n";
      }
      std::snprintf(num, sizeof num, "%.9f", r.sum);
      out += "arabesque_http_request_duration_seconds_sum{" + l + "} " + num + "\n";
      out += "arabesque_http_request_duration_seconds_count{" + l + "} " +
             std::to_string(r.count) + "\n";
    }
  }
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
  out +=
      "# HELP arabesque_build_info The running build: version, build type and compiler.\n"
      "# TYPE arabesque_build_info gauge\n"
      "arabesque_build_info{version=\"" ARABESQUE_VERSION "\",build_type=\"" ARABESQUE_BUILD_TYPE
      "\",compiler=\"" + label_value(ARABESQUE_COMPILER) + "\"} 1\n";
  out += render_process_metrics();
  out += extra;
  return out;
}

}  // namespace server
