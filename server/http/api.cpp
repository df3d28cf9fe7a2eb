#include "server/http/api.hpp"

#include <boost/beast/version.hpp>

#include <boost/asio/ip/address.hpp>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include <nlohmann/json.hpp>

#include "engine/avatar/avatar.hpp"
#include "engine/exports/avatar_export.hpp"
#include "engine/exports/bvh_export.hpp"
#include "engine/exports/frame_grid.hpp"
#include "engine/exports/gltf_export.hpp"
#include "server/http/router.hpp"
#include "server/http/sha256.hpp"
#include "server/scale_out.hpp"
#include "server/scores/alignment.hpp"

namespace server::http {

extern const std::string_view kOpenApiJson;  // openapi.json, embedded at build time
extern const std::string_view kProtoJs;      // proto/js/arabesque-proto.mjs, embedded likewise

namespace {

using json = nlohmann::json;

std::uint64_t realtime_us() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}
constexpr std::string_view kServerName = "arabesque/0.1";
constexpr std::size_t kMaxStaticFile = 64u * 1024u * 1024u;

Response make(unsigned status, const Request& req, std::string body, std::string_view type) {
  Response res{static_cast<bhttp::status>(status), req.version()};
  res.set(bhttp::field::server, kServerName);
  if (!type.empty()) res.set(bhttp::field::content_type, type);
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

bool iequals_prefix(std::string_view s, std::string_view prefix) {
  if (s.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    char a = s[i];
    if (a >= 'A' && a <= 'Z') a = static_cast<char>(a + 32);
    if (a != prefix[i]) return false;
  }
  return true;
}

bool media_type_is(const Request& req, std::string_view type) {
  const std::string_view ct = req[bhttp::field::content_type];
  if (!iequals_prefix(ct, type)) return false;
  return ct.size() == type.size() || ct[type.size()] == ';' || ct[type.size()] == ' ';
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

// The stored summary with the revision's identity added.
json score_json(const storage::Revision& r, bool with_text) {
  json j = json::parse(r.summary, nullptr, false);
  if (!j.is_object()) j = json::object();
  j["id"] = r.id;
  j["revision"] = r.revision;
  j["latest_revision"] = r.latest;
  j["created_us"] = r.created_us;
  j["title"] = r.title;
  j["url"] = "/api/scores/" + r.id;
  if (with_text) j["text"] = r.text;
  return j;
}

// A room row's info; `clients` counts this instance's sockets of it (shared mode).
rooms::RoomInfo row_info(Service& s, const rooms::RoomRow& row) {
  const auto local = s.rooms.get(row.id);
  return rooms::RoomInfo{row.id,         row.score,
                         row.tick_rate,  local ? local->info().clients : 0,
                         row.created_us, s.config.room_capacity,
                         row.state.music_aloud, row.avatar};
}

json room_json(const rooms::RoomInfo& i, const Request& req) {
  const std::string host(req[bhttp::field::host]);
  return {{"id", i.id},
          {"score", {{"id", i.score.id}, {"revision", i.score.revision}, {"title", i.score.title}}},
          {"tick_rate", i.tick_rate},
          {"clients", i.clients},
          {"capacity", i.capacity},
          {"created_us", i.created_us},
          {"music_aloud", proto::aloud_name(i.music_aloud)},
          {"avatar", i.avatar.empty() ? json(nullptr) : json(i.avatar)},
          {"avatar_url", i.avatar.empty() ? std::string(rooms::kServiceAvatarUrl)
                                          : rooms::stored_avatar_url(i.avatar)},
          {"ws", "/ws/rooms/" + i.id},
          {"ws_url", host.empty() ? json(nullptr) : json("ws://" + host + "/ws/rooms/" + i.id)}};
}

Response storage_problem(Service& s, const Request& req, const storage::StoreError& e) {
  s.metrics.storage_errors++;
  if (e.kind() == storage::StoreError::Kind::corrupt)
    return problem_for(req, 503, "Service Unavailable",
                       "the database is corrupt; nothing was stored. The operator must restore it");
  if (e.kind() == storage::StoreError::Kind::full)
    return problem_for(req, 507, "Insufficient Storage",
                       "the score could not be stored: the storage is full; nothing was stored");
  return problem_for(req, 503, "Service Unavailable",
                     "the database failed; nothing was stored. Retry later");
}

std::optional<int> revision_param(const Match& m, std::optional<Response>& bad,
                                  const Request& req) {
  const auto v = m.query.get("revision");
  if (!v) return std::nullopt;
  int n = 0;
  bool ok = !v->empty() && v->size() <= 9;
  for (char c : *v) ok = ok && c >= '0' && c <= '9';
  if (ok) n = std::stoi(*v);
  if (!ok || n < 1) {
    bad = problem_for(req, 400, "Bad Request", "revision must be an integer >= 1");
    return std::nullopt;
  }
  return n;
}

// The revision a request names (`?revision=N`, default the latest) and its compiled form; on
// failure `bad` holds the problem to answer (400, 404 or 500) and the result is empty.
struct CompiledRevision {
  storage::Revision revision;
  std::shared_ptr<const scores::Compiled> compiled;
};
CompiledRevision compiled_revision(Service& s, const Match& m, const Request& req,
                                   std::optional<Response>& bad) {
  CompiledRevision out;
  const auto rev = revision_param(m, bad, req);
  if (bad) return out;
  const auto r = s.store->get(m.id, rev);
  if (!r) {
    bad = problem_for(req, 404, "Not Found", "no such score or revision");
    return out;
  }
  out.compiled = s.compiled(*r);
  if (!out.compiled)
    bad = problem_for(req, 500, "Internal Server Error", "the stored score no longer compiles");
  out.revision = *r;
  return out;
}

// The export routes' query (`?dancer=ID`, `?fps=N`, `?units=m|cm`); on a bad value `bad` holds
// the 400 (or the 404 of an unknown dancer).
struct ExportParams {
  double fps = 30.0;
  std::optional<std::size_t> dancer;
  double units_per_metre = 1.0;
};
ExportParams export_params(const Match& m, const engine::motion::Motion& motion, const Request& req,
                           std::optional<Response>& bad) {
  ExportParams out;
  if (const auto v = m.query.get("fps")) {
    double f = 0.0;
    const char* end = v->data() + v->size();
    const auto [p, ec] = std::from_chars(v->data(), end, f);
    if (v->empty() || ec != std::errc() || p != end || !(f >= kMinExportFps && f <= kMaxExportFps)) {
      bad = problem_for(req, 400, "Bad Request", "fps must be a number from 1 to 1000");
      return out;
    }
    out.fps = f;
  }
  if (const auto v = m.query.get("units")) {
    if (*v == "cm") {
      out.units_per_metre = 100.0;
    } else if (*v != "m") {
      bad = problem_for(req, 400, "Bad Request", "units must be m or cm");
      return out;
    }
  }
  if (const auto want = m.query.get("dancer")) {
    for (std::size_t d = 0; d < motion.dancer_count(); ++d)
      if (motion.dancer(d).id == *want) out.dancer = d;
    if (!out.dancer) {
      std::string known;
      for (std::size_t d = 0; d < motion.dancer_count(); ++d)
        known += (d ? ", " : "") + motion.dancer(d).id;
      bad = problem_for(req, 404, "Not Found",
                        "no dancer " + want->substr(0, 64) + " in the score; its dancers are " +
                            known,
                        kProblemNoSuchDancer);
    }
  }
  return out;
}

// Parses and compiles a submitted score; a 4xx problem when it is not acceptable.
std::optional<Response> compile_body(Service& s, const Request& req, scores::CompileResult& out) {
  if (!media_type_is(req, "text/plain"))
    return problem_for(req, 415, "Unsupported Media Type",
                       "send the score's BMN text as text/plain");
  out = scores::compile(req.body(), "untitled.bmn", s.body());
  if (out.compiled) return std::nullopt;
  s.metrics.submissions_rejected++;
  json errors = json::array();
  for (const auto& d : out.errors)
    errors.push_back({{"line", d.pos.line}, {"column", d.pos.column}, {"message", d.message}});
  json p = {{"type", std::string(kProblemInvalidScore)},
            {"title", "The score is not valid"},
            {"status", 422},
            {"detail", std::to_string(out.errors.size()) + " error(s) in the score; nothing "
                                                           "was stored"},
            {"errors", errors}};
  return make(422, req, p.dump(), "application/problem+json");
}

// The CSP sources of the page's inline scripts (its import map): "'sha256-…' …".
std::string inline_script_hashes(std::string_view html) {
  std::string out;
  for (std::size_t at = html.find("<script"); at != std::string_view::npos;
       at = html.find("<script", at + 7)) {
    const std::size_t open_end = html.find('>', at);
    if (open_end == std::string_view::npos) break;
    if (html.substr(at, open_end - at).find(" src=") != std::string_view::npos) continue;
    const std::size_t close = html.find("</script>", open_end);
    if (close == std::string_view::npos) break;
    const auto digest = sha256(html.substr(open_end + 1, close - open_end - 1));
    out += " 'sha256-" + base64(digest.data(), digest.size()) + "'";
  }
  return out;
}

// connect-src allows blob: and data: because GLTFLoader fetches a GLB's embedded images (an
// avatar's textures, the generated dancer's costume) through blob: URLs the page made itself,
// and a .gltf's data: URIs through fetch.
std::string content_security_policy(const std::string& script_hashes) {
  return "default-src 'self'; script-src 'self'" + script_hashes +
         "; style-src 'self'; img-src 'self' data: blob:; connect-src 'self' blob: data:; "
         "media-src 'self' blob:; worker-src 'self' blob:; object-src 'none'; base-uri 'none'; "
         "form-action 'self'; frame-ancestors 'none'";
}

// The viewer's service worker, at the root of the site (web-viewer/sw.js).
constexpr std::string_view kServiceWorker = "sw.js";

Response static_file(const Service& s, const Request& req, const Match& m) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path root = fs::weakly_canonical(s.config.web_dir, ec);
  fs::path file = ec ? fs::path() : fs::weakly_canonical(root / m.file, ec);
  // after resolving symbolic links the file must still be inside the viewer folder
  const auto rel = file.lexically_relative(root);
  const bool inside = !ec && !rel.empty() && *rel.begin() != ".." && rel.is_relative();
  std::string body;
  std::string type(mime_type(m.file));
  // the room protocol's decoder is the one built into this program, never a copy on disk
  const bool proto_js = m.file == "proto/arabesque-proto.mjs";
  bool found = proto_js || (inside && fs::is_regular_file(file, ec) &&
                            fs::file_size(file, ec) <= kMaxStaticFile);
  if (proto_js) {
    body = std::string(kProtoJs);
  } else if (found) {
    std::ifstream in(file, std::ios::binary);
    body.assign(std::istreambuf_iterator<char>(in), {});
    found = static_cast<bool>(in) || in.eof();
  }
  if (!found) {
    if (m.file != "index.html")
      return problem_for(req, 404, "Not Found", "no such file: /" + m.file);
    type = "text/html; charset=utf-8";
    body =
        "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
        "<title>Arabesque</title></head>\n<body><h1>Arabesque rehearsal service</h1>\n"
        "<p>The viewer is not installed in this build. The service is running: see "
        "<a href=\"/api/scores\">/api/scores</a>, <a href=\"/api/rooms\">/api/rooms</a> and "
        "<a href=\"/api/openapi.json\">/api/openapi.json</a>.</p></body></html>\n";
  }
  const bool html = type.rfind("text/html", 0) == 0;
  std::string csp_scripts;
  if (html) csp_scripts = inline_script_hashes(body);
  Response res = make(200, req, std::move(body), type);
  if (html) res.set("Content-Security-Policy", content_security_policy(csp_scripts));
  if (found && m.file == kServiceWorker) {
    // the viewer's offline worker (web-viewer/sw.js): it controls the whole site, and a tablet
    // asks for a new one on every visit, so a new build's worker takes over at once
    res.set("Service-Worker-Allowed", "/");
    res.set(bhttp::field::cache_control, "no-cache");
  }
  return res;
}

// A GLB whose header's total length is the size written (a short write is never a 200).
bool glb_complete(const std::vector<std::uint8_t>& b) {
  if (b.size() < 12 || b[0] != 'g' || b[1] != 'l' || b[2] != 'T' || b[3] != 'F') return false;
  const std::uint32_t length = std::uint32_t{b[8]} | (std::uint32_t{b[9]} << 8) |
                               (std::uint32_t{b[10]} << 16) | (std::uint32_t{b[11]} << 24);
  return length == b.size();
}

// One of the kMaxConcurrentExports slots, held for the scope; false when none is free.
class ExportSlot {
 public:
  explicit ExportSlot(std::atomic<int>& running) : running_(running) {
    held_ = running_.fetch_add(1) < kMaxConcurrentExports;
  }
  ~ExportSlot() { running_.fetch_sub(1); }
  ExportSlot(const ExportSlot&) = delete;
  ExportSlot& operator=(const ExportSlot&) = delete;
  explicit operator bool() const { return held_; }

 private:
  std::atomic<int>& running_;
  bool held_ = false;
};

Response create_room(Service& s, const Request& req) {
  if (!media_type_is(req, "application/json"))
    return problem_for(req, 415, "Unsupported Media Type", "send a JSON object");
  const json body = json::parse(req.body(), nullptr, false);
  if (!body.is_object())
    return problem_for(req, 400, "Bad Request", "the body must be a JSON object");
  for (const auto& [k, v] : body.items())
    if (k != "score_id" && k != "revision" && k != "tick_rate" && k != "music_aloud" &&
        k != "avatar")
      return problem_for(req, 400, "Bad Request", "unknown field \"" + k + "\"");
  if (!body.contains("score_id") || !body["score_id"].is_string() ||
      !valid_id(body["score_id"].get<std::string>()))
    return problem_for(req, 400, "Bad Request", "score_id must be a score id string");
  std::optional<int> revision;
  if (body.contains("revision")) {
    const auto& r = body["revision"];
    if (!r.is_number_integer() || r.get<std::int64_t>() < 1 || r.get<std::int64_t>() > 1000000000)
      return problem_for(req, 400, "Bad Request", "revision must be an integer >= 1");
    revision = r.get<int>();
  }
  double tick = s.config.tick_hz;
  if (body.contains("tick_rate")) {
    const auto& t = body["tick_rate"];
    if (!t.is_number() || t.get<double>() < 10 || t.get<double>() > 120)
      return problem_for(req, 400, "Bad Request", "tick_rate must be a number 10-120");
    tick = t.get<double>();
  }
  auto aloud = proto::Aloud::conductor;
  if (body.contains("music_aloud")) {
    const auto& a = body["music_aloud"];
    const auto parsed = a.is_string() ? proto::aloud_from_name(a.get<std::string>()) : std::nullopt;
    if (!parsed)
      return problem_for(req, 400, "Bad Request",
                         "music_aloud must be \"conductor\", \"all\" or \"none\"");
    aloud = *parsed;
  }
  std::string avatar;  // empty: the service's avatar
  if (body.contains("avatar") && !body["avatar"].is_null()) {
    const auto& a = body["avatar"];
    if (!a.is_string() || !valid_id(a.get<std::string>()))
      return problem_for(req, 400, "Bad Request", "avatar must be an avatar id string or null");
    avatar = a.get<std::string>();
  }
  const std::string score_id = body["score_id"];
  auto rev = s.store->get(score_id, revision);
  if (!rev)
    return problem_for(
        req, 422, "Unknown score",
        "no score " + score_id + (revision ? " with revision " + std::to_string(*revision) : ""));
  if (!avatar.empty() && !s.store->avatar_meta(avatar))
    return problem_for(req, 422, "Unknown avatar",
                       "no avatar " + avatar + " (see GET /api/avatars)", kProblemInvalidAvatar);
  std::shared_ptr<const scores::Compiled> compiled;
  if (avatar.empty()) {
    compiled = s.compiled(*rev);
    if (!compiled)
      return problem_for(req, 500, "Internal Server Error", "the stored score no longer compiles");
  } else {
    // the key poses solved on the avatar's own proportions, which may refuse some of them
    const auto c = s.compiled_on(*rev, avatar);
    if (!c.compiled) {
      json errors = json::array();
      for (const auto& d : c.errors)
        errors.push_back({{"line", d.pos.line}, {"column", d.pos.column}, {"message", d.message}});
      json p = {{"type", std::string(kProblemInvalidScore)},
                {"title", "The score cannot be danced on this avatar"},
                {"status", 422},
                {"detail", std::to_string(c.errors.size()) + " error(s) solving score " +
                               score_id + " on avatar " + avatar + "; no room was made"},
                {"errors", errors}};
      return make(422, req, p.dump(), "application/problem+json");
    }
    compiled = c.compiled;
  }
  if (s.scale_out) {
    // the shared mode: the room is its row; instances make their local room when a socket comes
    rooms::RoomRow row;
    row.id = new_id("r-");
    row.score = proto::ScoreRef{rev->id, rev->revision, rev->title};
    row.tick_rate = tick;
    row.state = rooms::Clock(compiled->timeline, realtime_us()).state();
    row.state.music_aloud = aloud;
    row.created_us = static_cast<std::int64_t>(row.state.at_us);
    row.avatar = avatar;
    s.scale_out->rows().create(row);
    Response res = json_response(201, req, room_json(row_info(s, row), req));
    res.set(bhttp::field::location, "/api/rooms/" + row.id);
    return res;
  }
  // rooms are spread over the I/O shards; each shard's rooms tick at their own phase
  const std::size_t shard = s.io.next_room_index();
  auto state = rooms::Clock(compiled->timeline, realtime_us()).state();
  state.music_aloud = aloud;
  const auto created_us = static_cast<std::int64_t>(state.at_us);
  auto room = std::make_shared<rooms::Room>(
      s.io.context(shard).get_executor(), new_id("r-"),
      proto::ScoreRef{rev->id, rev->revision, rev->title}, compiled, tick, s.metrics,
      static_cast<double>(shard) / static_cast<double>(s.io.size()), std::move(state),
      created_us, rooms::Relay{});
  room->set_capacity(s.config.room_capacity);
  room->set_avatar(avatar);
  if (const auto meta = s.store->music_meta(rev->id)) room->set_music(music_ref(rev->id, *meta));
  if (!s.rooms.add(room))
    return problem_for(req, 503, "Service Unavailable",
                       "the service has its maximum number of rooms (" +
                           std::to_string(rooms::kMaxRooms) + "); delete one first");
  Response res = json_response(201, req, room_json(room->info(), req));
  res.set(bhttp::field::location, "/api/rooms/" + room->id());
  return res;
}

// GET/PUT /api/scores/{id}/music/alignment: the score's `music` header statements
// (engine/score/bmn-text.md §3.1) as {"score_id", "revision", "offset", "markers": [{"bar",
// "count", "time"}]}. GET reads a revision's (?revision=, default the latest). PUT takes
// {"offset", "markers"} (both optional: 0 and none), replaces the latest revision's statements
// by them (scores/alignment.hpp) and stores the text as a new revision, answered like GET; rooms
// made from then on follow it, a live room keeps the revision it plays. A body that is not such
// an object → 400 naming the field; statements the format refuses → 422 with the format's own
// messages, each with the `field` ("/offset", "/markers/2") it is about. Nothing is stored then.
json alignment_json(const storage::Revision& r, const scores::Alignment& a) {
  json markers = json::array();
  for (const auto& k : a.markers)
    markers.push_back({{"bar", k.bar}, {"count", k.count}, {"time", k.time}});
  return {{"score_id", r.id}, {"revision", r.revision}, {"offset", a.offset},
          {"markers", std::move(markers)}};
}

std::optional<scores::Alignment> alignment_body(const json& body, std::string& error) {
  if (!body.is_object()) {
    error = "the body must be a JSON object {\"offset\": seconds, \"markers\": [...]}";
    return std::nullopt;
  }
  for (const auto& [k, v] : body.items()) {
    if (k != "offset" && k != "markers") {
      error = "unknown field \"" + k + "\" (an alignment has \"offset\" and \"markers\")";
      return std::nullopt;
    }
  }
  scores::Alignment a;
  if (body.contains("offset")) {
    if (!body["offset"].is_number()) {
      error = "offset must be a number (seconds of the recording at bar 1 count 1)";
      return std::nullopt;
    }
    a.offset = body["offset"].get<double>();
  }
  if (!body.contains("markers")) return a;
  const json& ms = body["markers"];
  if (!ms.is_array()) {
    error = "markers must be an array of {\"bar\", \"count\", \"time\"}";
    return std::nullopt;
  }
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const json& k = ms[i];
    const std::string where = "markers/" + std::to_string(i);
    if (!k.is_object()) {
      error = where + " must be an object {\"bar\", \"count\", \"time\"}";
      return std::nullopt;
    }
    for (const auto& [f, v] : k.items()) {
      if (f != "bar" && f != "count" && f != "time") {
        error = where + ": unknown field \"" + f + "\" (a marker has \"bar\", \"count\", \"time\")";
        return std::nullopt;
      }
    }
    scores::Alignment::Marker mk;
    if (!k.contains("bar") || !k["bar"].is_number_integer()) {
      error = where + ": bar must be an integer (a bar number)";
      return std::nullopt;
    }
    // a bar past int64 is still out of the format's range: the parser says so
    mk.bar = k["bar"].is_number_unsigned() &&
                     k["bar"].get<std::uint64_t>() >
                         static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())
                 ? std::numeric_limits<std::int64_t>::max()
                 : k["bar"].get<std::int64_t>();
    if (k.contains("count")) {
      if (!k["count"].is_number()) {
        error = where + ": count must be a number (a count of the bar, default 1)";
        return std::nullopt;
      }
      mk.count = k["count"].get<double>();
    }
    if (!k.contains("time") || !k["time"].is_number()) {
      error = where + ": time must be a number (seconds of the recording)";
      return std::nullopt;
    }
    mk.time = k["time"].get<double>();
    a.markers.push_back(mk);
  }
  return a;
}

