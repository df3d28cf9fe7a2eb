#include "server/http/listener.hpp"

#include <boost/asio/post.hpp>

#include <cerrno>
#include <iostream>

namespace server::http {

namespace net = boost::asio;
using tcp = net::ip::tcp;

Listener::Listener(IoPool& pool, Service& s, net::thread_pool& work, Connections& c)
    : pool_(pool),
      acceptor_(pool.context(0)),
      backoff_(pool.context(0)),
      service_(s),
      work_(work),
      connections_(c) {}

tcp::endpoint Listener::open(const std::string& host, std::uint16_t port) {
  tcp::resolver resolver(pool_.context(0));
  const auto results = resolver.resolve(host, std::to_string(port),
                                        tcp::resolver::passive | tcp::resolver::numeric_service);
  boost::system::error_code ec;
  for (const auto& r : results) {
    acceptor_.open(r.endpoint().protocol(), ec);
    if (ec) continue;
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(r.endpoint(), ec);
    if (!ec) acceptor_.listen(net::socket_base::max_listen_connections, ec);
    if (!ec) return acceptor_.local_endpoint();
    acceptor_.close();
  }
  throw boost::system::system_error(ec ? ec : net::error::host_not_found, "bind " + host);
}

void Listener::accept() {
  acceptor_.async_accept(pool_.next(),
                         [self = shared_from_this()](boost::system::error_code ec,
                                                     tcp::socket socket) {
                           self->on_accept(ec, std::move(socket));
                         });
}

void Listener::on_accept(boost::system::error_code ec, tcp::socket socket) {
  if (ec == net::error::operation_aborted || !acceptor_.is_open()) return;
  if (ec == net::error::no_descriptors || ec.value() == ENFILE ||
      ec == net::error::no_buffer_space || ec == net::error::no_memory)
    return back_off(ec);
  if (ec) {
    fail(ec, "accept");
  } else {
    auto session = std::make_shared<Session>(std::move(socket), service_, work_, connections_);
    const auto admit = connections_.add(session);
    if (admit != Connections::Admit::refused) session->run(admit == Connections::Admit::reserve);
  }
  accept();
}

// Out of file descriptors (or kernel memory): free one by closing the longest-idle connection,
// log it (at most once per kBackoffLogEvery), and accept again after kBackoff.
void Listener::back_off(const boost::system::error_code& ec) {
  ++backoffs_;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_log_ >= kBackoffLogEvery) {
    std::cerr << "arabesque serve: cannot accept connections: " << ec.message() << " ("
              << backoffs_ << " time(s) since the last report; " << connections_.size()
              << " HTTP connections, " << service_.metrics.sockets.load()
              << " WebSockets open). Raise the open-files limit (ulimit -n, LimitNOFILE)"
              << std::endl;
    last_log_ = now;
    backoffs_ = 0;
  }
  connections_.evict_oldest_idle();
  backoff_.expires_after(kBackoff);
  backoff_.async_wait([self = shared_from_this()](const boost::system::error_code& tec) {
    if (!tec && self->acceptor_.is_open()) self->accept();
  });
}

void Listener::stop() {
  net::post(acceptor_.get_executor(), [self = shared_from_this()] {
    boost::system::error_code ignored;
    self->acceptor_.close(ignored);
    self->backoff_.cancel();
  });
}

void Listener::fail(const boost::system::error_code& ec, const char* what) {
  // a peer that reset before accept() returned is nobody's problem
  if (ec == net::error::connection_aborted || ec == net::error::connection_reset) return;
  std::cerr << "arabesque serve: " << what << ": " << ec.message() << std::endl;
}

}  // namespace server::http
