// Three `arabesque serve` instances on one PostgreSQL database (the shared mode,
// server/scale_out.hpp): scores and revisions submitted through one are served by the others; a
// room created on one is joined on all; a conductor on A drives viewers on B and C, which tick
// the room themselves from the row's state: the same score time for the same wall time, and at
// equal score times byte-identical rotations. Then PostgreSQL stopped under playing rooms.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <memory>
#include <thread>

#include "engine/avatar/rig.hpp"
#include "proto/frame.hpp"
#include "tests/engine/avatar/odd_rig.hpp"
#include "tests/server/support/harness.hpp"
#include "tests/server/support/pg_cluster.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;
using namespace std::chrono_literals;

std::string fresh_db() {
  static std::atomic<int> n{0};
  return "scale_" + std::to_string(getpid()) + "_" + std::to_string(n++);
}

// The next state message whose seq is at least `seq` (frames and other texts skipped).
std::optional<json> state_at_least(WsClient& c, std::uint64_t seq,
                                   std::chrono::milliseconds timeout = 3000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto m = c.read_type("state", std::chrono::duration_cast<std::chrono::milliseconds>(
                                      deadline - std::chrono::steady_clock::now()));
    if (!m) return std::nullopt;
    json j = json::parse(*m);
    if (j.at("state").at("seq").get<std::uint64_t>() >= seq) return j;
  }
  return std::nullopt;
}

// Every rotation of a frame's dancers, as the bytes of their quaternions.
std::vector<float> rotations(const proto::FrameView& f) {
  std::vector<float> out;
  for (std::size_t d = 0; d < f.dancer_count(); ++d)
    for (std::size_t j = 0; j < f.joint_count(); ++j) {
      const auto q = f.rotation(d, j);
      out.insert(out.end(), q.begin(), q.end());
    }
  return out;
}

class ThreeInstances : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const std::string m = PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
    uri = PgCluster::shared().create_database(fresh_db());
    for (auto& d : data)
      servers.push_back(
          std::make_unique<ServerProcess>(d.path(), std::vector<std::string>{"--store", uri}));
  }
  unsigned short port(int i) const { return servers[static_cast<std::size_t>(i)]->port(); }
  std::string uri;
  TempDir data[3];
  std::vector<std::unique_ptr<ServerProcess>> servers;
};

TEST_F(ThreeInstances, AScoreSubmittedThroughOneIsListedAndServedByTheOthersRevisionsToo) {
  const auto post = http(port(0), "POST", "/api/scores", sample_score(), "text/plain");
  ASSERT_EQ(post.status, 201u) << post.body;
  const std::string id = json::parse(post.body).at("id");
  const auto list = json::parse(http(port(1), "GET", "/api/scores").body).at("scores");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].at("id"), id);
  const auto got = http(port(2), "GET", "/api/scores/" + id);
  ASSERT_EQ(got.status, 200u);
  EXPECT_EQ(json::parse(got.body).at("text"), sample_score());

  const std::string v2 = sample_score() + "# second revision\n";
  const auto put = http(port(1), "PUT", "/api/scores/" + id, v2, "text/plain");
  ASSERT_EQ(put.status, 200u) << put.body;
  EXPECT_EQ(json::parse(put.body).at("revision"), 2);
  EXPECT_EQ(json::parse(http(port(2), "GET", "/api/scores/" + id).body).at("text"), v2);
  EXPECT_EQ(json::parse(http(port(0), "GET", "/api/scores/" + id + "?revision=1").body).at("text"),
            sample_score());
  EXPECT_EQ(json::parse(http(port(0), "GET", "/api/scores/" + id).body).at("revision"), 2);

  ASSERT_EQ(http(port(2), "DELETE", "/api/scores/" + id).status, 204u);
  EXPECT_EQ(http(port(0), "GET", "/api/scores/" + id).status, 404u);
}

