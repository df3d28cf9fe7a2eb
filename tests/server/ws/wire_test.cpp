// The bytes on a room WebSocket as a client receives them (server/ws/wire_frame.hpp,
// server/ws/frame_stream.hpp): every frame a valid unmasked RFC 6455 server frame, the binary
// frames of one tick byte-identical on every socket of the room, JSON and pongs never inside a
// frame and in the order the room produced them, also when the socket lags and Beast's pong has
// to wait for the rest of a frame. A raw TCP client, so nothing of a WebSocket library hides a
// malformed header.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"
#include "tests/server/support/harness.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;
using namespace std::chrono_literals;

struct WireMessage {
  std::uint8_t opcode = 0;
  std::string payload;
  std::string wire;  // header + payload, as received
};

// A WebSocket client on a plain socket: the upgrade by hand, then a strict frame parser.
class RawWs {
 public:
  RawWs(unsigned short port, const std::string& target, int recv_buffer = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (recv_buffer > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &recv_buffer, sizeof recv_buffer);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return;
    // permessage-deflate offered: the service must not accept it (the frames are pre-framed)
    send_all("GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
             "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
             "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n"
             "Sec-WebSocket-Extensions: permessage-deflate; client_max_window_bits\r\n\r\n");
    while (buf_.find("\r\n\r\n") == std::string::npos)
      if (!fill(5000ms)) return;
    const auto end = buf_.find("\r\n\r\n") + 4;
    response_ = buf_.substr(0, end);
    buf_.erase(0, end);
    open_ = response_.rfind("HTTP/1.1 101", 0) == 0;
  }
  ~RawWs() {
    if (fd_ >= 0) ::close(fd_);
  }
  bool open() const { return open_; }
  const std::string& response() const { return response_; }

  // The next frame; a malformed header is a test failure (nullopt).
  std::optional<WireMessage> next(std::chrono::milliseconds timeout = 3000ms) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    auto need = [&](std::size_t n) {
      while (buf_.size() < n) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
            deadline - std::chrono::steady_clock::now());
        if (left <= 0ms || !fill(left)) return false;
      }
      return true;
    };
    if (!need(2)) return std::nullopt;
    const auto b0 = static_cast<std::uint8_t>(buf_[0]), b1 = static_cast<std::uint8_t>(buf_[1]);
    EXPECT_EQ(b0 & 0x80, 0x80) << "FIN: the service never fragments";
    EXPECT_EQ(b0 & 0x70, 0) << "RSV bits: no extension";
    EXPECT_EQ(b1 & 0x80, 0) << "a server frame is never masked";
    if ((b0 & 0xF0) != 0x80 || (b1 & 0x80) != 0) return std::nullopt;
    std::size_t header = 2, len = b1 & 0x7F;
    if (len == 126) {
      if (!need(4)) return std::nullopt;
      len = (std::size_t{static_cast<std::uint8_t>(buf_[2])} << 8) |
            static_cast<std::uint8_t>(buf_[3]);
      header = 4;
      EXPECT_GE(len, 126u) << "the shortest length encoding";
    } else if (len == 127) {
      if (!need(10)) return std::nullopt;
      len = 0;
      for (int i = 0; i < 8; ++i) len = (len << 8) | static_cast<std::uint8_t>(buf_[2 + i]);
      header = 10;
      EXPECT_GT(len, 0xFFFFu) << "the shortest length encoding";
    }
    if (!need(header + len)) return std::nullopt;
    WireMessage m;
    m.opcode = b0 & 0x0F;
    m.wire = buf_.substr(0, header + len);
    m.payload = buf_.substr(header, len);
    buf_.erase(0, header + len);
    return m;
  }

  // Reads what the socket holds now, without waiting, and appends the whole messages buffered
  // to `out`; false once the service closed the connection or the socket failed.
  bool drain(std::vector<WireMessage>& out) {
    bool alive = true;
    for (;;) {
      char chunk[8192];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, MSG_DONTWAIT);
      if (n > 0) {
        buf_.append(chunk, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      alive = n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK);
      break;
    }
    while (auto m = next(0ms)) out.push_back(std::move(*m));
    return alive;
  }

  // A masked client frame (RFC 6455 §5.3).
  void send_frame(std::uint8_t opcode, const std::string& payload) {
    std::string f;
    f += static_cast<char>(0x80 | opcode);
    if (payload.size() <= 125) {
      f += static_cast<char>(0x80 | payload.size());
    } else {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>(payload.size() >> 8);
      f += static_cast<char>(payload.size() & 0xFF);
    }
    const char mask[4] = {0x12, 0x34, 0x56, 0x78};
    f.append(mask, 4);
    for (std::size_t i = 0; i < payload.size(); ++i) f += static_cast<char>(payload[i] ^ mask[i % 4]);
    send_all(f);
  }

 private:
  void send_all(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) return;
      off += static_cast<std::size_t>(n);
    }
  }
  bool fill(std::chrono::milliseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return false;
    char chunk[8192];
    const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
    if (n <= 0) return false;
    buf_.append(chunk, static_cast<std::size_t>(n));
    return true;
  }

  int fd_ = -1;
  bool open_ = false;
  std::string buf_, response_;
};

