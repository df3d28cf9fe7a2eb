// One room WebSocket (proto/README.md): the hello, then frames and state messages out, control
// messages in.
//
// Writes: JSON (hello, state, error, music), ping, pong and close go through Beast; the room's
// binary frames arrive pre-framed (server/ws/wire_frame.hpp, the same bytes for every socket of
// the room) and are written straight to the socket with one non-blocking send() when nothing
// else is being written (server/ws/frame_stream.hpp keeps the two writers apart). Only a frame
// the kernel takes in part goes on as an asynchronous write of its rest. The stream is built
// without permessage-deflate (websocket::stream<..., false>), so none is ever negotiated and the
// pre-framed bytes are valid on every socket.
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
//    (a newer one replaces it and counts as dropped; a frame also waits while Beast writes a
//    ping or pong of its own). Past kMaxQueuedText bytes of JSON, or a write stalled for kWriteStall:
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
#include <boost/container/deque.hpp>

#include <chrono>
#include <memory>
#include <string>

#include "server/rooms/room.hpp"
#include "server/service.hpp"
#include "server/ws/frame_stream.hpp"
#include "server/ws/send_batch.hpp"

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
// Bytes of an inbound message asked for per read: Beast's whole-message read reserves 1,536
// bytes in the session's buffer before anything arrives, on every socket, though a viewer
// never sends a message; reading a message in parts of this size reserves only this much
// (README, "Memory per streaming socket").
inline constexpr std::size_t kReadPart = 128;

class Session : public rooms::Peer,
                public FrameStream::Listener,
                public SendBatch::Client,
                public std::enable_shared_from_this<Session> {
 public:
  Session(boost::asio::ip::tcp::socket&& socket, Service& service,
          std::shared_ptr<rooms::Room> room, proto::Role role, std::string remote);
  ~Session() override;

  // Accepts the upgrade request (already read by the HTTP session) and joins the room.
  void run(boost::beast::http::request<boost::beast::http::string_body> req);

  void deliver_text(std::shared_ptr<const std::string> text) override;
  void push_frame(const std::shared_ptr<const WireFrame>& frame) override;
  void close_from_room(std::uint16_t code, std::string reason) override;
  void on_writable() override;         // FrameStream::Listener
  void on_sent(long result) override;  // SendBatch::Client: this tick's frame, batched

 private:
  struct Item {
    std::shared_ptr<const std::string> text;     // either text
    std::shared_ptr<const WireFrame> frame;      // or a frame
    // the message's bytes (a frame's payload, as Beast counts a text's)
    std::size_t size() const { return text ? text->size() : frame->payload().size(); }
  };
  void on_accept(boost::beast::error_code ec);
  void do_read();
  void on_read(boost::beast::error_code ec, std::size_t bytes);  // a part of a message
  void on_text(std::string text);
  void enqueue(Item item);
  // Starts writing `item`; true when it went out whole at once (a frame the kernel took).
  bool start_write(Item item);
  void write_next();
  void on_write(boost::beast::error_code ec, std::size_t bytes);       // a text, by Beast
  void on_rest_written(boost::beast::error_code ec, std::size_t bytes);  // a frame's rest
  void count_frame(std::size_t payload);
  // what the kernel took of the frame in flight (a send() or the tick's batch): done, the rest
  // asynchronously, or the socket fails
  void frame_sent(long result);
  void flush_metrics();
  void close_with(std::uint16_t code, std::string reason);
  void fail(boost::beast::error_code ec, const char* what);

  boost::beast::websocket::stream<FrameStream, false> ws_;  // false: no permessage-deflate
  boost::beast::flat_buffer buffer_;
  Service& service_;
  std::shared_ptr<rooms::Room> room_;
  const proto::Role role_;
  const std::string remote_;
  boost::asio::steady_timer close_timer_;

  // waiting behind the write in flight; Boost's deque allocates nothing until something waits
  // (std::deque allocates a 512-byte block and its map for every socket: README, "Memory per
  // streaming socket")
  boost::container::deque<Item> queue_;
  std::optional<Item> in_flight_;  // a text Beast writes, or the rest of a frame
  // when the write in flight started, or when a frame began to wait behind a write of Beast's
  // own (a ping, a pong): the stall clock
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