// An avatar uploaded through A is B's and C's too; a room made through B on it is solved on its
// proportions by C, which streams it (ScaleOut's local room from the row's avatar).
TEST_F(ThreeInstances, AnAvatarStoredThroughOneIsEveryInstancesAndARoomOnItIsSolvedOnItAnywhere) {
  const auto rig = engine::avatar::write_rig_glb(
      test_support::make_odd_rig(test_support::Naming::unreal, 1.1f));
  const auto up = http(port(0), "POST", "/api/avatars", std::string(rig.begin(), rig.end()),
                       "model/gltf-binary");
  ASSERT_EQ(up.status, 201u) << up.body;
  const std::string aid = json::parse(up.body).at("id");
  const auto listed = json::parse(http(port(1), "GET", "/api/avatars").body).at("avatars");
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].at("id"), aid);
  EXPECT_EQ(http(port(2), "GET", "/api/avatars/" + aid).header("etag"), up.header("etag"));

  const std::string sid =
      json::parse(http(port(0), "POST", "/api/scores", sample_score(), "text/plain").body).at("id");
  const auto make = [&](const json& body) {
    const auto r = http(port(1), "POST", "/api/rooms", body.dump(), "application/json");
    EXPECT_EQ(r.status, 201u) << r.body;
    return json::parse(r.body).value("id", "");
  };
  const std::string on_avatar = make({{"score_id", sid}, {"avatar", aid}});
  const std::string plain = make({{"score_id", sid}});
  EXPECT_EQ(json::parse(http(port(2), "GET", "/api/rooms/" + on_avatar).body).at("avatar"), aid);
  const auto hello = [&](const std::string& rid) {
    WsClient ws(port(2), "/ws/rooms/" + rid);
    const auto h = ws.read_type("hello");
    EXPECT_TRUE(h) << rid;
    return h ? json::parse(*h) : json::object();
  };
  const json h = hello(on_avatar), h0 = hello(plain);
  EXPECT_EQ(h.at("avatar_url"), "/api/avatars/" + aid);
  EXPECT_EQ(h0.at("avatar_url"), "/api/avatar.glb");
  const double hips = h.at("skeleton").at("joints")[0].at("offset")[1].get<double>();
  const double hips0 = h0.at("skeleton").at("joints")[0].at("offset")[1].get<double>();
  EXPECT_NEAR(hips / hips0, 1.1, 0.01);
  // in use by a room (a row): not deleted through any instance
  EXPECT_EQ(http(port(0), "DELETE", "/api/avatars/" + aid).status, 409u);
}