constexpr std::uint8_t kText = 1, kBinary = 2, kPing = 9, kPong = 10;

proto::FrameView frame_of(const WireMessage& m) {
  const auto r = proto::decode_frame(
      {reinterpret_cast<const std::uint8_t*>(m.payload.data()), m.payload.size()}, 51);
  EXPECT_TRUE(r) << "a binary message that is not a room frame";
  return r.frame;
}

// Both write paths (server/ws/send_batch.hpp): the tick's sends in one io_uring submission
// where the service may use io_uring, and one send() per socket (ARABESQUE_IO_URING=0).
class Wire : public ::testing::TestWithParam<const char*> {
 protected:
  TempDir data;
  std::unique_ptr<ServerProcess> server;
  void SetUp() override {
    ::setenv("ARABESQUE_IO_URING", GetParam(), 1);
    server = std::make_unique<ServerProcess>(data.path());
    ::unsetenv("ARABESQUE_IO_URING");
    const std::string log = server->log();
    const auto at = log.find("room frames written with ");
    ASSERT_NE(at, std::string::npos) << log;
    const std::string mode = log.substr(at, log.find('\n', at) - at);
    if (std::string(GetParam()) == "0")
      EXPECT_NE(mode.find("send() per socket (ARABESQUE_IO_URING=0)"), std::string::npos) << mode;
    else
      std::cout << mode << "\n";  // io_uring, or why not (built without liburing, refused)
  }
};

INSTANTIATE_TEST_SUITE_P(WritePaths, Wire, ::testing::Values("1", "0"),
                         [](const auto& info) { return std::string(info.param) == "1" ? "batched" : "send"; });

TEST_P(Wire, EveryMemberGetsTheSameValidUnmaskedBinaryFrameOfEachTick) {
  const Room r = make_room(server->port(), 60);
  RawWs conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  RawWs a(server->port(), "/ws/rooms/" + r.room);
  RawWs b(server->port(), "/ws/rooms/" + r.room);
  for (RawWs* c : {&conductor, &a, &b}) {
    ASSERT_TRUE(c->open()) << c->response();
    EXPECT_EQ(c->response().find("Sec-WebSocket-Extensions"), std::string::npos)
        << "permessage-deflate refused: " << c->response();
  }
  conductor.send_frame(kText, R"({"type":"play"})");

  // each socket's frames by frame index, the wire bytes (header included)
  std::map<RawWs*, std::map<std::uint32_t, std::string>> got;
  std::map<RawWs*, std::uint32_t> first;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < 700ms) {
    for (RawWs* c : {&conductor, &a, &b}) {
      auto m = c->next();
      ASSERT_TRUE(m);
      ASSERT_TRUE(m->opcode == kText || m->opcode == kBinary) << int(m->opcode);
      if (m->opcode != kBinary) continue;
      const auto f = frame_of(*m);
      const std::uint32_t index = f.header().frame_index;
      if (!first.count(c)) {
        first[c] = index;
        EXPECT_TRUE(f.header().flags & proto::kFlagDiscontinuity) << "a socket's first frame";
        continue;  // the only per-socket copy
      }
      got[c][index] = m->wire;
    }
  }
  std::size_t compared = 0;
  for (const auto& [index, bytes] : got[&a]) {
    for (RawWs* other : {&conductor, &b}) {
      const auto it = got[other].find(index);
      if (it == got[other].end()) continue;
      EXPECT_EQ(it->second, bytes) << "frame " << index << " differs between two members";
      ++compared;
    }
    EXPECT_EQ(static_cast<std::uint8_t>(bytes[0]), 0x82) << "FIN + binary";
  }
  EXPECT_GE(compared, 40u) << "frames of the same ticks on three sockets";
}

