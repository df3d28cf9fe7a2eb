#include "proto/messages.hpp"

#include <cmath>
#include <limits>
#include <set>
#include <utility>

#include <nlohmann/json.hpp>

#include "proto/frame.hpp"

namespace proto {
namespace {

// ordered_json: the builders write fields in the order the README documents them.
using json = nlohmann::ordered_json;

constexpr std::int64_t kMaxClientInt = (std::int64_t{1} << 53) - 1;
constexpr int kMaxDepth = 8;

json id_json(const ClientId& id) {
  if (const auto* i = std::get_if<std::int64_t>(&id)) return *i;
  if (const auto* s = std::get_if<std::string>(&id)) return *s;
  return nullptr;
}

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json state_object(const RoomState& s) {
  json loop = nullptr;
  if (s.loop) loop = {{"from_bar", s.loop->from_bar}, {"to_bar", s.loop->to_bar}};
  return {{"seq", s.seq},
          {"at_us", s.at_us},
          {"playing", s.playing},
          {"time", s.time},
          {"tempo", s.tempo},
          {"loop", std::move(loop)},
          {"effort",
           {{"weight", optional_number(s.effort.weight)},
            {"time", optional_number(s.effort.time)},
            {"space", optional_number(s.effort.space)}}},
          {"dancers", s.dancers},
          {"music_aloud", aloud_name(s.music_aloud)}};
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

// ---- parsing helpers ----

struct Fail {
  Error error;
};

[[noreturn]] void fail(ErrorCode code, std::string message) {
  throw Fail{Error{code, std::move(message)}};
}

std::string field_name(std::string_view field) { return "\"" + std::string(field) + "\""; }

// A JSON number (integer or not, never a boolean), finite.
double number(const json& v, std::string_view field) {
  if (!v.is_number()) fail(ErrorCode::wrong_type, field_name(field) + " must be a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) fail(ErrorCode::out_of_range, field_name(field) + " must be finite");
  return d;
}

double number_in(const json& v, std::string_view field, double lo, double hi) {
  const double d = number(v, field);
  if (!(d >= lo && d <= hi)) {
    fail(ErrorCode::out_of_range,
         field_name(field) + " must be in [" + json(lo).dump() + ", " + json(hi).dump() + "]");
  }
  return d;
}

// A JSON integer (no fraction, no exponent) in [lo, hi].
int integer_in(const json& v, std::string_view field, std::int64_t lo, std::int64_t hi) {
  if (!v.is_number_integer())
    fail(ErrorCode::wrong_type, field_name(field) + " must be an integer");
  const bool in_range = v.is_number_unsigned()
                            ? v.get<std::uint64_t>() <= std::uint64_t(hi) &&
                                  std::int64_t(v.get<std::uint64_t>()) >= lo
                            : v.get<std::int64_t>() >= lo && v.get<std::int64_t>() <= hi;
  if (!in_range) {
    fail(ErrorCode::out_of_range, field_name(field) + " must be an integer in [" +
                                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return static_cast<int>(v.get<std::int64_t>());
}

std::string short_string(const json& v, std::string_view field) {
  if (!v.is_string()) fail(ErrorCode::wrong_type, field_name(field) + " must be a string");
  const auto& s = v.get_ref<const std::string&>();
  if (s.empty() || s.size() > kMaxIdBytes) {
    fail(ErrorCode::out_of_range, field_name(field) + " must be 1 to 64 bytes long");
  }
  return s;
}

ClientId read_id(const json& v) {
  if (v.is_string()) return short_string(v, "id");
  if (!v.is_number_integer()) fail(ErrorCode::wrong_type, "\"id\" must be a string or an integer");
  const bool ok = v.is_number_unsigned()
                      ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(kMaxClientInt)
                      : v.get<std::int64_t>() >= 0 && v.get<std::int64_t>() <= kMaxClientInt;
  if (!ok) fail(ErrorCode::out_of_range, "\"id\" must be an integer in [0, 2^53 - 1]");
  return v.get<std::int64_t>();
}

void only_fields(const json& obj, std::string_view type,
                 std::initializer_list<std::string_view> ok) {
  for (const auto& [key, value] : obj.items()) {
    if (key == "type" || key == "id") continue;
    bool known = false;
    for (std::string_view k : ok) known = known || key == k;
    if (!known) {
      fail(ErrorCode::unknown_field, std::string(type) + " has no field " + field_name(key));
    }
  }
}

const json* field(const json& obj, std::string_view name) {
  const auto it = obj.find(name);
  return it == obj.end() ? nullptr : &*it;
}

const json& required(const json& obj, std::string_view type, std::string_view name) {
  const json* v = field(obj, name);
  if (v == nullptr) fail(ErrorCode::bad_message, std::string(type) + " needs " + field_name(name));
  return *v;
}

ControlBody parse_body(const json& obj, std::string_view type) {
  if (type == "play") {
    only_fields(obj, type, {});
    return Play{};
  }
  if (type == "pause") {
    only_fields(obj, type, {});
    return Pause{};
  }
  if (type == "seek") {
    only_fields(obj, type, {"time", "bar", "count"});
    const json* t = field(obj, "time");
    const json* b = field(obj, "bar");
    const json* c = field(obj, "count");
    Seek s;
    if (t != nullptr) {
      if (b != nullptr || c != nullptr) {
        fail(ErrorCode::bad_message, "seek takes either \"time\" or \"bar\" (and \"count\")");
      }
      s.time = number_in(*t, "time", 0.0, std::numeric_limits<double>::max());
      return s;
    }
    if (b == nullptr) fail(ErrorCode::bad_message, "seek needs \"time\" or \"bar\"");
    s.bar = integer_in(*b, "bar", 1, std::numeric_limits<int>::max());
    if (c != nullptr) s.count = number_in(*c, "count", 1.0, std::numeric_limits<double>::max());
    return s;
  }
  if (type == "tempo") {
    only_fields(obj, type, {"factor"});
    return Tempo{number_in(required(obj, type, "factor"), "factor", kMinTempo, kMaxTempo)};
  }
  if (type == "loop") {
    only_fields(obj, type, {"from_bar", "to_bar", "off"});
    const json* off = field(obj, "off");
    const json* from = field(obj, "from_bar");
    const json* to = field(obj, "to_bar");
    if (off != nullptr) {
      if (from != nullptr || to != nullptr) {
        fail(ErrorCode::bad_message, "loop takes either \"off\" or \"from_bar\" and \"to_bar\"");
      }
      if (!off->is_boolean()) fail(ErrorCode::wrong_type, "\"off\" must be true");
      if (!off->get<bool>()) fail(ErrorCode::out_of_range, "\"off\" must be true");
      return Loop{};
    }
    LoopRange r;
    r.from_bar =
        integer_in(required(obj, type, "from_bar"), "from_bar", 1, std::numeric_limits<int>::max());
    r.to_bar =
        integer_in(required(obj, type, "to_bar"), "to_bar", 1, std::numeric_limits<int>::max());
    if (r.to_bar < r.from_bar) {
      fail(ErrorCode::out_of_range, "\"to_bar\" must not be before \"from_bar\"");
    }
    return Loop{r};
  }
  if (type == "effort") {
    only_fields(obj, type, {"weight", "time", "space"});
    Effort e;
    auto factor = [&](std::string_view name, std::optional<double>& out) {
      const json* v = field(obj, name);
      if (v != nullptr && !v->is_null()) out = number_in(*v, name, -1.0, 1.0);
    };
    factor("weight", e.effort.weight);
    factor("time", e.effort.time);
    factor("space", e.effort.space);
    return e;
  }
  if (type == "choose") {
    only_fields(obj, type, {"ids"});
    const json& ids = required(obj, type, "ids");
    if (!ids.is_array()) fail(ErrorCode::wrong_type, "\"ids\" must be an array of strings");
    if (ids.size() > 255) fail(ErrorCode::out_of_range, "\"ids\" holds at most 255 dancers");
    Choose c;
    std::set<std::string> seen;
    for (const json& v : ids) {
      if (!v.is_string()) fail(ErrorCode::wrong_type, "\"ids\" must be an array of strings");
      std::string s = short_string(v, "ids");
      if (!seen.insert(s).second) fail(ErrorCode::bad_message, "\"ids\" repeats " + field_name(s));
      c.ids.push_back(std::move(s));
    }
    return c;
  }
  if (type == "music_aloud") {
    only_fields(obj, type, {"tablets"});
    const json& v = required(obj, type, "tablets");
    if (!v.is_string()) fail(ErrorCode::wrong_type, "\"tablets\" must be a string");
    const auto a = aloud_from_name(v.get_ref<const std::string&>());
    if (!a) fail(ErrorCode::out_of_range, "\"tablets\" must be \"conductor\", \"all\" or \"none\"");
    return MusicAloud{*a};
  }
  fail(ErrorCode::unknown_type, "unknown message type " + field_name(type));
}

void parse_into(std::string_view text, ParseResult& r) {
  if (text.size() > kMaxControlBytes) {
    fail(ErrorCode::bad_message, "message longer than 8192 bytes");
  }
  // The callback rejects duplicate keys (ambiguous) and deep nesting.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  bool too_deep = false;
  const auto callback = [&](int depth, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        keys.emplace_back();
        [[fallthrough]];
      case json::parse_event_t::array_start:
        if (depth >= kMaxDepth) too_deep = true;
        break;
      case json::parse_event_t::object_end:
        if (!keys.empty()) keys.pop_back();
        break;
      case json::parse_event_t::key:
        if (!keys.empty() && !keys.back().insert(parsed.get<std::string>()).second &&
            duplicate.empty()) {
          duplicate = parsed.get<std::string>();
        }
        break;
      default:
        break;
    }
    return true;
  };
  const json obj = json::parse(text.begin(), text.end(), callback, /*allow_exceptions=*/false);
  if (obj.is_discarded()) fail(ErrorCode::bad_message, "not valid JSON (or not UTF-8)");
  if (too_deep) fail(ErrorCode::bad_message, "nested too deeply");
  if (!obj.is_object()) fail(ErrorCode::bad_message, "a control message is a JSON object");
  if (!duplicate.empty())
    fail(ErrorCode::bad_message, "field " + field_name(duplicate) + " repeated");
  if (const json* id = field(obj, "id")) r.id = read_id(*id);
  const json* type = field(obj, "type");
  if (type == nullptr) fail(ErrorCode::bad_message, "missing \"type\"");
  if (!type->is_string()) fail(ErrorCode::wrong_type, "\"type\" must be a string");
  r.control = Control{r.id, parse_body(obj, type->get_ref<const std::string&>())};
}

}  // namespace

std::string_view error_name(ErrorCode c) noexcept {
  switch (c) {
    case ErrorCode::bad_message:
      return "bad_message";
    case ErrorCode::unknown_type:
      return "unknown_type";
    case ErrorCode::unknown_field:
      return "unknown_field";
    case ErrorCode::wrong_type:
      return "wrong_type";
    case ErrorCode::out_of_range:
      return "out_of_range";
    case ErrorCode::not_conductor:
      return "not_conductor";
    case ErrorCode::rate_limited:
      return "rate_limited";
    case ErrorCode::unknown_dancer:
      return "unknown_dancer";
    case ErrorCode::internal:
      return "internal";
    case ErrorCode::room_closed:
      return "room_closed";
    case ErrorCode::room_full:
      return "room_full";
    case ErrorCode::unsupported_version:
      return "unsupported_version";
    case ErrorCode::too_slow:
      return "too_slow";
  }
  return "unknown";
}

std::string_view aloud_name(Aloud a) noexcept {
  switch (a) {
    case Aloud::conductor:
      return "conductor";
    case Aloud::all:
      return "all";
    case Aloud::none:
      return "none";
  }
  return "conductor";
}

std::optional<Aloud> aloud_from_name(std::string_view name) noexcept {
  for (Aloud a : {Aloud::conductor, Aloud::all, Aloud::none})
    if (aloud_name(a) == name) return a;
  return std::nullopt;
}

std::string_view role_name(Role r) noexcept {
  return r == Role::conductor ? "conductor" : "viewer";
}

std::string_view control_type(const ControlBody& b) noexcept {
  static constexpr std::string_view kNames[] = {"play", "pause",  "seek",   "tempo",
                                                "loop", "effort", "choose", "music_aloud"};
  static_assert(std::size(kNames) == std::variant_size_v<ControlBody>);
  return kNames[b.index()];
}

namespace {
json music_object(const std::optional<MusicRef>& m, double offset) {
  if (!m) return nullptr;
  return {{"url", m->url},
          {"etag", m->etag},
          {"content_type", m->content_type},
          {"bytes", m->bytes},
          {"offset", offset}};
}
}  // namespace

std::string music_json(const std::optional<MusicRef>& music, double offset) {
  return dump(json{{"type", "music"}, {"music", music_object(music, offset)}});
}

std::string hello_json(const Hello& h) {
  json joints = json::array();
  for (const Joint& j : h.skeleton) {
    joints.push_back({{"name", j.name},
                      {"parent", j.parent < 0 ? json(nullptr) : json(j.parent)},
                      {"offset", j.offset}});
  }
  json dancers = json::array();
  json key_times = json::object();
  for (const Dancer& d : h.dancers) {
    dancers.push_back({{"id", d.id}, {"name", d.name}});
    key_times[d.id] = d.key_times;
  }
  json bars = json::array();
  for (const Bar& b : h.bars) {
    bars.push_back(
        {{"bar", b.number}, {"start", b.start}, {"duration", b.duration}, {"counts", b.counts}});
  }
  const json j = {
      {"type", "hello"},
      {"protocol", static_cast<int>(kProtocolVersion)},
      {"room", h.room},
      {"score", {{"id", h.score.id}, {"revision", h.score.revision}, {"title", h.score.title}}},
      {"role", role_name(h.role)},
      {"tick_rate", h.tick_rate},
      {"avatar_url", h.avatar_url.empty() ? json(nullptr) : json(h.avatar_url)},
      {"skeleton", {{"joints", std::move(joints)}}},
      {"dancers", std::move(dancers)},
      {"timeline",
       {{"duration", h.duration}, {"bars", std::move(bars)}, {"key_times", std::move(key_times)}}},
      {"music", music_object(h.music, h.music_offset)},
      {"state", state_object(h.state)}};
  return dump(j);
}

std::string state_json(const RoomState& s, const ClientId& reply_to) {
  json j = {{"type", "state"}};
  if (!std::holds_alternative<std::monostate>(reply_to)) j["id"] = id_json(reply_to);
  j["state"] = state_object(s);
  return dump(j);
}

std::string error_json(const Error& e, const ClientId& reply_to) {
  json j = {{"type", "error"}};
  if (!std::holds_alternative<std::monostate>(reply_to)) j["id"] = id_json(reply_to);
  j["code"] = static_cast<int>(e.code);
  j["error"] = error_name(e.code);
  j["message"] = e.message;
  return dump(j);
}

std::string control_json(const Control& c) {
  json j = {{"type", control_type(c.body)}};
  if (!std::holds_alternative<std::monostate>(c.id)) j["id"] = id_json(c.id);
  std::visit(Exhaustive{[](const Play&) {}, [](const Pause&) {},
                        [&](const Seek& s) {
                          if (s.time) {
                            j["time"] = *s.time;
                          } else {
                            j["bar"] = s.bar;
                            j["count"] = s.count;
                          }
                        },
                        [&](const Tempo& t) { j["factor"] = t.factor; },
                        [&](const Loop& l) {
                          if (l.range) {
                            j["from_bar"] = l.range->from_bar;
                            j["to_bar"] = l.range->to_bar;
                          } else {
                            j["off"] = true;
                          }
                        },
                        [&](const Effort& e) {
                          j["weight"] = optional_number(e.effort.weight);
                          j["time"] = optional_number(e.effort.time);
                          j["space"] = optional_number(e.effort.space);
                        },
                        [&](const Choose& ch) { j["ids"] = ch.ids; },
                        [&](const MusicAloud& m) { j["tablets"] = aloud_name(m.tablets); }},
             c.body);
  return dump(j);
}

ParseResult parse_control(std::string_view text) noexcept {
  ParseResult r;
  try {
    parse_into(text, r);
  } catch (const Fail& f) {
    r.control.reset();
    r.error = f.error;
  } catch (...) {
    r.control.reset();
    r.error = Error{ErrorCode::internal, "out of memory"};
  }
  return r;
}

std::optional<Error> check_control(const Control& c, std::span<const Bar> bars, double duration,
                                   std::span<const Dancer> dancers) {
  const auto bar_count = static_cast<std::int64_t>(bars.size());
  using Result = std::optional<Error>;
  return std::visit(
      Exhaustive{
          [](const Play&) -> Result { return std::nullopt; },
          [](const Pause&) -> Result { return std::nullopt; },
          [&](const Seek& s) -> Result {
            if (s.time) {
              if (*s.time > duration)
                return Error{ErrorCode::out_of_range, "\"time\" is after the end of the score (" +
                                                          json(duration).dump() + " s)"};
              return std::nullopt;
            }
            if (s.bar > bar_count)
              return Error{ErrorCode::out_of_range,
                           "\"bar\" is past the last bar (" + std::to_string(bar_count) + ")"};
            const Bar& b = bars[static_cast<std::size_t>(s.bar - 1)];
            if (s.count >= b.counts + 1)
              return Error{ErrorCode::out_of_range, "bar " + std::to_string(b.number) + " has " +
                                                        std::to_string(b.counts) + " counts"};
            return std::nullopt;
          },
          [](const Tempo&) -> Result { return std::nullopt; },
          [&](const Loop& l) -> Result {
            if (l.range && l.range->to_bar > bar_count)
              return Error{ErrorCode::out_of_range,
                           "\"to_bar\" is past the last bar (" + std::to_string(bar_count) + ")"};
            return std::nullopt;
          },
          [](const Effort&) -> Result { return std::nullopt; },
          [&](const Choose& ch) -> Result {
            for (const std::string& id : ch.ids) {
              bool known = false;
              for (const Dancer& d : dancers) known = known || d.id == id;
              if (!known) return Error{ErrorCode::unknown_dancer, "no dancer " + field_name(id)};
            }
            return std::nullopt;
          },
          [](const MusicAloud&) -> Result { return std::nullopt; }},
      c.body);
}

}  // namespace proto
