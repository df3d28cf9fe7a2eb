// What Linux's /proc tells of a process: CPU time used and resident memory.
// Returns nullopt when the process or the field does not exist (the process ended, not Linux).
#pragma once

#include <optional>

namespace load {

struct ProcSample {
  double cpu_seconds = 0.0;  // user + system time since the process started, seconds
  long rss_kib = 0;          // VmRSS, KiB
  long hwm_kib = 0;          // VmHWM (peak resident set), KiB
  int threads = 0;
};

// pid 0: this process.
std::optional<ProcSample> sample_process(int pid);

}  // namespace load