TEST_P(Wire, AStateSentBetweenTwoFramesArrivesBetweenThemAndPongsNeverSplitAFrame) {
  const Room r = make_room(server->port(), 100);
  RawWs conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  RawWs viewer(server->port(), "/ws/rooms/" + r.room);
  ASSERT_TRUE(conductor.open() && viewer.open());
  auto read_hello = [](RawWs& c) {
    auto m = c.next();
    ASSERT_TRUE(m && m->opcode == kText);
    EXPECT_EQ(json::parse(m->payload).at("type"), "hello");
  };
  read_hello(conductor);
  read_hello(viewer);
  // the viewer's first frame (a discontinuity of its own) before the first seek
  for (;;) {
    auto m = viewer.next();
    ASSERT_TRUE(m);
    if (m->opcode == kBinary) break;
  }

  for (int round = 0; round < 5; ++round) {
    const double target = 0.5 + round;
    // pings in the stream: Beast answers each with a pong while the room's frames go out
    viewer.send_frame(kPing, "p" + std::to_string(round));
    conductor.send_frame(kText, json{{"type", "seek"}, {"time", target}}.dump());
    // on the viewer: frames, then the state of the seek, then the first frame after it, which
    // is the only one with the seek's time and a discontinuity
    bool seen_state = false, seen_pong = false;
    for (int i = 0; i < 400; ++i) {
      auto m = viewer.next();
      ASSERT_TRUE(m) << "round " << round;
      if (m->opcode == kPong) {
        EXPECT_EQ(m->payload, "p" + std::to_string(round));
        seen_pong = true;
        continue;
      }
      if (m->opcode == kText) {
        const auto j = json::parse(m->payload);
        if (j.at("type") != "state") continue;
        EXPECT_DOUBLE_EQ(j.at("state").at("time").get<double>(), target);
        seen_state = true;
        continue;
      }
      ASSERT_EQ(m->opcode, kBinary);
      const auto f = frame_of(*m);
      const bool at_target = f.header().score_time == target;
      if (!seen_state) {
        EXPECT_FALSE(at_target) << "a frame of the seek before its state message";
        EXPECT_FALSE(f.header().flags & proto::kFlagDiscontinuity) << "round " << round;
        continue;
      }
      EXPECT_TRUE(at_target) << "the first frame after the state is the seek's";
      EXPECT_TRUE(f.header().flags & proto::kFlagDiscontinuity)
          << "round " << round << " frame " << f.header().frame_index << " time "
          << f.header().score_time;
      break;
    }
    EXPECT_TRUE(seen_state) << "round " << round;
    // the pong may come after the state's frame; it must come, whole
    for (int i = 0; i < 400 && !seen_pong; ++i) {
      auto m = viewer.next();
      ASSERT_TRUE(m);
      if (m->opcode == kPong) seen_pong = true;
    }
    EXPECT_TRUE(seen_pong) << "round " << round;
  }
}

// A socket whose reader stops: the kernel takes part of a frame, and the pongs Beast owes for
// the pings sent meanwhile wait for the rest of it. Every byte read afterwards still parses as
// whole frames, and the pongs arrive.
TEST_P(Wire, APongOwedWhileAFrameIsHalfWrittenWaitsForItsRest) {
  const Room r = make_room(server->port(), 120);
  RawWs conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  RawWs slow(server->port(), "/ws/rooms/" + r.room, 2048);
  ASSERT_TRUE(conductor.open() && slow.open());
  conductor.send_frame(kText, R"({"type":"play"})");
  // not reading: the socket buffers fill within about a second at 120 frames a second
  const auto stop = std::chrono::steady_clock::now();
  for (int i = 0; i < 12; ++i) {
    std::this_thread::sleep_for(150ms);
    slow.send_frame(kPing, "q" + std::to_string(i));
  }
  ASSERT_LT(std::chrono::steady_clock::now() - stop, 4s) << "well inside the 5 s stall limit";
  int pongs = 0, frames = 0;
  std::optional<std::uint32_t> last;
  for (int i = 0; i < 3000 && pongs < 12; ++i) {
    auto m = slow.next();
    ASSERT_TRUE(m) << "after " << frames << " frames and " << pongs << " pongs";
    if (m->opcode == kPong) {
      EXPECT_EQ(m->payload, "q" + std::to_string(pongs));
      ++pongs;
    } else if (m->opcode == kBinary) {
      const auto f = frame_of(*m);
      if (last) EXPECT_GT(f.header().frame_index, *last);
      last = f.header().frame_index;
      ++frames;
    }
  }
  EXPECT_EQ(pongs, 12);
  EXPECT_GT(frames, 20);
  const auto metrics = http(server->port(), "GET", "/metrics").body;
  const auto dropped = metrics.find("\narabesque_frames_dropped_total ");
  ASSERT_NE(dropped, std::string::npos);
  EXPECT_GT(std::stod(metrics.substr(dropped + 32)), 0)
      << "the socket lagged: frames waited behind a half-written one";
  EXPECT_EQ(metrics.find("\narabesque_ws_too_slow_total 1"), std::string::npos)
      << "a reader that catches up inside the stall limit is not closed";
}

