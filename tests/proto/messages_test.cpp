// proto/messages.hpp: hello/state/error builders and the strict control-message parser.
#include "proto/messages.hpp"

#include <fstream>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "proto/tools/examples.hpp"

namespace {

using nlohmann::json;
using proto::ErrorCode;

json read_json(const std::string& name) {
  std::ifstream f("proto/vectors/" + name);
  EXPECT_TRUE(f) << "cannot open proto/vectors/" << name;
  return json::parse(f);
}

std::string text_of(const json& v) {
  if (v.contains("text")) return v.at("text").get<std::string>();
  const std::string hex = v.at("text_hex").get<std::string>();
  std::string out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<char>(std::stoi(hex.substr(i, 2), nullptr, 16)));
  }
  return out;
}

json id_of(const proto::ClientId& id) {
  if (const auto* s = std::get_if<std::string>(&id)) return *s;
  if (const auto* i = std::get_if<std::int64_t>(&id)) return *i;
  return nullptr;
}

TEST(ControlVectors, ParserAgreesWithEveryVector) {
  const json cases = read_json("control.json");
  ASSERT_GE(cases.size(), 40u);
  std::set<int> codes;
  for (const json& c : cases) {
    SCOPED_TRACE(c.at("name").get<std::string>());
    const auto r = proto::parse_control(text_of(c));
    ASSERT_EQ(static_cast<bool>(r), c.at("valid").get<bool>()) << r.error.message;
    if (r) {
      const json canonical = json::parse(proto::control_json(*r.control));
      EXPECT_EQ(canonical, c.at("canonical"));
      // The canonical form parses to the same thing (what a client builds, the server accepts).
      const auto again = proto::parse_control(canonical.dump());
      ASSERT_TRUE(again) << again.error.message;
      EXPECT_EQ(json::parse(proto::control_json(*again.control)), canonical);
    } else {
      EXPECT_EQ(static_cast<int>(r.error.code), c.at("code").get<int>()) << r.error.message;
      EXPECT_EQ(proto::error_name(r.error.code), c.at("error").get<std::string>());
      EXPECT_EQ(id_of(r.id), c.at("id"));
      EXPECT_FALSE(r.error.message.empty());
      codes.insert(static_cast<int>(r.error.code));
    }
  }
  EXPECT_EQ(codes, (std::set<int>{4000, 4001, 4002, 4003, 4004}));
}

TEST(Control, ParsedValues) {
  auto r = proto::parse_control(R"({"type":"seek","bar":3,"count":2.5,"id":"x"})");
  ASSERT_TRUE(r);
  const auto& s = std::get<proto::Seek>(r.control->body);
  EXPECT_FALSE(s.time);
  EXPECT_EQ(s.bar, 3);
  EXPECT_EQ(s.count, 2.5);
  EXPECT_EQ(std::get<std::string>(r.control->id), "x");

  r = proto::parse_control(R"({"type":"effort","weight":-0.5,"time":null})");
  ASSERT_TRUE(r);
  const auto& e = std::get<proto::Effort>(r.control->body).effort;
  EXPECT_EQ(e.weight, -0.5);
  EXPECT_FALSE(e.time);
  EXPECT_FALSE(e.space);

  r = proto::parse_control(R"({"type":"loop","from_bar":1,"to_bar":8})");
  ASSERT_TRUE(r);
  EXPECT_EQ(std::get<proto::Loop>(r.control->body).range, (proto::LoopRange{1, 8}));
  r = proto::parse_control(R"({"type":"loop","off":true})");
  ASSERT_TRUE(r);
  EXPECT_FALSE(std::get<proto::Loop>(r.control->body).range);

  r = proto::parse_control(R"({"type":"tempo","factor":1})");
  ASSERT_TRUE(r);
  EXPECT_EQ(std::get<proto::Tempo>(r.control->body).factor, 1.0);
}

