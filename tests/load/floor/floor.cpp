// arabesque-floor: the least a fan-out server must do per frame on this machine, the floor the
// service's cost per frame is measured against (README, "Streaming: the floor"). It speaks what
// arabesque-load --peer needs, like the Node peer (tests/load/node-peer/peer.mjs): the upgrade
// of /ws/rooms/<id>, the recorded hello, and per room and tick one recorded frame with the
// room's frame index (offset 4) and the send time (offset 16, CLOCK_REALTIME µs), framed once
// and written to every member. Nothing else: no control messages, no timers per socket.
//
//   arabesque-floor --frames FILE [--port 0] [--uring]
//
// One thread, epoll, a timerfd at the recording's tick rate (late ticks are skipped, never sent
// in a burst). Writes: one send() per socket per tick, or with --uring (built only with
// liburing) one io_uring submission per tick holding every socket's send. A socket whose
// previous frame is not yet fully written skips the tick (the rest is written first). Prints
// "listening on port N" on stderr; exits 0 on SIGINT/SIGTERM, after printing the ticks it ran,
// the timer periods that passed (more: ticks skipped by a stall of the host) and its slowest tick.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <sys/epoll.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <boost/beast/websocket/detail/hybi13.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#ifdef ARABESQUE_HAVE_LIBURING
#include <liburing.h>
#endif

#include <nlohmann/json.hpp>

namespace {

struct Recording {
  std::string hello;
  std::vector<std::string> frames;
};

Recording read_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto u32 = [&](std::size_t at) {
    if (at + 4 > b.size()) throw std::runtime_error(path + ": truncated");
    std::uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return static_cast<std::size_t>(v);
  };
  if (b.compare(0, 10, "ARBFRAMES1") != 0) throw std::runtime_error(path + ": not a frames file");
  Recording r;
  std::size_t at = 10;
  const std::size_t hello_len = u32(at);
  at += 4;
  r.hello = b.substr(at, hello_len);
  at += hello_len;
  const std::size_t count = u32(at);
  at += 4;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t n = u32(at);
    at += 4;
    if (at + n > b.size()) throw std::runtime_error(path + ": truncated");
    r.frames.push_back(b.substr(at, n));
    at += n;
  }
  if (r.frames.empty()) throw std::runtime_error(path + ": no frames");
  return r;
}

// An unmasked server frame (RFC 6455 §5.2): FIN + opcode, the shortest length, the payload.
std::string ws_frame(std::uint8_t opcode, const std::string& payload) {
  std::string f(1, static_cast<char>(0x80 | opcode));
  const std::size_t n = payload.size();
  if (n <= 125) {
    f += static_cast<char>(n);
  } else if (n <= 0xFFFF) {
    f += static_cast<char>(126);
    f += static_cast<char>(n >> 8);
    f += static_cast<char>(n & 0xFF);
  } else {
    f += static_cast<char>(127);
    for (int i = 7; i >= 0; --i) f += static_cast<char>((static_cast<std::uint64_t>(n) >> (8 * i)) & 0xFF);
  }
  return f + payload;
}