TEST_F(ThreeInstances, AConductorOnADrivesViewersOnBAndCOnOneClock) {
  const std::string room = make_room(port(0)).room;
  for (int i = 1; i < 3; ++i) {
    const auto g = http(port(i), "GET", "/api/rooms/" + room);
    ASSERT_EQ(g.status, 200u) << g.body;
    EXPECT_EQ(json::parse(http(port(i), "GET", "/api/rooms").body).at("rooms").size(), 1u);
  }
  const double tick = 1.0 / 60.0;

  WsClient a(port(0), "/ws/rooms/" + room + "?role=conductor");
  WsClient b(port(1), "/ws/rooms/" + room + "?role=viewer");
  WsClient c(port(2), "/ws/rooms/" + room + "?role=viewer");
  for (auto* w : {&a, &b, &c}) {
    ASSERT_TRUE(w->open());
    ASSERT_TRUE(w->read_type("hello"));
  }
  EXPECT_EQ(http(port(404 % 3), "GET", "/api/rooms/r-000000000000").status, 404u);

  double max_skew = 0.0;  // seconds of score time between B and C for the same wall time
  std::uint64_t seq = 0;
  struct Step {
    const char* message;
    bool playing;
  };
  const Step steps[] = {
      {R"({"type":"play","id":1})", true},
      {R"({"type":"tempo","factor":0.5,"id":2})", true},
      {R"({"type":"pause","id":3})", false},
      {R"({"type":"seek","time":1.25,"id":4})", false},
      {R"({"type":"loop","from_bar":2,"to_bar":2,"id":5})", false},
      {R"({"type":"effort","weight":1,"space":-0.5,"id":6})", false},
      {R"({"type":"play","id":7})", true},
      {R"({"type":"music_aloud","tablets":"all","id":8})", true},
  };
  for (const auto& step : steps) {
    SCOPED_TRACE(step.message);
    a.send_text(step.message);
    const auto mine = a.read_type("state");
    ASSERT_TRUE(mine);
    const json reply = json::parse(*mine);
    EXPECT_EQ(reply.at("id"), json::parse(step.message).at("id"));
    const auto st = reply.at("state");
    EXPECT_GT(st.at("seq").get<std::uint64_t>(), seq);
    seq = st.at("seq").get<std::uint64_t>();
    EXPECT_EQ(st.at("playing"), step.playing);
    for (auto* v : {&b, &c}) {
      const auto theirs = state_at_least(*v, seq, 2000ms);
      ASSERT_TRUE(theirs) << "the state did not reach the viewer";
      EXPECT_EQ(theirs->at("state"), st) << "every instance shows the row's state";
      EXPECT_FALSE(theirs->contains("id"));
    }
    // frames after the state on every instance: one clock
    std::vector<proto::FrameView> fb, fc;
    std::vector<WsClient::Message> keep;
    for (int i = 0; i < 6; ++i) {
      auto mb = next_frame(b), mc = next_frame(c);
      ASSERT_TRUE(mb && mc);
      keep.push_back(*mb);
      keep.push_back(*mc);
    }
    for (std::size_t i = 0; i < keep.size(); ++i) (i % 2 ? fc : fb).push_back(decode(keep[i]));
    const double tempo = st.at("tempo");
    const bool looping = !st.at("loop").is_null();
    if (step.playing && !looping) {
      // score time - tempo * wall time is the same constant on B and C (a pure function of the
      // state and the clock): their difference is the skew of the two instances
      auto offset = [&](const proto::FrameView& f) {
        return f.header().score_time - tempo * static_cast<double>(f.header().send_time_us) / 1e6;
      };
      for (const auto& x : fb)
        for (const auto& y : fc) max_skew = std::max(max_skew, std::abs(offset(x) - offset(y)));
    } else if (!step.playing) {
      // paused: every frame on both at the state's time, with byte-identical rotations
      for (const auto& f : fb) EXPECT_DOUBLE_EQ(f.header().score_time, st.at("time").get<double>());
      for (const auto& f : fc) EXPECT_DOUBLE_EQ(f.header().score_time, st.at("time").get<double>());
      EXPECT_EQ(rotations(fb.back()), rotations(fc.back()));
      auto ma = next_frame(a);
      ASSERT_TRUE(ma);
      EXPECT_EQ(rotations(decode(*ma)), rotations(fb.back()));
    }
  }
  EXPECT_LT(max_skew, tick) << "B and C differ by more than one tick";
  // the room's setting is the row's, on every instance
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(json::parse(http(port(i), "GET", "/api/rooms/" + room).body).at("music_aloud"), "all");
  std::printf("[ figure ] score-time skew between instances B and C: %.1f us\n", max_skew * 1e6);

  // two conductors on two instances are ordered by the row: every state once, in seq order
  WsClient a2(port(1), "/ws/rooms/" + room + "?role=conductor");
  ASSERT_TRUE(a2.read_type("hello"));
  for (int i = 0; i < 5; ++i) {
    a.send_text(R"({"type":"tempo","factor":0.75})");
    a2.send_text(R"({"type":"tempo","factor":1.25})");
  }
  const auto last = state_at_least(c, seq + 10, 5000ms);
  ASSERT_TRUE(last);
  const auto on_a = state_at_least(a, seq + 10, 5000ms);
  ASSERT_TRUE(on_a);
  EXPECT_EQ(on_a->at("state"), last->at("state"));

  // deleting the room on C closes its sockets on every instance
  ASSERT_EQ(http(port(2), "DELETE", "/api/rooms/" + room).status, 204u);
  EXPECT_EQ(b.wait_close(3000ms), 4100);
  EXPECT_EQ(a.wait_close(3000ms), 4100);
  EXPECT_EQ(http(port(0), "GET", "/api/rooms/" + room).status, 404u);
}

}  // namespace