Response alignment(Service& s, const Request& req, const Match& m) {
  if (m.route == Route::score_alignment_get) {
    std::optional<Response> bad;
    const auto rc = compiled_revision(s, m, req, bad);
    if (bad) return *bad;
    return json_response(200, req,
                         alignment_json(rc.revision, scores::alignment_of(rc.compiled->score)));
  }
  if (!media_type_is(req, "application/json"))
    return problem_for(req, 415, "Unsupported Media Type",
                       "send the alignment as application/json");
  const json body = json::parse(req.body(), nullptr, false);
  if (body.is_discarded()) return problem_for(req, 400, "Bad Request", "the body is not JSON");
  std::string error;
  const auto a = alignment_body(body, error);
  if (!a) return problem_for(req, 400, "Bad Request", error);
  const auto latest = s.store->get(m.id);
  if (!latest) return problem_for(req, 404, "Not Found", "no score " + m.id);
  const auto compiled = s.compiled(*latest);
  if (!compiled)
    return problem_for(req, 500, "Internal Server Error", "the stored score no longer compiles");
  const auto rw = scores::with_alignment(latest->text, compiled->score, *a);
  const auto c = scores::compile(rw.text, "untitled.bmn");
  if (!c.compiled) {
    s.metrics.submissions_rejected++;
    json errors = json::array();
    for (const auto& d : c.errors) {
      const auto field = rw.field_of_line(d.pos.line);
      errors.push_back({{"field", field ? json(*field) : json(nullptr)},
                        {"line", d.pos.line},
                        {"column", d.pos.column},
                        {"message", d.message}});
    }
    json p = {{"type", std::string(kProblemInvalidScore)},
              {"title", "The alignment is not valid"},
              {"status", 422},
              {"detail", std::to_string(c.errors.size()) +
                             " error(s) in the music statements; nothing was stored"},
              {"errors", errors}};
    return make(422, req, p.dump(), "application/problem+json");
  }
  const auto r = s.store->add_revision(m.id, c.compiled->title, c.compiled->summary_json(), rw.text);
  if (!r) return problem_for(req, 404, "Not Found", "no score " + m.id);
  s.cache.put(r->id, r->revision, c.compiled);
  s.metrics.submissions_accepted++;
  Response res = json_response(200, req, alignment_json(*r, scores::alignment_of(c.compiled->score)));
  res.set(bhttp::field::content_location,
          "/api/scores/" + r->id + "?revision=" + std::to_string(r->revision));
  return res;
}

}  // namespace

