#include "tests/load/proc.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <string>

namespace load {

std::optional<ProcSample> sample_process(int pid) {
  const std::string dir = pid == 0 ? "/proc/self" : "/proc/" + std::to_string(pid);
  std::ifstream stat(dir + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return std::nullopt;
  // the command name (field 2) is in parentheses and may hold spaces: parse after the last ')'
  const auto close = line.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  ProcSample s;
  unsigned long utime = 0, stime = 0;
  // fields 3.. : state(3) ... utime(14) stime(15) ... num_threads(20)
  for (int i = 3; i <= 20 && rest >> field; ++i) {
    if (i == 14) utime = std::stoul(field);
    if (i == 15) stime = std::stoul(field);
    if (i == 20) s.threads = std::stoi(field);
  }
  s.cpu_seconds = static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
  std::ifstream status(dir + "/status");
  while (std::getline(status, line)) {
    if (line.rfind("VmRSS:", 0) == 0) s.rss_kib = std::stol(line.substr(6));
    if (line.rfind("VmHWM:", 0) == 0) s.hwm_kib = std::stol(line.substr(6));
  }
  return s;
}

}  // namespace load
