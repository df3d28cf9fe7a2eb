#include "server/http/session.hpp"

#include "server/scale_out.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket.hpp>

#include <cstdio>
#include <ctime>
#include <iostream>

#include "server/http/router.hpp"
#include "server/ws/session.hpp"

namespace server::http {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;

namespace {
std::int64_t steady_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

std::shared_ptr<Session> Connections::oldest_idle_locked() {
  std::shared_ptr<Session> oldest;
  std::int64_t since = 0;
  for (auto& [k, w] : open_)
    if (auto s = w.lock()) {
      const std::int64_t t = s->idle_since_us();
      if (t != 0 && (!oldest || t < since)) {
        oldest = std::move(s);
        since = t;
      }
    }
  return oldest;
}

Connections::Admit Connections::add(const std::shared_ptr<Session>& s) {
  std::shared_ptr<Session> evicted;
  Admit admit = Admit::normal;
  {
    std::lock_guard lock(mu_);
    if (open_.size() >= kMaxConnections) {
      evicted = oldest_idle_locked();
      if (!evicted) admit = open_.size() < kMaxConnections + kReserveConnections
                                ? Admit::reserve
                                : Admit::refused;
    }
    if (admit != Admit::refused) open_[s.get()] = s;
  }
  if (evicted) evicted->evict();  // outside the lock: it may be the last reference
  return admit;
}

bool Connections::evict_oldest_idle() {
  std::shared_ptr<Session> evicted;
  {
    std::lock_guard lock(mu_);
    evicted = oldest_idle_locked();
  }
  if (!evicted) return false;
  evicted->evict();
  return true;
}

bool Connections::under_pressure() {
  std::lock_guard lock(mu_);
  return open_.size() >= kPressureConnections;
}

void Connections::remove(const Session* s) {
  std::lock_guard lock(mu_);
  open_.erase(s);
}

std::size_t Connections::size() {
  std::lock_guard lock(mu_);
  return open_.size();
}

void Connections::drain_all() {
  std::vector<std::shared_ptr<Session>> all;
  {
    std::lock_guard lock(mu_);
    for (auto& [k, w] : open_)
      if (auto s = w.lock()) all.push_back(std::move(s));
  }
  for (auto& s : all) s->drain();
}

Session::Session(net::ip::tcp::socket&& socket, Service& service, net::thread_pool& work,
                 Connections& connections)
    : stream_(std::move(socket)), service_(service), work_(work), connections_(connections) {
  boost::system::error_code ec;
  const auto ep = stream_.socket().remote_endpoint(ec);
  remote_ = ec ? "-" : ep.address().to_string() + ":" + std::to_string(ep.port());
}

Session::~Session() { connections_.remove(this); }

void Session::run(bool reserve) {
  reserve_ = reserve;
  idle_since_us_ = steady_us();  // waiting for the first head from now on
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&Session::do_read, shared_from_this()));
}

void Session::drain() {
  net::post(stream_.get_executor(), [self = shared_from_this()] {
    self->draining_ = true;
    if (self->idle_ && !self->handed_over_) self->close();
  });
}

void Session::evict() {
  net::post(stream_.get_executor(), [self = shared_from_this()] {
    if (self->idle_ && !self->handed_over_) self->close();
  });
}

void Session::fail(beast::error_code ec, const char* what) {
  // what clients do every day (hang up, time out, go away mid-body) is not logged
  const bool ordinary =
      ec == beast::http::error::end_of_stream || ec == net::error::operation_aborted ||
      ec == beast::error::timeout || ec == net::error::eof || ec == net::error::connection_reset ||
      ec == net::error::broken_pipe || ec == beast::http::error::partial_message;
  if (!ordinary) std::cerr << "http " << remote_ << " " << what << ": " << ec.message() << "\n";
  close();
}

void Session::close() {
  boost::system::error_code ignored;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
  stream_.socket().close(ignored);
}

void Session::do_read() {
  if (draining_) return close();
  parser_.emplace();
  parser_->header_limit(static_cast<std::uint32_t>(kMaxHeaderBytes));
  parser_->body_limit(kMaxMusicBody);  // the largest; the route's limit is set after the header
  idle_ = true;
  if (idle_since_us_.load(std::memory_order_relaxed) == 0) idle_since_us_ = steady_us();
  stream_.expires_after(reserve_ || connections_.under_pressure() ? kPressureReadTimeout
                                                                  : kReadTimeout);
  beast::http::async_read_header(
      stream_, buffer_, *parser_,
      beast::bind_front_handler(&Session::on_header, shared_from_this()));
}

