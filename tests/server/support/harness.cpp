#include "tests/server/support/harness.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/server/support/pg_cluster.hpp"

#ifndef ARABESQUE_BIN
#error "ARABESQUE_BIN must name the arabesque program"
#endif

namespace test_server {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace bhttp = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

bool pg_store_mode() {
  const char* v = std::getenv("ARABESQUE_TEST_STORE");
  return v && std::string(v) == "postgresql";
}

TempDir::TempDir() {
  const char* tmp = std::getenv("TMPDIR");
  std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/arabesque-test-XXXXXX";
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
  path_ = tmpl;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

ServerProcess::ServerProcess(const std::string& data_dir, std::vector<std::string> extra,
                             std::string bundled, int max_open_files) {
  log_path_ =
      empty_.path() + "/../" + std::filesystem::path(empty_.path()).filename().string() + ".log";
  // ARABESQUE_SERVER_BIN runs the black-box tests against another build of the program (the
  // sanitizer builds of make test).
  const char* override_bin = std::getenv("ARABESQUE_SERVER_BIN");
  const std::string bin = override_bin && *override_bin ? override_bin : ARABESQUE_BIN;
  std::vector<std::string> args = {
      bin,     "serve",  "--host",  "127.0.0.1", "--port",
      "0",     "--data", data_dir,  "--bundled", bundled.empty() ? empty_.path() : bundled,
      "--web", empty_.path()};
  if (pg_store_mode()) {
    if (const std::string m = PgCluster::missing(); !m.empty()) {
      std::printf("SKIPPED: %s\n", m.c_str());
      std::fflush(stdout);
      std::_Exit(0);
    }
    // one database per data folder: a server restarted on the same folder finds its scores
    const std::string db =
        "svc_" + std::to_string(std::hash<std::string>{}(data_dir) & 0xffffffffffffull);
    args.push_back("--store");
    args.push_back(PgCluster::shared().create_database(db));
  }
  for (auto& e : extra) args.push_back(std::move(e));
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int fd = ::open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 2);
      close(fd);
    }
    const int devnull = ::open("/dev/null", O_RDWR);
    if (devnull >= 0) {
      dup2(devnull, 0);
      dup2(devnull, 1);
    }
    if (max_open_files > 0) {
      const rlimit l{static_cast<rlim_t>(max_open_files), static_cast<rlim_t>(max_open_files)};
      setrlimit(RLIMIT_NOFILE, &l);
    }
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string l = log();
    const auto at = l.find("listening on http://127.0.0.1:");
    const auto end = at == std::string::npos ? at : l.find('\n', at);
    if (end != std::string::npos) {
      port_ = static_cast<unsigned short>(std::stoi(l.substr(at + 30)));
      return;
    }
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("the server exited at start-up:\n" + l);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const std::string started_log = log();
  stop(SIGKILL);
  throw std::runtime_error("the server did not start:\n" + started_log);
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0) stop(SIGKILL);
  // a sanitizer build of the server reports into its log: such a report fails the test run
  const std::string l = log();
  if (l.find("WARNING: ThreadSanitizer") != std::string::npos ||
      l.find("ERROR: AddressSanitizer") != std::string::npos ||
      l.find("ERROR: LeakSanitizer") != std::string::npos || l.find("runtime error:") != std::string::npos) {
    std::fprintf(stderr, "the server under test reported a sanitizer error:\n%s\n", l.c_str());
    std::abort();
  }
  std::error_code ec;
  std::filesystem::remove(log_path_, ec);
}

int ServerProcess::stop(int sig, std::chrono::milliseconds wait) {
  if (pid_ <= 0) return -1;
  kill(pid_, sig);
  const auto deadline = std::chrono::steady_clock::now() + wait;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid_, SIGKILL);
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return -1;
}

std::string ServerProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

long ServerProcess::rss_kib() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