// Many sockets of one room in each tick's batch, half of them lagging (a small receive buffer,
// read in bursts inside the stall limit): tick after tick the kernel takes part of a frame or
// nothing of it (EAGAIN) on those, whole frames on the others, in the same submission. No
// connection is lost: every socket stays open without a close frame, parses as whole frames to
// the end, its frame indices only increase, and the sockets that keep up miss next to nothing.
TEST_P(Wire, LaggingAndKeepingUpSocketsInOneBatchAllStayConnected) {
  constexpr double kTick = 120;
  constexpr int kLagging = 16, kKeepingUp = 16;
  const Room r = make_room(server->port(), kTick);
  RawWs conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(conductor.open()) << conductor.response();
  std::vector<std::unique_ptr<RawWs>> socks;
  for (int i = 0; i < kLagging + kKeepingUp; ++i) {
    socks.push_back(std::make_unique<RawWs>(server->port(), "/ws/rooms/" + r.room,
                                            i < kLagging ? 2048 : 0));
    ASSERT_TRUE(socks.back()->open()) << i << ": " << socks.back()->response();
  }
  conductor.send_frame(kText, R"({"type":"play"})");
  struct Seen {
    int frames = 0;
    std::optional<std::uint32_t> last;
    std::chrono::steady_clock::time_point last_at;
    bool alive = true;
  };
  std::vector<Seen> seen(socks.size());
  auto read = [&](std::size_t i) {
    std::vector<WireMessage> got;
    seen[i].alive = seen[i].alive && socks[i]->drain(got);
    for (const auto& m : got) {
      ASSERT_NE(m.opcode, 8) << "socket " << i << " closed by the service: " << m.payload.substr(2);
      if (m.opcode != kBinary) continue;
      const auto f = frame_of(m);
      if (seen[i].last) {
        ASSERT_GT(f.header().frame_index, *seen[i].last) << "socket " << i;
      }
      seen[i].last = f.header().frame_index;
      seen[i].last_at = std::chrono::steady_clock::now();
      ++seen[i].frames;
    }
  };
  // lagging sockets: 1.3 s without reading (their buffers fill in well under a second at 120
  // frames a second), 0.4 s reading, twice, then everyone reads for a second
  const auto start = std::chrono::steady_clock::now();
  auto lagging_reads = [&](std::chrono::steady_clock::duration t) {
    return (t > 1300ms && t < 1700ms) || t > 3000ms;
  };
  while (std::chrono::steady_clock::now() - start < 4000ms) {
    const auto t = std::chrono::steady_clock::now() - start;
    for (std::size_t i = 0; i < socks.size(); ++i) {
      if (static_cast<int>(i) >= kLagging || lagging_reads(t)) read(i);
      if (::testing::Test::HasFatalFailure()) return;
    }
    std::vector<WireMessage> ignored;
    conductor.drain(ignored);
    std::this_thread::sleep_for(2ms);
  }
  const auto end = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < socks.size(); ++i) {
    EXPECT_TRUE(seen[i].alive) << "socket " << i << " lost";
    EXPECT_LT(end - seen[i].last_at, 500ms) << "socket " << i << " still streams at the end";
    if (static_cast<int>(i) >= kLagging) {
      EXPECT_GT(seen[i].frames, static_cast<int>(3.5 * kTick * 0.8)) << "socket " << i;
    }
  }
  const auto metrics = http(server->port(), "GET", "/metrics").body;
  const auto dropped = metrics.find("\narabesque_frames_dropped_total ");
  ASSERT_NE(dropped, std::string::npos);
  EXPECT_GT(std::stod(metrics.substr(dropped + 32)), 0)
      << "the lagging sockets had frames waiting behind half-written ones";
  const auto too_slow = metrics.find("\narabesque_ws_too_slow_total ");
  ASSERT_NE(too_slow, std::string::npos);
  EXPECT_EQ(std::stod(metrics.substr(too_slow + 29)), 0) << "no socket closed as too slow";
}

}  // namespace
