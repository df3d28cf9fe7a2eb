// One HTTP/1.1 connection: read a request, answer it, repeat (keep-alive); a WebSocket upgrade
// to /ws/rooms/{id} hands the socket to a ws::Session.
//
// Threading and lifetime: the socket's executor is one I/O shard, run by a single thread
// (server/io_pool.hpp), so the connection's handlers never run concurrently; the request's work
// (server::http::handle) runs on the worker pool and its response is posted back to the shard.
// shared_from_this keeps the session alive while an operation is pending.
//
// Limits: request line + headers kMaxHeaderBytes (431 past it), body kMaxMusicBody for
// PUT /api/scores/{id}/music, kMaxScoreBody for POST/PUT /api/scores and kMaxOtherBody
// otherwise (413; a Content-Length past the route's limit is refused before any body is read); kReadTimeout to read a request head
// (kPressureReadTimeout while kPressureConnections or more are open), kBodyTimeout for its body
// (the connection is closed).
//
// Connections (class Connections): up to kMaxConnections are served normally. When that many
// are open, a new one evicts the connection that has waited longest for a request head (an
// idle keep-alive or a client that never sent one); when none is waiting, it takes one of
// kReserveConnections reserve places, which answer only /livez, /readyz, /metrics and
// WebSocket upgrades (anything else: 503 with Retry-After) and wait at most
// kPressureReadTimeout for a head. Past the reserve, new connections are closed at once.
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/thread_pool.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>

#include "server/http/api.hpp"
#include "server/http/router.hpp"
#include "server/service.hpp"

namespace server::http {

inline constexpr std::chrono::seconds kReadTimeout{30};
inline constexpr std::chrono::seconds kPressureReadTimeout{5};
inline constexpr std::chrono::seconds kBodyTimeout{60};
inline constexpr std::size_t kMaxConnections = 1024;
inline constexpr std::size_t kReserveConnections = 64;
inline constexpr std::size_t kPressureConnections = kMaxConnections * 3 / 4;

class Session;

// The open HTTP connections: admission, eviction of the longest-idle one, the drain.
// Thread-safe.
class Connections {
 public:
  enum class Admit { normal, reserve, refused };
  Admit add(const std::shared_ptr<Session>& s);
  void remove(const Session* s);
  void drain_all();
  std::size_t size();
  bool under_pressure();
  // Closes the connection that has waited longest for a request head; false when none waits.
  bool evict_oldest_idle();

 private:
  std::shared_ptr<Session> oldest_idle_locked();
  std::mutex mu_;
  std::map<const Session*, std::weak_ptr<Session>> open_;
};

// The request target for the access log: the value of every query parameter whose decoded key
// is "token" in any case (so `%74oken=T` too), or whose key does not decode, replaced by "-".
std::string redact_query(std::string_view target);

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(boost::asio::ip::tcp::socket&& socket, Service& service, boost::asio::thread_pool& work,
          Connections& connections);
  ~Session();
  void run(bool reserve = false);
  void drain();  // any thread: finish the current request, then close
  void evict();  // any thread: close if still waiting for a request head
  // steady-clock microseconds since this connection began waiting for a request head; 0 while
  // a request is in progress (any thread)
  std::int64_t idle_since_us() const { return idle_since_us_.load(std::memory_order_relaxed); }

 private:
  void do_read();
  void on_header(boost::beast::error_code ec, std::size_t bytes);
  void on_body(boost::beast::error_code ec, std::size_t bytes);
  void upgrade();
  void dispatch_request();
  void send(Response res);
  void on_write(bool keep_alive, boost::beast::error_code ec, std::size_t bytes);
  void observe(unsigned status) const;  // the request series of Metrics (metrics.hpp)
  void log(unsigned status, std::size_t bytes) const;
  void fail(boost::beast::error_code ec, const char* what);  // the one error sink: log, close
  void close();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  Service& service_;
  boost::asio::thread_pool& work_;
  Connections& connections_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::shared_ptr<Response> response_;
  std::string remote_;
  std::string method_, target_;  // of the current request, for the access log
  Match match_;                  // the current request, routed once (server/http/router.hpp)
  std::chrono::steady_clock::time_point started_;
  bool idle_ = false;         // waiting for the next request
  bool reserve_ = false;      // admitted to a reserve place (health checks and upgrades only)
  std::atomic<std::int64_t> idle_since_us_{0};
  bool draining_ = false;     // close after the current request
  bool handed_over_ = false;  // the socket became a WebSocket
  bool looked_up_room_ = false;  // the shared mode asked the rows for the upgrade's room
};

}  // namespace server::http