void Session::on_header(beast::error_code ec, std::size_t) {
  idle_ = false;
  idle_since_us_ = 0;
  started_ = std::chrono::steady_clock::now();
  if (ec == beast::http::error::end_of_stream || ec == net::error::operation_aborted ||
      ec == beast::error::timeout || ec == net::error::eof || ec == net::error::connection_reset)
    return fail(ec, "read");
  method_ = "-";
  target_ = "-";
  match_ = {};
  if (ec) {
    if (ec == beast::http::error::body_limit)
      return send(problem(413, "Content Too Large",
                          "the body is limited to " + std::to_string(kMaxMusicBody) + " bytes", 11,
                          false));
    if (ec == beast::http::error::header_limit)
      return send(problem(431, "Request Header Fields Too Large",
                          "the request line and headers are limited to " +
                              std::to_string(kMaxHeaderBytes) + " bytes",
                          11, false));
    return send(problem(400, "Bad Request", "malformed HTTP request: " + ec.message(), 11, false));
  }
  const auto& req = parser_->get();
  method_ = std::string(req.method_string());
  target_ = std::string(req.target());
  if (auto refused = check_head(service_, req)) return send(std::move(*refused));
  match_ = match(req.method_string(), req.target());
  const bool inline_route = match_.spec && match_.spec->answered_inline;
  if (reserve_ && !websocket::is_upgrade(req) && !inline_route) {
    Response busy = problem(503, "Service Unavailable",
                            "the service has its maximum number of connections; retry shortly",
                            req.version(), false);
    busy.set(beast::http::field::retry_after, "1");
    return send(std::move(busy));
  }
  if (websocket::is_upgrade(req)) return upgrade();
  const std::size_t limit = body_limit(match_);
  if (parser_->content_length() && *parser_->content_length() > limit)
    return send(problem(413, "Content Too Large",
                        "the body is limited to " + std::to_string(limit) + " bytes", req.version(),
                        false));
  parser_->body_limit(limit);
  if (beast::iequals(req[beast::http::field::expect], "100-continue")) {
    // tell the client to send the body (curl waits otherwise); the limit is checked as it comes
    auto cont = std::make_shared<beast::http::response<beast::http::empty_body>>(
        beast::http::status::continue_, req.version());
    beast::http::async_write(
        stream_, *cont, [self = shared_from_this(), cont](beast::error_code wec, std::size_t) {
          if (wec) return self->fail(wec, "write 100-continue");
          self->stream_.expires_after(kBodyTimeout);
          beast::http::async_read(self->stream_, self->buffer_, *self->parser_,
                                  beast::bind_front_handler(&Session::on_body, self));
        });
    return;
  }
  stream_.expires_after(kBodyTimeout);
  beast::http::async_read(stream_, buffer_, *parser_,
                          beast::bind_front_handler(&Session::on_body, shared_from_this()));
}

void Session::on_body(beast::error_code ec, std::size_t) {
  if (ec == beast::http::error::body_limit)
    return send(
        problem(413, "Content Too Large",
                "the body is limited to " + std::to_string(body_limit(match_)) + " bytes",
                parser_->get().version(), false));
  if (ec == beast::error::timeout || ec == net::error::eof || ec == net::error::connection_reset ||
      ec == beast::http::error::partial_message)
    return fail(ec, "read body");
  if (ec)
    return send(problem(400, "Bad Request", "malformed HTTP request: " + ec.message(), 11, false));
  dispatch_request();
}

void Session::dispatch_request() {
  if (match_.spec && match_.spec->answered_inline) {
    // cheap and never blocking: answered here, so a busy worker pool cannot delay them
    const Request req = parser_->release();
    return send(handle(service_, req, match_));
  }
  auto req = std::make_shared<Request>(parser_->release());
  net::post(work_, [self = shared_from_this(), req, m = match_] {
    Response res = handle(self->service_, *req, m);
    net::post(self->stream_.get_executor(),
              [self, res = std::move(res)]() mutable { self->send(std::move(res)); });
  });
}

