// The process_* families an operator's Prometheus setup expects of any process (the names and
// meanings of the Prometheus client libraries' process collector), read from Linux's /proc:
//   process_cpu_seconds_total        user + system CPU time (counter)
//   process_resident_memory_bytes    resident set size
//   process_virtual_memory_bytes     virtual memory size
//   process_open_fds                 open file descriptors
//   process_max_fds                  the soft limit on them (RLIMIT_NOFILE)
//   process_start_time_seconds       start of the process, seconds since the Unix epoch
// A value that cannot be read (no /proc) is left out, never written as 0.
#pragma once

#include <string>

namespace server {

std::string render_process_metrics();

}  // namespace server