double ServerProcess::cpu_seconds() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), {});
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  std::stringstream rest(stat.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; rest >> field; ++i) {  // fields 14 and 15: utime, stime in clock ticks
    if (i == 14) utime = std::stod(field);
    if (i == 15) {
      stime = std::stod(field);
      break;
    }
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

int idle_connection(unsigned short port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

std::string HttpResult::header(const std::string& lower_name) const {
  auto it = headers.find(lower_name);
  return it == headers.end() ? "" : it->second;
}

namespace {
// Runs the io_context until `done` or the timeout; on timeout cancels and throws.
void run_until(net::io_context& ioc, bool& done, std::chrono::milliseconds timeout,
               beast::tcp_stream* stream) {
  ioc.restart();
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done && std::chrono::steady_clock::now() < deadline)
    ioc.run_one_for(deadline - std::chrono::steady_clock::now());
  if (!done) {
    if (stream) stream->cancel();
    ioc.restart();
    ioc.run();
    throw std::runtime_error("timed out");
  }
}
}  // namespace

HttpResult http(unsigned short port, const std::string& method, const std::string& target,
                const std::string& body, const std::string& content_type,
                const std::map<std::string, std::string>& headers,
                std::chrono::milliseconds timeout) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  bhttp::request<bhttp::string_body> req{bhttp::string_to_verb(method), target, 11};
  req.set(bhttp::field::host, "127.0.0.1:" + std::to_string(port));
  if (!content_type.empty()) req.set(bhttp::field::content_type, content_type);
  for (const auto& [k, v] : headers) req.set(k, v);
  req.body() = body;
  req.prepare_payload();
  if (req.method() == bhttp::verb::unknown) req.method_string(method);
  bool done = false;
  beast::error_code ec;
  bhttp::async_write(stream, req, [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  run_until(ioc, done, timeout, &stream);
  beast::flat_buffer buf;
  bhttp::response_parser<bhttp::string_body> parser;
  parser.body_limit(256u * 1024u * 1024u);
  if (req.method() == bhttp::verb::head) parser.skip(true);
  done = false;
  bhttp::async_read(stream, buf, parser, [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  run_until(ioc, done, timeout, &stream);
  if (ec) throw std::runtime_error("http read: " + ec.message());
  HttpResult r;
  auto res = parser.release();
  r.status = res.result_int();
  r.body = res.body();
  for (const auto& f : res) {
    std::string name(f.name_string());
    for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    r.headers[name] = std::string(f.value());
  }
  return r;
}

std::string raw_exchange(unsigned short port, const std::string& bytes,
                         std::chrono::milliseconds timeout) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  bool done = false;
  net::async_write(stream, net::buffer(bytes),
                   [&](beast::error_code, std::size_t) { done = true; });
  run_until(ioc, done, timeout, &stream);
  std::string out;
  std::array<char, 4096> chunk;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    done = false;
    beast::error_code ec;
    std::size_t n = 0;
    stream.async_read_some(net::buffer(chunk), [&](beast::error_code e, std::size_t k) {
      ec = e;
      n = k;
      done = true;
    });
    try {
      run_until(ioc, done,
                std::chrono::duration_cast<std::chrono::milliseconds>(
                    deadline - std::chrono::steady_clock::now()),
                &stream);
    } catch (const std::runtime_error&) {
      break;
    }
    out.append(chunk.data(), n);
    if (ec) break;
  }
  return out;
}

WsClient::WsClient(unsigned short port, const std::string& target,
                   const std::map<std::string, std::string>& headers, int recv_buffer)
    : ws_(ioc_) {
  auto& sock = beast::get_lowest_layer(ws_).socket();
  sock.open(tcp::v4());
  if (recv_buffer > 0) sock.set_option(net::socket_base::receive_buffer_size(recv_buffer));
  beast::get_lowest_layer(ws_).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  ws_.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
    for (const auto& [k, v] : headers) req.set(k, v);
  }));
  ws_.read_message_max(64u * 1024u * 1024u);
  websocket::response_type res;
  bool done = false;
  beast::error_code ec;
  ws_.async_handshake(res, "127.0.0.1:" + std::to_string(port), target, [&](beast::error_code e) {
    ec = e;
    done = true;
  });
  run_until(ioc_, done, std::chrono::milliseconds(10000), &beast::get_lowest_layer(ws_));
  if (ec) {
    refused_status_ = res.result_int();
    return;
  }
  open_ = true;
}