std::uint64_t realtime_us() {
  timespec ts;
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

struct Conn {
  int fd = -1;
  std::string in;       // the upgrade request until it is complete
  std::string pending;  // bytes the kernel did not take yet
  std::string room;     // empty until upgraded
};

struct Room {
  std::vector<Conn*> members;
  std::uint32_t index = 0;
  std::size_t position = 0;
};

class Floor {
 public:
  Floor(Recording rec, bool uring) : rec_(std::move(rec)), uring_(uring) {
    const auto hello = nlohmann::json::parse(rec_.hello);
    tick_rate_ = hello.value("tick_rate", 60.0);
    hello_frame_ = ws_frame(1, rec_.hello);
#ifdef ARABESQUE_HAVE_LIBURING
    if (uring_ && io_uring_queue_init(4096, &ring_, 0) != 0) throw std::runtime_error("io_uring refused");
#endif
  }

  int run(unsigned short port) {
    ep_ = epoll_create1(0);
    lfd_ = socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    int one = 1;
    setsockopt(lfd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(lfd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || listen(lfd_, 4096) != 0) {
      std::perror("arabesque-floor: listen");
      return 1;
    }
    socklen_t len = sizeof a;
    getsockname(lfd_, reinterpret_cast<sockaddr*>(&a), &len);
    add(lfd_, EPOLLIN, nullptr);

    tfd_ = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK);
    const long period_ns = static_cast<long>(1e9 / tick_rate_);
    itimerspec its{{period_ns / 1000000000, period_ns % 1000000000},
                   {period_ns / 1000000000, period_ns % 1000000000}};
    timerfd_settime(tfd_, 0, &its, nullptr);
    add(tfd_, EPOLLIN, nullptr);

    sigset_t sigs;
    sigemptyset(&sigs);
    sigaddset(&sigs, SIGINT);
    sigaddset(&sigs, SIGTERM);
    sigprocmask(SIG_BLOCK, &sigs, nullptr);
    sfd_ = signalfd(-1, &sigs, SFD_NONBLOCK);
    add(sfd_, EPOLLIN, nullptr);
    signal(SIGPIPE, SIG_IGN);

    std::cerr << "listening on port " << ntohs(a.sin_port) << std::endl;
    epoll_event ev[256];
    for (;;) {
      const int n = epoll_wait(ep_, ev, 256, -1);
      for (int i = 0; i < n; ++i) {
        Conn* c = static_cast<Conn*>(ev[i].data.ptr);
        if (c == &listener_) {
          accept_all();
        } else if (c == &timer_) {
          std::uint64_t expirations;
          if (read(tfd_, &expirations, sizeof expirations) > 0) {
            const auto t0 = std::chrono::steady_clock::now();
            tick();
            ++ticks_;
            expirations_ += expirations;
            slowest_us_ = std::max<long>(slowest_us_, std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
          }
        } else if (c == &signal_) {
          std::cerr << "ticks " << ticks_ << " expirations " << expirations_ << " slowest tick "
                    << slowest_us_ << " us\n";
          return 0;
        } else {
          if (ev[i].events & (EPOLLERR | EPOLLHUP)) {
            drop(c);
            continue;
          }
          if (ev[i].events & EPOLLIN) readable(c);
          if (conns_.count(c->fd) && (ev[i].events & EPOLLOUT)) flush(c);
        }
      }
    }
  }

 private:
  void add(int fd, std::uint32_t events, Conn* c) {
    epoll_event e{};
    e.events = events;
    e.data.ptr = c ? c : fd == lfd_ ? &listener_ : fd == tfd_ ? &timer_ : &signal_;
    epoll_ctl(ep_, EPOLL_CTL_ADD, fd, &e);
  }

  void accept_all() {
    for (;;) {
      const int fd = accept4(lfd_, nullptr, nullptr, SOCK_NONBLOCK);
      if (fd < 0) return;
      int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      auto c = std::make_unique<Conn>();
      c->fd = fd;
      add(fd, EPOLLIN, c.get());
      conns_[fd] = std::move(c);
    }
  }

  void readable(Conn* c) {
    char buf[4096];
    for (;;) {
      const ssize_t n = recv(c->fd, buf, sizeof buf, 0);
      if (n == 0 || (n < 0 && errno != EAGAIN && errno != EINTR)) return drop(c);
      if (n < 0) return;
      if (!c->room.empty()) continue;  // what a client sends after the upgrade is ignored
      c->in.append(buf, static_cast<std::size_t>(n));
      const auto end = c->in.find("\r\n\r\n");
      if (end == std::string::npos) {
        if (c->in.size() > 16384) return drop(c);
        continue;
      }
      upgrade(c, c->in.substr(0, end));
      if (!conns_.count(c->fd)) return;
    }
  }

  void upgrade(Conn* c, const std::string& request) {
    const auto path_at = request.find("/ws/rooms/");
    const auto key_at = request.find("Sec-WebSocket-Key:");
    if (path_at == std::string::npos || key_at == std::string::npos) return drop(c);
    std::string room = request.substr(path_at + 10);
    room = room.substr(0, room.find_first_of(" ?"));
    std::string key = request.substr(key_at + 18);
    key = key.substr(0, key.find("\r\n"));
    key.erase(0, key.find_first_not_of(' '));
    if (key.empty() || key.size() > boost::beast::websocket::detail::sec_ws_key_type::static_capacity)
      return drop(c);
    boost::beast::websocket::detail::sec_ws_accept_type accept;
    boost::beast::websocket::detail::make_sec_ws_accept(accept, key);
    const std::string response = "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\n"
                                 "Connection: Upgrade\r\nSec-WebSocket-Accept: " +
                                 std::string(accept.data(), accept.size()) + "\r\n\r\n";
    c->room = room;
    c->in.clear();
    c->pending = response + hello_frame_;
    rooms_[room].members.push_back(c);
    flush(c);
  }

  // Writes what the kernel did not take before; EPOLLOUT while some remains.
  void flush(Conn* c) {
    while (!c->pending.empty()) {
      const ssize_t n = send(c->fd, c->pending.data(), c->pending.size(), MSG_NOSIGNAL);
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
      if (n < 0) return drop(c);
      c->pending.erase(0, static_cast<std::size_t>(n));
    }
    epoll_event e{};
    e.events = EPOLLIN | (c->pending.empty() ? 0u : static_cast<std::uint32_t>(EPOLLOUT));
    e.data.ptr = c;
    epoll_ctl(ep_, EPOLL_CTL_MOD, c->fd, &e);
  }

  void drop(Conn* c) {
    if (!c->room.empty()) {
      auto& m = rooms_[c->room].members;
      std::erase(m, c);
    }
    close(c->fd);
    conns_.erase(c->fd);
  }

  void tick() {
    frames_.reserve(rooms_.size());  // the sends refer to these strings until the tick ends
    for (auto& [id, room] : rooms_) {
      if (room.members.empty()) continue;
      std::string payload = rec_.frames[room.position];
      room.position = (room.position + 1) % rec_.frames.size();
      const std::uint64_t now = realtime_us();
      std::memcpy(payload.data() + 4, &room.index, 4);
      std::memcpy(payload.data() + 16, &now, 8);
      ++room.index;
      frames_.push_back(ws_frame(2, payload));  // framed once per room and tick
      const std::string& f = frames_.back();
      for (Conn* c : room.members) {
        if (!c->pending.empty()) continue;  // still writing an older frame: skip this one
        if (uring_) {
          queue_send(c, f);
          continue;
        }
        const ssize_t n = send(c->fd, f.data(), f.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
        sent(c, f, n < 0 ? -errno : n);
      }
    }
    if (uring_) submit();
    frames_.clear();
    for (Conn* c : dead_)
      if (conns_.count(c->fd)) drop(c);
    dead_.clear();
  }

  void sent(Conn* c, const std::string& f, ssize_t n) {
    if (n == static_cast<ssize_t>(f.size())) return;
    if (n == -EAGAIN) n = 0;
    if (n < 0) {
      dead_.push_back(c);
      return;
    }
    c->pending.assign(f, static_cast<std::size_t>(n));  // the rest, on EPOLLOUT
    epoll_event e{};
    e.events = EPOLLIN | EPOLLOUT;
    e.data.ptr = c;
    epoll_ctl(ep_, EPOLL_CTL_MOD, c->fd, &e);
  }

#ifdef ARABESQUE_HAVE_LIBURING
  void queue_send(Conn* c, const std::string& f) {
    io_uring_sqe* sqe = io_uring_get_sqe(&ring_);
    if (!sqe) {
      submit();
      sqe = io_uring_get_sqe(&ring_);
    }
    io_uring_prep_send(sqe, c->fd, f.data(), f.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    inflight_.push_back({c, &f});
    io_uring_sqe_set_data64(sqe, inflight_.size() - 1);
  }
  // One io_uring_enter for the whole tick: submits every send and waits for their completions
  // (MSG_DONTWAIT: each completes at once, with what the kernel took).
  void submit() {
    if (inflight_.empty()) return;
    io_uring_submit_and_wait(&ring_, static_cast<unsigned>(inflight_.size()));
    io_uring_cqe* cqe;
    unsigned head, seen = 0;
    io_uring_for_each_cqe(&ring_, head, cqe) {
      const auto& s = inflight_[cqe->user_data];
      sent(s.first, *s.second, cqe->res);
      ++seen;
    }
    io_uring_cq_advance(&ring_, seen);
    inflight_.clear();
  }
  std::vector<std::pair<Conn*, const std::string*>> inflight_;
  io_uring ring_{};
#else
  void queue_send(Conn*, const std::string&) {}
  void submit() {}
#endif

  Recording rec_;
  bool uring_;
  double tick_rate_ = 60.0;
  std::string hello_frame_;
  int ep_ = -1, lfd_ = -1, tfd_ = -1, sfd_ = -1;
  Conn listener_, timer_, signal_;  // epoll tags
  std::map<int, std::unique_ptr<Conn>> conns_;
  std::map<std::string, Room> rooms_;
  std::vector<std::string> frames_;  // this tick's framed frames (stable until the tick ends)
  std::vector<Conn*> dead_;
  long ticks_ = 0, expirations_ = 0, slowest_us_ = 0;  // printed at exit
};

}  // namespace

int main(int argc, char** argv) {
  std::string frames;
  unsigned short port = 0;
  bool uring = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = argv[++i];
    } else if (a == "--port" && i + 1 < argc) {
      port = static_cast<unsigned short>(std::stoi(argv[++i]));
    } else if (a == "--uring") {
      uring = true;
    } else {
      frames.clear();
      break;
    }
  }
  if (frames.empty()) {
    std::cerr << "usage: arabesque-floor --frames FILE [--port P] [--uring]\n";
    return 2;
  }
#ifndef ARABESQUE_HAVE_LIBURING
  if (uring) {
    std::cerr << "arabesque-floor: built without liburing (Debian: liburing-dev)\n";
    return 2;
  }
#endif
  try {
    Floor f(read_recording(frames), uring);
    return f.run(port);
  } catch (const std::exception& e) {
    std::cerr << "arabesque-floor: " << e.what() << "\n";
    return 1;
  }
}
