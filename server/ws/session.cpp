#include "server/ws/session.hpp"

#include <boost/asio/bind_allocator.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/recycling_allocator.hpp>

#include <cerrno>
#include <iostream>

namespace server::ws {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;

namespace {
// Binds a completion handler to asio's per-thread recycling allocator: the operation state of
// a read or write is reused instead of going through malloc on every frame.
template <class Handler>
auto recycled(Handler&& h) {
  return net::bind_allocator(net::recycling_allocator<void>(), std::forward<Handler>(h));
}

bool discontinuous(const WireFrame& f) {
  return (proto::frame_flags(f.payload()) & proto::kFlagDiscontinuity) != 0;
}

// A copy of the shared frame with the discontinuity bit set, for one socket.
std::shared_ptr<const WireFrame> with_discontinuity(const WireFrame& f) {
  auto copy = std::make_shared<WireFrame>(f);
  proto::set_frame_flags(copy->payload(), static_cast<std::uint16_t>(proto::frame_flags(f.payload()) |
                                                                     proto::kFlagDiscontinuity));
  return copy;
}
}  // namespace

Session::Session(net::ip::tcp::socket&& socket, Service& service, std::shared_ptr<rooms::Room> room,
                 proto::Role role, std::string remote)
    : ws_(std::move(socket)),
      service_(service),
      room_(std::move(room)),
      role_(role),
      remote_(std::move(remote)),
      close_timer_(ws_.get_executor()),
      refilled_(std::chrono::steady_clock::now()) {}

Session::~Session() {
  ws_.next_layer().set_listener(nullptr);
  if (accepted_) service_.metrics.sockets--;
  if (joined_) room_->leave(this);
  service_.metrics.queued_bytes -= static_cast<std::int64_t>(queued_bytes_);
  flush_metrics();
}

void Session::run(beast::http::request<beast::http::string_body> req) {
  boost::system::error_code ignored;
  auto& socket = ws_.next_layer().socket();
  socket.set_option(net::socket_base::send_buffer_size(kSendBufferBytes), ignored);
  socket.set_option(net::ip::tcp::no_delay(true), ignored);
  ws_.next_layer().set_listener(this);
  ws_.set_option(websocket::stream_base::timeout{kHandshakeTimeout, kIdleTimeout, true});
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "arabesque/0.1"); }));
  ws_.read_message_max(proto::kMaxControlBytes);
  ws_.auto_fragment(false);
  ws_.text(true);  // Beast writes only JSON; frames are written pre-framed
  ws_.async_accept(req, beast::bind_front_handler(&Session::on_accept, shared_from_this()));
}

void Session::on_accept(beast::error_code ec) {
  if (ec) return fail(ec, "accept");
  accepted_ = true;
  service_.metrics.sockets++;
  joined_ = true;
  room_->join(shared_from_this(), role_);
  do_read();
}

void Session::do_read() {
  ws_.async_read_some(buffer_, kReadPart,
                      recycled(beast::bind_front_handler(&Session::on_read, shared_from_this())));
}

// Beast checks the message's size against read_message_max and its UTF-8 as the parts arrive;
// the parts gather in buffer_ until the message is done.
void Session::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    close_timer_.cancel();
    return fail(ec, "read");
  }
  if (!ws_.is_message_done()) return do_read();
  if (!ws_.got_text()) {
    buffer_.clear();
    close_with(static_cast<std::uint16_t>(websocket::close_code::policy_error),
               "binary messages are not allowed");
  } else {
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.clear();
    on_text(std::move(text));
  }
  if (buffer_.capacity() > kReadPart) buffer_.shrink_to_fit();  // a long message's room
  do_read();
}

void Session::on_text(std::string text) {
  if (closing_) return;
  service_.metrics.control_messages++;
  const auto now = std::chrono::steady_clock::now();
  tokens_ =
      std::min(kRateBurst,
               tokens_ + kRatePerSecond * std::chrono::duration<double>(now - refilled_).count());
  refilled_ = now;
  proto::ParseResult parsed = proto::parse_control(text);
  auto error = [&](proto::ErrorCode code, std::string message) {
    enqueue(Item{std::make_shared<const std::string>(
                     proto::error_json(proto::Error{code, std::move(message)}, parsed.id)),
                 nullptr});
  };
  if (tokens_ < 1.0) {
    if (++rate_limited_in_a_row_ > kMaxRateLimited)
      return close_with(static_cast<std::uint16_t>(websocket::close_code::policy_error),
                        "too many messages");
    return error(proto::ErrorCode::rate_limited, "too many messages; this one was dropped");
  }
  tokens_ -= 1.0;
  rate_limited_in_a_row_ = 0;
  if (!parsed) {
    enqueue(Item{std::make_shared<const std::string>(proto::error_json(parsed.error, parsed.id)),
                 nullptr});
    return;
  }
  if (role_ != proto::Role::conductor)
    return error(
        proto::ErrorCode::not_conductor,
        "only the conductor can " + std::string(proto::control_type(parsed.control->body)));
  room_->control(shared_from_this(), std::move(*parsed.control));
}