namespace {

// Polls `target` on `port` until its status is `want` (or `timeout`); true when it was.
bool status_becomes(unsigned short port, const std::string& target, unsigned want,
                    std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (http(port, "GET", target).status == want) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

// Frames for `span` on `c`: their count and the score time they advanced by.
// The end of the piece: three instances tick the room, each sees it play past its end, and the
// row pauses it there once (one state, seq + 1), as one instance of the SQLite mode does.
TEST_F(ThreeInstances, APieceThatPlaysToItsEndPausesThereOnceForEveryInstance) {
  const std::string room = make_room(port(0)).room;
  WsClient a(port(0), "/ws/rooms/" + room + "?role=conductor");
  WsClient b(port(1), "/ws/rooms/" + room + "?role=viewer");
  WsClient c(port(2), "/ws/rooms/" + room + "?role=viewer");
  ASSERT_TRUE(a.open() && b.open() && c.open());
  const auto hello = a.read_type("hello");
  ASSERT_TRUE(hello && b.read_type("hello") && c.read_type("hello"));
  const double duration = json::parse(*hello).at("timeline").at("duration");

  a.send_text(json{{"type", "seek"}, {"time", duration - 0.3}, {"id", 1}}.dump());
  ASSERT_TRUE(a.read_type("state"));
  a.send_text(R"({"type":"play","id":2})");
  const auto played = a.read_type("state");
  ASSERT_TRUE(played);
  const std::uint64_t seq = json::parse(*played).at("state").at("seq");
  for (auto* v : {&a, &b, &c}) {
    const auto end = state_at_least(*v, seq + 1, 3000ms);
    ASSERT_TRUE(end) << "the room did not pause at its end";
    const json st = end->at("state");
    EXPECT_EQ(st.at("seq"), seq + 1);
    EXPECT_EQ(st.at("playing"), false);
    EXPECT_NEAR(st.at("time").get<double>(), duration, 1e-6);
  }
  // each instance asked; the row changed once
  for (auto* v : {&a, &b, &c}) EXPECT_FALSE(state_at_least(*v, seq + 2, 1000ms));
}

std::pair<int, double> frames_for(WsClient& c, std::chrono::milliseconds span) {
  const auto until = std::chrono::steady_clock::now() + span;
  int n = 0;
  double first = -1, last = -1;
  while (std::chrono::steady_clock::now() < until) {
    auto m = next_frame(c, nullptr, 1000ms);
    if (!m) break;
    const auto f = decode(*m);
    if (first < 0) first = f.header().score_time;
    last = f.header().score_time;
    ++n;
  }
  return {n, last - first};
}

TEST(PostgresqlOutage, RoomsPlayOnControlAndWritesAnswer503AndReadyzFollows) {
  if (const std::string m = PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
  PgCluster own;  // its own cluster: this test stops it
  const std::string uri = own.create_database("arabesque");
  TempDir da, db;
  ServerProcess a(da.path(), {"--store", uri});
  ServerProcess b(db.path(), {"--store", uri});
  const auto s = http(a.port(), "POST", "/api/scores", sample_score(), "text/plain");
  ASSERT_EQ(s.status, 201u);
  const std::string sid = json::parse(s.body).at("id");
  const std::string room = json::parse(http(a.port(), "POST", "/api/rooms",
                                            json{{"score_id", sid}}.dump(), "application/json")
                                           .body)
                               .at("id");
  WsClient conductor(a.port(), "/ws/rooms/" + room + "?role=conductor");
  WsClient viewer(b.port(), "/ws/rooms/" + room + "?role=viewer");
  ASSERT_TRUE(conductor.read_type("hello"));
  ASSERT_TRUE(viewer.read_type("hello"));
  conductor.send_text(R"({"type":"loop","from_bar":1,"to_bar":2,"id":1})");
  conductor.send_text(R"({"type":"play","id":2})");
  ASSERT_TRUE(state_at_least(viewer, 2));  // seq 0 at the start, then one per control
  ASSERT_EQ(http(a.port(), "GET", "/readyz").status, 200u);

  own.stop();
  // frames keep flowing on both instances, the score time advancing
  for (auto* w : {&conductor, &viewer}) {
    const auto [n, advanced] = frames_for(*w, 500ms);
    EXPECT_GE(n, 20) << "frames stopped while PostgreSQL is down";
    EXPECT_GT(advanced, 0.2);
  }
  // control: error 4008 with the message's id, and no state
  conductor.send_text(R"({"type":"pause","id":3})");
  auto err = conductor.read_type("error", 3000ms);
  ASSERT_TRUE(err);
  EXPECT_EQ(json::parse(*err).at("code"), 4008);
  EXPECT_EQ(json::parse(*err).at("id"), 3);
  // writes: 503 problem+json; /readyz follows on both
  const auto w = http(a.port(), "POST", "/api/scores", sample_score(), "text/plain");
  EXPECT_EQ(w.status, 503u);
  EXPECT_NE(w.header("content-type").find("application/problem+json"), std::string::npos);
  EXPECT_TRUE(status_becomes(a.port(), "/readyz", 503, 3000ms));
  EXPECT_TRUE(status_becomes(b.port(), "/readyz", 503, 3000ms));
  // still playing (the pause was refused)
  EXPECT_GT(frames_for(viewer, 200ms).second, 0.05);

  own.start();
  EXPECT_TRUE(status_becomes(a.port(), "/readyz", 200, 5000ms));
  EXPECT_TRUE(status_becomes(b.port(), "/readyz", 200, 5000ms));
  conductor.send_text(R"({"type":"pause","id":4})");
  const auto st = state_at_least(conductor, 3, 3000ms);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->at("id"), 4);
  EXPECT_EQ(st->at("state").at("seq"), 3) << "the refused pause changed nothing";
  EXPECT_EQ(st->at("state").at("playing"), false);
  const auto on_b = state_at_least(viewer, st->at("state").at("seq").get<std::uint64_t>(), 3000ms);
  ASSERT_TRUE(on_b);
  EXPECT_EQ(on_b->at("state"), st->at("state"));
  EXPECT_EQ(http(b.port(), "POST", "/api/scores", sample_score(), "text/plain").status, 201u);
  EXPECT_EQ(http(b.port(), "GET", "/api/scores/" + sid).status, 200u)
      << "an acknowledged score was lost";
}

}  // namespace

namespace {

int clients_on(unsigned short port, const std::string& room) {
  const auto g = http(port, "GET", "/api/rooms/" + room);
  return g.status == 200 ? json::parse(g.body).at("clients").get<int>() : -1;
}

TEST(Presence, RoomFullHoldsAcrossInstancesAndARoomNobodyHoldsExpires) {
  if (const std::string m = PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
  const std::string uri = PgCluster::shared().create_database(fresh_db());
  TempDir d[3];
  std::vector<std::unique_ptr<ServerProcess>> s;
  for (auto& x : d)
    s.push_back(std::make_unique<ServerProcess>(
        x.path(), std::vector<std::string>{"--store", uri, "--room-expiry", "2", "--room-capacity", "8"}));
  const std::string sid =
      json::parse(http(s[0]->port(), "POST", "/api/scores", sample_score(), "text/plain").body)
          .at("id");
  auto make_room = [&] {
    return json::parse(http(s[0]->port(), "POST", "/api/rooms", json{{"score_id", sid}}.dump(),
                            "application/json")
                           .body)
        .at("id")
        .get<std::string>();
  };
  const std::string full = make_room();

  // 8 sockets (the room's capacity) over A and B: one more on C is refused with room_full
  std::vector<std::unique_ptr<WsClient>> members;
  for (int i = 0; i < 8; ++i) {
    members.push_back(std::make_unique<WsClient>(s[i % 2]->port(), "/ws/rooms/" + full));
    ASSERT_TRUE(members.back()->read_type("hello")) << i;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(2 * 1000 + 200));  // two heartbeats
  WsClient extra(s[2]->port(), "/ws/rooms/" + full);
  EXPECT_EQ(extra.wait_close(3000ms), 4101);
  members.pop_back();  // one leaves B: after a heartbeat there is room on C again
  std::this_thread::sleep_for(std::chrono::milliseconds(2 * 1000 + 200));
  EXPECT_EQ(clients_on(s[0]->port(), full) + clients_on(s[1]->port(), full), 7);
  WsClient again(s[2]->port(), "/ws/rooms/" + full);
  EXPECT_TRUE(again.read_type("hello"))
      << "closed " << again.close_code() << " refused " << again.refused_status();

  // a room with a socket on some instance lives on; one nobody holds ends after the expiry
  const std::string kept = make_room(), left = make_room();
  WsClient holder(s[2]->port(), "/ws/rooms/" + kept);
  ASSERT_TRUE(holder.read_type("hello"));
  {
    WsClient brief(s[1]->port(), "/ws/rooms/" + left);
    ASSERT_TRUE(brief.read_type("hello"));
  }
  const auto until = std::chrono::steady_clock::now() + 6s;
  while (http(s[0]->port(), "GET", "/api/rooms/" + left).status != 404 &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(100ms);
  EXPECT_EQ(http(s[0]->port(), "GET", "/api/rooms/" + left).status, 404u);
  EXPECT_EQ(http(s[1]->port(), "GET", "/api/rooms/" + kept).status, 200u);
  EXPECT_EQ(clients_on(s[2]->port(), kept), 1);
  EXPECT_TRUE(next_frame(holder)) << "the kept room streams on";
}

// HAProxy on loopback in front of three instances (a generated configuration: round robin,
// health on /readyz, WebSocket timeouts); stopped by the destructor.
class Haproxy {
 public:
  Haproxy(const std::vector<unsigned short>& backends, const std::string& dir) {
    port_ = free_port();
    const std::string cfg = dir + "/haproxy.cfg";
    std::ofstream f(cfg);
    f << "global\n  maxconn 2000\n"
         "defaults\n  mode http\n  timeout connect 500ms\n  timeout client 30s\n"
         "  timeout server 30s\n  timeout tunnel 1h\n  option redispatch\n  retries 3\n"
         "frontend fe\n  bind 127.0.0.1:"
      << port_
      << "\n  default_backend be\n"
         "backend be\n  balance roundrobin\n  option httpchk GET /readyz\n"
         "  default-server inter 200ms fall 1 rise 2\n";
    int i = 0;
    for (auto p : backends) f << "  server s" << i++ << " 127.0.0.1:" << p << " check\n";
    f.close();
    pid_ = fork();
    if (pid_ == 0) {
      const int null = ::open("/dev/null", O_RDWR);
      dup2(null, 0);
      dup2(null, 1);
      dup2(null, 2);
      execl("/usr/sbin/haproxy", "haproxy", "-db", "-f", cfg.c_str(), nullptr);
      _exit(127);
    }
    const auto until = std::chrono::steady_clock::now() + 5s;
    while (std::chrono::steady_clock::now() < until) {
      try {
        if (http(port_, "GET", "/readyz", {}, {}, {}, 1000ms).status == 200) return;
      } catch (const std::exception&) {
      }
      std::this_thread::sleep_for(50ms);
    }
    throw std::runtime_error("haproxy did not start");
  }
  ~Haproxy() {
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
  unsigned short port() const { return port_; }

 private:
  static unsigned short free_port() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    close(fd);
    return ntohs(a.sin_port);
  }
  pid_t pid_ = -1;
  unsigned short port_ = 0;
};

TEST(Failover, AViewerOfAKilledInstanceStreamsAgainThroughHaproxyAtTheRightScoreTime) {
  if (const std::string m = PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
  if (access("/usr/sbin/haproxy", X_OK) != 0) GTEST_SKIP() << "haproxy is not installed";
  const std::string uri = PgCluster::shared().create_database(fresh_db());
  TempDir d[3], cfg;
  std::vector<std::unique_ptr<ServerProcess>> s;
  std::vector<unsigned short> ports;
  for (auto& x : d) {
    s.push_back(
        std::make_unique<ServerProcess>(x.path(), std::vector<std::string>{"--store", uri}));
    ports.push_back(s.back()->port());
  }
  Haproxy lb(ports, cfg.path());
  const std::string sid =
      json::parse(http(lb.port(), "POST", "/api/scores", sample_score(), "text/plain").body)
          .at("id");
  const std::string room = json::parse(http(lb.port(), "POST", "/api/rooms",
                                            json{{"score_id", sid}}.dump(), "application/json")
                                           .body)
                               .at("id");
  std::uint64_t acknowledged_seq = 0;
  {
    WsClient conductor(lb.port(), "/ws/rooms/" + room + "?role=conductor");
    ASSERT_TRUE(conductor.read_type("hello"));
    conductor.send_text(R"({"type":"tempo","factor":0.25,"id":1})");
    conductor.send_text(R"({"type":"play","id":2})");
    for (int i = 0; i < 2; ++i) {
      const auto st = conductor.read_type("state");
      ASSERT_TRUE(st);
      acknowledged_seq = json::parse(*st).at("state").at("seq");
    }
  }
  auto viewer = std::make_unique<WsClient>(lb.port(), "/ws/rooms/" + room);
  ASSERT_TRUE(viewer->read_type("hello"));
  auto last = next_frame(*viewer);
  ASSERT_TRUE(last);
  std::size_t holder = 3;
  for (std::size_t i = 0; i < 3; ++i)
    if (clients_on(ports[i], room) == 1) holder = i;
  ASSERT_LT(holder, 3u);
  // the viewer's instance dies
  std::optional<proto::FrameView> before;
  for (const auto until = std::chrono::steady_clock::now() + 300ms;
       std::chrono::steady_clock::now() < until;)
    if (auto m = next_frame(*viewer)) last = m;
  before = decode(*last);
  const auto killed = std::chrono::steady_clock::now();
  s[holder]->stop(SIGKILL);
  viewer->wait_close(2000ms);
  // it reconnects through the balancer (as the viewer page does) to another instance
  std::optional<WsClient::Message> first;
  while (!first && std::chrono::steady_clock::now() - killed < 5s) {
    viewer = std::make_unique<WsClient>(lb.port(), "/ws/rooms/" + room);
    if (!viewer->open() || !viewer->read_type("hello", 1000ms)) continue;
    first = next_frame(*viewer, nullptr, 1000ms);
  }
  ASSERT_TRUE(first);
  const double back_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  EXPECT_LT(back_s, 2.0) << "the viewer was not streaming again within 2 s";
  const auto after = decode(*first);
  // the same room clock: score time moved by tempo x the wall time between the two frames
  const double expected =
      before->header().score_time +
      0.25 * static_cast<double>(after.header().send_time_us - before->header().send_time_us) / 1e6;
  EXPECT_NEAR(after.header().score_time, expected, 0.25 / 60.0 + 0.001);
  std::printf(
      "[ figure ] viewer streaming again %.0f ms after kill -9 of its instance; "
      "score time off by %.1f us\n",
      back_s * 1e3, std::abs(after.header().score_time - expected) * 1e6);

  // every instance killed: nothing acknowledged is lost
  for (auto& x : s) x->stop(SIGKILL);
  TempDir fresh;
  ServerProcess revived(fresh.path(), {"--store", uri});
  EXPECT_EQ(http(revived.port(), "GET", "/api/scores/" + sid).status, 200u);
  WsClient back(revived.port(), "/ws/rooms/" + room);
  const auto hello = back.read_type("hello");
  ASSERT_TRUE(hello);
  EXPECT_EQ(json::parse(*hello).at("state").at("seq"), acknowledged_seq);
  EXPECT_EQ(json::parse(*hello).at("state").at("tempo"), 0.25);
}

}  // namespace

namespace {

// A small RIFF/WAVE body (the magic bytes the music routes check; the samples are not played).
std::string tiny_wav() {
  std::string body = "RIFF";
  body += std::string("\x40\x00\x00\x00", 4) + "WAVEfmt ";
  for (int i = 0; i < 60; ++i) body += static_cast<char>(i * 7);
  return body;
}

TEST(Migrate, ASqliteStoreMovesIntoPostgresqlWithEveryRevisionOnceOnly) {
  if (const std::string m = PgCluster::missing(); !m.empty()) GTEST_SKIP() << m;
  const std::string uri = PgCluster::shared().create_database(fresh_db());
  TempDir sqlite;
  std::string id, avatar_id, avatar_glb;
  json before;
  {
    ServerProcess s(sqlite.path());
    id = json::parse(http(s.port(), "POST", "/api/scores", sample_score(), "text/plain").body)
             .at("id");
    ASSERT_EQ(
        http(s.port(), "PUT", "/api/scores/" + id, sample_score() + "# two\n", "text/plain").status,
        200u);
    before = json::parse(http(s.port(), "GET", "/api/scores/" + id + "?revision=1").body);
    ASSERT_EQ(http(s.port(), "PUT", "/api/scores/" + id + "/music", tiny_wav(), "audio/wav").status,
              201u);
    const auto rig = engine::avatar::write_rig_glb(
        test_support::make_odd_rig(test_support::Naming::mixamo));
    const auto up = http(s.port(), "POST", "/api/avatars?name=moved",
                         std::string(rig.begin(), rig.end()), "model/gltf-binary");
    ASSERT_EQ(up.status, 201u) << up.body;
    avatar_id = json::parse(up.body).at("id");
    avatar_glb = http(s.port(), "GET", "/api/avatars/" + avatar_id).body;
    s.stop(SIGTERM);
  }
  const std::string cmd = std::string(ARABESQUE_BIN) + " migrate --data " + sqlite.path() +
                          " --store '" + uri + "' 2>" + sqlite.path() + "/migrate.log";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "a second run leaves what is there";
  std::ifstream log(sqlite.path() + "/migrate.log");
  const std::string said((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(said.find("already there"), std::string::npos) << said;

  TempDir other;
  ServerProcess pg(other.path(), {"--store", uri});
  const auto list = json::parse(http(pg.port(), "GET", "/api/scores").body).at("scores");
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].at("revision"), 2);
  EXPECT_EQ(json::parse(http(pg.port(), "GET", "/api/scores/" + id + "?revision=1").body), before);
  EXPECT_EQ(json::parse(http(pg.port(), "GET", "/api/scores/" + id).body).at("text"),
            sample_score() + "# two\n");
  // the recording came along (the second run found it there and copied none)
  EXPECT_NE(said.find("0 recording(s) copied"), std::string::npos) << said;
  const auto music = http(pg.port(), "GET", "/api/scores/" + id + "/music");
  EXPECT_EQ(music.status, 200u);
  EXPECT_EQ(music.body, tiny_wav());
  // and the avatar, once
  EXPECT_NE(said.find("0 avatar(s) copied"), std::string::npos) << said;
  const auto avatar = http(pg.port(), "GET", "/api/avatars/" + avatar_id);
  EXPECT_EQ(avatar.status, 200u);
  EXPECT_EQ(avatar.body, avatar_glb);
  const auto avatars = json::parse(http(pg.port(), "GET", "/api/avatars").body).at("avatars");
  ASSERT_EQ(avatars.size(), 1u);
  EXPECT_EQ(avatars[0].at("name"), "moved");
  EXPECT_NE(std::system((std::string(ARABESQUE_BIN) + " migrate --data x 2>/dev/null").c_str()), 0);
}

}  // namespace
