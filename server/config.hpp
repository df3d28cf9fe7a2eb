// `arabesque serve` settings: flags, then environment variables, then defaults.
//
// Contract: parse_config never throws and never exits; a bad flag or value comes back as
// `error` (exit code 2, usage). Every flag has an environment variable (see kServeUsage).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace server {

struct Config {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;         // 0: an ephemeral port (printed on stderr at start-up)
  std::string data_dir;              // the SQLite database lives here; created if missing
  double tick_hz = 60.0;             // default room tick rate, 10..120 Hz
  std::vector<std::string> origins;  // allowed Origin values besides the page's own
  std::vector<std::string> allowed_hosts;  // Host names answered without a token (besides
                                           // loopback names and IP literals)
  std::string token;                 // required for writes and room control when non-empty
  bool no_token = false;             // explicitly allow a non-loopback bind without a token
  std::string bundled_dir;           // example scores loaded at start-up (*.bmn)
  std::string web_dir;               // the viewer's static files
  std::string avatar;                // --avatar FILE: the rooms' and exports' avatar; empty:
                                     // the generated default dancer
  int threads = 2;                   // I/O threads (1..64)
  std::uint64_t max_db_bytes = 0;    // storage quota for the SQLite database; 0: none
  std::string store;                 // a postgresql:// URI; empty: SQLite in data_dir
  double room_expiry_s = 600;        // shared mode: a room with no socket anywhere this long ends
  std::size_t room_capacity = 64;    // WebSockets per room (shared mode: over all instances);
                                     // parse_config sets rooms::kDefaultRoomCapacity
  bool help = false;
  std::string error;  // non-empty: a usage error
};

extern const char* const kServeUsage;

// `getenv` is injectable for tests. `argv[first..argc)` are the command's own arguments.
Config parse_config(int argc, char** argv, int first,
                    const std::function<const char*(const char*)>& getenv);

// True for "localhost" and for addresses in 127.0.0.0/8 or ::1 (an IPv4-mapped one too); a
// name that only starts with "127." is not one.
bool is_loopback_host(const std::string& host);

inline constexpr std::size_t kMinTokenBytes = 16;

}  // namespace server