TEST(Control, ErrorsEchoAReadableId) {
  auto r = proto::parse_control(R"({"type":"tempo","factor":9,"id":42})");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error.code, ErrorCode::out_of_range);
  EXPECT_EQ(std::get<std::int64_t>(r.id), 42);
  const json reply = json::parse(proto::error_json(r.error, r.id));
  EXPECT_EQ(reply.at("type"), "error");
  EXPECT_EQ(reply.at("id"), 42);
  EXPECT_EQ(reply.at("code"), 4004);
  EXPECT_EQ(reply.at("error"), "out_of_range");
  EXPECT_NE(reply.at("message").get<std::string>().find("factor"), std::string::npos);
  // No id: none in the reply.
  EXPECT_FALSE(json::parse(proto::error_json(r.error)).contains("id"));
}

TEST(Control, HostileInputNeverEscapes) {
  proto::examples::Rng rng{21};
  const std::string seeds[] = {R"({"type":"seek","bar":3,"count":2.5,"id":"x"})",
                               R"({"type":"choose","ids":["A","B"]})",
                               R"({"type":"effort","weight":-1,"time":0.25,"space":1})"};
  int parsed = 0;
  for (int i = 0; i < 30000; ++i) {
    std::string t = seeds[rng.next() % 3];
    const int edits = 1 + static_cast<int>(rng.next() % 4);
    for (int k = 0; k < edits; ++k) {
      const std::size_t at = rng.next() % (t.size() + 1);
      switch (rng.next() % 3) {
        case 0:
          t.insert(t.begin() + static_cast<long>(at), static_cast<char>(rng.next()));
          break;
        case 1:
          if (at < t.size()) t.erase(at, 1);
          break;
        default:
          if (at < t.size()) t[at] = "{}[]\",:0e-.9ntf\\ \xc3"[rng.next() % 19];
          break;
      }
    }
    const auto r = proto::parse_control(t);
    if (r) {
      ++parsed;
      // Whatever was accepted re-serializes and re-parses.
      ASSERT_TRUE(proto::parse_control(proto::control_json(*r.control))) << t;
    } else {
      const int c = static_cast<int>(r.error.code);
      ASSERT_TRUE(c >= 4000 && c <= 4004) << t << " -> " << c;
    }
  }
  EXPECT_GT(parsed, 100);
}

TEST(Control, SizeLimit) {
  const std::string pad(proto::kMaxControlBytes - std::string(R"({"type":"play"})").size(), ' ');
  EXPECT_TRUE(proto::parse_control(R"({"type":"play"})" + pad));
  EXPECT_FALSE(proto::parse_control(R"({"type":"play"})" + pad + " "));
}

TEST(Control, CheckAgainstTheRoom) {
  const proto::Hello h = proto::examples::hello();  // 4 bars of 3 counts, 6 s, dancers A, B
  auto check = [&](const char* text) -> std::optional<ErrorCode> {
    const auto r = proto::parse_control(text);
    EXPECT_TRUE(r) << text;
    const auto e = proto::check_control(*r.control, h.bars, h.duration, h.dancers);
    return e ? std::optional(e->code) : std::nullopt;
  };
  EXPECT_EQ(check(R"({"type":"seek","time":6})"), std::nullopt);
  EXPECT_EQ(check(R"({"type":"seek","time":6.001})"), ErrorCode::out_of_range);
  EXPECT_EQ(check(R"({"type":"seek","bar":4,"count":3.99})"), std::nullopt);
  EXPECT_EQ(check(R"({"type":"seek","bar":4,"count":4})"), ErrorCode::out_of_range);
  EXPECT_EQ(check(R"({"type":"seek","bar":5})"), ErrorCode::out_of_range);
  EXPECT_EQ(check(R"({"type":"loop","from_bar":1,"to_bar":4})"), std::nullopt);
  EXPECT_EQ(check(R"({"type":"loop","from_bar":1,"to_bar":5})"), ErrorCode::out_of_range);
  EXPECT_EQ(check(R"({"type":"choose","ids":["B","A"]})"), std::nullopt);
  EXPECT_EQ(check(R"({"type":"choose","ids":["C"]})"), ErrorCode::unknown_dancer);
  EXPECT_EQ(check(R"({"type":"play"})"), std::nullopt);
}

