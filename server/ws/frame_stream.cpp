#include "server/ws/frame_stream.hpp"

#include <sys/socket.h>

#include <cerrno>

namespace server::ws {

FrameStream::FrameStream(socket_type&& socket)
    : socket_(std::move(socket)), state_(std::make_shared<State>()) {}

std::size_t FrameStream::send_now(std::span<const std::uint8_t> bytes,
                                  boost::system::error_code& ec) {
  ec.clear();
  for (;;) {
    const ssize_t n =
        ::send(socket_.native_handle(), bytes.data(), bytes.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n >= 0) return static_cast<std::size_t>(n);
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    ec.assign(errno, boost::system::system_category());
    return 0;
  }
}

void FrameStream::end_rest() {
  state_->rest_busy = false;
  if (!state_->deferred) return;
  Deferred d = std::move(*state_->deferred);
  state_->deferred.reset();
  state_->beast_busy = true;
  socket_.async_write_some(d.buffers, Done{state_, std::move(d.handler)});
}

void FrameStream::Done::operator()(boost::system::error_code ec, std::size_t n) {
  state->beast_busy = false;
  std::move(handler)(ec, n);
  if (!state->beast_busy && !state->rest_busy && state->listener) state->listener->on_writable();
}

void teardown(boost::beast::role_type role, FrameStream& s, boost::system::error_code& ec) {
  boost::beast::websocket::teardown(role, s.socket(), ec);
}

}  // namespace server::ws