Response bare_response(unsigned status, const Request& req) {
  Response res{static_cast<bhttp::status>(status), req.version()};
  res.set(bhttp::field::server, kServerName);
  res.keep_alive(req.keep_alive());
  return res;
}

Response json_response(unsigned status, const Request& req, const json& j) {
  return make(status, req, j.dump(), "application/json");
}

Response problem_for(const Request& req, unsigned status, std::string_view title,
                     std::string_view detail, std::string_view type) {
  return problem(status, title, detail, req.version(), req.keep_alive(), type);
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::string_view problem_type(unsigned status) {
  switch (status) {
    case 400: return kProblemBadRequest;
    case 401: return kProblemUnauthorized;
    case 403: return kProblemForbiddenOrigin;
    case 404: return kProblemNotFound;
    case 405: return kProblemMethodNotAllowed;
    case 413: return kProblemTooLarge;
    case 415: return kProblemUnsupportedMediaType;
    case 422: return kProblemInvalidScore;
    case 426: return kProblemUpgradeRequired;
    case 431: return kProblemHeadersTooLarge;
    case 500: return kProblemInternal;
    case 501: return kProblemNotImplemented;
    case 507: return kProblemStorageFull;
    default: return status >= 500 ? kProblemUnavailable : kProblemBadRequest;
  }
}

Response problem(unsigned status, std::string_view title, std::string_view detail, unsigned version,
                 bool keep_alive, std::string_view type) {
  json p = {{"type", std::string(type.empty() ? problem_type(status) : type)},
            {"title", std::string(title)},
            {"status", status},
            {"detail", std::string(detail)}};
  Response res{static_cast<bhttp::status>(status), version};
  res.set(bhttp::field::server, kServerName);
  res.set(bhttp::field::content_type, "application/problem+json");
  res.keep_alive(keep_alive);
  res.body() = p.dump();
  res.prepare_payload();
  return res;
}

std::size_t body_limit(const Match& m) {
  if (m.spec && m.spec->music_body) return kMaxMusicBody;
  if (m.spec && m.spec->avatar_body) return kMaxAvatarBody;
  return m.spec && m.spec->score_body ? kMaxScoreBody : kMaxOtherBody;
}

std::optional<Response> check_access(const Service& s, const Request& req, bool write,
                                     std::string_view query_token) {
  const std::string_view origin = req[bhttp::field::origin];
  if (!origin.empty()) {
    // the page's own origin, and every --origin
    const std::string given = normalize_origin(origin);
    const std::string host(req[bhttp::field::host]);
    bool allowed = !host.empty() && (given == normalize_origin("http://" + host) ||
                                     given == normalize_origin("https://" + host));
    for (const auto& o : s.config.origins) allowed = allowed || normalize_origin(o) == given;
    if (!allowed)
      return problem_for(req, 403, "Forbidden",
                         "pages from origin " + std::string(origin).substr(0, 200) +
                             " may not use this service (see serve --origin)",
                         kProblemForbiddenOrigin);
  }
  if (write && !s.config.token.empty()) {
    const std::string_view auth = req[bhttp::field::authorization];
    const bool bearer =
        iequals_prefix(auth, "bearer ") && constant_time_equal(auth.substr(7), s.config.token);
    const bool query = !query_token.empty() && constant_time_equal(query_token, s.config.token);
    if (!bearer && !query) {
      // RFC 6750 §3.1: a token that was given and is wrong is invalid_token; none given, no code
      const bool given = !auth.empty() || !query_token.empty();
      Response r = problem_for(req, 401, "Unauthorized",
                               given ? "the access token is not this service's"
                                     : "this needs the service's access token: Authorization: Bearer T",
                               given ? kProblemInvalidToken : kProblemUnauthorized);
      r.set(bhttp::field::www_authenticate,
            given ? "Bearer realm=\"arabesque\", error=\"invalid_token\", "
                    "error_description=\"the access token is not this service's\""
                  : "Bearer realm=\"arabesque\"");
      return r;
    }
  }
  return std::nullopt;
}

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c + 32);
  return out;
}

