// A room state as the JSON text stored in its row (server/rooms/shared.hpp).
#include <nlohmann/json.hpp>

#include <stdexcept>

#include "server/rooms/shared.hpp"

namespace server::rooms {

using nlohmann::json;

std::string state_to_json(const proto::RoomState& s) {
  json j = {{"seq", s.seq},    {"at_us", s.at_us},        {"playing", s.playing},
            {"time", s.time},  {"tempo", s.tempo},        {"dancers", s.dancers},
            {"loop", nullptr}, {"effort", json::object()},
            {"music_aloud", std::string(proto::aloud_name(s.music_aloud))}};
  if (s.loop) j["loop"] = {s.loop->from_bar, s.loop->to_bar};
  if (s.effort.weight) j["effort"]["weight"] = *s.effort.weight;
  if (s.effort.time) j["effort"]["time"] = *s.effort.time;
  if (s.effort.space) j["effort"]["space"] = *s.effort.space;
  return j.dump();
}

proto::RoomState state_from_json(const std::string& text) {
  try {
    const json j = json::parse(text);
    proto::RoomState s;
    s.seq = j.at("seq").get<std::uint64_t>();
    s.at_us = j.at("at_us").get<std::uint64_t>();
    s.playing = j.at("playing").get<bool>();
    s.time = j.at("time").get<double>();
    s.tempo = j.at("tempo").get<double>();
    s.dancers = j.at("dancers").get<std::vector<std::string>>();
    if (!j.at("loop").is_null())
      s.loop = proto::LoopRange{j["loop"].at(0).get<int>(), j["loop"].at(1).get<int>()};
    const json& e = j.at("effort");
    if (e.contains("weight")) s.effort.weight = e["weight"].get<double>();
    if (e.contains("time")) s.effort.time = e["time"].get<double>();
    if (e.contains("space")) s.effort.space = e["space"].get<double>();
    // a row written before the setting existed has none: the default
    if (j.contains("music_aloud")) {
      const auto a = proto::aloud_from_name(j["music_aloud"].get<std::string>());
      if (!a) throw std::runtime_error("a room state with an unknown music_aloud");
      s.music_aloud = *a;
    }
    return s;
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("a room state that is not one: ") + e.what());
  }
}

}  // namespace server::rooms