// The room calls these on its shard, which is this socket's (rooms::Peer): no hop, so texts and
// frames are queued in the order the room produced them.
void Session::deliver_text(std::shared_ptr<const std::string> text) {
  enqueue(Item{std::move(text), nullptr});
}

void Session::push_frame(const std::shared_ptr<const WireFrame>& frame) {
  // the common case without an Item (no shared_ptr copy): a socket that has had its first frame,
  // with nothing waiting, sends now (or in the tick's batch, which needs the Item in flight)
  if (sent_a_frame_ && !closing_ && !in_flight_ && queue_.empty() &&
      !SendBatch::local().collecting() && ws_.next_layer().writable() && ws_.is_open()) {
    const auto bytes = frame->bytes();
    beast::error_code ec;
    const std::size_t n = ws_.next_layer().send_now(bytes, ec);
    if (!ec && n == bytes.size()) return count_frame(frame->payload().size());
    in_flight_ = Item{nullptr, frame};
    ws_.next_layer().begin_rest();
    return frame_sent(ec ? -static_cast<long>(ec.value()) : static_cast<long>(n));
  }
  enqueue(Item{nullptr, frame});
}

void Session::close_from_room(std::uint16_t code, std::string reason) {
  close_with(code, std::move(reason));
}

void Session::on_writable() { write_next(); }