// The host part of a Host value or authority: "[::1]:80" -> "::1", "Name:80" -> "name".
std::string host_of(std::string_view authority) {
  authority = trim(authority);
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return {};
    const std::string_view rest = authority.substr(close + 1);
    if (!rest.empty() && rest.front() != ':') return {};
    return lower(authority.substr(1, close - 1));
  }
  const std::size_t colon = authority.rfind(':');
  if (colon != std::string_view::npos && authority.find(':') != colon) return {};  // bare IPv6
  std::string h = lower(authority.substr(0, colon));
  if (!h.empty() && h.back() == '.') h.pop_back();  // "localhost." is "localhost"
  return h;
}

}  // namespace

std::string media_type(std::string_view content_type) {
  return lower(trim(content_type.substr(0, content_type.find(';'))));
}

std::string normalize_origin(std::string_view origin) {
  std::string o = lower(trim(origin));
  while (!o.empty() && o.back() == '/') o.pop_back();
  for (const auto& [scheme, port] : {std::pair{"http://", ":80"}, std::pair{"https://", ":443"}})
    if (o.rfind(scheme, 0) == 0 && o.size() > std::string_view(port).size() &&
        o.compare(o.size() - std::string_view(port).size(), std::string_view::npos, port) == 0)
      o.resize(o.size() - std::string_view(port).size());
  return o;
}

