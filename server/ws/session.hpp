// One room WebSocket (proto/README.md): the hello, then frames and state messages out, control
// messages in.
//
// Threading and lifetime: all work runs on the socket's executor, the room's I/O shard, run by
// a single thread (server/io_pool.hpp), so the session needs no strand and the room calls its
// Peer methods directly. The session keeps itself alive with shared_from_this while an
// operation is pending; its reads and writes allocate their operation state from asio's
// per-thread recycling allocator.
//
// Limits (README section 5):
//  - inbound messages over proto::kMaxControlBytes: close 1009; a text message that is not
//    UTF-8: 1007; a binary message: 1008 (Beast checks the first two while reading);
//  - control messages: a token bucket (burst kRateBurst, kRatePerSecond refill); over it, an
//    error 4006 each; kMaxRateLimited of those in a row: close 1008;
//  - the send queue: JSON is never dropped; at most one frame waits behind the write in flight
//    (a newer one replaces it and counts as dropped). Past kMaxQueuedText bytes of JSON, or a write stalled for kWriteStall:
//    close 4103 too_slow; a close that does not complete in kCloseTimeout drops the TCP
//    connection.
//  - handshake timeout kHandshakeTimeout; idle: a ping after kIdleTimeout / 2 of silence, the
//    connection is dropped after kIdleTimeout without any answer.
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <chrono>
#include <deque>
#include <memory>
#include <string>

#include "server/rooms/room.hpp"
#include "server/service.hpp"

namespace server::ws {

inline constexpr std::chrono::seconds kHandshakeTimeout{10};
inline constexpr std::chrono::seconds kIdleTimeout{30};
inline constexpr std::chrono::seconds kWriteStall{5};
inline constexpr std::chrono::seconds kCloseTimeout{3};
inline constexpr std::size_t kMaxQueuedText = 1u << 20;  // bytes of JSON waiting
inline constexpr double kRateBurst = 20, kRatePerSecond = 10;
inline constexpr int kMaxRateLimited = 20;
inline constexpr int kSendBufferBytes = 64 * 1024;  // SO_SNDBUF of a room socket
inline constexpr std::int64_t kMetricsBatch = 32;   // frames per flush of the sent counters

class Session : public rooms::Peer, public std::enable_shared_from_this<Session> {
 public:
  Session(boost::asio::ip::tcp::socket&& socket, Service& service,
          std::shared_ptr<rooms::Room> room, proto::Role role, std::string remote);
  ~Session() override;

  // Accepts the upgrade request (already read by the HTTP session) and joins the room.
  void run(boost::beast::http::request<boost::beast::http::string_body> req);

  void deliver_text(std::shared_ptr<const std::string> text) override;
  void push_frame(const std::shared_ptr<const rooms::Buffer>& frame) override;
  void close_from_room(std::uint16_t code, std::string reason) override;

 private:
  struct Item {
    std::shared_ptr<const std::string> text;     // either text
    std::shared_ptr<const rooms::Buffer> frame;  // or a frame
    std::size_t size() const { return text ? text->size() : frame->size(); }
  };
  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void on_text(std::string text);
  void enqueue(Item item);
  void start_write(Item item);
  void write_next();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void flush_metrics();
  void close_with(std::uint16_t code, std::string reason);
  void fail(boost::beast::error_code ec, const char* what);

  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
  boost::beast::flat_buffer buffer_;
  Service& service_;
  std::shared_ptr<rooms::Room> room_;
  const proto::Role role_;
  const std::string remote_;
  boost::asio::steady_timer close_timer_;

  std::deque<Item> queue_;  // waiting behind the write in flight
  std::optional<Item> in_flight_;
  std::chrono::steady_clock::time_point write_started_;
  std::size_t queued_bytes_ = 0;  // bytes in queue_ (the arabesque_ws_queued_bytes gauge)
  std::size_t queued_text_ = 0;   // bytes of JSON in queue_
  // frames and bytes written but not yet added to the shared counters (flushed every
  // kMetricsBatch frames and when the session ends, so the shards do not contend per frame)
  std::int64_t unflushed_frames_ = 0;
  std::int64_t unflushed_bytes_ = 0;
  bool accepted_ = false;
  bool sent_a_frame_ = false;  // a frame was queued or written to this socket
  bool closing_ = false;
  bool joined_ = false;

  double tokens_ = kRateBurst;
  std::chrono::steady_clock::time_point refilled_;
  int rate_limited_in_a_row_ = 0;
};

}  // namespace server::ws