void Session::upgrade() {
  const Request& req = parser_->get();
  const unsigned v = req.version();
  const Match& m = match_;
  if (m.route != Route::room_socket) {
    parser_->body_limit(kMaxOtherBody);
    if (!parser_->is_done())
      return send(problem(400, "Bad Request", "an upgrade request has no body", v, false));
    return dispatch_request();
  }
  if (service_.draining)
    return send(problem(503, "Service Unavailable", "the service is shutting down", v, false));
  const auto role_text = m.query.get("role").value_or("viewer");
  if (role_text != "viewer" && role_text != "conductor")
    return send(problem(400, "Bad Request", "role must be conductor or viewer", v, false));
  const proto::Role role = role_text == "conductor" ? proto::Role::conductor : proto::Role::viewer;
  const std::string token = m.query.get("token").value_or("");
  if (auto denied = check_access(service_, req, role == proto::Role::conductor, token)) {
    denied->keep_alive(false);
    return send(std::move(*denied));
  }
  auto room = service_.rooms.get(m.id);
  if (!room && service_.scale_out && !looked_up_room_) {
    // the shared mode: a room this instance holds no socket of yet is made from its row, on the
    // worker pool (the database is never asked on an I/O thread); then the upgrade starts over
    looked_up_room_ = true;
    net::post(work_, [self = shared_from_this(), id = m.id] {
      bool failed = false;
      try {
        self->service_.scale_out->local(id);
      } catch (const storage::StoreError&) {
        failed = true;
      }
      net::post(self->stream_.get_executor(), [self, failed] {
        if (failed)
          return self->send(problem(503, "Service Unavailable",
                                    "the database is unreachable; retry",
                                    self->parser_->get().version(), false));
        self->upgrade();
      });
    });
    return;
  }
  if (!room) return send(problem(404, "Not Found", "no room " + m.id, v, false));
  observe(101);
  log(101, 0);
  handed_over_ = true;
  stream_.expires_never();
  // The socket moves to the room's I/O shard: a room's clock and all of its sockets then run on
  // one thread, and its frame reaches every socket without crossing threads.
  auto socket = stream_.release_socket();
  boost::system::error_code ec;
  const auto protocol = socket.local_endpoint(ec).protocol();
  if (ec) return;  // the peer is already gone; dropping the socket closes it
  const auto fd = socket.release(ec);
  if (ec) return;
  net::ip::tcp::socket moved(room->executor(), protocol, fd);
  std::make_shared<ws::Session>(std::move(moved), service_, std::move(room), role, remote_)
      ->run(parser_->release());
}

void Session::send(Response res) {
  if (draining_) res.keep_alive(false);
  if (service_.draining) res.keep_alive(false);
  const unsigned status = res.result_int();
  observe(status);
  log(status, res.body().size());
  add_security_headers(res);
  response_ = std::make_shared<Response>(std::move(res));
  const bool keep = response_->keep_alive();
  stream_.expires_after(kReadTimeout);
  beast::http::async_write(stream_, *response_,
                           beast::bind_front_handler(&Session::on_write, shared_from_this(), keep));
}

void Session::on_write(bool keep_alive, beast::error_code ec, std::size_t) {
  response_.reset();
  if (ec) return fail(ec, "write");
  if (!keep_alive) {
    boost::system::error_code ignored;
    stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ignored);
    return;
  }
  do_read();
}

std::string redact_query(std::string_view target) {
  const std::size_t q = target.find('?');
  if (q == std::string_view::npos) return std::string(target);
  std::string out(target.substr(0, q + 1));
  std::string_view rest = target.substr(q + 1);
  bool first = true;
  while (true) {
    const std::size_t amp = rest.find('&');
    const std::string_view item = rest.substr(0, amp);
    const std::size_t eq = item.find('=');
    const auto key = percent_decode(item.substr(0, eq), true);
    if (!first) out += '&';
    first = false;
    const bool token = key && key->size() == 5 && beast::iequals(*key, "token");
    if (eq != std::string_view::npos && (!key || token))
      out.append(item.substr(0, eq)).append("=-");
    else
      out.append(item);
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return out;
}

void Session::observe(unsigned status) const {
  std::string_view route = "none";
  if (match_.spec) route = match_.spec->path;
  else if (match_.route == Route::static_file) route = "static";
  else if (match_.route == Route::options) route = "options";
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  service_.metrics.observe_request(route, method_, status, seconds);
}

void Session::log(unsigned status, std::size_t bytes) const {
  const auto ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_)
          .count();
  char when[32];
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
  std::string target = redact_query(target_).substr(0, 256);
  for (char& c : target)
    if (static_cast<unsigned char>(c) < 0x20 || c == '"' || c == 0x7f) c = '?';
  char line[512];
  std::snprintf(line, sizeof line, "%s %s \"%s %s\" %u %zu %.1fms\n", when, remote_.c_str(),
                method_.c_str(), target.c_str(), status, bytes, ms);
  std::fputs(line, stderr);  // one write per line; stderr is unbuffered
}

}  // namespace server::http