bool host_allowed(const Config& c, std::string_view host_value) {
  const std::string h = host_of(host_value);
  if (h.empty()) return false;
  if (h == "localhost" || (h.size() > 10 && h.compare(h.size() - 10, 10, ".localhost") == 0))
    return true;
  boost::system::error_code ec;
  boost::asio::ip::make_address(h, ec);
  if (!ec) return true;  // an address literal cannot be rebound
  for (const auto& name : c.allowed_hosts)
    if (host_of(name) == h) return true;
  for (const auto& o : c.origins) {
    const std::string n = normalize_origin(o);
    const std::size_t scheme_end = n.find("://");
    if (scheme_end != std::string::npos && host_of(n.substr(scheme_end + 3)) == h) return true;
  }
  return false;
}

std::optional<Response> check_head(const Service& s, const Request& req) {
  const unsigned v = req.version();
  auto refuse = [&](unsigned status, std::string_view title, std::string detail) {
    return problem(status, title, detail, v, false);
  };
  const std::size_t hosts = req.count(bhttp::field::host);
  if (hosts > 1) return refuse(400, "Bad Request", "the request has more than one Host header");
  if (hosts == 0 && v >= 11) return refuse(400, "Bad Request", "an HTTP/1.1 request needs a Host header");
  const std::size_t codings = req.count(bhttp::field::transfer_encoding);
  if (codings > 0) {
    if (v < 11) return refuse(400, "Bad Request", "Transfer-Encoding is not allowed in HTTP/1.0");
    if (req.count(bhttp::field::content_length) > 0)
      return refuse(400, "Bad Request", "a request may not have both Transfer-Encoding and Content-Length");
    const std::string te = lower(trim(req[bhttp::field::transfer_encoding]));
    if (codings > 1 || te != "chunked")
      return refuse(501, "Not Implemented",
                    "the only transfer coding this service reads is \"chunked\"");
  }
  // (an HTTP/1.0 request without Host comes from no browser, so it cannot be a rebinding)
  if (s.config.token.empty() && hosts == 1 && !host_allowed(s.config, req[bhttp::field::host]))
    return problem(403, "Forbidden",
                   "Host \"" + std::string(req[bhttp::field::host]).substr(0, 100) +
                       "\" is not a name of this service (see serve --allowed-host)",
                   v, false, kProblemForbiddenHost);
  return std::nullopt;
}

