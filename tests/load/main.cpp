// arabesque-load: streams many viewers from a rehearsal service (or the Node peer) on loopback,
// decodes every frame and reports frame rate, jitter, latency, drops, bytes and the server's CPU
// and memory as JSON on stdout. Usage: see kUsage. Exit 0 when the run completed with every
// socket connected, 1 when sockets failed or the service answered badly, 2 on a usage error.
//
// Threading: `--threads` io_contexts, each run by one thread; a socket lives on one of them
// for its whole life, so its figures need no lock. The main thread paces the connects, opens
// and closes the measurement window, reads /proc and merges the figures at the end.
#include <sys/resource.h>

#include <boost/asio/bind_allocator.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/recycling_allocator.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "proto/frame.hpp"
#include "tests/load/proc.hpp"
#include "tests/load/stats.hpp"

namespace load {
namespace {

namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::ordered_json;

constexpr const char* kUsage =
    "usage: arabesque-load --url URL [--rooms R] [--viewers-per-room V] [--seconds S]\n"
    "                      [--warmup S] [--score ID | --score-file FILE] [--peer]\n"
    "                      [--server-pid PID] [--threads N] [--token T] [--record FILE]\n"
    "                      [--idle N] [--also-url URL --also-pid PID]...\n"
    "  --url URL            the service, http://127.0.0.1:8080 or ws://...; loopback only\n"
    "  --rooms R            rooms to create (1..64, default 1)\n"
    "  --viewers-per-room V sockets per room (1..4096, default 1; the service admits its\n"
    "                       --room-capacity); the first is the conductor,\n"
    "                       which loops the whole score and plays it\n"
    "  --seconds S          the measurement window (0.5..600, default 10)\n"
    "  --warmup S           streaming before the window opens (0..60, default 2)\n"
    "  --score ID           the stored score the rooms play (default ex-01-port-de-bras)\n"
    "  --score-file FILE    upload this score first (POST /api/scores) and play it\n"
    "  --peer               the target is the Node peer (tests/load/node-peer): no REST, rooms\n"
    "                       are /ws/rooms/peer-<n>, no conductor\n"
    "  --server-pid PID     read the server's CPU and memory from /proc/PID\n"
    "  --threads N          load generator threads (1..16, default 1)\n"
    "  --record FILE        write the hello and the frames one viewer got in the window\n"
    "                       (the Node peer's input; format in tests/load/README.md)\n"
    "  --idle N             instead of streaming: hold N silent TCP connections for --seconds\n"
    "                       and report the server's memory per idle connection (1..1000)\n"
    "  --also-url URL       another instance sharing the rooms (serve --store): the sockets\n"
    "                       go round robin over --url and every --also-url (the conductor on\n"
    "                       --url); repeatable\n"
    "  --also-pid PID       that instance's process, for its CPU in the report (`instances`);\n"
    "                       repeatable, in the order of --also-url\n";

struct Options {
  std::string host = "127.0.0.1";
  std::string port = "8080";
  int rooms = 1;
  int viewers = 1;
  double seconds = 10.0;
  double warmup = 2.0;
  std::string score = "ex-01-port-de-bras";
  std::string score_file;
  bool peer = false;
  int server_pid = 0;
  int threads = 1;
  std::string token;
  std::string record;
  int idle = 0;
  std::vector<std::pair<std::string, std::string>> also;  // more instances: host, port
  std::vector<int> also_pids;
};

// host and port of http://H:P, ws://H:P or H:P ([::1]:P for IPv6); an error message, else empty.
std::string parse_url(const std::string& v, std::string& host, std::string& port) {
  auto rest = v;
  for (const char* scheme : {"http://", "ws://"})
    if (rest.rfind(scheme, 0) == 0) rest = rest.substr(std::string(scheme).size());
  rest = rest.substr(0, rest.find('/'));
  if (!rest.empty() && rest[0] == '[') {  // [::1]:8080
    const auto close = rest.find(']');
    if (close == std::string::npos) return "a bad IPv6 address";
    host = rest.substr(1, close - 1);
    if (close + 1 < rest.size() && rest[close + 1] == ':') port = rest.substr(close + 2);
  } else if (const auto colon = rest.rfind(':'); colon != std::string::npos) {
    host = rest.substr(0, colon);
    port = rest.substr(colon + 1);
  } else {
    host = rest;
    port = "80";
  }
  if (host.empty()) return "no host";
  return {};
}

std::int64_t steady_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
std::int64_t realtime_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Parses argv; returns an error message, empty when fine.
std::string parse(int argc, char** argv, Options& o, bool& help) {
  auto number = [](const std::string& text, double lo, double hi, double& out) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || !(v >= lo && v <= hi)) return false;
    out = v;
    return true;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      help = true;
      return {};
    }
    if (a == "--peer") {
      o.peer = true;
      continue;
    }
    if (i + 1 >= argc) return a + " needs a value";
    const std::string v = argv[++i];
    double d = 0;
    if (a == "--url") {
      if (const auto e = parse_url(v, o.host, o.port); !e.empty()) return "--url: " + e;
    } else if (a == "--also-url") {
      std::string h, p;
      if (const auto e = parse_url(v, h, p); !e.empty()) return "--also-url: " + e;
      o.also.emplace_back(h, p);
    } else if (a == "--also-pid") {
      if (!number(v, 1, 1 << 30, d)) return "--also-pid must be a process id";
      o.also_pids.push_back(static_cast<int>(d));
    } else if (a == "--rooms") {
      if (!number(v, 1, 64, d)) return "--rooms must be 1..64";
      o.rooms = static_cast<int>(d);
    } else if (a == "--viewers-per-room") {
      if (!number(v, 1, 4096, d)) return "--viewers-per-room must be 1..4096";
      o.viewers = static_cast<int>(d);
    } else if (a == "--seconds") {
      if (!number(v, 0.5, 600, o.seconds)) return "--seconds must be 0.5..600";
    } else if (a == "--warmup") {
      if (!number(v, 0, 60, o.warmup)) return "--warmup must be 0..60";
    } else if (a == "--score") {
      o.score = v;
    } else if (a == "--score-file") {
      o.score_file = v;
    } else if (a == "--server-pid") {
      if (!number(v, 1, 1 << 30, d)) return "--server-pid must be a process id";
      o.server_pid = static_cast<int>(d);
    } else if (a == "--threads") {
      if (!number(v, 1, 16, d)) return "--threads must be 1..16";
      o.threads = static_cast<int>(d);
    } else if (a == "--token") {
      o.token = v;
    } else if (a == "--record") {
      o.record = v;
    } else if (a == "--idle") {
      if (!number(v, 1, 1000, d)) return "--idle must be 1..1000";
      o.idle = static_cast<int>(d);
    } else {
      return "unknown option " + a;
    }
  }
  if (o.also_pids.size() > o.also.size()) return "--also-pid without its --also-url";
  if (o.rooms * o.viewers > 8192) return "at most 8192 sockets (--rooms x --viewers-per-room)";
  return {};
}

