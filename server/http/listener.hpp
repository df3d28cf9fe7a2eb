// The service's listening socket: accepts connections on shard 0 and binds each to the next
// shard, admits it through Connections (server/http/session.hpp), and backs off when the
// process is out of file descriptors instead of spinning.
//
// Threading: every member runs on shard 0's thread; open() before the pool runs, stop() from
// any thread.
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>

#include <chrono>
#include <memory>
#include <string>

#include "server/http/session.hpp"
#include "server/io_pool.hpp"
#include "server/service.hpp"

namespace server::http {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(IoPool& pool, Service& s, boost::asio::thread_pool& work, Connections& c);
  // Binds and listens; throws boost::system::system_error when the address cannot be bound.
  boost::asio::ip::tcp::endpoint open(const std::string& host, std::uint16_t port);
  void accept();
  void stop();

 private:
  static constexpr std::chrono::milliseconds kBackoff{100};
  static constexpr std::chrono::seconds kBackoffLogEvery{10};
  void on_accept(boost::system::error_code ec, boost::asio::ip::tcp::socket socket);
  void back_off(const boost::system::error_code& ec);
  void fail(const boost::system::error_code& ec, const char* what);

  IoPool& pool_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer backoff_;
  Service& service_;
  boost::asio::thread_pool& work_;
  Connections& connections_;
  std::chrono::steady_clock::time_point last_log_{};
  long backoffs_ = 0;
};

}  // namespace server::http
