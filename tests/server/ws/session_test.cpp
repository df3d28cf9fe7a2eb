// Room WebSockets of the real `arabesque serve` (server/ws/session.hpp, server/rooms/room.hpp):
// the hello, frames at the tick rate that decode to Motion::sample, control from the conductor
// reaching every viewer within a tick, and bad peers.
#include "server/ws/session.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"
#include "server/scores/compiled.hpp"
#include "tests/server/support/harness.hpp"

namespace {

using json = nlohmann::json;
using namespace test_server;
using namespace std::chrono_literals;

class Ws : public ::testing::Test {
 protected:
  TempDir data;
  std::unique_ptr<ServerProcess> server;
  void SetUp() override { server = std::make_unique<ServerProcess>(data.path()); }
};

TEST_F(Ws, HelloThenFramesAtTheTickRate) {
  const Room r = make_room(server->port(), 50);
  WsClient c(server->port(), "/ws/rooms/" + r.room);
  ASSERT_TRUE(c.open());
  auto first = c.read();
  ASSERT_TRUE(first && first->text);
  const auto hello = json::parse(first->data);
  EXPECT_EQ(hello.at("type"), "hello");
  EXPECT_EQ(hello.at("protocol"), 1);
  EXPECT_EQ(hello.at("room"), r.room);
  EXPECT_EQ(hello.at("role"), "viewer");
  EXPECT_EQ(hello.at("tick_rate"), 50.0);
  EXPECT_EQ(hello.at("score").at("id"), r.score);
  EXPECT_EQ(hello.at("skeleton").at("joints").size(), 51u);
  EXPECT_EQ(hello.at("skeleton").at("joints")[0].at("name"), "hips");
  EXPECT_EQ(hello.at("dancers").size(), 2u);
  EXPECT_EQ(hello.at("timeline").at("bars").size(), 4u);
  EXPECT_EQ(hello.at("state").at("playing"), false);

  const auto start = std::chrono::steady_clock::now();
  std::optional<std::uint32_t> prev;
  int frames = 0;
  while (std::chrono::steady_clock::now() - start < 1000ms) {
    auto m = next_frame(c);
    ASSERT_TRUE(m);
    const auto f = decode(*m);
    EXPECT_EQ(f.dancer_count(), 2u);
    if (prev) {
      EXPECT_EQ(f.header().frame_index, *prev + 1) << "a fast reader misses nothing";
    }
    if (!prev) {
      EXPECT_TRUE(f.header().flags & proto::kFlagDiscontinuity) << "first frame";
    }
    prev = f.header().frame_index;
    ++frames;
  }
  EXPECT_GE(frames, 40);
  EXPECT_LE(frames, 56);
}

TEST_F(Ws, FramesDecodeToMotionSampleWithinTheQuantization) {
  const Room r = make_room(server->port(), 60);
  const auto compiled = server::scores::compile(sample_score(), "x.bmn").compiled;
  ASSERT_TRUE(compiled);
  WsClient c(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(c.read_type("hello"));
  c.send_text(R"({"type":"play"})");
  std::vector<glm::quat> local(51);
  double worst = 0;
  int checked = 0;
  for (int i = 0; i < 40; ++i) {
    auto m = next_frame(c);
    ASSERT_TRUE(m);
    const auto f = decode(*m);
    for (std::size_t d = 0; d < f.dancer_count(); ++d) {
      glm::vec3 root;
      compiled->motion.sample(f.dancer_index(d), f.header().score_time, {}, local, root);
      const auto fr = f.root(d);
      EXPECT_FLOAT_EQ(fr[0], root.x);
      EXPECT_FLOAT_EQ(fr[1], root.y);
      EXPECT_FLOAT_EQ(fr[2], root.z);
      for (std::size_t j = 0; j < 51; ++j) {
        const proto::Quat want{local[j].x, local[j].y, local[j].z, local[j].w};
        worst = std::max(worst, proto::rotation_angle_deg(f.rotation(d, j), want));
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 80);
  EXPECT_LE(worst, proto::kMaxQuatErrorDeg);
}

TEST_F(Ws, APausedKeyPoseEqualsThePosesJson) {
  const Room r = make_room(server->port(), 60);
  const auto poses =
      json::parse(http(server->port(), "GET", "/api/scores/" + r.score + "/poses").body);
  WsClient c(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(c.read_type("hello"));
  // the second key frame of the pose JSON
  const auto& key = poses.at("frames")[1];
  c.send_text(json{{"type", "seek"}, {"time", key.at("time")}}.dump());
  ASSERT_TRUE(c.read_type("state"));
  auto m = next_frame(c);
  ASSERT_TRUE(m);
  const auto f = decode(*m);
  EXPECT_DOUBLE_EQ(f.header().score_time, key.at("time").get<double>());
  const auto& joints = poses.at("skeleton");
  for (const auto& [dancer, pose] : key.at("dancers").items()) {
    const std::size_t d = dancer == "A" ? 0 : 1;
    for (std::size_t j = 0; j < joints.size(); ++j) {
      const auto q = pose.at("joints").at(joints[j].at("name").get<std::string>()).at("q");
      const proto::Quat want{q[0].get<float>(), q[1].get<float>(), q[2].get<float>(),
                             q[3].get<float>()};
      // the pose JSON rounds to 6 decimals: allow 1e-4 degrees more
      EXPECT_LE(proto::rotation_angle_deg(f.rotation(d, j), want), proto::kMaxQuatErrorDeg + 1e-4)
          << dancer << " " << joints[j].at("name");
    }
  }
}

TEST_F(Ws, ControlReachesEveryViewerWithinOneTick) {
  const Room r = make_room(server->port(), 30);
  WsClient conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  WsClient v1(server->port(), "/ws/rooms/" + r.room);
  WsClient v2(server->port(), "/ws/rooms/" + r.room + "?role=viewer");
  for (auto* c : {&conductor, &v1, &v2}) ASSERT_TRUE(c->read_type("hello"));

  struct Step {
    std::string message;
    std::function<void(const json& state, const proto::FrameView& f)> check;
  };
  const std::vector<Step> steps = {
      {R"({"type":"seek","time":1.25,"id":7})",
       [](const json& s, const proto::FrameView& f) {
         EXPECT_DOUBLE_EQ(s.at("time").get<double>(), 1.25);
         EXPECT_DOUBLE_EQ(f.header().score_time, 1.25);
         EXPECT_TRUE(f.header().flags & proto::kFlagDiscontinuity);
         EXPECT_FALSE(f.header().flags & proto::kFlagPlaying);
       }},
      {R"({"type":"seek","bar":3,"count":2,"id":8})",
       [](const json& s, const proto::FrameView& f) {
         EXPECT_DOUBLE_EQ(s.at("time").get<double>(), 3.5);
         EXPECT_DOUBLE_EQ(f.header().score_time, 3.5);
       }},
      {R"({"type":"tempo","factor":0.5,"id":"t"})",
       [](const json& s, const proto::FrameView&) { EXPECT_EQ(s.at("tempo"), 0.5); }},
      {R"({"type":"loop","from_bar":2,"to_bar":2,"id":9})",
       [](const json& s, const proto::FrameView& f) {
         EXPECT_EQ(s.at("loop").at("from_bar"), 2);
         EXPECT_GE(f.header().score_time, 1.5);
         EXPECT_LT(f.header().score_time, 3.0);
       }},
      {R"({"type":"play","id":10})",
       [](const json& s, const proto::FrameView& f) {
         EXPECT_EQ(s.at("playing"), true);
         EXPECT_TRUE(f.header().flags & proto::kFlagPlaying);
       }},
      {R"({"type":"choose","ids":["B"],"id":11})",
       [](const json& s, const proto::FrameView& f) {
         EXPECT_EQ(s.at("dancers"), json::array({"B"}));
         ASSERT_EQ(f.dancer_count(), 1u);
         EXPECT_EQ(f.dancer_index(0), 1);
       }},
      {R"({"type":"effort","weight":1,"id":12})",
       [](const json& s, const proto::FrameView&) {
         EXPECT_EQ(s.at("effort").at("weight"), 1.0);
         EXPECT_TRUE(s.at("effort").at("time").is_null());
       }},
  };
  std::uint64_t last_seq = 0;
  for (const auto& step : steps) {
    SCOPED_TRACE(step.message);
    conductor.send_text(step.message);
    const auto sent_id = json::parse(step.message).at("id");
    std::optional<std::uint32_t> frame_index;
    for (auto* c : {&conductor, &v1, &v2}) {
      auto st = c->read_type("state");
      ASSERT_TRUE(st);
      const auto j = json::parse(*st);
      if (c == &conductor)
        EXPECT_EQ(j.at("id"), sent_id);
      else
        EXPECT_FALSE(j.contains("id")) << "only the sender's copy carries the id";
      const auto seq = j.at("state").at("seq").get<std::uint64_t>();
      EXPECT_GT(seq, last_seq);
      // the very next frame already shows the change: within one tick
      auto m = next_frame(*c);
      ASSERT_TRUE(m);
      const auto f = decode(*m);
      step.check(j.at("state"), f);
      if (c != &conductor && frame_index) {
        // every socket gets the same frame index per tick (allow one tick of read skew)
        EXPECT_LE(std::abs(static_cast<long>(f.header().frame_index) - long(*frame_index)), 1);
      }
      frame_index = f.header().frame_index;
    }
    last_seq = json::parse(*std::optional<std::string>(step.message)).contains("id") ? last_seq + 1
                                                                                     : last_seq;
  }
}

// With several I/O shards (server/io_pool.hpp) rooms are spread over them and each room's
// sockets are moved to its shard: every socket of a room gets the same bytes for a frame index,
// with no index skipped for a reader that keeps up, in every room; and rooms on different
// shards tick at different phases of the period.
TEST(WsShards, EveryRoomOnEveryShardStreamsOneFramePerTickToAllItsSockets) {
  TempDir data;
  ServerProcess server(data.path(), {"--threads", "3"});
  constexpr int kRooms = 3, kSockets = 4, kFrames = 15;
  std::vector<Room> rooms;
  std::vector<std::vector<std::unique_ptr<WsClient>>> clients(kRooms);
  for (int r = 0; r < kRooms; ++r) {
    rooms.push_back(make_room(server.port(), 60));
    for (int c = 0; c < kSockets; ++c) {
      clients[r].push_back(std::make_unique<WsClient>(server.port(), "/ws/rooms/" + rooms[r].room));
      ASSERT_TRUE(clients[r].back()->read_type("hello"));
    }
  }
  std::vector<double> phase_us(kRooms);
  for (int r = 0; r < kRooms; ++r) {
    SCOPED_TRACE(rooms[r].room);
    // frame index -> bytes, from the first socket; the others must agree byte for byte
    std::map<std::uint32_t, std::string> seen;
    std::vector<std::uint64_t> sends;
    for (int c = 0; c < kSockets; ++c) {
      std::optional<std::uint32_t> prev;
      for (int i = 0; i < kFrames; ++i) {
        auto m = next_frame(*clients[r][c]);
        ASSERT_TRUE(m);
        const auto f = decode(*m);
        if (prev) {
          EXPECT_EQ(f.header().frame_index, *prev + 1);
        }
        prev = f.header().frame_index;
        // a socket's first frame carries the discontinuity bit for that socket alone
        std::string bytes = m->data;
        if (i == 0) {
          EXPECT_TRUE(f.header().flags & proto::kFlagDiscontinuity);
          bytes[2] = static_cast<char>(bytes[2] & ~proto::kFlagDiscontinuity);
        }
        if (c == 0) {
          seen[f.header().frame_index] = bytes;
          sends.push_back(f.header().send_time_us);
        } else if (auto it = seen.find(f.header().frame_index); it != seen.end()) {
          EXPECT_EQ(it->second, bytes) << "frame " << f.header().frame_index;
        }
      }
    }
    // the room's phase: the median of its send times modulo the period
    std::vector<double> mods;
    for (auto t : sends) mods.push_back(std::fmod(static_cast<double>(t), 1e6 / 60.0));
    std::sort(mods.begin(), mods.end());
    phase_us[r] = mods[mods.size() / 2];
  }
  // rooms 0, 1, 2 went to shards 0, 1, 2 (round robin), a third of a period apart; the send
  // time is taken on another clock than the tick grid, so only the spread is checked
  const double period = 1e6 / 60.0;
  auto circular = [&](double a, double b) {
    const double d = std::fabs(a - b);
    return std::min(d, period - d);
  };
  // Under a sanitizer (ARABESQUE_SANITIZED, set by make test-asan and test-tsan) a tick runs
  // several times slower and the phases smear: the spread is a timing property of the plain
  // build, the bytes and indices above hold everywhere.
  if (std::getenv("ARABESQUE_SANITIZED")) return;
  EXPECT_GT(circular(phase_us[0], phase_us[1]), period / 6);
  EXPECT_GT(circular(phase_us[1], phase_us[2]), period / 6);
  EXPECT_GT(circular(phase_us[0], phase_us[2]), period / 6);
}

TEST_F(Ws, AViewerCannotControlAndBadControlGetsErrors) {
  const Room r = make_room(server->port());
  WsClient viewer(server->port(), "/ws/rooms/" + r.room);
  ASSERT_TRUE(viewer.read_type("hello"));
  viewer.send_text(R"({"type":"play","id":3})");
  auto e = viewer.read_type("error");
  ASSERT_TRUE(e);
  auto j = json::parse(*e);
  EXPECT_EQ(j.at("code"), 4005);
  EXPECT_EQ(j.at("error"), "not_conductor");
  EXPECT_EQ(j.at("id"), 3);
  // the room did not start playing
  auto m = next_frame(viewer);
  ASSERT_TRUE(m);
  EXPECT_FALSE(decode(*m).header().flags & proto::kFlagPlaying);

  WsClient conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(conductor.read_type("hello"));
  const std::vector<std::pair<std::string, int>> bad = {
      {"not json", 4000},
      {R"({"type":"jump"})", 4001},
      {R"({"type":"play","x":1})", 4002},
      {R"({"type":"tempo","factor":"fast"})", 4003},
      {R"({"type":"tempo","factor":2})", 4004},
      {R"({"type":"seek","bar":99})", 4004},
      {R"({"type":"choose","ids":["Z"]})", 4007},
  };
  for (const auto& [text, code] : bad) {
    conductor.send_text(text);
    auto err = conductor.read_type("error");
    ASSERT_TRUE(err) << text;
    EXPECT_EQ(json::parse(*err).at("code"), code) << text;
  }
  EXPECT_TRUE(conductor.open()) << "errors do not close the connection";
}

// Which tablets play the music aloud by default (proto/README.md, `music_aloud`): set when the
// room is made, changed by the conductor only, carried in the hello, every state and the room's
// REST resource, and refused clearly when it is not one of the three.
TEST_F(Ws, TheRoomsMusicAloudSettingRoundTripsAndIsValidated) {
  const Room plain = make_room(server->port());
  const auto post = [&](const json& body) {
    return http(server->port(), "POST", "/api/rooms", body.dump(), "application/json");
  };
  const auto aloud_of = [&](const std::string& room) {
    const auto g = http(server->port(), "GET", "/api/rooms/" + room);
    EXPECT_EQ(g.status, 200u) << g.body;
    return json::parse(g.body).at("music_aloud").get<std::string>();
  };
  EXPECT_EQ(aloud_of(plain.room), "conductor") << "the default";
  for (const json& bad : {json("loud"), json("All"), json(""), json(1), json(nullptr),
                          json::array({"all"})}) {
    const auto r = post({{"score_id", plain.score}, {"music_aloud", bad}});
    EXPECT_EQ(r.status, 400u) << bad.dump();
    EXPECT_NE(r.body.find("music_aloud must be"), std::string::npos) << r.body;
  }
  const auto made = post({{"score_id", plain.score}, {"music_aloud", "all"}});
  ASSERT_EQ(made.status, 201u) << made.body;
  EXPECT_EQ(json::parse(made.body).at("music_aloud"), "all");
  const std::string id = json::parse(made.body).at("id");
  EXPECT_EQ(aloud_of(id), "all");

  WsClient viewer(server->port(), "/ws/rooms/" + id);
  const auto hello = viewer.read_type("hello");
  ASSERT_TRUE(hello);
  EXPECT_EQ(json::parse(*hello).at("state").at("music_aloud"), "all");
  viewer.send_text(R"({"type":"music_aloud","tablets":"none","id":1})");
  const auto refused = viewer.read_type("error");
  ASSERT_TRUE(refused);
  EXPECT_EQ(json::parse(*refused).at("code"), 4005);

  WsClient conductor(server->port(), "/ws/rooms/" + id + "?role=conductor");
  ASSERT_TRUE(conductor.read_type("hello"));
  const std::vector<std::pair<std::string, int>> bad = {
      {R"({"type":"music_aloud"})", 4000},
      {R"({"type":"music_aloud","tablets":"all","x":1})", 4002},
      {R"({"type":"music_aloud","tablets":2})", 4003},
      {R"({"type":"music_aloud","tablets":"viewers"})", 4004},
  };
  for (const auto& [text, code] : bad) {
    conductor.send_text(text);
    const auto err = conductor.read_type("error");
    ASSERT_TRUE(err) << text;
    EXPECT_EQ(json::parse(*err).at("code"), code) << text;
  }
  EXPECT_EQ(aloud_of(id), "all") << "nothing changed";

  conductor.send_text(R"({"type":"music_aloud","tablets":"none","id":"m"})");
  const auto reply = conductor.read_type("state");
  ASSERT_TRUE(reply);
  EXPECT_EQ(json::parse(*reply).at("id"), "m");
  EXPECT_EQ(json::parse(*reply).at("state").at("music_aloud"), "none");
  const auto seen = viewer.read_type("state");
  ASSERT_TRUE(seen);
  EXPECT_EQ(json::parse(*seen).at("state").at("music_aloud"), "none");
  EXPECT_EQ(aloud_of(id), "none");
  // a later change of something else keeps it
  conductor.send_text(R"({"type":"tempo","factor":0.75})");
  const auto later = conductor.read_type("state");
  ASSERT_TRUE(later);
  EXPECT_EQ(json::parse(*later).at("state").at("music_aloud"), "none");
  WsClient late(server->port(), "/ws/rooms/" + id);
  const auto hello2 = late.read_type("hello");
  ASSERT_TRUE(hello2);
  EXPECT_EQ(json::parse(*hello2).at("state").at("music_aloud"), "none");
}

TEST_F(Ws, BadPeersGetTheirCloseCodesWhileAnotherRoomStreams) {
  const Room quiet = make_room(server->port(), 60);
  const Room busy = make_room(server->port(), 60);
  WsClient watcher(server->port(), "/ws/rooms/" + quiet.room);
  ASSERT_TRUE(watcher.read_type("hello"));

  const std::vector<std::pair<std::function<void(WsClient&)>, int>> cases = {
      {[](WsClient& c) { c.send_text(std::string(proto::kMaxControlBytes + 1, ' ')); }, 1009},
      {[](WsClient& c) { c.send_text("{\"type\":\"play\",\"id\":\"\xff\xfe\"}"); }, 1007},
      {[](WsClient& c) { c.send_binary("\xa5\x01"); }, 1008},
  };
  for (const auto& [act, code] : cases) {
    WsClient c(server->port(), "/ws/rooms/" + busy.room + "?role=conductor");
    ASSERT_TRUE(c.read_type("hello"));
    act(c);
    EXPECT_EQ(c.wait_close(3000ms), code);
  }
  // the other room kept streaming, frame after frame
  std::optional<std::uint32_t> prev;
  for (int i = 0; i < 10; ++i) {
    auto m = next_frame(watcher);
    ASSERT_TRUE(m);
    const auto f = decode(*m);
    if (prev) {
      EXPECT_GT(f.header().frame_index, *prev);
    }
    prev = f.header().frame_index;
  }
}

// The session reads a message in parts of kReadPart bytes (server/ws/session.hpp): a control
// message many parts long, its JSON spread over the parts, arrives whole and acts once; and one
// of exactly kMaxControlBytes is still accepted (the next byte closes 1009, above).
TEST_F(Ws, AControlMessageOfManyReadPartsArrivesWhole) {
  const Room r = make_room(server->port(), 30);
  WsClient conductor(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(conductor.read_type("hello"));
  for (const std::size_t size : {server::ws::kReadPart + 1, 10 * server::ws::kReadPart + 7,
                                 proto::kMaxControlBytes}) {
    const std::string body = R"("type":"seek","time":2.5,"id":")" + std::to_string(size) + "\"";
    std::string text = "{" + std::string((size - body.size() - 2) / 2, ' ') + body;
    text += std::string(size - text.size() - 1, ' ') + "}";
    ASSERT_EQ(text.size(), size);
    conductor.send_text(text);
    const auto state = conductor.read_type("state");
    ASSERT_TRUE(state) << size << " bytes";
    const json j = json::parse(*state);
    EXPECT_EQ(j.at("id"), std::to_string(size));
    EXPECT_DOUBLE_EQ(j.at("state").at("time").get<double>(), 2.5);
  }
}

TEST_F(Ws, ControlMessagesAreRateLimitedWithOneReplyEach) {
  const Room r = make_room(server->port());
  WsClient c(server->port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(c.read_type("hello"));
  for (int i = 0; i < 30; ++i) c.send_text(json{{"type", "pause"}, {"id", i}}.dump());
  int states = 0, limited = 0;
  while (states + limited < 30) {
    auto m = c.read(2000ms);
    ASSERT_TRUE(m);
    if (!m->text) continue;
    const auto j = json::parse(m->data);
    if (j.at("type") == "state") ++states;
    if (j.at("type") == "error" && j.at("code") == 4006) ++limited;
  }
  EXPECT_GE(states, 20);
  EXPECT_GE(limited, 1);
  EXPECT_TRUE(c.open());
}

TEST_F(Ws, UnknownRoomsAndRolesAreRefused) {
  WsClient none(server->port(), "/ws/rooms/r-none");
  EXPECT_FALSE(none.open());
  EXPECT_EQ(none.refused_status(), 404u);
  const Room r = make_room(server->port());
  WsClient bad(server->port(), "/ws/rooms/" + r.room + "?role=king");
  EXPECT_EQ(bad.refused_status(), 400u);
  WsClient evil(server->port(), "/ws/rooms/" + r.room, {{"Origin", "http://evil.example"}});
  EXPECT_EQ(evil.refused_status(), 403u);
}

TEST_F(Ws, DeletingTheRoomClosesItsSocketsWith4100) {
  const Room r = make_room(server->port());
  WsClient c(server->port(), "/ws/rooms/" + r.room);
  ASSERT_TRUE(c.read_type("hello"));
  EXPECT_EQ(http(server->port(), "DELETE", "/api/scores/" + r.score).status, 204u);
  EXPECT_EQ(c.wait_close(3000ms), 4100);
}

// --room-capacity: a room admits that many sockets, conductors included; one more is closed
// with 4101 room_full, and a place that frees up is taken again. The room's JSON says it.
TEST(WsCapacity, ARoomAdmitsItsCapacityAndClosesTheNextWith4101) {
  TempDir data;
  ServerProcess s(data.path(), {"--room-capacity", "3"});
  const Room r = make_room(s.port());
  EXPECT_EQ(json::parse(http(s.port(), "GET", "/api/rooms/" + r.room).body).at("capacity"), 3);
  std::vector<std::unique_ptr<WsClient>> members;
  members.push_back(std::make_unique<WsClient>(s.port(), "/ws/rooms/" + r.room + "?role=conductor"));
  for (int i = 0; i < 2; ++i)
    members.push_back(std::make_unique<WsClient>(s.port(), "/ws/rooms/" + r.room));
  for (auto& m : members) ASSERT_TRUE(m->read_type("hello"));
  WsClient extra(s.port(), "/ws/rooms/" + r.room);
  EXPECT_EQ(extra.wait_close(3000ms), 4101);
  members.pop_back();
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (json::parse(http(s.port(), "GET", "/api/rooms/" + r.room).body).at("clients") != 2 &&
         std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(20ms);
  WsClient again(s.port(), "/ws/rooms/" + r.room);
  EXPECT_TRUE(again.read_type("hello")) << "closed " << again.close_code();
}

// A slow reader gets fewer frames, the server's queue stays bounded, and a reader that stops
// for longer than the write stall limit is closed with 4103.
TEST(WsSlow, ASlowReaderIsBoundedAndAStalledOneClosedTooSlow) {
  TempDir data;
  ServerProcess s(data.path());
  const Room r = make_room(s.port(), 120);
  WsClient fast(s.port(), "/ws/rooms/" + r.room + "?role=conductor");
  ASSERT_TRUE(fast.read_type("hello"));
  fast.send_text(R"({"type":"play"})");
  WsClient slow(s.port(), "/ws/rooms/" + r.room, {}, 4096);
  ASSERT_TRUE(slow.read_type("hello"));
  const long rss_before = s.rss_kib();

  // read one frame every 50 ms for 2 s: far slower than 120 Hz
  std::optional<std::uint32_t> first, last, fast_first, fast_last;
  int got = 0;
  const auto start = std::chrono::steady_clock::now();
  std::thread fast_reader([&] {  // the fast reader keeps up meanwhile
    while (std::chrono::steady_clock::now() - start < 2s) {
      auto fm = next_frame(fast);
      if (!fm) break;
      const auto ff = proto::decode_frame(
          {reinterpret_cast<const std::uint8_t*>(fm->data.data()), fm->data.size()}, 51);
      if (!ff) break;
      if (!fast_first) fast_first = ff.frame.header().frame_index;
      fast_last = ff.frame.header().frame_index;
    }
  });
  while (std::chrono::steady_clock::now() - start < 2s) {
    std::this_thread::sleep_for(50ms);
    auto m = next_frame(slow);
    ASSERT_TRUE(m);
    const auto f = decode(*m);
    if (!first) first = f.header().frame_index;
    last = f.header().frame_index;
    ++got;
    // the fast reader keeps up meanwhile
  }
  fast_reader.join();
  ASSERT_TRUE(first && last);
  ASSERT_TRUE(fast_first && fast_last);
  const int ticks = static_cast<int>(*fast_last - *fast_first);
  // the room ticks at 120 Hz; a loaded machine may tick late, so only the ratio is asserted:
  // the slow reader (one read per 50 ms, at most 40 reads) got far fewer frames than were sent
  EXPECT_GT(ticks, 80) << "the room kept ticking while a reader was slow";
  EXPECT_LT(got, ticks / 2) << "the slow reader got fewer frames";
  const auto metrics = http(s.port(), "GET", "/metrics").body;
  auto value = [&](const std::string& name) {
    const auto at = metrics.find("\n" + name + " ");
    return at == std::string::npos ? -1.0 : std::stod(metrics.substr(at + name.size() + 2));
  };
  EXPECT_GT(value("arabesque_frames_dropped_total"), 0);
  EXPECT_LT(value("arabesque_ws_queued_bytes"), 64 * 1024) << "at most a frame or two queued";
  EXPECT_LT(s.rss_kib() - rss_before, 16 * 1024) << "server memory stays bounded";

  // stop reading for longer than the stall limit: closed with 4103 (frames dropped first)
  std::this_thread::sleep_for(server::ws::kWriteStall + 1500ms);
  EXPECT_EQ(slow.wait_close(5000ms), 4103);
  const auto after = http(s.port(), "GET", "/metrics").body;
  EXPECT_NE(after.find("arabesque_ws_too_slow_total 1"), std::string::npos);
}

}  // namespace