// One synchronous HTTP exchange with the service (set-up and clean-up only).
struct HttpReply {
  unsigned status = 0;
  std::string body;
};
HttpReply http_call(net::io_context& ioc, const tcp::resolver::results_type& eps,
                    const Options& o, bhttp::verb verb, const std::string& target,
                    const std::string& body, const std::string& type) {
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(30));
  stream.connect(eps);
  bhttp::request<bhttp::string_body> req{verb, target, 11};
  req.set(bhttp::field::host, o.host);
  if (!o.token.empty()) req.set(bhttp::field::authorization, "Bearer " + o.token);
  if (!body.empty()) {
    req.set(bhttp::field::content_type, type);
    req.body() = body;
  }
  req.prepare_payload();
  bhttp::write(stream, req);
  beast::flat_buffer buf;
  bhttp::response<bhttp::string_body> res;
  bhttp::read(stream, buf, res);
  beast::error_code ignored;
  stream.socket().shutdown(tcp::socket::shutdown_both, ignored);
  return {res.result_int(), res.body()};
}

// The frames one viewer got in the window, for --record.
struct Recorder {
  std::string hello;
  std::vector<std::vector<std::uint8_t>> frames;
  static constexpr std::size_t kMaxFrames = 36000;  // 10 min at 60 Hz
};

// Figures of one load thread.
struct Figures {
  Histogram latency, jitter;
  std::uint64_t late = 0, decode_errors = 0, bad_hello = 0, closed_early = 0;
  std::map<int, std::uint64_t> close_codes;
  std::vector<std::string> errors;  // the first few
  void error(std::string e) {
    if (errors.size() < 10) errors.push_back(std::move(e));
  }
};

