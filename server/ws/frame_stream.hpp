// The TCP socket under a room WebSocket (the NextLayer of its beast::websocket::stream), shared
// by two writers whose bytes must never interleave: Beast (the handshake's answer, text
// messages, ping, pong and close, all through async_write_some below) and the room's
// pre-framed binary frames (server/ws/wire_frame.hpp), which the session writes straight to the
// socket with one send() and no asynchronous operation when the socket takes them whole.
//
// Contract (every call on the socket's one thread, server/io_pool.hpp):
//  - writable(): neither a write of Beast's nor the rest of a frame is on the socket, so the
//    socket is at a WebSocket frame boundary and the next bytes may be a whole frame. Beast
//    writes each of its frames with one asio::async_write, whose write_some calls follow each
//    other inside their completion handlers: it counts as writing from its first write_some
//    until the completion of the last, whatever Beast's own websocket state says.
//  - send_now(): only when writable(); a non-blocking send() of as much as the kernel takes.
//    A partial send must be completed with begin_rest() + an async write of the rest to
//    socket() + end_rest(); a write Beast starts meanwhile waits (its completion handler too,
//    so Beast's reads that answer a ping wait with it) and starts at end_rest().
//  - set_listener(): told after each write of Beast's completes when the socket is writable
//    again (frames that waited behind a ping go out then); cleared by the listener's destructor.
//    The stream may outlive its session (Beast's idle ping holds the stream, not the session):
//    the completion handlers keep the shared state alive, not the object.
#pragma once

#include <boost/asio/any_completion_handler.hpp>
#include <boost/asio/async_result.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/role.hpp>
#include <boost/beast/websocket/teardown.hpp>

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

namespace server::ws {

class FrameStream {
 public:
  using socket_type = boost::asio::ip::tcp::socket;
  using executor_type = socket_type::executor_type;
  using WriteHandler =
      boost::asio::any_completion_handler<void(boost::system::error_code, std::size_t)>;

  struct Listener {
    virtual void on_writable() = 0;

   protected:
    ~Listener() = default;
  };

  explicit FrameStream(socket_type&& socket);

  executor_type get_executor() noexcept { return socket_.get_executor(); }
  socket_type& next_layer() noexcept { return socket_; }  // beast::get_lowest_layer ends here
  socket_type& socket() noexcept { return socket_; }

  bool writable() const noexcept { return !state_->beast_busy && !state_->rest_busy; }
  std::size_t send_now(std::span<const std::uint8_t> bytes, boost::system::error_code& ec);
  void begin_rest() noexcept { state_->rest_busy = true; }
  void end_rest();
  void set_listener(Listener* l) noexcept { state_->listener = l; }

  template <class MutableBuffers, class Token>
  auto async_read_some(const MutableBuffers& buffers, Token&& token) {
    return socket_.async_read_some(buffers, std::forward<Token>(token));
  }

  // Beast's writes: straight to the socket when writable, else after end_rest().
  template <class ConstBuffers, class Token>
  auto async_write_some(const ConstBuffers& buffers, Token&& token) {
    return boost::asio::async_initiate<Token, void(boost::system::error_code, std::size_t)>(
        [this](auto handler, const ConstBuffers& b) {
          WriteHandler h(std::move(handler));
          if (state_->rest_busy) {
            state_->deferred.emplace(
                Deferred{{boost::asio::buffer_sequence_begin(b), boost::asio::buffer_sequence_end(b)},
                         std::move(h)});
            return;
          }
          state_->beast_busy = true;
          socket_.async_write_some(b, Done{state_, std::move(h)});
        },
        token, buffers);
  }

 private:
  struct Deferred {
    std::vector<boost::asio::const_buffer> buffers;
    WriteHandler handler;
  };
  struct State {
    bool beast_busy = false;
    bool rest_busy = false;
    Listener* listener = nullptr;
    std::optional<Deferred> deferred;
  };
  // Completion of one write_some of Beast's: hands the result to Beast, which may chain the
  // next write_some of the same frame (busy again), then tells the listener.
  struct Done {
    std::shared_ptr<State> state;
    WriteHandler handler;
    void operator()(boost::system::error_code ec, std::size_t n);
  };

  socket_type socket_;
  std::shared_ptr<State> state_;
};

// Beast's closing handshake ends with a TCP teardown of the socket itself (after Beast's close
// frame, i.e. after any frame the session wrote).
void teardown(boost::beast::role_type role, FrameStream& s, boost::system::error_code& ec);

template <class TeardownHandler>
void async_teardown(boost::beast::role_type role, FrameStream& s, TeardownHandler&& handler) {
  boost::beast::websocket::async_teardown(role, s.socket(),
                                          std::forward<TeardownHandler>(handler));
}

}  // namespace server::ws