std::optional<WsClient::Message> WsClient::read(std::chrono::milliseconds timeout) {
  if (!open_) return std::nullopt;
  bool done = false;
  beast::error_code ec;
  ws_.async_read(buffer_, [&](beast::error_code e, std::size_t) {
    ec = e;
    done = true;
  });
  try {
    run_until(ioc_, done, timeout, &beast::get_lowest_layer(ws_));
  } catch (const std::runtime_error&) {
    open_ = false;
    return std::nullopt;
  }
  if (ec) {
    open_ = false;
    if (ws_.reason().code != 0 || ec == websocket::error::closed) close_code_ = ws_.reason().code;
    return std::nullopt;
  }
  Message m;
  m.text = ws_.got_text();
  m.data = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  return m;
}

std::optional<std::string> WsClient::read_type(const std::string& type,
                                               std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!m) return std::nullopt;
    if (!m->text) continue;
    const auto j = nlohmann::json::parse(m->data, nullptr, false);
    if (j.is_object() && j.value("type", "") == type) return m->data;
  }
  return std::nullopt;
}

void WsClient::send_text(const std::string& text) {
  ws_.text(true);
  bool done = false;
  ws_.async_write(net::buffer(text), [&](beast::error_code, std::size_t) { done = true; });
  run_until(ioc_, done, std::chrono::milliseconds(5000), &beast::get_lowest_layer(ws_));
}

void WsClient::send_binary(const std::string& bytes) {
  ws_.binary(true);
  bool done = false;
  ws_.async_write(net::buffer(bytes), [&](beast::error_code, std::size_t) { done = true; });
  run_until(ioc_, done, std::chrono::milliseconds(5000), &beast::get_lowest_layer(ws_));
}

int WsClient::wait_close(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (open_ && std::chrono::steady_clock::now() < deadline)
    read(std::chrono::duration_cast<std::chrono::milliseconds>(deadline -
                                                               std::chrono::steady_clock::now()));
  return close_code_;
}

void WsClient::close() {
  if (!open_) return;
  bool done = false;
  ws_.async_close(websocket::close_code::normal, [&](beast::error_code) { done = true; });
  try {
    run_until(ioc_, done, std::chrono::milliseconds(3000), &beast::get_lowest_layer(ws_));
  } catch (const std::runtime_error&) {
  }
  open_ = false;
}

std::string sample_score() {
  return R"(bmn 1
title "Test duet"
style cecchetti
tempo 120 bpm
meter 3/4
dancer A "Odette"
dancer B "Siegfried"

bar 1
frame A at 1
  feet fifth right
  arms fifth-en-bas
  square
frame B at 1
  feet first
  arms second
frame A at 3
  arms fifth-en-avant
  head turn left 0.3
bar 2
frame A at 3
  arms fifth-en-haut
frame B at 2
  arms fifth-en-haut
bar 3
frame A at 3
  arms second
  head turn right 0.4
frame B at 3
  arms fifth-en-bas
bar 4
frame A at 3
  arms fifth-en-bas
  square
)";
}

std::string json_field(const std::string& json, const std::string& key) {
  const auto j = nlohmann::json::parse(json, nullptr, false);
  if (!j.is_object() || !j.contains(key)) return "";
  return j[key].is_string() ? j[key].get<std::string>() : j[key].dump();
}

Room make_room(unsigned short port, double tick) {
  using nlohmann::json;
  const auto s = http(port, "POST", "/api/scores", sample_score(), "text/plain");
  EXPECT_EQ(s.status, 201u) << s.body;
  const std::string sid = json::parse(s.body).at("id");
  const auto r = http(port, "POST", "/api/rooms",
                      json{{"score_id", sid}, {"tick_rate", tick}}.dump(), "application/json");
  EXPECT_EQ(r.status, 201u) << r.body;
  return {sid, json::parse(r.body).at("id")};
}

proto::FrameView decode(const WsClient::Message& m) {
  const auto r = proto::decode_frame(
      {reinterpret_cast<const std::uint8_t*>(m.data.data()), m.data.size()}, 51);
  EXPECT_TRUE(r) << proto::to_string(r.error);
  return r.frame;
}

std::optional<WsClient::Message> next_frame(WsClient& c, std::vector<nlohmann::json>* texts,
                                            std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = c.read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!m) return std::nullopt;
    if (!m->text) return m;
    if (texts) texts->push_back(nlohmann::json::parse(m->data));
  }
  return std::nullopt;
}

}  // namespace test_server
