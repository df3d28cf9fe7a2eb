#include "server/config.hpp"

#include "server/rooms/room.hpp"

#include <boost/asio/ip/address.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#ifndef ARABESQUE_SOURCE_DIR
#define ARABESQUE_SOURCE_DIR "."
#endif

namespace server {

const char* const kServeUsage =
    "usage: arabesque serve [--host H] [--port P] [--data DIR] [--tick-hz N] [--origin ORIGIN]...\n"
    "                       [--token T | --no-token] [--bundled DIR] [--web DIR] [--threads N]\n"
    "                       [--max-db-mib N] [--allowed-host NAME]... [--store URI]\n"
    "                       [--room-expiry S] [--room-capacity N]\n"
    "\n"
    "Runs the rehearsal service: the REST API (/api/...), room WebSockets (/ws/rooms/{id}),\n"
    "/livez, /readyz, /metrics and the viewer at /. Runs until SIGINT or SIGTERM, then closes\n"
    "every WebSocket with 1001 and exits 0.\n"
    "\n"
    "  --host H         address to bind (ARABESQUE_HOST; default 127.0.0.1)\n"
    "  --port P         TCP port, 0 for any free one (ARABESQUE_PORT; default 8080)\n"
    "  --data DIR       data folder holding arabesque.db (ARABESQUE_DATA; default\n"
    "                   $XDG_DATA_HOME/arabesque, else ~/.local/share/arabesque, else ./data)\n"
    "  --store URI      keep scores and rooms in PostgreSQL instead of the data folder's SQLite\n"
    "                   database: postgresql://[user[:password]@][host][:port]/dbname[?...]\n"
    "                   (ARABESQUE_STORE; default: the data folder). Many instances may share\n"
    "                   one database; the schema is created or migrated at start-up\n"
    "  --room-expiry S  with --store: a room with no WebSocket on any instance for S seconds\n"
    "                   ends (ARABESQUE_ROOM_EXPIRY; 1-86400, default 600)\n"
    "  --room-capacity N  WebSockets one room admits, the conductors' included; with --store\n"
    "                   counted over every instance, so give them all the same N\n"
    "                   (ARABESQUE_ROOM_CAPACITY; 1-4096, default 64)\n"
    "  --tick-hz N      frames per second of new rooms, 10-120 (ARABESQUE_TICK_HZ; default 60)\n"
    "  --origin ORIGIN  also allow browser pages from ORIGIN (e.g. http://tablet.local:8080);\n"
    "                   repeatable (ARABESQUE_ORIGIN, comma-separated). Same-origin pages\n"
    "                   (Origin host = Host header) and non-browser clients are always allowed\n"
    "  --token T        access token for writes (POST/PUT/DELETE) and for joining a room as\n"
    "                   conductor: `Authorization: Bearer T`, or `?token=T` on the WebSocket\n"
    "                   URL (ARABESQUE_TOKEN). Off by default on a loopback address; binding\n"
    "                   any other address requires one unless --no-token is given\n"
    "                   (at least 16 bytes, no spaces)\n"
    "  --no-token       run without a token on a non-loopback address (ARABESQUE_NO_TOKEN=1)\n"
    "  --allowed-host NAME  without a token, the Host names answered besides localhost, IP\n"
    "                   addresses and the --origin hosts (DNS rebinding); repeatable\n"
    "                   (ARABESQUE_ALLOWED_HOSTS, comma-separated)\n"
    "  --bundled DIR    example scores (*.bmn) loaded at start-up; invalid ones are skipped\n"
    "                   with a log line (ARABESQUE_BUNDLED; default ./scores)\n"
    "  --web DIR        the viewer's files served at / (ARABESQUE_WEB; default ./web-viewer)\n"
    "  --avatar FILE    your own avatar (a glTF, GLB or VRM humanoid: VRM 0/1, Mixamo, Unity or\n"
    "                   Unreal bone names) for every room and export: the poses are solved on\n"
    "                   its proportions, tablets draw it (/api/avatar.glb) and GLB exports are\n"
    "                   it animated (ARABESQUE_AVATAR; default: the generated dancer). A file\n"
    "                   that is not a humanoid stops the start with the bones it lacks\n"
    "  --threads N      I/O threads, 1-64 (ARABESQUE_THREADS; default 2)\n"
    "  --max-db-mib N   storage quota: writes past it answer 507 (ARABESQUE_MAX_DB_MIB;\n"
    "                   default none)\n"
    "\n"
    "Flags win over environment variables. Start-up prints `listening on http://HOST:PORT` on\n"
    "stderr; then one access-log line per request.\n"
    "Exit status: 0 after a drain on SIGINT/SIGTERM, 1 if it cannot start, 2 usage.\n";

namespace {

std::string default_data_dir(const std::function<const char*(const char*)>& env) {
  if (const char* x = env("XDG_DATA_HOME"); x && *x) return std::string(x) + "/arabesque";
  if (const char* h = env("HOME"); h && *h) return std::string(h) + "/.local/share/arabesque";
  return "data";
}

std::string default_folder(const char* name) {
  std::error_code ec;
  if (std::filesystem::is_directory(name, ec)) return name;
  return std::string(ARABESQUE_SOURCE_DIR) + "/" + name;
}

bool number(const std::string& text, double lo, double hi, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size() || !std::isfinite(v) || v < lo || v > hi) return false;
  out = v;
  return true;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "localhost") return true;
  std::string h = host;
  if (h.size() > 2 && h.front() == '[' && h.back() == ']') h = h.substr(1, h.size() - 2);
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(h, ec);
  if (ec) return false;
  if (a.is_v6() && a.to_v6().is_v4_mapped())
    return boost::asio::ip::make_address_v4(boost::asio::ip::v4_mapped, a.to_v6()).is_loopback();
  return a.is_loopback();
}

