// A room state as stored in its row (server/rooms/shared.hpp): exact round trips, and text that
// is not a state refused.
#include <gtest/gtest.h>

#include <stdexcept>

#include "server/rooms/shared.hpp"

namespace server::rooms {
namespace {

TEST(StateCodec, RoundTripsExactly) {
  proto::RoomState s;
  s.seq = 12345678901234ull;
  s.at_us = 1718000000123456ull;
  s.playing = true;
  s.time = 0.1 + 0.2;  // not a short decimal
  s.tempo = 0.7500000000000001;
  s.loop = proto::LoopRange{2, 3};
  s.effort.weight = -1.0 / 3.0;
  s.effort.space = 0.25;
  s.dancers = {"A", "\xc3\x9c \"q\""};
  s.music_aloud = proto::Aloud::none;
  const proto::RoomState back = state_from_json(state_to_json(s));
  EXPECT_EQ(back.seq, s.seq);
  EXPECT_EQ(back.at_us, s.at_us);
  EXPECT_EQ(back.playing, s.playing);
  EXPECT_EQ(back.time, s.time);
  EXPECT_EQ(back.tempo, s.tempo);
  EXPECT_EQ(back.loop, s.loop);
  EXPECT_EQ(back.effort, s.effort);
  EXPECT_EQ(back.dancers, s.dancers);
  EXPECT_EQ(back.music_aloud, proto::Aloud::none);
  s.music_aloud = proto::Aloud::all;
  EXPECT_EQ(state_from_json(state_to_json(s)).music_aloud, proto::Aloud::all);
  const proto::RoomState empty = state_from_json(state_to_json(proto::RoomState{}));
  EXPECT_FALSE(empty.loop);
  EXPECT_FALSE(empty.effort.time);
}

TEST(StateCodec, ARowWrittenBeforeMusicAloudReadsAsTheDefault) {
  const auto s = state_from_json(R"({"seq":3,"at_us":5,"playing":false,"time":1.5,"tempo":1,
      "dancers":["A"],"loop":null,"effort":{}})");
  EXPECT_EQ(s.seq, 3u);
  EXPECT_EQ(s.music_aloud, proto::Aloud::conductor);
}

TEST(StateCodec, RefusesWhatIsNotAState) {
  for (const char* bad : {"", "{", "[]", R"({"seq":1})", R"({"seq":"x","at_us":0,"playing":true,
      "time":0,"tempo":1,"dancers":[],"loop":null,"effort":{}})",
                          R"({"seq":1,"at_us":0,"playing":true,"time":0,"tempo":1,"dancers":[],
      "loop":null,"effort":{},"music_aloud":"loud"})",
                          R"({"seq":1,"at_us":0,"playing":true,"time":0,"tempo":1,"dancers":[],
      "loop":null,"effort":{},"music_aloud":2})"})
    EXPECT_THROW(state_from_json(bad), std::runtime_error) << bad;
}

}  // namespace
}  // namespace server::rooms