struct Shared {
  std::atomic<bool> measuring{false};
  std::atomic<bool> stopping{false};
  std::atomic<int> connected{0}, failed{0};
  double tick_rate = 60.0;  // from the first hello (every room plays at the same rate)
  std::atomic<int> dancers{0};
  std::mutex hello_mu;
};

// Sockets bound to their io_context's own executor type (no type erasure) and handlers bound to
// asio's per-thread recycling allocator: the client's own cost per frame stays small, so that
// on a shared machine the service gets the CPU.
using Socket = net::basic_stream_socket<tcp, net::io_context::executor_type>;
template <class Handler>
auto recycled(Handler&& h) {
  return net::bind_allocator(net::recycling_allocator<void>(), std::forward<Handler>(h));
}

class Conn : public std::enable_shared_from_this<Conn> {
 public:
  Conn(net::io_context& ioc, Figures& fig, Shared& sh, std::string host, std::string target,
       bool conductor, Recorder* rec)
      : ws_(ioc.get_executor()),
        fig_(fig),
        sh_(sh),
        host_(std::move(host)),
        target_(std::move(target)),
        conductor_(conductor),
        rec_(rec) {}

  void start(const tcp::resolver::results_type& eps) {
    net::async_connect(
        ws_.next_layer(), eps,
        [self = shared_from_this()](beast::error_code ec, const tcp::endpoint&) {
          if (ec) return self->fail_connect("connect: " + ec.message());
          self->ws_.set_option(
              websocket::stream_base::timeout::suggested(beast::role_type::client));
          self->ws_.read_message_max(1u << 20);
          self->ws_.async_handshake(self->host_, self->target_, [self](beast::error_code hec) {
            if (hec) return self->fail_connect("handshake: " + hec.message());
            self->sh_.connected++;
            self->open_ = true;
            self->read();
          });
        });
  }

  void close() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      if (!self->open_ || self->closing_) return;
      self->closing_ = true;
      self->ws_.async_close(websocket::close_code::normal, [self](beast::error_code) {});
    });
  }

  const SocketFrames& frames() const { return frames_; }

 private:
  void fail_connect(std::string what) {
    sh_.failed++;
    fig_.error(target_ + ": " + what);
  }

  void read() {
    ws_.async_read(buf_, recycled([self = shared_from_this()](beast::error_code ec, std::size_t n) {
      self->on_read(ec, n);
    }));
  }

  void on_read(beast::error_code ec, std::size_t n) {
    if (ec) {
      if (!closing_ && !sh_.stopping) {
        fig_.closed_early++;
        if (ec == websocket::error::closed) fig_.close_codes[ws_.reason().code]++;
        fig_.error(target_ + ": read: " + ec.message() + " " + std::string(ws_.reason().reason.data(), ws_.reason().reason.size()));
      }
      open_ = false;
      return;
    }
    if (ws_.got_text()) {
      if (!hello_) on_hello(beast::buffers_to_string(buf_.data()));
    } else {
      on_frame(n);
    }
    buf_.consume(n);
    read();
  }

  void on_hello(const std::string& text) {
    hello_ = true;
    const json h = json::parse(text, nullptr, false);
    if (h.is_discarded() || h.value("type", "") != "hello" || !h.contains("skeleton")) {
      fig_.bad_hello++;
      fig_.error(target_ + ": the first message is not a hello");
      return;
    }
    joints_ = h["skeleton"]["joints"].size();
    period_us_ = 1e6 / h.value("tick_rate", 60.0);
    {
      std::lock_guard lock(sh_.hello_mu);
      sh_.tick_rate = h.value("tick_rate", 60.0);
    }
    if (rec_) rec_->hello = text;
    if (conductor_) {
      const auto bars = h["timeline"]["bars"].size();
      outbox_ = {json{{"type", "loop"}, {"from_bar", 1}, {"to_bar", bars}}.dump(),
                 json{{"type", "play"}}.dump()};
      write_next();
    }
  }

  void write_next() {
    if (outbox_.empty() || closing_) return;
    ws_.text(true);
    ws_.async_write(net::buffer(outbox_.front()),
                    [self = shared_from_this()](beast::error_code ec, std::size_t) {
                      if (ec) return;
                      self->outbox_.erase(self->outbox_.begin());
                      self->write_next();
                    });
  }

  void on_frame(std::size_t n) {
    const std::int64_t arrival = steady_us();
    const std::int64_t now_rt = realtime_us();
    const auto* p = static_cast<const std::uint8_t*>(buf_.data().data());
    const auto d = proto::decode_frame({p, n}, joints_);
    if (!d) {
      fig_.decode_errors++;
      fig_.error(target_ + ": frame: " + std::string(proto::to_string(d.error)));
      return;
    }
    if (!sh_.measuring.load(std::memory_order_relaxed)) {
      last_arrival_ = 0;
      return;
    }
    const auto& hdr = d.frame.header();
    if (sh_.dancers.load(std::memory_order_relaxed) == 0)
      sh_.dancers = static_cast<int>(d.frame.dancer_count());
    const std::uint64_t gap = frames_.add(hdr.frame_index, arrival, n);
    const std::int64_t latency = now_rt - static_cast<std::int64_t>(hdr.send_time_us);
    fig_.latency.add(latency);
    if (static_cast<double>(latency) > period_us_) fig_.late++;
    if (last_arrival_ != 0 && gap == 0)
      fig_.jitter.add(static_cast<std::int64_t>(
          std::abs(static_cast<double>(arrival - last_arrival_) - period_us_)));
    last_arrival_ = arrival;
    if (rec_ && rec_->frames.size() < Recorder::kMaxFrames) rec_->frames.emplace_back(p, p + n);
  }

  websocket::stream<Socket> ws_;
  beast::flat_buffer buf_;
  Figures& fig_;
  Shared& sh_;
  const std::string host_, target_;
  const bool conductor_;
  Recorder* rec_;
  bool hello_ = false, open_ = false, closing_ = false;
  std::size_t joints_ = 0;
  double period_us_ = 1e6 / 60.0;
  std::int64_t last_arrival_ = 0;
  SocketFrames frames_;
  std::vector<std::string> outbox_;
};