Config parse_config(int argc, char** argv, int first,
                    const std::function<const char*(const char*)>& getenv) {
  Config c;
  // name -> value, in the order: environment, then flags
  struct Setting {
    const char* flag;
    const char* env;
    std::optional<std::string> value;
  };
  std::vector<Setting> s = {{"--host", "ARABESQUE_HOST", {}},
                            {"--port", "ARABESQUE_PORT", {}},
                            {"--data", "ARABESQUE_DATA", {}},
                            {"--tick-hz", "ARABESQUE_TICK_HZ", {}},
                            {"--token", "ARABESQUE_TOKEN", {}},
                            {"--bundled", "ARABESQUE_BUNDLED", {}},
                            {"--web", "ARABESQUE_WEB", {}},
                            {"--threads", "ARABESQUE_THREADS", {}},
                            {"--max-db-mib", "ARABESQUE_MAX_DB_MIB", {}},
                            {"--store", "ARABESQUE_STORE", {}},
                            {"--room-expiry", "ARABESQUE_ROOM_EXPIRY", {}},
                            {"--room-capacity", "ARABESQUE_ROOM_CAPACITY", {}},
                            {"--avatar", "ARABESQUE_AVATAR", {}}};
  for (auto& x : s)
    if (const char* v = getenv(x.env)) x.value = v;
  if (const char* v = getenv("ARABESQUE_ORIGIN")) {
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty()) c.origins.push_back(item);
  }
  if (const char* v = getenv("ARABESQUE_NO_TOKEN")) c.no_token = std::string(v) == "1";
  if (const char* v = getenv("ARABESQUE_ALLOWED_HOSTS")) {
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ','))
      if (!item.empty()) c.allowed_hosts.push_back(item);
  }
  bool flag_hosts = false;

  bool flag_origins = false;
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      c.help = true;
      return c;
    }
    if (arg == "--no-token") {
      c.no_token = true;
      continue;
    }
    std::string value;
    bool has_value = false;
    if (const auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      has_value = true;
    }
    Setting* hit = nullptr;
    for (auto& x : s)
      if (arg == x.flag) hit = &x;
    if (!hit && arg != "--origin" && arg != "--allowed-host") {
      c.error = "unknown argument \"" + arg + "\"";
      return c;
    }
    if (!has_value) {
      if (i + 1 >= argc) {
        c.error = arg + " needs a value";
        return c;
      }
      value = argv[++i];
    }
    if (hit) {
      hit->value = value;
      continue;
    }
    // the repeatable flags: the first one replaces the environment's list
    const bool hosts = arg == "--allowed-host";
    bool& first_seen = hosts ? flag_hosts : flag_origins;
    std::vector<std::string>& list = hosts ? c.allowed_hosts : c.origins;
    if (!first_seen) list.clear();
    first_seen = true;
    if (value.empty()) {
      c.error = arg + " needs a value";
      return c;
    }
    list.push_back(value);
  }
  auto get = [&](const char* flag) -> const std::optional<std::string>& {
    for (auto& x : s)
      if (std::string_view(flag) == x.flag) return x.value;
    static const std::optional<std::string> none;
    return none;
  };
  double v = 0;
  if (get("--host")) c.host = *get("--host");
  if (c.host.empty()) c.error = "--host is empty";
  if (get("--port")) {
    if (!number(*get("--port"), 0, 65535, v) || v != std::floor(v))
      c.error = "--port takes an integer 0-65535, not \"" + *get("--port") + "\"";
    else
      c.port = static_cast<std::uint16_t>(v);
  }
  if (get("--tick-hz")) {
    if (!number(*get("--tick-hz"), 10, 120, v))
      c.error = "--tick-hz takes a number 10-120, not \"" + *get("--tick-hz") + "\"";
    else
      c.tick_hz = v;
  }
  if (get("--threads")) {
    if (!number(*get("--threads"), 1, 64, v) || v != std::floor(v))
      c.error = "--threads takes an integer 1-64, not \"" + *get("--threads") + "\"";
    else
      c.threads = static_cast<int>(v);
  }
  if (get("--max-db-mib")) {
    if (!number(*get("--max-db-mib"), 1, 1e7, v))
      c.error = "--max-db-mib takes a number 1-10000000, not \"" + *get("--max-db-mib") + "\"";
    else
      c.max_db_bytes = static_cast<std::uint64_t>(v * 1024 * 1024);
  }
  if (get("--room-expiry")) {
    if (!number(*get("--room-expiry"), 1, 86400, v))
      c.error = "--room-expiry takes seconds 1-86400, not \"" + *get("--room-expiry") + "\"";
    else
      c.room_expiry_s = v;
  }
  c.room_capacity = rooms::kDefaultRoomCapacity;
  if (get("--room-capacity")) {
    if (!number(*get("--room-capacity"), 1, static_cast<double>(rooms::kMaxRoomCapacity), v) ||
        v != std::floor(v))
      c.error = "--room-capacity takes an integer 1-" + std::to_string(rooms::kMaxRoomCapacity) +
                ", not \"" + *get("--room-capacity") + "\"";
    else
      c.room_capacity = static_cast<std::size_t>(v);
  }
  c.data_dir = get("--data") ? *get("--data") : default_data_dir(getenv);
  if (get("--store") && c.error.empty()) {
    c.store = *get("--store");
    if (c.store.rfind("postgresql://", 0) != 0 && c.store.rfind("postgres://", 0) != 0)
      c.error = "--store takes a PostgreSQL URI (postgresql://...), not \"" + c.store +
                "\"; without --store the scores live in the data folder";
    else if (c.max_db_bytes)
      c.error = "--max-db-mib limits the SQLite store; PostgreSQL's disk is its own to manage";
  }
  if (c.data_dir.empty()) c.error = "--data is empty";
  c.token = get("--token").value_or("");
  if (get("--token") && c.error.empty()) {
    const auto blank = c.token.find_first_not_of(" \t\r\n") == std::string::npos;
    if (c.no_token)
      c.error = "--token and --no-token contradict each other: give one";
    else if (blank || c.token.size() < kMinTokenBytes)
      c.error = "--token must be at least " + std::to_string(kMinTokenBytes) +
                " bytes and not blank (e.g. `openssl rand -hex 16`)";
    else if (c.token.find_first_of(" \t\r\n") != std::string::npos)
      c.error = "--token may not contain spaces or line breaks";
  }
  c.bundled_dir = get("--bundled") ? *get("--bundled") : default_folder("scores");
  c.web_dir = get("--web") ? *get("--web") : default_folder("web-viewer");
  if (get("--avatar")) c.avatar = *get("--avatar");
  if (c.error.empty() && c.token.empty() && !c.no_token && !is_loopback_host(c.host))
    c.error = "binding " + c.host +
              " (not a loopback address) needs --token T (or ARABESQUE_TOKEN); give --no-token "
              "to run without one";
  return c;
}

}  // namespace server