TEST(Messages, HelloStateAndErrorMatchTheVectors) {
  const proto::Hello h = proto::examples::hello();
  EXPECT_EQ(json::parse(proto::hello_json(h)), read_json("hello.json"));
  EXPECT_EQ(json::parse(proto::state_json(h.state, std::string("c-1"))), read_json("state.json"));
  EXPECT_EQ(json::parse(proto::error_json({ErrorCode::not_conductor, "only the conductor can seek"},
                                          std::int64_t{7})),
            read_json("error.json"));
}

TEST(Messages, HelloShape) {
  const json j = json::parse(proto::hello_json(proto::examples::hello()));
  EXPECT_EQ(j.at("type"), "hello");
  EXPECT_EQ(j.at("protocol"), 1);
  const json& joints = j.at("skeleton").at("joints");
  ASSERT_EQ(joints.size(), 51u);
  EXPECT_EQ(joints.at(0).at("name"), "hips");
  EXPECT_TRUE(joints.at(0).at("parent").is_null());
  for (std::size_t i = 1; i < joints.size(); ++i) {
    EXPECT_LT(joints.at(i).at("parent").get<int>(), static_cast<int>(i));  // parents first
  }
  EXPECT_EQ(joints.at(50).at("name"), "rightLittleDistal");
  EXPECT_EQ(j.at("timeline").at("key_times").at("A").size(), 5u);
  EXPECT_TRUE(j.at("state").at("effort").at("time").is_null());
  // An empty avatar URL is written as null.
  proto::Hello h = proto::examples::hello();
  h.avatar_url.clear();
  EXPECT_TRUE(json::parse(proto::hello_json(h)).at("avatar_url").is_null());
}

TEST(Messages, StateWithoutReplyIdAndWithoutLoop) {
  proto::RoomState s;
  s.dancers = {"A"};
  const json j = json::parse(proto::state_json(s));
  EXPECT_FALSE(j.contains("id"));
  EXPECT_TRUE(j.at("state").at("loop").is_null());
  EXPECT_EQ(j.at("state").at("playing"), false);
}

TEST(Messages, InvalidUtf8IsReplacedNotThrown) {
  proto::RoomState s;
  s.dancers = {std::string("\xff\xfe")};
  const std::string out = proto::state_json(s);
  EXPECT_TRUE(json::accept(out));
}

TEST(Messages, ErrorCodeNamesAreUnique) {
  std::set<std::string> names;
  const int codes[] = {4000, 4001, 4002, 4003, 4004, 4005, 4006,
                       4007, 4008, 4100, 4101, 4102, 4103};
  for (int c : codes) names.insert(std::string(proto::error_name(static_cast<ErrorCode>(c))));
  EXPECT_EQ(names.size(), std::size(codes));
  EXPECT_FALSE(names.count("unknown"));
  EXPECT_EQ(proto::error_name(static_cast<ErrorCode>(1234)), "unknown");
}

}  // namespace

TEST(Messages, MusicMessageAndTheHellosMusic) {
  const json none = json::parse(proto::music_json(std::nullopt, 3.0));
  EXPECT_EQ(none.at("type"), "music");
  EXPECT_TRUE(none.at("music").is_null());
  const proto::MusicRef m{"/api/scores/s-1/music", "\"ab\"", "audio/wav", 44};
  const json some = json::parse(proto::music_json(m, 12.35));
  EXPECT_EQ(some.at("music").at("url"), "/api/scores/s-1/music");
  EXPECT_EQ(some.at("music").at("etag"), "\"ab\"");
  EXPECT_EQ(some.at("music").at("bytes"), 44);
  EXPECT_DOUBLE_EQ(some.at("music").at("offset").get<double>(), 12.35);
  proto::Hello h = proto::examples::hello();
  h.music.reset();
  EXPECT_TRUE(json::parse(proto::hello_json(h)).at("music").is_null());
}
