#include "server/process_metrics.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

namespace server {
namespace {

void gauge(std::string& out, const char* name, const char* type, const char* help, double v) {
  char line[256];
  std::snprintf(line, sizeof line, "# HELP %s %s\n# TYPE %s %s\n%s %.15g\n", name, help, name,
                type, name, v);
  out += line;
}

// The fields of /proc/self/stat after the command name (field 3, "state", is [0]).
std::vector<std::string> stat_fields() {
  std::ifstream in("/proc/self/stat");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const std::size_t close = text.rfind(')');  // the command name may hold spaces and ')'
  std::vector<std::string> out;
  if (close == std::string::npos) return out;
  std::istringstream rest(text.substr(close + 1));
  for (std::string f; rest >> f;) out.push_back(f);
  return out;
}

// The boot time (seconds since the epoch) from /proc/stat's btime line; 0 if unknown.
double boot_time() {
  std::ifstream in("/proc/stat");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("btime ", 0) == 0) return std::stod(line.substr(6));
  return 0.0;
}

}  // namespace

std::string render_process_metrics() {
  std::string out;
  const double ticks = static_cast<double>(::sysconf(_SC_CLK_TCK));
  const double page = static_cast<double>(::sysconf(_SC_PAGESIZE));
  const std::vector<std::string> f = stat_fields();
  // proc(5): utime 14, stime 15, starttime 22, vsize 23, rss 24 (1-based; [0] is field 3)
  if (f.size() > 21 && ticks > 0) {
    try {
      gauge(out, "process_cpu_seconds_total", "counter",
            "Total user and system CPU time spent in seconds.",
            (std::stod(f[11]) + std::stod(f[12])) / ticks);
      gauge(out, "process_virtual_memory_bytes", "gauge", "Virtual memory size in bytes.",
            std::stod(f[20]));
      gauge(out, "process_resident_memory_bytes", "gauge", "Resident memory size in bytes.",
            std::stod(f[21]) * page);
      const double boot = boot_time();
      if (boot > 0.0)
        gauge(out, "process_start_time_seconds", "gauge",
              "Start time of the process since unix epoch in seconds.",
              boot + std::stod(f[19]) / ticks);
    } catch (const std::exception&) {
      // a /proc that does not read as proc(5) says: leave the values out
    }
  }
  std::error_code ec;
  std::size_t fds = 0;
  for (std::filesystem::directory_iterator it("/proc/self/fd", ec), end; !ec && it != end;
       it.increment(ec))
    ++fds;
  if (!ec && fds > 0)  // the iterator's own descriptor is counted: it is open while we look
    gauge(out, "process_open_fds", "gauge", "Number of open file descriptors.",
          static_cast<double>(fds));
  rlimit lim{};
  if (::getrlimit(RLIMIT_NOFILE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
    gauge(out, "process_max_fds", "gauge", "Maximum number of open file descriptors.",
          static_cast<double>(lim.rlim_cur));
  return out;
}

}  // namespace server