void add_security_headers(Response& res) {
  res.set("X-Content-Type-Options", "nosniff");
  res.set("Referrer-Policy", "no-referrer");
  if (res[bhttp::field::content_type].starts_with("text/html")) {
    if (res["Content-Security-Policy"].empty())
      res.set("Content-Security-Policy", content_security_policy(""));
    res.set(bhttp::field::x_frame_options, "DENY");
  }
}

namespace {

// arabesque_store_bytes{file}: the database's files on disk (stat only: /metrics is answered on
// the I/O threads and never waits for the store's lock).
std::string store_metrics(const Service& s) {
  std::string out =
      "# HELP arabesque_store_bytes Size of the score database's files on disk.\n"
      "# TYPE arabesque_store_bytes gauge\n";
  for (const auto& [file, bytes] : s.store->local_files())
    out += "arabesque_store_bytes{file=\"" + file + "\"} " + std::to_string(bytes) + "\n";
  return out;
}

// The request's Origin when it is one of --origin (a cross-origin page allowed to read).
std::optional<std::string> cors_origin(const Service& s, const Request& req) {
  const std::string_view origin = req[bhttp::field::origin];
  if (origin.empty()) return std::nullopt;
  const std::string given = normalize_origin(origin);
  for (const auto& o : s.config.origins)
    if (normalize_origin(o) == given) return std::string(origin);
  return std::nullopt;
}

// OPTIONS: a CORS preflight, or the path's methods.
Response options(const Service& s, const Request& req, const Match& m) {
  const bool preflight = !req[bhttp::field::origin].empty() &&
                         !req[bhttp::field::access_control_request_method].empty();
  if (preflight) {
    if (auto denied = check_access(s, req, false)) return *denied;
    if (!cors_origin(s, req))  // the page's own origin: no preflight is ever needed
      return problem_for(req, 403, "Forbidden",
                         "cross-origin requests are answered for the --origin values only",
                         kProblemForbiddenOrigin);
  }
  Response res = make(204, req, "", "");
  res.set(bhttp::field::allow, m.allow);
  if (preflight) {
    res.set(bhttp::field::access_control_allow_methods, m.allow);
    res.set(bhttp::field::access_control_allow_headers, "Authorization, Content-Type");
    res.set(bhttp::field::access_control_max_age, "600");
  }
  return res;
}

Response respond(Service& s, const Request& req, const Match& m) {
  const bool write = req.method() == bhttp::verb::post || req.method() == bhttp::verb::put ||
                     req.method() == bhttp::verb::delete_;
  switch (m.route) {
    case Route::not_found:
      return problem_for(req, 404, "Not Found", "no such resource");
    case Route::bad_request:
      return problem_for(req, 400, "Bad Request", m.error);
    case Route::method_not_allowed: {
      Response r =
          problem_for(req, 405, "Method Not Allowed",
                      std::string(req.method_string()) + " is not allowed here; use " + m.allow);
      r.set(bhttp::field::allow, m.allow);
      return r;
    }
    case Route::options:
      return options(s, req, m);
    default:
      break;
  }
  if (auto denied = check_access(s, req, write)) return *denied;

  try {
    switch (m.route) {
      case Route::livez:
        return json_response(200, req, {{"status", "ok"}});
      case Route::readyz:
        if (s.draining)
          return problem_for(req, 503, "Service Unavailable", "the service is shutting down");
        if (!s.store->healthy())
          return problem_for(req, 503, "Service Unavailable", "the database does not answer or is corrupt");
        return json_response(200, req, {{"status", "ready"}});
      case Route::metrics:
        return make(200, req, s.metrics.render(store_metrics(s)),
                    "text/plain; version=0.0.4; charset=utf-8");
      case Route::openapi:
        return make(200, req, std::string(kOpenApiJson), "application/json");
      case Route::scores_list: {
        json list = json::array();
        for (const auto& r : s.store->list()) list.push_back(score_json(r, false));
        return json_response(200, req, {{"scores", list}});
      }
      case Route::scores_create: {
        scores::CompileResult c;
        if (auto bad = compile_body(s, req, c)) return *bad;
        const storage::Revision r = s.store->create(new_id("s-"), c.compiled->title,
                                                    c.compiled->summary_json(), req.body());
        s.cache.put(r.id, r.revision, c.compiled);
        s.metrics.submissions_accepted++;
        Response res = json_response(201, req, score_json(r, false));
        res.set(bhttp::field::location, "/api/scores/" + r.id);
        return res;
      }
      case Route::score_get: {
        std::optional<Response> bad;
        const auto rev = revision_param(m, bad, req);
        if (bad) return *bad;
        const auto r = s.store->get(m.id, rev);
        if (!r)
          return problem_for(req, 404, "Not Found",
                             rev ? "no revision " + std::to_string(*rev) + " of score " + m.id
                                 : "no score " + m.id);
        return json_response(200, req, score_json(*r, true));
      }
      case Route::score_put: {
        if (!s.store->get(m.id)) return problem_for(req, 404, "Not Found", "no score " + m.id);
        scores::CompileResult c;
        if (auto bad = compile_body(s, req, c)) return *bad;
        const auto r =
            s.store->add_revision(m.id, c.compiled->title, c.compiled->summary_json(), req.body());
        if (!r) return problem_for(req, 404, "Not Found", "no score " + m.id);
        s.cache.put(r->id, r->revision, c.compiled);
        s.metrics.submissions_accepted++;
        Response res = json_response(200, req, score_json(*r, false));
        res.set(bhttp::field::content_location,
                "/api/scores/" + r->id + "?revision=" + std::to_string(r->revision));
        return res;
      }
      case Route::score_delete: {
        if (!s.store->remove(m.id)) return problem_for(req, 404, "Not Found", "no score " + m.id);
        s.cache.forget(m.id);
        if (s.scale_out) s.scale_out->rows().remove_score(m.id);
        s.rooms.remove_score(m.id);
        return make(204, req, "", "");
      }
      case Route::score_poses: {
        std::optional<Response> bad;
        const auto rc = compiled_revision(s, m, req, bad);
        if (bad) return *bad;
        return make(200, req, rc.compiled->poses_json(), "application/json");
      }
      case Route::score_notation: {
        std::optional<Response> bad;
        const auto rc = compiled_revision(s, m, req, bad);
        if (bad) return *bad;
        return make(200, req, rc.compiled->notation_json(rc.revision.text), "application/json");
      }
      case Route::score_export_glb:
      case Route::score_export_bvh: {
        std::optional<Response> bad;
        const auto rc = compiled_revision(s, m, req, bad);
        if (bad) return *bad;
        const auto& r = rc.revision;
        const auto& c = rc.compiled;
        const auto opts = export_params(m, c->motion, req, bad);
        if (bad) return *bad;
        const double fps = opts.fps;
        const std::size_t dancers =
            m.route == Route::score_export_glb
                ? (opts.dancer || s.avatar ? 1 : c->motion.dancer_count())
                : 1;
        const double frames =
            static_cast<double>(engine::exports::last_frame(c->motion.duration(), fps) + 1) *
            static_cast<double>(dancers);
        if (frames > static_cast<double>(kMaxExportDancerFrames)) {
          char fps_text[32];
          std::snprintf(fps_text, sizeof fps_text, "%g", fps);
          return problem_for(
              req, 422, "The export is too long",
              "this export would hold " + std::to_string(static_cast<long long>(frames)) +
                  " sampled poses (dancers x frames at " + fps_text + " fps); the limit is " +
                  std::to_string(kMaxExportDancerFrames) +
                  ". Export one dancer (?dancer=ID), at a lower ?fps, or a shorter score",
              kProblemExportTooLong);
        }
        ExportSlot slot(s.exports_running);
        if (!slot) {
          Response busy = problem_for(req, 503, "Service Unavailable",
                                      "another export is being written; retry in a moment",
                                      kProblemExportBusy);
          busy.set(bhttp::field::retry_after, "2");
          return busy;
        }
        const std::string base = "attachment; filename=\"" + r.id + "-r" +
                                 std::to_string(r.revision);
        if (m.route == Route::score_export_glb && s.avatar) {
          // serve --avatar: that avatar animated, one dancer (?dancer=ID, else the first)
          engine::exports::AvatarExportOptions o;
          o.fps = fps;
          o.dancer = opts.dancer.value_or(0);
          const auto bytes = engine::exports::export_avatar_glb(c->motion, *s.avatar, o);
          if (!glb_complete(bytes))
            return problem_for(req, 500, "Internal Server Error", "the GLB could not be written");
          Response res = make(200, req, std::string(bytes.begin(), bytes.end()), "model/gltf-binary");
          res.set(bhttp::field::content_disposition, base + ".glb\"");
          return res;
        }
        if (m.route == Route::score_export_glb) {
          engine::exports::GltfExportOptions o;
          o.fps = fps;
          if (opts.dancer) o.dancers = {*opts.dancer};
          const auto bytes = engine::exports::export_glb(c->motion, o);
          if (!glb_complete(bytes))
            return problem_for(req, 500, "Internal Server Error", "the GLB could not be written");
          Response res = make(200, req, std::string(bytes.begin(), bytes.end()), "model/gltf-binary");
          res.set(bhttp::field::content_disposition, base + ".glb\"");
          return res;
        }
        // BVH holds one skeleton: the first dancer, or ?dancer=ID
        engine::exports::BvhOptions o;
        o.fps = fps;
        o.dancer = opts.dancer.value_or(0);
        o.units_per_metre = opts.units_per_metre;
        if (s.avatar) o.joint_names = engine::exports::bvh_joint_names(*s.avatar);  // its names
        Response res = make(200, req, engine::exports::export_bvh(c->motion, o), "text/plain; charset=utf-8");
        res.set(bhttp::field::content_disposition, base + ".bvh\"");
        return res;
      }
      case Route::avatar: {
        if (s.avatar) {  // serve --avatar: the rig as loaded, one GLB
          Response res = make(200, req, s.avatar_glb, "model/gltf-binary");
          res.set(bhttp::field::cache_control, "no-cache");
          return res;
        }
        // the default dancer, built once (thread-safe static initialization)
        static const std::string glb = [] {
          const auto bytes = engine::avatar::build_glb(engine::skeleton::default_dancer());
          return std::string(bytes.begin(), bytes.end());
        }();
        Response res = make(200, req, glb, "model/gltf-binary");
        res.set(bhttp::field::cache_control, "public, max-age=3600");
        return res;
      }
      case Route::rooms_list: {
        json list = json::array();
        if (s.scale_out)
          for (const auto& row : s.scale_out->rows().list())
            list.push_back(room_json(row_info(s, row), req));
        else
          for (const auto& r : s.rooms.list()) list.push_back(room_json(r->info(), req));
        return json_response(200, req, {{"rooms", list}});
      }
      case Route::rooms_create:
        return create_room(s, req);
      case Route::room_get: {
        if (s.scale_out) {
          const auto row = s.scale_out->rows().get(m.id);
          if (!row) return problem_for(req, 404, "Not Found", "no room " + m.id);
          return json_response(200, req, room_json(row_info(s, *row), req));
        }
        auto r = s.rooms.get(m.id);
        if (!r) return problem_for(req, 404, "Not Found", "no room " + m.id);
        return json_response(200, req, room_json(r->info(), req));
      }
      case Route::room_delete:
        if (s.scale_out) {
          // every instance closes its sockets of the room when it hears of the deletion
          if (!s.scale_out->rows().remove(m.id))
            return problem_for(req, 404, "Not Found", "no room " + m.id);
          s.rooms.remove(m.id, static_cast<std::uint16_t>(proto::ErrorCode::room_closed));
          return make(204, req, "", "");
        }
        if (!s.rooms.remove(m.id, static_cast<std::uint16_t>(proto::ErrorCode::room_closed)))
          return problem_for(req, 404, "Not Found", "no room " + m.id);
        return make(204, req, "", "");
      case Route::room_socket: {
        Response r = problem_for(req, 426, "Upgrade Required",
                                 "this is a WebSocket endpoint: send a WebSocket upgrade");
        r.set(bhttp::field::upgrade, "websocket");
        r.set(bhttp::field::connection, "Upgrade");
        return r;
      }
      case Route::static_file:
        return static_file(s, req, m);
      case Route::score_music_get:
      case Route::score_music_put:
      case Route::score_music_delete:
        return music(s, req, m);
      case Route::score_alignment_get:
      case Route::score_alignment_put:
        return alignment(s, req, m);
      case Route::avatars_list:
      case Route::avatars_create:
      case Route::avatar_get:
      case Route::avatar_delete:
        return avatars(s, req, m);
      default:
        break;
    }
  } catch (const storage::StoreError& e) {
    return storage_problem(s, req, e);
  } catch (const std::exception& e) {
    std::cerr << "arabesque serve: " << req.method_string() << " "
              << std::string(req.target()).substr(0, 200) << " failed: " << e.what() << std::endl;
    return problem_for(req, 500, "Internal Server Error", "the request failed");
  }
  return problem_for(req, 404, "Not Found", "no such resource");
}

}  // namespace

Response handle(Service& s, const Request& req, const Match& m) {
  Response res = respond(s, req, m);
  if (req.method() == bhttp::verb::head && !res.body().empty()) {
    // (a route that answers HEAD without reading its body has set Content-Length itself)
    const auto size = res.body().size();
    res.body().clear();
    res.content_length(size);
  }
  if (const auto origin = cors_origin(s, req)) {
    res.set(bhttp::field::access_control_allow_origin, *origin);
    res.set(bhttp::field::access_control_expose_headers,
            "Content-Disposition, Content-Location, Location, Retry-After, WWW-Authenticate");
  }
  if (!req[bhttp::field::origin].empty()) res.set(bhttp::field::vary, "Origin");
  return res;
}

}  // namespace server::http