void Session::enqueue(Item item) {
  if (closing_ || !accepted_) return;
  // after the peer's close, Beast is answering it: no data frame may follow
  if (item.frame && !ws_.is_open()) return;
  // This socket's first frame, and a frame that replaces a waiting one that did not continue
  // its predecessor, do not continue what this client last received either.
  bool discontinuity = false;
  if (item.frame && !sent_a_frame_) {
    discontinuity = true;
    sent_a_frame_ = true;
  }
  // nothing of ours waiting or being written, and (for a frame) nothing of Beast's on the
  // socket: write it now (the common case for a tablet that keeps up; the send-queue gauge is
  // not touched)
  const bool idle = !in_flight_ && queue_.empty();
  if (idle && (item.text || ws_.next_layer().writable())) {
    if (discontinuity && !discontinuous(*item.frame)) item.frame = with_discontinuity(*item.frame);
    start_write(std::move(item));
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (idle) {
    write_started_ = now;  // a frame waits behind Beast's own ping or pong
  } else if (now - write_started_ > kWriteStall) {
    service_.metrics.too_slow_closes++;
    return close_with(static_cast<std::uint16_t>(proto::ErrorCode::too_slow),
                      "not reading fast enough");
  }
  if (item.frame) {
    for (auto it = queue_.begin(); it != queue_.end(); ++it)
      if (it->frame) {
        discontinuity = discontinuity || discontinuous(*it->frame);
        queued_bytes_ -= it->size();
        service_.metrics.queued_bytes -= static_cast<std::int64_t>(it->size());
        service_.metrics.frames_dropped++;
        queue_.erase(it);
        break;
      }
    if (discontinuity && !discontinuous(*item.frame)) item.frame = with_discontinuity(*item.frame);
  } else {
    queued_text_ += item.size();
    if (queued_text_ > kMaxQueuedText) {
      service_.metrics.too_slow_closes++;
      return close_with(static_cast<std::uint16_t>(proto::ErrorCode::too_slow),
                        "not reading fast enough");
    }
  }
  queued_bytes_ += item.size();
  service_.metrics.queued_bytes += static_cast<std::int64_t>(item.size());
  queue_.push_back(std::move(item));
}

bool Session::start_write(Item item) {
  if (item.text) {
    in_flight_ = std::move(item);
    write_started_ = std::chrono::steady_clock::now();
    ws_.async_write(net::buffer(*in_flight_->text),
                    recycled(beast::bind_front_handler(&Session::on_write, shared_from_this())));
    return false;
  }
  // the shared frame's bytes, straight to the socket (FrameStream: nothing else is on it)
  FrameStream& stream = ws_.next_layer();
  SendBatch& batch = SendBatch::local();
  if (batch.collecting()) {  // inside a room's tick: in this tick's submission (on_sent)
    in_flight_ = std::move(item);
    stream.begin_rest();
    batch.add(this, stream.socket().native_handle(), in_flight_->frame->bytes());
    return false;
  }
  const auto bytes = item.frame->bytes();
  beast::error_code ec;
  const std::size_t n = stream.send_now(bytes, ec);
  if (!ec && n == bytes.size()) {
    count_frame(item.frame->payload().size());
    return true;
  }
  in_flight_ = std::move(item);
  stream.begin_rest();
  frame_sent(ec ? -static_cast<long>(ec.value()) : static_cast<long>(n));
  return false;
}

void Session::on_sent(long result) { frame_sent(result); }

void Session::frame_sent(long result) {
  FrameStream& stream = ws_.next_layer();
  const auto bytes = in_flight_->frame->bytes();
  if (result == static_cast<long>(bytes.size())) {
    stream.end_rest();
    count_frame(in_flight_->frame->payload().size());
    in_flight_.reset();
    return write_next();
  }
  if (result == -EAGAIN || result == -EWOULDBLOCK) result = 0;
  if (result < 0) {
    stream.end_rest();
    in_flight_.reset();
    fail(beast::error_code(static_cast<int>(-result), boost::system::system_category()), "write");
    boost::system::error_code ignored;
    stream.socket().close(ignored);  // the read fails next and the session ends
    return;
  }
  // the kernel took part of it (a tablet that lags): the rest asynchronously, Beast waits
  write_started_ = std::chrono::steady_clock::now();
  const auto n = static_cast<std::size_t>(result);
  net::async_write(stream.socket(), net::buffer(bytes.data() + n, bytes.size() - n),
                   recycled(beast::bind_front_handler(&Session::on_rest_written,
                                                      shared_from_this())));
}

void Session::write_next() {
  while (!in_flight_ && !queue_.empty() && !closing_) {
    if (queue_.front().frame && (!ws_.next_layer().writable() || !ws_.is_open()))
      return;  // behind Beast's own write: on_writable() comes back
    Item next = std::move(queue_.front());
    queue_.pop_front();
    queued_bytes_ -= next.size();
    service_.metrics.queued_bytes -= static_cast<std::int64_t>(next.size());
    if (next.text) queued_text_ -= next.size();
    if (!start_write(std::move(next))) return;
  }
}

void Session::count_frame(std::size_t payload) {
  ++unflushed_frames_;
  unflushed_bytes_ += static_cast<std::int64_t>(payload);
  if (unflushed_frames_ >= kMetricsBatch) flush_metrics();
}

void Session::on_write(beast::error_code ec, std::size_t bytes) {
  if (!ec) {
    unflushed_bytes_ += static_cast<std::int64_t>(bytes);
  }
  in_flight_.reset();
  if (ec) return fail(ec, "write");
  write_next();
}

void Session::on_rest_written(beast::error_code ec, std::size_t) {
  ws_.next_layer().end_rest();  // a write of Beast's that waited starts now
  if (!ec) count_frame(in_flight_->frame->payload().size());
  in_flight_.reset();
  if (ec) {
    fail(ec, "write");
    boost::system::error_code ignored;
    ws_.next_layer().socket().close(ignored);
    return;
  }
  write_next();
}

void Session::flush_metrics() {
  service_.metrics.frames_sent += unflushed_frames_;
  service_.metrics.bytes_sent += unflushed_bytes_;
  unflushed_frames_ = 0;
  unflushed_bytes_ = 0;
}

void Session::close_with(std::uint16_t code, std::string reason) {
  if (closing_ || !accepted_) return;
  closing_ = true;
  for (const auto& item : queue_) {
    queued_bytes_ -= item.size();
    service_.metrics.queued_bytes -= static_cast<std::int64_t>(item.size());
    if (item.text) queued_text_ -= item.size();
  }
  queue_.clear();
  if (joined_) {
    room_->leave(this);
    joined_ = false;
  }
  ws_.async_close(websocket::close_reason(static_cast<websocket::close_code>(code), reason),
                  [self = shared_from_this()](beast::error_code ec) {
                    if (ec) self->fail(ec, "close");
                  });
  close_timer_.expires_after(kCloseTimeout);
  close_timer_.async_wait([self = shared_from_this()](beast::error_code ec) {
    if (ec) return;  // cancelled: the close completed
    boost::system::error_code ignored;
    self->ws_.next_layer().socket().shutdown(net::socket_base::shutdown_both, ignored);
    self->ws_.next_layer().socket().close(ignored);
  });
}

void Session::fail(beast::error_code ec, const char* what) {
  if (ec == net::error::operation_aborted || ec == websocket::error::closed ||
      ec == beast::error::timeout || ec == net::error::eof || ec == net::error::connection_reset ||
      ec == net::error::broken_pipe)
    return;
  // protocol violations by the peer (too big, bad UTF-8, ...) are answered by Beast with the
  // matching close code; they are the peer's problem, logged once here
  std::cerr << "ws " << remote_ << " " << what << ": " << ec.message() << "\n";
}

}  // namespace server::ws