bool all_loopback(const tcp::resolver::results_type& eps) {
  if (eps.empty()) return false;
  for (const auto& e : eps)
    if (!e.endpoint().address().is_loopback()) return false;
  return true;
}

void raise_fd_limit() {
  rlimit r{};
  if (getrlimit(RLIMIT_NOFILE, &r) == 0 && r.rlim_cur < r.rlim_max) {
    r.rlim_cur = r.rlim_max;
    setrlimit(RLIMIT_NOFILE, &r);
  }
}

json ms(const Histogram& h) {
  auto f = [](std::int64_t us) { return static_cast<double>(us) / 1000.0; };
  return {{"p50", f(h.quantile(0.5))}, {"p99", f(h.quantile(0.99))},
          {"p999", f(h.quantile(0.999))}, {"max", f(h.max())}, {"mean", h.mean() / 1000.0},
          {"samples", h.count()}};
}

std::optional<ProcSample> sample(int pid) {
  return pid ? sample_process(pid) : std::nullopt;
}

int run_idle(const Options& o, const tcp::resolver::results_type& eps) {
  net::io_context ioc;
  const auto before = sample(o.server_pid);
  std::vector<tcp::socket> held;
  held.reserve(static_cast<std::size_t>(o.idle));
  int failed = 0;
  for (int i = 0; i < o.idle; ++i) {
    tcp::socket s(ioc);
    boost::system::error_code ec;
    net::connect(s, eps, ec);
    if (ec) {
      ++failed;
      continue;
    }
    held.push_back(std::move(s));
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  const auto after = sample(o.server_pid);
  json report{{"mode", "idle"},
              {"target", "http://" + o.host + ":" + o.port},
              {"connections", held.size()},
              {"failed", failed},
              {"seconds", o.seconds}};
  if (before && after && !held.empty())
    report["server"] = {{"pid", o.server_pid},
                        {"rss_kib_before", before->rss_kib},
                        {"rss_kib", after->rss_kib},
                        {"rss_kib_per_connection",
                         static_cast<double>(after->rss_kib - before->rss_kib) /
                             static_cast<double>(held.size())}};
  std::cout << report.dump(2) << "\n";
  return failed == 0 ? 0 : 1;
}

int run(const Options& o) {
  raise_fd_limit();
  net::io_context setup;
  tcp::resolver resolver(setup);
  boost::system::error_code ec;
  const auto eps = resolver.resolve(o.host, o.port, ec);
  if (ec) {
    std::cerr << "arabesque-load: cannot resolve " << o.host << ": " << ec.message() << "\n";
    return 2;
  }
  if (!all_loopback(eps)) {
    std::cerr << "arabesque-load: " << o.host << " is not a loopback address (loopback only)\n";
    return 2;
  }
  if (o.idle) return run_idle(o, eps);
  // the instances the sockets go to, round robin: --url first
  std::vector<tcp::resolver::results_type> instances{eps};
  for (const auto& [h, p] : o.also) {
    auto more = resolver.resolve(h, p, ec);
    if (ec || !all_loopback(more)) {
      std::cerr << "arabesque-load: --also-url " << h << ":" << p
                << " does not resolve to a loopback address\n";
      return 2;
    }
    instances.push_back(std::move(more));
  }
  std::vector<std::optional<ProcSample>> also_start(o.also_pids.size()),
      also_end(o.also_pids.size());

  // rooms
  std::vector<std::string> rooms;
  std::string score_id = o.score;
  try {
    if (!o.peer && !o.score_file.empty()) {
      std::ifstream in(o.score_file, std::ios::binary);
      if (!in) {
        std::cerr << "arabesque-load: cannot read " << o.score_file << "\n";
        return 2;
      }
      std::stringstream text;
      text << in.rdbuf();
      const auto r = http_call(setup, eps, o, bhttp::verb::post, "/api/scores", text.str(),
                               "text/plain; charset=utf-8");
      if (r.status != 201) {
        std::cerr << "arabesque-load: POST /api/scores: " << r.status << " " << r.body << "\n";
        return 1;
      }
      score_id = json::parse(r.body).at("id").get<std::string>();
    }
    for (int i = 0; i < o.rooms; ++i) {
      if (o.peer) {
        rooms.push_back("peer-" + std::to_string(i));
        continue;
      }
      const auto r = http_call(setup, eps, o, bhttp::verb::post, "/api/rooms",
                               json{{"score_id", score_id}}.dump(), "application/json");
      if (r.status != 201) {
        std::cerr << "arabesque-load: POST /api/rooms: " << r.status << " " << r.body << "\n";
        for (const auto& id : rooms)
          http_call(setup, eps, o, bhttp::verb::delete_, "/api/rooms/" + id, "", "");
        return 1;
      }
      rooms.push_back(json::parse(r.body).at("id").get<std::string>());
    }
  } catch (const std::exception& e) {
    std::cerr << "arabesque-load: the service did not answer: " << e.what() << "\n";
    return 1;
  }

  const auto server_before = sample(o.server_pid);
  Shared sh;
  Recorder rec;
  std::vector<std::unique_ptr<net::io_context>> ctx;
  std::vector<Figures> figs(static_cast<std::size_t>(o.threads));
  std::vector<net::executor_work_guard<net::io_context::executor_type>> guards;
  for (int t = 0; t < o.threads; ++t) {
    ctx.push_back(std::make_unique<net::io_context>(1));
    guards.push_back(net::make_work_guard(*ctx.back()));
  }
  std::vector<std::thread> threads;
  for (auto& c : ctx) threads.emplace_back([&c] { c->run(); });

  // connect in batches so the listen backlog never overflows
  std::vector<std::shared_ptr<Conn>> conns;
  const int total = o.rooms * o.viewers;
  const std::string token_q = o.token.empty() ? "" : "&token=" + o.token;
  const auto connect_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  constexpr int kBatch = 128;
  for (int i = 0; i < total; ++i) {
    const int room = i / o.viewers, seat = i % o.viewers;
    const bool conductor = !o.peer && seat == 0;
    Recorder* r = (!o.record.empty() && room == 0 && seat == (o.viewers > 1 ? 1 : 0)) ? &rec : nullptr;
    const std::string target = "/ws/rooms/" + rooms[static_cast<std::size_t>(room)] +
                               "?role=" + (conductor ? "conductor" : "viewer") + token_q;
    auto& fig = figs[static_cast<std::size_t>(i % o.threads)];
    auto c = std::make_shared<Conn>(*ctx[static_cast<std::size_t>(i % o.threads)], fig, sh, o.host,
                                    target, conductor, r);
    conns.push_back(c);
    c->start(instances[static_cast<std::size_t>(seat) % instances.size()]);
    while (i + 1 - (sh.connected + sh.failed) >= kBatch &&
           std::chrono::steady_clock::now() < connect_deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  while (sh.connected + sh.failed < total && std::chrono::steady_clock::now() < connect_deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));

  std::this_thread::sleep_for(std::chrono::duration<double>(o.warmup));
  const auto self_start = sample_process(0);
  const auto server_start = sample(o.server_pid);
  for (std::size_t k = 0; k < o.also_pids.size(); ++k) also_start[k] = sample(o.also_pids[k]);
  const std::int64_t window_start = steady_us();
  sh.measuring = true;
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  sh.measuring = false;
  const double window = static_cast<double>(steady_us() - window_start) * 1e-6;
  const auto server_end = sample(o.server_pid);
  for (std::size_t k = 0; k < o.also_pids.size(); ++k) also_end[k] = sample(o.also_pids[k]);
  const auto self_end = sample_process(0);

  sh.stopping = true;
  for (auto& c : conns) c->close();
  guards.clear();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (auto& c : ctx) c->stop();
  for (auto& t : threads) t.join();
  if (!o.peer)
    for (const auto& id : rooms) {
      try {
        http_call(setup, eps, o, bhttp::verb::delete_, "/api/rooms/" + id, "", "");
      } catch (const std::exception&) {
      }
    }

  // merge
  Figures all;
  for (auto& f : figs) {
    all.latency.merge(f.latency);
    all.jitter.merge(f.jitter);
    all.late += f.late;
    all.decode_errors += f.decode_errors;
    all.bad_hello += f.bad_hello;
    all.closed_early += f.closed_early;
    for (auto& [k, v] : f.close_codes) all.close_codes[k] += v;
    for (auto& e : f.errors) all.error(e);
  }
  std::uint64_t received = 0, produced = 0, gaps = 0, bytes = 0, index_span = 0;
  std::int64_t arrival_span = 0;
  double fps_min = 1e9, fps_max = 0;
  for (const auto& c : conns) {
    const auto& f = c->frames();
    received += f.received;
    produced += f.produced();
    gaps += f.gaps;
    bytes += f.bytes;
    if (f.received >= 2) {
      index_span += f.last_index - f.first_index;
      arrival_span += f.last_arrival_us - f.first_arrival_us;
    }
    const double fps = static_cast<double>(f.received) / window;
    fps_min = std::min(fps_min, fps);
    fps_max = std::max(fps_max, fps);
  }
  const double room_rate =
      arrival_span > 0 ? static_cast<double>(index_span) / (static_cast<double>(arrival_span) * 1e-6)
                       : 0.0;
  // dropped: frames the room produced that a socket never got, plus the ticks the rooms did not
  // produce at all (their rate below the nominal one)
  const double tick_shortfall = std::max(0.0, 1.0 - room_rate / sh.tick_rate);
  const double dropped_fraction =
      (produced ? static_cast<double>(gaps) / static_cast<double>(produced) : 1.0) + tick_shortfall;
  const int connected = sh.connected;
  json report{
      {"mode", o.peer ? "peer" : "arabesque"},
      {"target", "ws://" + o.host + ":" + o.port},
      {"rooms", o.rooms},
      {"viewers_per_room", o.viewers},
      {"sockets", total},
      {"connected", connected},
      {"failed", sh.failed.load()},
      {"load_threads", o.threads},
      {"seconds", window},
      {"tick_rate", sh.tick_rate},
      {"dancers_per_frame", sh.dancers.load()},
      {"frame_bytes", received ? static_cast<double>(bytes) / static_cast<double>(received) : 0.0},
      {"frames",
       {{"received", received},
        {"produced", produced},
        {"gaps", gaps},
        {"decode_errors", all.decode_errors},
        {"late", all.late},
        {"late_fraction", received ? static_cast<double>(all.late) / static_cast<double>(received) : 0.0},
        {"dropped_fraction", dropped_fraction}}},
      {"room_tick_rate_hz", room_rate},
      {"fps_per_socket",
       {{"mean", total ? static_cast<double>(received) / window / total : 0.0},
        {"min", conns.empty() ? 0.0 : fps_min},
        {"max", fps_max}}},
      {"latency_ms", ms(all.latency)},
      {"jitter_ms", ms(all.jitter)},
      {"bytes_per_second", static_cast<double>(bytes) / window},
      {"closed_early", all.closed_early},
      {"close_codes", all.close_codes},
      {"errors", all.errors}};
  if (self_start && self_end)
    report["load_generator"] = {{"cpu_cores", (self_end->cpu_seconds - self_start->cpu_seconds) / window},
                                {"rss_kib", self_end->rss_kib}};
  if (server_before && server_start && server_end)
    report["server"] = {
        {"pid", o.server_pid},
        {"cpu_cores", (server_end->cpu_seconds - server_start->cpu_seconds) / window},
        {"threads", server_end->threads},
        {"rss_kib_before", server_before->rss_kib},
        {"rss_kib", server_end->rss_kib},
        {"rss_kib_per_socket", connected ? static_cast<double>(server_end->rss_kib - server_before->rss_kib) /
                                               connected
                                         : 0.0}};
  if (!o.also.empty()) {
    json inst = json::array();
    for (std::size_t k = 0; k < instances.size(); ++k) {
      std::size_t sockets = 0;  // seats k, k + n, ... of every room
      for (std::size_t seat = k; seat < static_cast<std::size_t>(o.viewers); seat += instances.size())
        sockets += static_cast<std::size_t>(o.rooms);
      json x{{"target", k == 0 ? o.host + ":" + o.port : o.also[k - 1].first + ":" + o.also[k - 1].second},
             {"sockets", sockets}};
      const auto& a = k == 0 ? server_start : (k - 1 < also_start.size() ? also_start[k - 1] : std::nullopt);
      const auto& b = k == 0 ? server_end : (k - 1 < also_end.size() ? also_end[k - 1] : std::nullopt);
      if (a && b) x["cpu_cores"] = (b->cpu_seconds - a->cpu_seconds) / window;
      inst.push_back(std::move(x));
    }
    report["instances"] = std::move(inst);
  }
  const bool ok = connected == total && all.closed_early == 0 && all.decode_errors == 0 &&
                  all.bad_hello == 0 && produced > 0;
  const double p99_ms = static_cast<double>(all.latency.quantile(0.99)) / 1000.0;
  report["verdict"] = {{"complete", ok},
                       {"p99_limit_ms", 20.0},
                       {"dropped_limit", 0.001},
                       {"held", ok && p99_ms <= 20.0 && dropped_fraction < 0.001}};
  std::cout << report.dump(2) << "\n";

  if (!o.record.empty()) {
    std::ofstream out(o.record, std::ios::binary);
    auto u32 = [&](std::uint32_t v) {
      const std::uint8_t b[4] = {static_cast<std::uint8_t>(v), static_cast<std::uint8_t>(v >> 8),
                                 static_cast<std::uint8_t>(v >> 16), static_cast<std::uint8_t>(v >> 24)};
      out.write(reinterpret_cast<const char*>(b), 4);
    };
    out.write("ARBFRAMES1", 10);
    u32(static_cast<std::uint32_t>(rec.hello.size()));
    out.write(rec.hello.data(), static_cast<std::streamsize>(rec.hello.size()));
    u32(static_cast<std::uint32_t>(rec.frames.size()));
    for (const auto& f : rec.frames) {
      u32(static_cast<std::uint32_t>(f.size()));
      out.write(reinterpret_cast<const char*>(f.data()), static_cast<std::streamsize>(f.size()));
    }
    if (!out || rec.frames.empty()) {
      std::cerr << "arabesque-load: could not record frames to " << o.record << "\n";
      return 1;
    }
  }
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace load

int main(int argc, char** argv) {
  load::Options o;
  bool help = false;
  const std::string err = load::parse(argc, argv, o, help);
  if (help) {
    std::cout << load::kUsage;
    return 0;
  }
  if (!err.empty()) {
    std::cerr << "arabesque-load: " << err << "\n" << load::kUsage;
    return 2;
  }
  try {
    return load::run(o);
  } catch (const std::exception& e) {
    std::cerr << "arabesque-load: " << e.what() << "\n";
    return 1;
  }
}
