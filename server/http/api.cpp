#include "server/http/api.hpp"

#include <boost/beast/version.hpp>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/avatar/avatar.hpp"
#include "engine/exports/bvh_export.hpp"
#include "engine/exports/gltf_export.hpp"
#include "server/http/router.hpp"

namespace server::http {

extern const std::string_view kOpenApiJson;  // openapi.json, embedded at build time

namespace {

using json = nlohmann::json;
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

Response json_response(unsigned status, const Request& req, const json& j) {
  return make(status, req, j.dump(), "application/json");
}

Response problem_for(const Request& req, unsigned status, std::string_view title,
                     std::string_view detail, std::string_view type = {}) {
  return problem(status, title, detail, req.version(), req.keep_alive(), type);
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

json room_json(const rooms::RoomInfo& i, const Request& req) {
  const std::string host(req[bhttp::field::host]);
  return {{"id", i.id},
          {"score", {{"id", i.score.id}, {"revision", i.score.revision}, {"title", i.score.title}}},
          {"tick_rate", i.tick_rate},
          {"clients", i.clients},
          {"created_us", i.created_us},
          {"ws", "/ws/rooms/" + i.id},
          {"ws_url", host.empty() ? json(nullptr) : json("ws://" + host + "/ws/rooms/" + i.id)}};
}

Response storage_problem(Service& s, const Request& req, const storage::StoreError& e) {
  s.metrics.storage_errors++;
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

// Parses and compiles a submitted score; a 4xx problem when it is not acceptable.
std::optional<Response> compile_body(Service& s, const Request& req, scores::CompileResult& out) {
  if (!media_type_is(req, "text/plain"))
    return problem_for(req, 415, "Unsupported Media Type",
                       "send the score's BMN text as text/plain");
  out = scores::compile(req.body(), "untitled.bmn");
  if (out.compiled) return std::nullopt;
  s.metrics.submissions_rejected++;
  json errors = json::array();
  for (const auto& d : out.errors)
    errors.push_back({{"line", d.pos.line}, {"column", d.pos.column}, {"message", d.message}});
  json p = {{"type", "urn:arabesque:problem:invalid-score"},
            {"title", "The score is not valid"},
            {"status", 422},
            {"detail", std::to_string(out.errors.size()) + " error(s) in the score; nothing "
                                                           "was stored"},
            {"errors", errors}};
  return make(422, req, p.dump(), "application/problem+json");
}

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
  bool found = inside && fs::is_regular_file(file, ec) && fs::file_size(file, ec) <= kMaxStaticFile;
  if (found) {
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
  Response res = make(200, req, std::move(body), type);
  res.set("X-Content-Type-Options", "nosniff");
  if (req.method() == bhttp::verb::head) {
    const auto size = res.body().size();
    res.body().clear();
    res.content_length(size);
  }
  return res;
}

Response create_room(Service& s, const Request& req) {
  if (!media_type_is(req, "application/json"))
    return problem_for(req, 415, "Unsupported Media Type", "send a JSON object");
  const json body = json::parse(req.body(), nullptr, false);
  if (!body.is_object())
    return problem_for(req, 400, "Bad Request", "the body must be a JSON object");
  for (const auto& [k, v] : body.items())
    if (k != "score_id" && k != "revision" && k != "tick_rate")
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
  const std::string score_id = body["score_id"];
  auto rev = s.store->get(score_id, revision);
  if (!rev)
    return problem_for(
        req, 422, "Unknown score",
        "no score " + score_id + (revision ? " with revision " + std::to_string(*revision) : ""));
  auto compiled = s.compiled(*rev);
  if (!compiled)
    return problem_for(req, 500, "Internal Server Error", "the stored score no longer compiles");
  // rooms are spread over the I/O shards; each shard's rooms tick at their own phase
  const std::size_t shard = s.io.next_room_index();
  auto room = std::make_shared<rooms::Room>(
      s.io.context(shard).get_executor(), new_id("r-"),
      proto::ScoreRef{rev->id, rev->revision, rev->title}, compiled, tick, s.metrics,
      static_cast<double>(shard) / static_cast<double>(s.io.size()));
  if (!s.rooms.add(room))
    return problem_for(req, 503, "Service Unavailable",
                       "the service has its maximum number of rooms (" +
                           std::to_string(rooms::kMaxRooms) + "); delete one first");
  Response res = json_response(201, req, room_json(room->info(), req));
  res.set(bhttp::field::location, "/api/rooms/" + room->id());
  return res;
}

}  // namespace

Response problem(unsigned status, std::string_view title, std::string_view detail, unsigned version,
                 bool keep_alive, std::string_view type) {
  json p = {{"type", type.empty() ? "about:blank" : std::string(type)},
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

std::size_t body_limit(std::string_view method, std::string_view target) {
  const Match m = match(method, target);
  return (m.route == Route::scores_create || m.route == Route::score_put) ? kMaxScoreBody
                                                                          : kMaxOtherBody;
}

std::optional<Response> check_access(const Service& s, const Request& req, bool write,
                                     std::string_view query_token) {
  const std::string_view origin = req[bhttp::field::origin];
  if (!origin.empty()) {
    bool allowed = false;
    for (const auto& o : s.config.origins) allowed = allowed || o == origin;
    if (s.config.origins.empty()) {
      const std::string host(req[bhttp::field::host]);
      allowed = origin == "http://" + host || origin == "https://" + host;
    }
    if (!allowed)
      return problem_for(req, 403, "Forbidden",
                         "pages from origin " + std::string(origin) +
                             " may not use this service (see serve --origin)");
  }
  if (write && !s.config.token.empty()) {
    const std::string_view auth = req[bhttp::field::authorization];
    const bool bearer =
        iequals_prefix(auth, "bearer ") && constant_time_equal(auth.substr(7), s.config.token);
    const bool query = !query_token.empty() && constant_time_equal(query_token, s.config.token);
    if (!bearer && !query) {
      Response r = problem_for(req, 401, "Unauthorized",
                               "this needs the service's access token: Authorization: Bearer T");
      r.set(bhttp::field::www_authenticate, "Bearer realm=\"arabesque\"");
      return r;
    }
  }
  return std::nullopt;
}

Response handle(Service& s, const Request& req) {
  const Match m = match(req.method_string(), req.target());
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
          return problem_for(req, 503, "Service Unavailable", "the database does not answer");
        return json_response(200, req, {{"status", "ready"}});
      case Route::metrics:
        return make(200, req, s.metrics.render(), "text/plain; version=0.0.4; charset=utf-8");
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
        s.rooms.remove_score(m.id);
        return make(204, req, "", "");
      }
      case Route::score_poses: {
        std::optional<Response> bad;
        const auto rc = compiled_revision(s, m, req, bad);
        if (bad) return *bad;
        return make(200, req, rc.compiled->poses_json(), "application/json");
      }
      case Route::score_export_glb:
      case Route::score_export_bvh: {
        std::optional<Response> bad;
        const auto rc = compiled_revision(s, m, req, bad);
        if (bad) return *bad;
        const auto& r = rc.revision;
        const auto& c = rc.compiled;
        const std::string base = "attachment; filename=\"" + r.id + "-r" +
                                 std::to_string(r.revision);
        if (m.route == Route::score_export_glb) {
          const auto bytes = engine::exports::export_glb(c->motion);
          if (bytes.empty())
            return problem_for(req, 500, "Internal Server Error", "the GLB could not be written");
          Response res = make(200, req, std::string(bytes.begin(), bytes.end()), "model/gltf-binary");
          res.set(bhttp::field::content_disposition, base + ".glb\"");
          return res;
        }
        // BVH holds one skeleton: the first dancer, or ?dancer=ID
        engine::exports::BvhOptions o;
        if (const auto want_q = m.query.get("dancer")) {
          const std::string want(*want_q);
          bool found = false;
          for (std::size_t d = 0; d < c->motion.dancer_count(); ++d)
            if (c->motion.dancer(d).id == want) {
              o.dancer = d;
              found = true;
            }
          if (!found) return problem_for(req, 404, "Not Found", "no dancer " + want + " in the score");
        }
        Response res = make(200, req, engine::exports::export_bvh(c->motion, o), "text/plain; charset=utf-8");
        res.set(bhttp::field::content_disposition, base + ".bvh\"");
        return res;
      }
      case Route::avatar: {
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
        for (const auto& r : s.rooms.list()) list.push_back(room_json(r->info(), req));
        return json_response(200, req, {{"rooms", list}});
      }
      case Route::rooms_create:
        return create_room(s, req);
      case Route::room_get: {
        auto r = s.rooms.get(m.id);
        if (!r) return problem_for(req, 404, "Not Found", "no room " + m.id);
        return json_response(200, req, room_json(r->info(), req));
      }
      case Route::room_delete:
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
      default:
        break;
    }
  } catch (const storage::StoreError& e) {
    return storage_problem(s, req, e);
  } catch (const std::exception& e) {
    return problem_for(req, 500, "Internal Server Error", "the request failed");
  }
  return problem_for(req, 404, "Not Found", "no such resource");
}

}  // namespace server::http
