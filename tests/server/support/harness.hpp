// Test harness for the rehearsal service: the real `arabesque serve` in a child process on an
// ephemeral loopback port, with its own data folder, and small blocking HTTP and WebSocket
// clients (Boost.Beast) with timeouts.
#pragma once

#include <sys/types.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"

namespace test_server {

// True when $ARABESQUE_TEST_STORE is "postgresql": every ServerProcess then keeps its scores in
// a database of the throwaway test cluster (PgCluster::shared(), one database per data folder)
// through `--store`; without the PostgreSQL binaries the test prints "SKIPPED: ..." and exits 0
// (ctest's SKIP_REGULAR_EXPRESSION). Tests of SQLite's own files GTEST_SKIP in this mode.
bool pg_store_mode();

// A fresh empty folder under $TMPDIR, removed by the destructor.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

class ServerProcess {
 public:
  // Starts `arabesque serve --host 127.0.0.1 --port 0 --data DATA --bundled BUNDLED` plus
  // `extra`; waits (up to 20 s) for the "listening on" line. An empty `bundled` gives an empty
  // folder. `max_open_files` > 0 sets the child's RLIMIT_NOFILE (soft and hard). Throws
  // std::runtime_error with the server's log when it exits at start-up. The process is killed
  // (SIGKILL) by the destructor if still running.
  // With pg_store_mode(), the scores live in PostgreSQL (see there).
  ServerProcess(const std::string& data_dir, std::vector<std::string> extra = {},
                std::string bundled = {}, int max_open_files = 0);
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }
  // Sends `sig` and waits (up to `wait`) for the exit; returns the exit status (128 + signal
  // when killed by one), or -1 when it did not exit in time.
  int stop(int sig, std::chrono::milliseconds wait = std::chrono::milliseconds(10000));
  std::string log() const;  // everything the server wrote on stderr so far
  long rss_kib() const;     // resident memory of the server, KiB (from /proc)
  double cpu_seconds() const;  // user + system CPU time of the server so far (from /proc)

 private:
  pid_t pid_ = -1;
  unsigned short port_ = 0;
  std::string log_path_;
  TempDir empty_;  // the default bundled folder
};

struct HttpResult {
  unsigned status = 0;
  std::string body;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string header(const std::string& lower_name) const;
};

// One request on a fresh connection. Throws on connection errors and after `timeout`.
HttpResult http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body = {}, const std::string& content_type = {},
                const std::map<std::string, std::string>& headers = {},
                std::chrono::milliseconds timeout = std::chrono::milliseconds(20000));

// Sends raw bytes and returns everything read until the server closes or `timeout`.
std::string raw_exchange(unsigned short port, const std::string& bytes,
                         std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));

// A plain TCP connection to the server that sends nothing (an idle client); -1 on failure.
// Close it with ::close.
int idle_connection(unsigned short port);

// A blocking WebSocket client with timeouts.
class WsClient {
 public:
  struct Message {
    bool text = false;
    std::string data;
  };
  // Connects and upgrades; on an HTTP refusal `status` holds it and open() is false.
  WsClient(unsigned short port, const std::string& target,
           const std::map<std::string, std::string>& headers = {}, int recv_buffer = 0);
  bool open() const { return open_; }
  unsigned refused_status() const { return refused_status_; }

  // The next message, or nullopt after `timeout` or when the connection closed (then
  // close_code() is set).
  std::optional<Message> read(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
  // The next text message whose "type" equals `type` (frames and others skipped).
  std::optional<std::string> read_type(
      const std::string& type, std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
  void send_text(const std::string& text);
  void send_binary(const std::string& bytes);
  // Reads until the server closes; returns its close code (0: no close frame / timeout).
  int wait_close(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
  int close_code() const { return close_code_; }
  void close();

 private:
  boost::asio::io_context ioc_;
  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  bool open_ = false;
  unsigned refused_status_ = 0;
  int close_code_ = 0;
};

// The BMN text of a small valid score (two dancers A and B, 3/4, a few bars).
std::string sample_score();
std::string json_field(const std::string& json, const std::string& key);  // top-level string

// A stored sample_score() and a room playing it at `tick` Hz, made through `port`'s REST API.
struct Room {
  std::string score, room;
};
Room make_room(unsigned short port, double tick = 60);

// A binary room frame decoded (a failure is a test failure); 51 joints.
proto::FrameView decode(const WsClient::Message& m);

// The next binary frame (JSON messages are appended to `texts` when given).
std::optional<WsClient::Message> next_frame(WsClient& c, std::vector<nlohmann::json>* texts = nullptr,
                                            std::chrono::milliseconds timeout =
                                                std::chrono::milliseconds(3000));

}  // namespace test_server
